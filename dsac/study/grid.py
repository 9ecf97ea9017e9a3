"""The grid of a sweep and its shards: axes, coordinates, the models of the cells, data size.

The grid is known in advance: :func:`grid_coords` gives its coordinates in the config's order
(the first is the outer dimension). Shard ``i`` of ``k`` holds the outer-dimension rows
``i, i + k, i + 2k, ...`` (:func:`shard_indices`; strided, not a block: the cost of a cell
varies ~10x along A, and strided shards all get the same mix, so they take about equal time and
a 2-core run is not left waiting on one expensive tail shard) and every value of the others;
the merge puts the rows back in grid order.
"""

from __future__ import annotations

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


def axis_values(ax: dict) -> np.ndarray:
    """One axis of the grid: ``{values: [...]}`` or ``{start, stop, num}`` (linspace); finite,
    strictly monotonic. A bad axis is a :class:`ConfigError` (the caller names the key)."""
    if "values" in ax and ax["values"] is not None:
        vals = np.asarray(ax["values"], dtype=float)
        if vals.ndim != 1 or vals.size < 1:
            raise ConfigError("values: allowed: a non-empty list of numbers")
    else:
        try:
            start, stop, num = float(ax["start"]), float(ax["stop"]), int(ax["num"])
        except (KeyError, TypeError, ValueError):
            raise ConfigError("= " + short(ax) + "; allowed: {values: [...]} or {start, stop, num}") from None
        if num < 1:
            raise ConfigError(f"num = {num}; allowed: >= 1")
        vals = np.linspace(start, stop, num)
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
    """Outer-dimension rows of each shard: shard i holds rows i, i + n_shards, ... (strided, so
    every shard gets the same mix of cheap and expensive cells); sizes differ by at most one."""
    if not (1 <= n_shards <= n_outer):
        raise ValueError(f"n_shards = {n_shards} must be between 1 and {n_outer}")
    return [np.arange(i, n_outer, n_shards) for i in range(n_shards)]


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
    options = Options(**{k: (tuple(v) if k == "strict" else v) for k, v in sweep["options"].items()})
    return Model(Params(**params), reading, options, phys)


def cell_model(base: Model, cell: dict[str, float]) -> Model:
    """``base`` with one grid cell's values (``omega`` converts to gamma with the physical set)."""
    return base.replace(**{k: float(v) for k, v in cell.items()})


def map_dim(sweep: dict) -> int:
    """The dimension of the sweep's Poincare map: 2, or 3 with the contact release (tau)."""
    return 2 if sweep.get("release", "paper") == "paper" else 3


def shard_nbytes(sweep: dict) -> tuple[int, int]:
    """(bytes of the largest shard, bytes of the merged sweep) of a resolved sweep's data."""
    coords = grid_coords(sweep)
    dims = list(coords)
    n_outer = len(coords[dims[0]])
    inner = int(np.prod([len(coords[d]) for d in dims[1:]] or [1]))
    block = max(len(r) for r in shard_indices(n_outer, max(1, min(sweep["shards"], n_outer))))
    dim = map_dim(sweep)
    sizes = {name: d.size for name, d in extra_dims(sweep, dim).items()}
    per_cell = sum(np.dtype(v.dtype).itemsize * int(np.prod([sizes[e] for e in v.extra] or [1]))
                   for v in variables(sweep, dim))
    return block * inner * per_cell, n_outer * inner * per_cell
