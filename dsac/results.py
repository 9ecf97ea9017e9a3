"""Open the workflow's results: merged sweep files (``results/sweeps/<sweep>.nc``) as xarray.

>>> ds = open_results("results/sweeps/stability_map.nc")        # doctest: +SKIP
>>> ds.A.where((ds.stable == 1) & (ds.A > 0.7), drop=True)        # doctest: +SKIP

:func:`open_results` returns an ``xarray.Dataset`` (loaded into memory, file closed) with the
stored variables as written by :mod:`dsac.sweep` plus, for convenience:

* ``multipliers`` / ``multipliers_p2``: complex, from the stored ``*_re`` / ``*_im`` pairs;
* ``regime_name`` (and ``status_name``, ``orbit_status_name``, ...): the flag meanings of each
  integer code as strings, so ``ds.where(ds.regime_name == "stable_p1")`` reads as it says.

Codes stay small integers in the file (``flag_values`` / ``flag_meanings``); :func:`code` turns
a meaning into its value: ``ds.regime == code(ds.regime, "stable_p1")``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np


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


def _decorate(ds) -> Any:
    for base in ("multipliers", "multipliers_p2"):
        re_, im_ = f"{base}_re", f"{base}_im"
        if re_ in ds and im_ in ds:
            ds[base] = ds[re_] + 1j * ds[im_]
            ds[base].attrs = {"units": "1", "long_name": ds[re_].attrs.get("long_name", base)
                              .replace("real part of the ", "")}
    for name in list(ds.data_vars):
        da = ds[name]
        if "flag_values" in da.attrs and "flag_meanings" in da.attrs:
            ds[f"{name}_name"] = (da.dims, meanings(da),
                                  {"long_name": f"{da.attrs.get('long_name', name)} (meaning)"})
    return ds


def open_results(path: str | os.PathLike, decorate: bool = True):
    """Open a merged sweep file (or a directory of its shards, merged with the same checks as
    the workflow's ``merge_sweep``) as an ``xarray.Dataset`` loaded into memory.

    ``decorate`` adds the complex ``multipliers`` and the ``*_name`` string variables.

    A truncated or corrupted file raises :class:`dsac.sweep.UnreadableFileError` (an
    ``OSError``) with one line naming it; a bad directory of shards a ``MergeError``.
    """
    from .sweep import merge_shards, read_dataset

    p = Path(path)
    if p.is_dir():
        shards = sorted((q for q in p.glob("shard~*.nc") if q.stem.split("~")[1].isdigit()),
                        key=lambda q: int(q.stem.split("~")[1]))
        ds = merge_shards(shards)
    else:
        if not p.exists():
            raise FileNotFoundError(f"{p}: no such results file (run `make paper` first?)")
        # mask_and_scale=False keeps the integer codes integers (fill -1; floats use NaN)
        ds = read_dataset(p)
    return _decorate(ds) if decorate else ds


__all__ = ["open_results", "code", "meanings"]
