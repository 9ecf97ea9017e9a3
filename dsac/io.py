"""Files: atomic writes, NetCDF write/read with checksums, opening results, the job-log tee.

Every writer of the package goes through :func:`atomic_path`: it yields a temporary name beside
the target, and only a complete file is renamed to the final name (a killed job leaves a
temporary, never half a file under the final name). Temporaries are named
``.<name>.<host>.<pid>.tmp`` (a long name shortened to its head and a digest, so that a 255-byte
name has a temporary too); those of writers on this host that no longer run are removed
(:func:`remove_stale_temporaries`) when the file is written again, and all of them below a
folder by :func:`remove_stale_temporaries_under` (the workflow does so when it starts: a figure,
a GIF or a NetCDF file killed mid-write is swept even when no job writes it again).

* :func:`write_dataset` writes NetCDF4 (zlib, Fletcher-32 checksums on every variable,
  ``Conventions`` :data:`CONVENTIONS`, and in the group :data:`FILE_GROUP` the attribute
  ``dsac_checksum``, a SHA-256 of the contents, :func:`content_checksum`, beside the file's
  own attributes such as a shard's index: xarray neither reads nor copies that group).
* :func:`read_dataset` opens one file; a truncated or corrupted one is an
  :class:`UnreadableFileError` naming it (one line), never a NetCDF/HDF5 traceback. Only a
  file :func:`write_dataset` wrote is checked against its checksum: a subset or an edit a user
  saved with xarray is the user's file, not a corrupted one.
* :func:`open_results` opens a merged sweep file (``results/sweeps/<sweep>.nc``) for a user:

  >>> ds = open_results("results/sweeps/stability_map.nc")        # doctest: +SKIP
  >>> ds.A.where((ds.stable == 1) & (ds.A > 0.7), drop=True)        # doctest: +SKIP

  It adds, for convenience (:func:`decorated`), ``regime_name`` (``status_name``, ...): the
  flag meaning of each integer code, so ``ds.where(ds.regime_name == "stable_p1")`` reads as it
  says. Codes stay small integers in the file (``flag_values`` / ``flag_meanings``, no
  ``_FillValue``: a plain ``xr.open_dataset`` keeps them integers too); :func:`code` turns a
  meaning into its value: ``ds.regime == code(ds.regime, "stable_p1")``. The multipliers are
  stored as ``*_re`` / ``*_im`` pairs; :func:`complex_pair` makes them complex. What
  ``open_results`` returns writes back with ``to_netcdf`` and reopens with it.
  A directory of shards is merged by :func:`dsac.study.open_shards` (the merge is the sweep's
  business, not this module's).
* :class:`Tee`: the log of a workflow job, to its log file and optionally stderr (the frame
  of a workflow script is :func:`dsac.study.jobs.job`).

This module knows nothing of sweeps or models (it imports only numpy, and xarray when used).
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import socket
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np


class UnreadableFileError(OSError):
    """A results file that cannot be read (truncated, corrupted, not NetCDF): one line naming it."""


# ============================================================================================
# atomic writes
# ============================================================================================
#: the longest file name most filesystems allow (bytes)
NAME_MAX = 255


def _temporary_stem(name: str) -> str:
    """``name``, or when ``.<name>.<host>.<pid>.tmp`` could pass :data:`NAME_MAX` bytes, its
    head and a digest of it (a final name of 255 bytes has a temporary too)."""
    budget = NAME_MAX - len(os.fsencode(f"..{socket.gethostname()}..tmp")) - 10  # 10: any pid
    utf8 = _is_utf8(name)
    if utf8 and len(os.fsencode(name)) <= budget:
        return name
    digest = "~" + hashlib.sha256(os.fsencode(name)).hexdigest()[:16]
    head = name if utf8 else ""  # a name that is not UTF-8: the digest alone (NetCDF needs UTF-8)
    while head and len(os.fsencode(head + digest)) > budget:
        head = head[:-1]
    return head + digest


def _is_utf8(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:  # bytes that are not UTF-8, surrogate-escaped by os.fsdecode
        return False
    return True


@contextmanager
def _utf8_path(path: Path, writing: bool) -> Iterator[str]:
    """``path`` as netCDF4 can open it: netCDF4 encodes a path as UTF-8, and a folder or file
    whose name is not UTF-8 is reached through ``/proc/self/fd`` (Linux) instead."""
    import errno

    if _is_utf8(os.path.abspath(path)):  # xarray makes a relative path absolute
        yield str(path)
        return
    if not os.path.isdir("/proc/self/fd") or (writing and not _is_utf8(path.name)):
        raise OSError(errno.EINVAL, "NetCDF cannot open a path that is not UTF-8", str(path))
    fd = os.open(path.parent if writing else path, os.O_RDONLY)
    try:
        yield f"/proc/self/fd/{fd}/{path.name}" if writing else f"/proc/self/fd/{fd}"
    finally:
        os.close(fd)


def _temporary_name(path: Path) -> Path:
    """``.<name>.<host>.<pid>.tmp`` beside ``path``: unique per writer, never a final name."""
    stem = _temporary_stem(path.name)
    return path.with_name(f".{stem}.{socket.gethostname()}.{os.getpid()}.tmp")


def _fsync(path: Path) -> None:
    """Flush a file's (or a directory's entries') data to disk, where the filesystem can."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:  # e.g. a directory on a filesystem that does not sync directories
        pass
    finally:
        os.close(fd)


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. PermissionError: it exists, under another user
        return True
    return True


def _stale(tmp: Path, target_name: str | None = None) -> bool:
    """Whether ``tmp`` is a temporary (``.<name>.<host>.<pid>.tmp``, of ``target_name`` when
    given) of a writer on this host that no longer runs."""
    core = tmp.name
    if not (core.startswith(".") and core.endswith(".tmp")):
        return False
    core = core[1:-len(".tmp")]
    mark = f".{socket.gethostname()}."
    cut = core.rfind(mark)
    if cut <= 0 or (target_name is not None and core[:cut] != target_name):
        return False
    pid = core[cut + len(mark):]
    return pid.isdigit() and int(pid) != os.getpid() and not pid_alive(int(pid))


def _unlink(paths) -> list[Path]:
    gone = []
    for tmp in paths:
        try:
            tmp.unlink()
            gone.append(tmp)
        except FileNotFoundError:  # removed meanwhile by another cleaner
            pass
    return gone


def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Delete the temporaries of ``path`` left by writers on this host that no longer run
    (a job killed mid-write); returns them. Another host's, or a live writer's, are kept."""
    path = Path(path)
    stem = _temporary_stem(path.name)
    return _unlink([t for t in path.parent.glob(f".{glob.escape(stem)}.*.tmp")
                    if _stale(t, stem)])


def remove_stale_temporaries_under(folder: str | os.PathLike) -> list[Path]:
    """Delete every stale temporary (:func:`remove_stale_temporaries`) below ``folder``: those
    of files no job writes again (a figure killed mid-plot whose job is not rerun, a GIF, a
    NetCDF file; the workflow calls this when it starts). Returns them."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    return _unlink([t for t in folder.rglob(".*.tmp") if t.is_file() and _stale(t)])


def clamp_future_mtimes(folder: str | os.PathLike, slack: float = 2.0) -> list[Path]:
    """Set to now the modification time of every file below ``folder`` dated more than
    ``slack`` seconds in the future (written under a clock that ran ahead, or since set back, or
    touched): Snakemake touches each output when its job ends and refuses it when it is older
    than an input, so one such input failed its job on every run until the clock caught up.
    Returns the files moved (their dependants rerun, with the same bytes)."""
    import time

    folder = Path(folder)
    if not folder.is_dir():
        return []
    now = time.time_ns()
    moved = []
    for p in folder.rglob("*"):
        try:
            st = p.lstat()
            if p.is_file() and not p.is_symlink() and st.st_mtime_ns > now + int(slack * 1e9):
                os.utime(p, ns=(st.st_atime_ns, now))
                moved.append(p)
        except OSError:  # removed meanwhile, or not ours to change
            continue
    return moved


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; write the file there. On success it is synced
    and renamed over ``path`` (a file under its final name is always complete); on an error it
    is removed. The parent directory is created; stale temporaries of ``path`` are removed.

    The temporary name ends in ``.tmp``: writers that infer the format from the suffix must be
    told it (``savefig(tmp, format="png")``, ``Image.save(tmp, format="GIF")``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    tmp = _temporary_name(path)
    try:
        yield tmp
        _fsync(tmp)  # the bytes reach the disk before the name does (a crash, not only a kill)
        os.replace(tmp, path)
        _fsync(path.parent)
    except OSError as e:
        if e.filename is not None or e.errno is None:
            raise
        # a writer's OSError names no file (savefig, Pillow): name the target
        raise OSError(e.errno, _reason(e.errno, e.strerror), str(path)) from None
    finally:
        if tmp.exists():
            tmp.unlink()


def _reason(err: int | None, text: str | None) -> str:
    """The words of an errno, for one line (``cannot write, no space left on device``)."""
    import errno as _errno

    if err in (_errno.ENOSPC, getattr(_errno, "EDQUOT", -1)):
        return "cannot write, no space left on device" + (
            " (disk quota exceeded)" if err != _errno.ENOSPC else "")
    return text or os.strerror(err or _errno.EIO)


def _disk_full(folder: Path) -> bool:
    """Whether the filesystem of ``folder`` is (nearly) full: under 1 MiB free."""
    try:
        st = os.statvfs(folder)
    except (OSError, AttributeError):
        return False
    return st.f_bavail * st.f_frsize < 2**20


# ============================================================================================
# NetCDF
# ============================================================================================
def encoding_for(ds) -> dict[str, dict[str, Any]]:
    """zlib-compressed encoding and a Fletcher-32 checksum on every variable, coordinates
    included, so that a flipped bit is a read error (:class:`UnreadableFileError`), never a
    silently wrong number. Floats declare the fill NaN; integers (codes, counts) declare none:
    xarray turns an integer variable with a ``_FillValue`` into floats, and a code must stay an
    integer under a plain ``xr.open_dataset`` (its -1, "no value", is outside ``valid_min``)."""
    enc: dict[str, dict[str, Any]] = {}
    for name, v in ds.variables.items():
        for key in ("_FillValue", "missing_value"):  # a file opened with mask_and_scale=False
            v.attrs.pop(key, None)
        e: dict[str, Any] = {"fletcher32": True}
        if name not in ds.dims:  # a dimension's coordinate: small, never missing, no fill
            e.update(zlib=True, complevel=4, shuffle=True)
        e["_FillValue"] = np.nan if v.dtype.kind == "f" and name not in ds.dims else None
        if v.dtype.kind in "OUS":  # text (a user's *_name variable): no filters apply
            e = {}
        enc[name] = e
    return enc


#: the unit of the model's lengths in the parameter table: half the wall gap, d_wall
LENGTH_UNIT = "d_wall"


def cf_units(units: str, d_wall: float) -> dict[str, str]:
    """The CF attributes of a unit of the parameter table: UDUNITS has no ``d_wall``, so a
    length in units of d_wall is nondimensional, ``units = "1"``, with its scale in
    ``length_unit = "d_wall = 0.045 m"``; any other unit is returned as it is."""
    if units == LENGTH_UNIT:
        return {"units": "1", "length_unit": f"{LENGTH_UNIT} = {float(d_wall):g} m"}
    return {"units": units}


#: the CF version every file written by :func:`write_dataset` declares (the newest one the CF
#: checker, ``cfchecks`` 4.1, knows; tests/test_data_conventions.py runs it on every file)
CONVENTIONS = "CF-1.8"
#: the netCDF group of a file written by :func:`write_dataset` that holds what belongs to that
#: file rather than to its data: :data:`CHECKSUM_ATTR` and the per-file attributes
#: (:data:`FILE_ATTRS`, e.g. a shard's index). xarray reads and writes the root group only, so
#: a copy made by xarray (``ds.sel(...).to_netcdf(f)``) carries no checksum that its changed
#: contents would contradict, and ``xr.open_mfdataset`` never sees a per-shard attribute.
FILE_GROUP = "dsac"
#: attribute of :data:`FILE_GROUP` holding :func:`content_checksum` of the file's contents
CHECKSUM_ATTR = "dsac_checksum"
#: key of ``Dataset.encoding``: the global attributes :func:`write_dataset` stores in
#: :data:`FILE_GROUP` instead of the root (set by the producer, e.g. a shard; restored there by
#: :func:`read_dataset`, which returns them among ``ds.attrs``)
FILE_ATTRS = "dsac_file_attrs"


def _plain(v: Any) -> Any:
    """An attribute value as plain JSON-able Python (numpy scalars and arrays unwrapped)."""
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()] if v.ndim else v.item()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    return v


def content_checksum(ds) -> str:
    """SHA-256 of a Dataset's contents: every variable's name, dims, shape, dtype, attributes
    and values, and the global attributes (but this checksum's own).

    Fletcher-32 guards each chunk, but not HDF5's chunk index: one flipped bit there can change
    a number silently (found by the reliability tests), so :func:`write_dataset` stores this
    and :func:`read_dataset` compares it.
    """
    h = hashlib.sha256()

    def put(obj: Any) -> None:
        h.update(json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str).encode())
        h.update(b"\0")

    put({str(k): _plain(v) for k, v in ds.attrs.items() if k != CHECKSUM_ATTR})
    for name in sorted(map(str, ds.variables)):
        var = ds.variables[name]
        a = np.asarray(var.values)
        text = a.dtype.kind in "OUS"
        put([name, list(map(str, var.dims)), list(a.shape), "text" if text else a.dtype.str,
             {str(k): _plain(v) for k, v in var.attrs.items() if k != "_FillValue"}])
        if text:
            h.update("\0".join(map(str, a.ravel().tolist())).encode())
        else:
            h.update(np.ascontiguousarray(a).tobytes())
    return "sha256:" + h.hexdigest()


def _check_attrs(ds, path: Path) -> None:
    """Refuse text attributes NetCDF cannot store as given (a NUL ends a C string; a lone
    surrogate is no UTF-8): written, the file would differ from its checksum forever."""
    for owner, attrs in [("", ds.attrs)] + [(f"{n}:", v.attrs) for n, v in ds.variables.items()]:
        for k, v in attrs.items():
            for text in (v if isinstance(v, list | tuple) else [v]):
                if not isinstance(text, str):
                    continue
                bad = "\0" in text
                if not bad:
                    try:
                        text.encode("utf-8")
                    except UnicodeEncodeError:
                        bad = True
                if bad:
                    raise ValueError(f"{path}: attribute {owner}{k} = {text[:40]!r}...: NetCDF "
                                     "cannot store a NUL character or a lone surrogate")


def write_dataset(ds, path: str | os.PathLike) -> Path:
    """Write ``ds`` as NetCDF4 (zlib, Fletcher-32) through :func:`atomic_path`: a file under its
    final name is always complete. ``Conventions`` is :data:`CONVENTIONS` unless ``ds`` says
    otherwise. The group :data:`FILE_GROUP` holds :data:`CHECKSUM_ATTR`
    (:func:`content_checksum` of what :func:`read_dataset` will return) and the global
    attributes named in ``ds.encoding[FILE_ATTRS]``. Text attributes that
    NetCDF cannot store as given (a NUL, a lone surrogate) are a ``ValueError`` naming them; a
    failed write (a full disk: netCDF4 says only "NetCDF: HDF error") is an ``OSError`` naming
    the file and the reason, ``<path>: cannot write, no space left on device``."""
    path = Path(path)
    _check_attrs(ds, path)
    ds = ds.copy(deep=False)
    for v in ds.variables.values():  # the copy's own attribute dicts: encoding_for edits them
        v.attrs = dict(v.attrs)
    encoding = encoding_for(ds)
    ds.attrs = {k: v for k, v in ds.attrs.items() if k != CHECKSUM_ATTR}
    ds.attrs.setdefault("Conventions", CONVENTIONS)
    checksum = content_checksum(ds)  # of the attributes read_dataset returns: root and group
    own = tuple(ds.encoding.get(FILE_ATTRS, ()))
    group = {k: ds.attrs.pop(k) for k in own if k in ds.attrs}
    group[CHECKSUM_ATTR] = checksum
    import errno

    with atomic_path(path) as tmp, _utf8_path(tmp, writing=True) as where:
        try:
            ds.to_netcdf(where, engine="netcdf4", format="NETCDF4", encoding=encoding)
            import netCDF4

            with netCDF4.Dataset(where, "a") as nc:
                nc.createGroup(FILE_GROUP).setncatts(
                    {k: _plain(v) if isinstance(v, np.generic) else v for k, v in group.items()})
        except (OSError, RuntimeError) as e:  # netCDF4 says "NetCDF: HDF error" on a full disk
            if isinstance(e, OSError) and e.filename is not None and not _disk_full(path.parent):
                raise OSError(e.errno, e.strerror, str(path)) from None
            why = " ".join(str(getattr(e, "strerror", None) or e).split())[:200]
            if getattr(e, "errno", None) == errno.ENOSPC or _disk_full(path.parent):
                raise OSError(errno.ENOSPC, _reason(errno.ENOSPC, None), str(path)) from None
            raise OSError(errno.EIO, f"cannot write ({why})", str(path)) from None
    return path


def _decoded(ds) -> None:
    """Codes kept as integers, floats masked (in place): the file was opened with
    ``mask_and_scale=False``. An integer's fill (files of dsac before 0.x, or another writer's)
    is dropped, a float's moves to the encoding (NaN where the file holds it), so the Dataset
    writes back with ``to_netcdf`` as it came."""
    for name, v in ds.variables.items():
        fill = v.attrs.pop("_FillValue", None)
        missing = v.attrs.pop("missing_value", None)
        if v.dtype.kind != "f":
            v.encoding["_FillValue"] = None
            continue
        for f in (fill, missing):
            if f is not None and np.isfinite(np.asarray(f, dtype=float)).all():
                v.values = np.where(np.isin(v.values, np.asarray(f)), np.nan, v.values)
        v.encoding["_FillValue"] = None if name in ds.dims else np.nan


def read_dataset(path: str | os.PathLike):
    """Open one NetCDF file, loaded into memory, codes kept as integers, floats with NaN where
    missing. A missing, truncated, corrupted (Fletcher-32, or a file of :func:`write_dataset`
    whose contents differ from its :data:`CHECKSUM_ATTR`) or non-NetCDF file raises
    :class:`UnreadableFileError` with one line naming it. The per-file attributes of
    :data:`FILE_GROUP` are returned among ``ds.attrs`` (their names in
    ``ds.encoding[FILE_ATTRS]``), the checksum is dropped (the Dataset may be changed;
    :func:`write_dataset` writes a new one).

    Integrity is checked on the files :func:`write_dataset` wrote: a file without the group
    (written by xarray or another tool, a subset of a result) is read unchecked, and a global
    attribute ``dsac_checksum`` (files of dsac 0.x before the group, and every copy xarray
    made of one) is dropped unchecked: a copy carries it forward without its meaning."""
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise UnreadableFileError(f"{p}: no such file" if not p.exists() else f"{p}: not a file")
    try:
        with _utf8_path(p, writing=False) as where:
            with xr.open_dataset(where, engine="netcdf4", mask_and_scale=False) as f:
                ds = f.load()
            import netCDF4

            with netCDF4.Dataset(where) as nc:
                grp = nc.groups.get(FILE_GROUP)
                own = {k: _plain(grp.getncattr(k)) for k in grp.ncattrs()} if grp else {}
    except Exception as e:  # noqa: BLE001 - netCDF4/HDF5 raise OSError, RuntimeError, ValueError...
        why = getattr(e, "strerror", None) or str(e) or type(e).__name__
        why = " ".join(str(why).split())[:200]
        raise UnreadableFileError(f"{p}: not a readable NetCDF file, truncated or corrupted "
                                  f"({why}); delete it and rerun to recompute it") from None
    _decoded(ds)
    ds.attrs.pop(CHECKSUM_ATTR, None)
    stored = own.pop(CHECKSUM_ATTR, None)
    ds.attrs.update(own)
    ds.encoding[FILE_ATTRS] = tuple(own)
    if stored is not None and str(stored) != content_checksum(ds):
        raise UnreadableFileError(f"{p}: contents differ from the checksum written with them, "
                                  "truncated or corrupted; delete it and rerun to recompute it")
    return ds


# ============================================================================================
# opening results for a user: codes by meaning
# ============================================================================================
def code(da, meaning: str) -> int:
    """The integer value of ``meaning`` in a flag variable's ``flag_meanings``."""
    meanings = str(da.attrs.get("flag_meanings", "")).split()
    if meaning not in meanings:
        raise KeyError(f"{meaning!r} is not a flag of {da.name!r}; allowed: {', '.join(meanings)}")
    values = da.attrs.get("flag_values", np.arange(len(meanings)))
    return int(np.asarray(values).ravel()[meanings.index(meaning)])


def meanings(da) -> np.ndarray:
    """A string array of the flag meaning of each code in ``da`` ("" for fill values)."""
    names = str(da.attrs.get("flag_meanings", "")).split()
    values = np.asarray(da.attrs.get("flag_values", np.arange(len(names)))).ravel()
    lut = {int(v): n for v, n in zip(values, names, strict=False)}
    vals = np.asarray(da.values)
    out = np.full(vals.shape, "", dtype=object)
    for v, n in lut.items():
        out[vals == v] = n
    return out.astype(str)


def decorated(ds) -> Any:
    """Add a ``<code>_name`` string variable for every code variable (in place; returns
    ``ds``). Nothing complex is added (NetCDF and CF have no complex type, so the Dataset
    writes back with ``to_netcdf``): :func:`complex_pair` gives the multipliers as complex."""
    for name in list(ds.data_vars):
        da = ds[name]
        if "flag_values" in da.attrs and "flag_meanings" in da.attrs:
            ds[f"{name}_name"] = (da.dims, meanings(da),
                                  {"long_name": f"{da.attrs.get('long_name', name)} (meaning)"})
            ds[f"{name}_name"].encoding["dtype"] = "S1"  # written as CF's char array, not vlen
    return ds


def complex_pair(ds, base: str = "multipliers"):
    """The complex DataArray ``<base>_re + 1j <base>_im`` (``multipliers``, ``multipliers_p2``:
    stored as two real variables, the pair CF and netCDF4 both read)."""
    re_, im_ = ds[f"{base}_re"], ds[f"{base}_im"]
    out = re_ + 1j * im_
    out.attrs = {"units": re_.attrs.get("units", "1"),
                 "long_name": str(re_.attrs.get("long_name", base)).replace("real part of the ", "")}
    return out.rename(base)


def open_results(path: str | os.PathLike, decorate: bool = True):
    """Open a results file (a merged sweep, or any NetCDF file, e.g. a subset a user wrote with
    ``to_netcdf``) as an ``xarray.Dataset`` loaded into memory, codes as integers (-1: no value;
    floats use NaN); it writes back with ``to_netcdf``. ``decorate`` adds the ``*_name`` string
    variables (:func:`decorated`); :func:`complex_pair` gives the complex multipliers.

    A truncated or corrupted file of the workflow raises :class:`UnreadableFileError` (an ``OSError``) with one
    line naming it; a directory (of shards) an ``IsADirectoryError`` naming
    :func:`dsac.study.open_shards`, which merges it with the workflow's checks.
    """
    p = Path(path)
    if p.is_dir():
        raise IsADirectoryError(f"{p}: a directory; open a directory of shards with "
                                "dsac.study.open_shards (it merges them with the workflow's checks)")
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such results file (run `make paper` first?)")
    ds = read_dataset(p)
    return decorated(ds) if decorate else ds


# ============================================================================================
# the job log
# ============================================================================================
class Tee:
    """Write log lines to a file (and optionally stderr); a callable for
    :func:`dsac.study.run_shard`'s ``log``."""

    def __init__(self, path: str | os.PathLike | None = None, echo: bool = False) -> None:
        self.f = open(path, "w") if path else None  # noqa: SIM115 - closed in close()
        self.echo = echo

    def __call__(self, line: str) -> None:
        if self.f and not self.f.closed:
            self.f.write(line + "\n")
            self.f.flush()
        if self.echo or not self.f:
            print(line, file=sys.stderr)

    def close(self) -> None:
        if self.f:
            self.f.close()


def in_chain(e: BaseException | None, kind: type) -> Any:
    """The exception of type ``kind`` behind ``e`` (its causes and contexts), or None."""
    for _ in range(20):
        if e is None or isinstance(e, kind):
            return e
        e = e.__cause__ or e.__context__
    return None


__all__ = ["atomic_path", "remove_stale_temporaries", "remove_stale_temporaries_under",
           "clamp_future_mtimes",
           "write_dataset", "read_dataset",
           "encoding_for", "content_checksum", "CHECKSUM_ATTR", "CONVENTIONS", "FILE_GROUP",
           "FILE_ATTRS", "LENGTH_UNIT", "cf_units", "UnreadableFileError", "open_results", "decorated", "complex_pair", "code", "meanings", "Tee", "in_chain", "pid_alive"]
