"""NetCDF: CF attributes, the encoding, the content checksum, writing, reading, opening results.

Part of :mod:`dsac.io` (its docstring says what a file of the workflow holds and promises).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .files import UnreadableFileError, _disk_full, _reason, _utf8_path, atomic_path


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
#: checker, ``cfchecks`` 4.1, knows; tests/io/test_cf_conventions.py runs it on every file)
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
    a number silently (tests/io/test_shard_integrity.py flips bits), so :func:`write_dataset`
    stores this and :func:`read_dataset` compares it.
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


#: why a file with the group :data:`FILE_GROUP` but without its checksum is refused
_NO_CHECKSUM = (f"the checksum written with it is missing (attribute {CHECKSUM_ATTR} of group "
                f"/{FILE_GROUP}): changed after it was written; delete it and rerun to "
                "recompute it")


class ForeignFileError(UnreadableFileError):
    """A readable NetCDF file that :func:`write_dataset` did not write (no group
    :data:`FILE_GROUP`): a copy made with xarray, or another tool's file. Its contents cannot be
    checked; a workflow input of this kind is recomputed (:func:`dsac.study.stale_shards`)."""


def read_dataset(path: str | os.PathLike, require_checksum: bool = True):
    """Open one NetCDF file, loaded into memory, codes kept as integers, floats with NaN where
    missing. The per-file attributes of :data:`FILE_GROUP` are returned among ``ds.attrs``
    (their names in ``ds.encoding[FILE_ATTRS]``), the checksum is dropped (the Dataset may be
    changed; :func:`write_dataset` writes a new one).

    Refused, each an :class:`UnreadableFileError` with one line naming the file: a missing,
    truncated, corrupted (Fletcher-32) or non-NetCDF file; a file with the group
    :data:`FILE_GROUP` whose :data:`CHECKSUM_ATTR` is missing or differs from its contents
    (changed after it was written); and, with ``require_checksum`` (the default), a file without
    the group (:class:`ForeignFileError`: not written by dsac, so nothing vouches for it).
    ``require_checksum=False`` opens such a file (a subset a user saved with xarray) unchecked;
    its global ``dsac_checksum`` (every xarray copy carries one of a file of dsac 0.x forward,
    without its meaning) is dropped."""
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
                own = {k: _plain(grp.getncattr(k)) for k in grp.ncattrs()} if grp else None
    except Exception as e:  # noqa: BLE001 - netCDF4/HDF5 raise OSError, RuntimeError, ValueError...
        why = getattr(e, "strerror", None) or str(e) or type(e).__name__
        why = " ".join(str(why).split())[:200]
        raise UnreadableFileError(f"{p}: not a readable NetCDF file, truncated or corrupted "
                                  f"({why}); delete it and rerun to recompute it") from None
    if own is None and require_checksum:
        raise ForeignFileError(f"{p}: not a file written by dsac (no group /{FILE_GROUP} with "
                               "its checksum), so its contents cannot be checked; a file of "
                               "your own (e.g. a subset saved with xarray) opens with "
                               "open_results(path, require_checksum=False)")
    has_group = own is not None
    own = own or {}
    _decoded(ds)
    ds.attrs.pop(CHECKSUM_ATTR, None)
    stored = own.pop(CHECKSUM_ATTR, None)
    ds.attrs.update(own)
    ds.encoding[FILE_ATTRS] = tuple(own)
    if has_group and stored is None:
        raise UnreadableFileError(f"{p}: {_NO_CHECKSUM}")
    if stored is not None and str(stored) != content_checksum(ds):
        raise UnreadableFileError(f"{p}: contents differ from the checksum written with them, "
                                  "truncated or corrupted; delete it and rerun to recompute it")
    return ds


def checksum_problem(path: str | os.PathLike) -> str | None:
    """Why an existing file of the workflow cannot be trusted, read from its group alone
    (milliseconds, whatever its size), or None: no group :data:`FILE_GROUP` (not written by
    :func:`write_dataset`), or no :data:`CHECKSUM_ATTR` in it (removed after it was written).
    One line naming the file, as :func:`read_dataset` says it. A checksum that is there is
    compared by :func:`read_dataset`, which reads the whole file; a path that does not exist,
    or that NetCDF cannot open (truncated, corrupted: :func:`read_dataset` names it when it is
    read), is None here."""
    p = Path(path)
    if not p.is_file():
        return None
    try:
        with _utf8_path(p, writing=False) as where:
            import netCDF4

            with netCDF4.Dataset(where) as nc:
                grp = nc.groups.get(FILE_GROUP)
                names = set(grp.ncattrs()) if grp is not None else None
    except Exception:  # noqa: BLE001 - netCDF4/HDF5 raise OSError, RuntimeError, ...: not ours
        return None
    if names is None:
        return (f"{p}: not a file written by dsac (no group /{FILE_GROUP} with its checksum); "
                "delete it and rerun to recompute it")
    return f"{p}: {_NO_CHECKSUM}" if CHECKSUM_ATTR not in names else None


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
    name = str(re_.attrs.get("long_name", base))
    out.attrs = {"units": re_.attrs.get("units", "1"),
                 "long_name": name.replace("real part of the ", "")}
    return out.rename(base)


def open_results(path: str | os.PathLike, decorate: bool = True,
                 require_checksum: bool = True):
    """Open a results file (a merged sweep) as an ``xarray.Dataset`` loaded into memory, codes
    as integers (-1: no value; floats use NaN); it writes back with ``to_netcdf``. ``decorate``
    adds the ``*_name`` string variables (:func:`decorated`); :func:`complex_pair` gives the
    complex multipliers.

    A truncated, corrupted or changed file of the workflow (its checksum missing or not its
    contents') raises :class:`UnreadableFileError` (an ``OSError``) with one line naming it, so
    does a file dsac did not write (:class:`ForeignFileError`) unless ``require_checksum`` is
    False (a subset a user wrote with ``to_netcdf``: opened unchecked; :func:`read_dataset`); a
    directory (of shards) an ``IsADirectoryError`` naming :func:`dsac.study.open_shards`, which
    merges it with the workflow's checks.
    """
    p = Path(path)
    if p.is_dir():
        raise IsADirectoryError(f"{p}: a directory; open a directory of shards with "
                                "dsac.study.open_shards (it merges them with the workflow's "
                                "checks)")
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such results file (`make paper` writes the paper's "
                                "results/sweeps/<sweep>.nc, `dsac study FILE --out DIR` a study's "
                                "DIR/results/sweeps/<sweep>.nc)")
    ds = read_dataset(p, require_checksum=require_checksum)
    return decorated(ds) if decorate else ds
