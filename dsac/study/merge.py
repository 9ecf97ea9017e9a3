"""Merging the shards of a sweep into one Dataset, refusing anything that does not fit.

:func:`merge_shards` refuses to merge (a :class:`MergeError` naming the shard, one line) when a
cell is missing or duplicated, when a shard cannot be read (its checksum removed or not its
contents'), holds cells without a status, is named after another shard (two names swapped),
or when shards disagree with each other or with the sweep config on the reading, release,
tolerances, package version, sweep config or variables. A readable shard the sweep config did
not make (or dsac did not write: no group ``/dsac``) is a :class:`StaleShardError`
(:func:`stale_shards` lists them all: the workflow's
merge removes them, so that a rerun recomputes them; so are the files :func:`leftover_shards`
lists, left by a larger ``shards:`` value). :func:`open_shards` opens a directory of shard files
the same way, for a look at a sweep before the workflow merged it; so does one call of xarray:

    xr.open_mfdataset("results/sweeps/<sweep>/shard~*.nc", combine="by_coords")

(the shards are contiguous blocks of the outer dimension; their own attributes, index and
checksum, sit in the file group :data:`dsac.io.FILE_GROUP`, which xarray does not read).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..io import (
    FILE_ATTRS,
    ForeignFileError,
    UnreadableFileError,
    checksum_problem,
    decorated,
    read_dataset,
)
from .cells import CELL_STATUSES, variables
from .grid import grid_coords, map_dim, shard_indices
from .schema import short
from .shard import SHARD_ATTRS, ordered_json, sweep_fingerprint


class MergeError(RuntimeError):
    """Shards that cannot be merged: a missing or duplicated cell, or disagreeing metadata."""


class StaleShardError(MergeError):
    """A readable shard that the sweep config did not make (another sweep config, package
    version or set of variables; not a dsac shard; cells never computed): it must be
    recomputed. ``path`` names it; the workflow's merge removes it, so that a rerun recomputes
    it (a shard copied in, or one left from before a config change that Snakemake has no record
    of, would otherwise be refused forever)."""

    def __init__(self, message: str, path: str | os.PathLike) -> None:
        super().__init__(message)
        self.path = Path(path)


#: global attributes every shard must agree on (with each other and with the expected sweep)
MERGE_KEYS = ("sweep_name", "dsac_version", "model_reading", "release_rule", "jacobian",
              "tolerances", "physical_set", "sweep_fingerprint", "grid_dims")


def _expected(sweep: dict) -> dict[str, str]:
    return {"sweep_fingerprint": sweep_fingerprint(sweep), "sweep_name": sweep["name"],
            "dsac_version": str(__version__), "grid_dims": " ".join(sweep["grid"])}


def _stale(p, ds, sweep: dict | None, expected: dict | None) -> StaleShardError | None:
    """Why shard ``ds`` (file ``p``) is not one the sweep config made, or None."""
    attrs = ds.attrs
    for k in MERGE_KEYS:
        if k not in attrs:
            return StaleShardError(f"{p}: not a dsac sweep shard (global attribute {k!r} "
                                   "missing); recompute this shard", p)
    for k, v in (expected or {}).items():
        if attrs[k] != v:
            return StaleShardError(f"{p}: {k} = {short(attrs[k])} but the sweep config gives "
                                   f"{short(v)}; recompute this shard", p)
    if sweep is not None:
        specs = variables(sweep, map_dim(sweep))
        want = {v.name for v in specs if not v.coord} | {f"{v.name} (coordinate)"
                                                         for v in specs if v.coord}
        have = set(ds.data_vars) | {f"{c} (coordinate)" for c in ds.coords
                                    if c in {v.name for v in specs}}
        if have != want:
            odd = sorted(have ^ want)
            return StaleShardError(f"{p}: variables {', '.join(odd[:5])} differ from what the "
                                   "sweep config makes; recompute this shard", p)
    if "status" in ds:
        st = ds["status"].values
        bad = int(np.sum((st < 0) | (st >= len(CELL_STATUSES))))
        if bad:
            return StaleShardError(f"{p}: {bad} cells hold no status (never computed); "
                                   "recompute this shard", p)
    return None


def stale_shards(paths: Sequence[str | os.PathLike], sweep: dict) -> list[StaleShardError]:
    """Every readable shard among ``paths`` that ``sweep`` did not make (a
    :class:`StaleShardError` each, naming it and why); unreadable ones are left to
    :func:`merge_shards`, which names them."""
    out = []
    expected = _expected(sweep)
    for p in paths:
        try:
            ds = read_dataset(p)
        except ForeignFileError as e:  # readable, but nothing vouches for its contents
            out.append(StaleShardError(f"{e}; recompute this shard", p))
            continue
        except UnreadableFileError:
            continue
        err = _stale(p, ds, sweep, expected)
        if err is not None:
            out.append(err)
    return out


def _misnamed(p, attrs: dict) -> str | None:
    """Why the file ``p`` named ``shard~<i>.nc`` is not shard ``i`` (renamed, or two names
    swapped), or None: the rows it holds and those its name stands for."""
    i = _shard_number(Path(p))
    idx, count = attrs.get("shard_index"), attrs.get("shard_count")
    if i is None or idx is None or count is None or int(idx) == i:
        return None
    want = "none (beyond the shard count)"
    try:
        if 0 <= i < int(count):
            outer = str(attrs["grid_dims"]).split()[0]
            n = len(grid_coords(json.loads(attrs["sweep_config"]))[outer])
            rows = shard_indices(n, int(count))[i]
            want = f"{outer}[{int(rows[0])}:{int(rows[-1]) + 1}]"
    except (KeyError, TypeError, ValueError, IndexError):
        want = f"those of shard {i}"
    return (f"{p}: holds rows {attrs.get('shard_rows', '?')} (shard {int(idx)} of {int(count)}), "
            f"expected rows {want} (shard {i}): shard files renamed or swapped; rename them "
            "back, or delete them and rerun to recompute them")


def merge_shards(paths: Sequence[str | os.PathLike], sweep: dict | None = None):
    """Combine shard files into one Dataset, or raise :class:`MergeError` naming the shard.

    Checks: every shard agrees on :data:`MERGE_KEYS` (and with ``sweep`` when given: the
    workflow passes the config that should have made them; a shard it did not make is a
    :class:`StaleShardError`); the inner coordinates are the grid's; every outer value of the
    grid is held by exactly one shard (a missing or duplicated cell is an error). The result is
    concatenated along the outer dimension. Its attributes do not depend on the shard count
    (the shard files keep ``shard_index``, ``shard_count`` and ``shard_rows``): one sweep gives
    the same bytes in 1 or 7 shards.
    """
    import xarray as xr

    if not paths:
        raise MergeError("no shard files to merge")
    expected = _expected(sweep) if sweep is not None else None
    parts = []
    ref_attrs: dict[str, Any] | None = None
    ref_path = None
    ref_vars: dict[str, tuple[str, ...]] | None = None
    for p in paths:
        try:
            ds = read_dataset(p)
        except ForeignFileError as e:
            raise StaleShardError(f"{e}; recompute this shard", p) from None
        except UnreadableFileError as e:
            raise MergeError(str(e)) from None
        attrs = ds.attrs
        err = _stale(p, ds, sweep, expected)
        if err is not None:
            raise err
        if ref_attrs is None:
            ref_attrs, ref_path = dict(attrs), p
        else:
            for k in MERGE_KEYS:
                if attrs[k] != ref_attrs[k]:
                    raise MergeError(f"{p}: {k} = {short(attrs[k])} disagrees with "
                                     f"{ref_path} ({short(ref_attrs[k])})")
        shape = {name: tuple(v.dims) for name, v in ds.data_vars.items()}
        if ref_vars is None:
            ref_vars = shape
        elif shape != ref_vars:
            odd = sorted(k for k in set(shape) | set(ref_vars) if shape.get(k) != ref_vars.get(k))
            raise MergeError(f"{p}: variables {', '.join(odd[:5])} differ from {ref_path}")
        parts.append((p, ds))
    dims = ref_attrs["grid_dims"].split()
    outer = dims[0]
    full = grid_coords(json.loads(ref_attrs["sweep_config"]) if sweep is None else sweep)
    for p, ds in parts:
        for d in dims[1:]:
            if not np.array_equal(ds[d].values, full[d]):
                raise MergeError(f"{p}: coordinate {d!r} differs from the sweep's grid")
    owner: dict[float, str] = {}
    for p, ds in parts:
        for v in ds[outer].values.tolist():
            if v in owner:
                raise MergeError(f"{p}: duplicated cells {outer} = {v:g} (also in {owner[v]})")
            owner[v] = str(p)
    extra = [v for v in owner if v not in set(full[outer].tolist())]
    if extra:
        raise MergeError(f"{owner[extra[0]]}: cells {outer} = {extra[0]:g} are not on the grid")
    missing = [v for v in full[outer].tolist() if v not in owner]
    if missing:
        raise MergeError(f"missing cells {outer} = {', '.join(f'{v:g}' for v in missing[:5])}"
                         f"{' ...' if len(missing) > 5 else ''}: no shard holds them "
                         f"(shards: {', '.join(str(p) for p, _ in parts)})")
    for p, ds in parts:  # every cell once: are the files named after what they hold?
        misnamed = _misnamed(p, ds.attrs)
        if misnamed:
            raise MergeError(misnamed)
    parts.sort(key=lambda t: float(np.where(full[outer] == t[1][outer].values[0])[0][0]))
    merged = xr.concat([ds for _p, ds in parts], dim=outer, data_vars="minimal",
                       coords="minimal", compat="override", join="override",
                       combine_attrs="override")
    # grid order, whatever order the shards came in
    pos = {v: i for i, v in enumerate(full[outer].tolist())}
    merged = merged.isel({outer: np.argsort([pos[v] for v in merged[outer].values.tolist()],
                                            kind="stable")})
    if not np.array_equal(merged[outer].values, full[outer]):
        raise MergeError(f"merged coordinate {outer!r} is not the sweep's grid")
    for k in SHARD_ATTRS:
        merged.attrs.pop(k, None)
    merged.encoding.pop(FILE_ATTRS, None)  # a merged file's attributes all belong to the sweep
    if "sweep_config" in merged.attrs:  # the resolved sweep without its shard count
        cfg = json.loads(merged.attrs["sweep_config"])
        cfg.pop("shards", None)
        merged.attrs["sweep_config"] = ordered_json(cfg)
    merged.attrs["cells_failed"] = int(sum(int(ds.attrs.get("cells_failed", 0))
                                           for _p, ds in parts))
    if any("cell_faults" in ds.attrs for _p, ds in parts):  # the sweep's on_cell_error: record
        reasons: dict[str, int] = {}
        for _p, ds in parts:
            for why, n in json.loads(str(ds.attrs.get("cell_fault_reasons", "{}"))).items():
                reasons[why] = reasons.get(why, 0) + int(n)
        merged.attrs["cell_faults"] = int(sum(int(ds.attrs.get("cell_faults", 0))
                                              for _p, ds in parts))
        merged.attrs["cell_fault_reasons"] = fault_text(reasons)
    return merged


def fault_text(reasons: dict[str, int], most: int = 20) -> str:
    """The distinct reasons of the cells that raised, most cells first, each with its count
    (``most`` of them, then how many more): a merged sweep's ``cell_fault_reasons``."""
    order = sorted(reasons.items(), key=lambda t: (-t[1], t[0]))
    text = "; ".join(f"{why} ({n} cell{'s' if n != 1 else ''})" for why, n in order[:most])
    more = f"; and {len(order) - most} more reasons" if len(order) > most else ""
    return (text + more) or "none"


def _shard_number(q: Path) -> int | None:
    tail = q.stem.split("~", 1)[-1]
    return int(tail) if q.stem.startswith("shard~") and tail.isdigit() else None


def leftover_shards(directory: str | os.PathLike,
                    inputs: Sequence[str | os.PathLike]) -> list[Path]:
    """The shard files ``shard~<i>.nc`` of ``directory`` that are not among ``inputs``: left by
    a run with a larger ``shards:`` value (the workflow's merge removes them, so that neither
    ``open_shards`` nor ``xr.open_mfdataset`` of the directory reads them)."""
    keep = {Path(p).resolve() for p in inputs}
    return sorted((q for q in Path(directory).glob("shard~*.nc")
                   if _shard_number(q) is not None and q.resolve() not in keep),
                  key=lambda q: _shard_number(q) or 0)


def current_shards(directory: str | os.PathLike) -> list[Path]:
    """The shard files of ``directory`` that make one complete set: those of the most recent
    complete ``shard_count`` (its ``shard_index`` 0 .. count - 1 all present), so that a file
    left from an earlier ``shards:`` value is not read. No complete set: a :class:`MergeError`
    naming the missing shards."""
    p = Path(directory)
    sets: dict[int, dict[int, Path]] = {}
    unread: list[Path] = []
    misnamed: list[str] = []
    for q in sorted(p.glob("shard~*.nc"), key=lambda q: (_shard_number(q) or 0, q.name)):
        i = _shard_number(q)
        if i is None:
            continue
        try:
            attrs = read_dataset(q).attrs
        except UnreadableFileError:
            unread.append(q)
            continue
        count = int(attrs.get("shard_count", -1))
        why = _misnamed(q, attrs)
        if why:
            misnamed.append(why)
        elif 0 <= i < count:
            sets.setdefault(count, {})[i] = q
    complete = {k: v for k, v in sets.items() if len(v) == k}
    if not complete:
        if unread:  # it may be the shard that completes a set: name it
            try:
                read_dataset(unread[0])
            except UnreadableFileError as e:
                raise MergeError(str(e)) from None
        if misnamed:  # a renamed file may be the one that completes a set
            raise MergeError(misnamed[0])
        if not sets:
            raise MergeError(f"{p}: no shard files shard~<i>.nc")
        k, have = max(sets.items(), key=lambda t: len(t[1]))
        gone = [f"shard~{i}.nc" for i in range(k) if i not in have]
        raise MergeError(f"{p}: shards {', '.join(gone[:5])} of {k} are missing")
    newest = max(complete, key=lambda k: max(q.stat().st_mtime_ns for q in complete[k].values()))
    return [complete[newest][i] for i in range(newest)]


def untrusted_files(sweeps: Iterable[str], root: str | os.PathLike = ".") -> list[str]:
    """Why each existing merged file ``results/sweeps/<name>.nc`` of ``sweeps`` (names) under
    ``root`` cannot be trusted (:func:`dsac.io.checksum_problem`: no group ``/dsac``, or its
    checksum removed), one line each. Snakemake compares times only, so a file changed after
    it was written would be kept by every rerun: the workflow and ``dsac study`` refuse these
    before any job. (A changed shard is newer than its merged file: the merge runs again and
    refuses it, :func:`merge_shards`.)"""
    base = Path(root) / "results" / "sweeps"
    return [why for why in (checksum_problem(base / f"{name}.nc") for name in sweeps) if why]


def open_shards(path: str | os.PathLike, decorate: bool = True):
    """The shard files ``shard~<i>.nc`` of a directory merged by :func:`merge_shards` (the
    metadata checks of the workflow's merge, without a sweep config to compare with), as
    :func:`dsac.io.open_results` opens a merged file (``decorate``: the ``*_name``
    variables). Only one complete set of shards is read (:func:`current_shards`: a file left
    from an earlier ``shards:`` value is not). A bad set of shards is a :class:`MergeError`."""
    p = Path(path)
    if not p.is_dir():
        raise NotADirectoryError(f"{p}: not a directory of shards")
    ds = merge_shards(current_shards(p))
    return decorated(ds) if decorate else ds
