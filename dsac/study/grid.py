"""The grid of a sweep and its shards: axes, coordinates, the models of the cells, data size.

The grid is known in advance: :func:`grid_coords` gives its coordinates in the config's order
(the first is the outer dimension). Shard ``i`` of ``k`` holds the ``i``-th contiguous block of
the outer-dimension rows (:func:`shard_indices`) and every value of the others, so the shard
files tile the grid and ``xr.open_mfdataset`` combines them by their coordinates. (Strided rows
gave every shard the same mix of cheap and expensive cells, the cost varying ~10x along A, but
the shards then overlap in A and do not combine as xarray data; more shards than cores evens
out the blocks' cost instead.)
"""

from __future__ import annotations

import math

import numpy as np

from ..model import Model
from ..params import (
    MODEL_PARAMS,
    PHYSICAL_PARAMS,
    Options,
    Params,
    Physical,
    Reading,
    gamma_from_omega,
)
from .cells import extra_dims, variables
from .schema import ConfigError, short

#: parameters a grid (or ``fixed``) may set: the model table plus ``omega`` (rad/s -> gamma)
GRID_PARAMS: tuple[str, ...] = tuple(MODEL_PARAMS) + ("omega",)
#: the most values of one grid axis (the schema says the same), far above any use: an extra
#: zero or ten in ``num`` is a config error, not a linspace of gigabytes
MAX_AXIS_VALUES = 1_000_000


def axis_length(ax: dict) -> int:
    """The number of values of one axis, from the config alone (nothing is built): a bad count
    is a :class:`ConfigError` (the caller names the key)."""
    if "values" in ax and ax["values"] is not None:
        vals = ax["values"]
        if not isinstance(vals, list | tuple | np.ndarray) or len(vals) < 1:
            raise ConfigError("values: allowed: a non-empty list of numbers")
        return len(vals)
    try:
        float(ax["start"]), float(ax["stop"])
        num = ax["num"]
        if isinstance(num, bool) or int(num) != num:
            raise ValueError
        num = int(num)
    except (KeyError, TypeError, ValueError, OverflowError):
        raise ConfigError("= " + short(ax)
                          + "; allowed: {values: [...]} or {start, stop, num}") from None
    if not 1 <= num <= MAX_AXIS_VALUES:
        raise ConfigError(f"num = {num}; allowed: 1 to {MAX_AXIS_VALUES}")
    return num


def axis_values(ax: dict) -> np.ndarray:
    """One axis of the grid: ``{values: [...]}`` or ``{start, stop, num}`` (linspace); finite,
    strictly monotonic. A bad axis is a :class:`ConfigError` (the caller names the key); its
    length is checked (:func:`axis_length`) before anything is built."""
    n = axis_length(ax)
    if "values" in ax and ax["values"] is not None:
        vals = np.asarray(ax["values"], dtype=float)
        if vals.ndim != 1:
            raise ConfigError("values: allowed: a non-empty list of numbers")
    else:
        vals = np.linspace(float(ax["start"]), float(ax["stop"]), n)
    if not np.all(np.isfinite(vals)):
        raise ConfigError(f"= {short(vals.tolist())}; allowed: finite numbers")
    d = np.diff(vals)
    if vals.size > 1 and not (np.all(d > 0) or np.all(d < 0)):
        raise ConfigError(f"= {short(vals.tolist())}; allowed: strictly monotonic values")
    return vals


def grid_coords(sweep: dict) -> dict[str, np.ndarray]:
    """The grid's coordinate values, in the config's order (the first is the outer dimension)."""
    return {dim: axis_values(ax) for dim, ax in sweep["grid"].items()}


def shard_indices(n_outer: int, n_shards: int) -> list[np.ndarray]:
    """Outer-dimension rows of each shard: contiguous blocks in grid order (shard 0 the first),
    sizes differing by at most one, the larger ones first."""
    if not (1 <= n_shards <= n_outer):
        raise ValueError(f"n_shards = {n_shards} must be between 1 and {n_outer}")
    return np.array_split(np.arange(n_outer), n_shards)


def param_attrs(name: str) -> dict[str, str]:
    """CF attributes (units, long_name) of a grid coordinate, from the parameter table."""
    if name == "omega":
        s = PHYSICAL_PARAMS["omega"]
        return {"units": "rad s-1", "long_name": s.meaning}
    s = MODEL_PARAMS[name]
    return {"units": "rad" if s.unit == "rad" else s.unit, "long_name": s.meaning}


def base_model(sweep: dict) -> Model:
    """The sweep's model before the grid values are applied."""
    phys = Physical(**sweep.get("physical", {}))
    fixed = dict(sweep["fixed"])
    params = {k: v for k, v in fixed.items() if k in MODEL_PARAMS}
    if "omega" in fixed:
        phys = phys.replace(omega=float(fixed["omega"]))
        params["gamma"] = gamma_from_omega(phys.omega, phys.g, phys.d_wall)
    reading = Reading(**sweep["reading"], release=sweep["release"])
    options = Options(**{k: (tuple(v) if k == "strict" else v)
                         for k, v in sweep["options"].items()})
    return Model(Params(**params), reading, options, phys)


def cell_model(base: Model, cell: dict[str, float], l_body: float | None = None) -> Model:
    """``base`` with one grid cell's values (``omega`` converts to gamma with the physical set);
    ``l_body`` (a preset that keeps the body length): a cell's l_s sets L_s = l_body / l_s."""
    kw = {k: float(v) for k, v in cell.items()}
    if l_body is not None and "l_s" in kw:
        kw["L_s"] = float(l_body) / kw["l_s"]
    return base.replace(**kw)


def map_dim(sweep: dict) -> int:
    """The dimension of the sweep's Poincare map: 2, or 3 with the contact release (tau)."""
    return 2 if sweep.get("release", "paper") == "paper" else 3


def shard_nbytes(sweep: dict) -> tuple[int, int]:
    """(bytes of the largest shard, bytes of the merged sweep) of a resolved sweep's data,
    computed from the counts alone (Python integers: no overflow, nothing allocated)."""
    lengths = [axis_length(ax) for ax in sweep["grid"].values()]
    n_outer, inner = lengths[0], math.prod(lengths[1:])
    block = -(-n_outer // max(1, min(int(sweep["shards"]), n_outer)))  # the largest shard's rows
    dim = map_dim(sweep)
    sizes = {name: int(d.size) for name, d in extra_dims(sweep, dim).items()}
    per_cell = sum(np.dtype(v.dtype).itemsize * math.prod(sizes[e] for e in v.extra)
                   for v in variables(sweep, dim))
    return block * inner * per_cell, n_outer * inner * per_cell


# What a workflow job of a sweep asks the scheduler for: memory from the sweep's result size,
# measured with /usr/bin/time -v (maximum resident set size) on the job's own calls. A job's
# Python with numba, xarray and netCDF4 loaded peaks at 250-280 MB with no results. A sweep of
# 80 cells x 100,000 orbit maps (192 MB of results, 2 shards): one shard (96 MB) peaked at
# 485 MB, base + 2.3 x its results (each cell's orbit, its copy into the shard's arrays, the
# dataset, the encoded write), the merge at 936 MB, 253 MB + 3.55 x the results (every shard
# read, the combined copy, the encoded copy the write makes).
#: memory of a job before any result [MB]
JOB_BASE_MB = 300
#: memory per byte of a shard's results in its job (measured 2.3, rounded up)
SHARD_MEM_PER_BYTE = 2.5
#: memory per byte of a sweep's results in its merge (measured 3.55, rounded up)
MERGE_MEM_PER_BYTE = 4.0
#: the smallest requests [MB] and the run times [min]: wide margins over the measured peaks of
#: the paper's sweeps (shards <= 350 MB and under a minute, merges <= 400 MB and seconds)
SHARD_MEM_MIN_MB, MERGE_MEM_MIN_MB = 1000, 2000
SHARD_RUNTIME_MIN, MERGE_RUNTIME_MIN = 60, 15
#: disk beyond a job's output file: its log and benchmark files, HDF5's own metadata [MB]
DISK_MARGIN_MB = 100


def job_resources(sweep: dict) -> dict[str, dict[str, int]]:
    """What the jobs of a resolved sweep ask for, per rule (``sweep_shard``, ``merge_sweep``):
    ``mem_mb`` (base + the measured factor x the result bytes, at least the minimum),
    ``runtime`` [min] and ``disk_mb`` (the job's output at its uncompressed size, the most a
    zlib-compressed file of it takes, plus :data:`DISK_MARGIN_MB`). The rules' own
    ``resources:`` (workflow/rules/*.smk): a profile's ``set-resources`` replaces them."""
    shard, total = shard_nbytes(sweep)

    def mb(nbytes: float) -> int:
        return math.ceil(nbytes / 1e6)

    shard_mem = max(SHARD_MEM_MIN_MB, JOB_BASE_MB + mb(SHARD_MEM_PER_BYTE * shard))
    merge_mem = max(MERGE_MEM_MIN_MB, JOB_BASE_MB + mb(MERGE_MEM_PER_BYTE * total))
    return {
        "sweep_shard": {"mem_mb": shard_mem, "runtime": SHARD_RUNTIME_MIN,
                        "disk_mb": mb(shard) + DISK_MARGIN_MB},
        "merge_sweep": {"mem_mb": merge_mem, "runtime": MERGE_RUNTIME_MIN,
                        "disk_mb": mb(total) + DISK_MARGIN_MB},
    }
