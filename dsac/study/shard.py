"""One shard of a sweep: its cells computed one by one into an xarray Dataset with CF attributes.

Every cell is a pure function of its parameters and the analysis settings (:mod:`.cells`): no
warm start crosses cells, so the numbers do not depend on the shard count, the order of the
jobs or the number of cores (the workflow tests 1 shard against 4, byte for byte). The global
attributes record what made the numbers (model reading, release rule, how the Jacobians were
formed, tolerances, physical set, package version, the resolved sweep and its fingerprint); the
merge checks them.
"""

from __future__ import annotations

import hashlib
import json
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..io import CONVENTIONS, FILE_ATTRS, cf_units, in_chain
from ..params import MODEL_PARAMS, Physical, gamma_from_omega, omega_from_gamma
from .cells import CELL_STATUSES, analyse_cell, extra_dims, variables
from .grid import base_model, cell_model, grid_coords, param_attrs, shard_indices


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def ordered_json(obj: Any) -> str:
    """JSON in the config's own key order: a sweep's grid axes are its dims, in that order."""
    return json.dumps(obj, separators=(",", ":"), default=str)


def sweep_fingerprint(sweep: dict) -> str:
    """SHA-256 of everything that defines the numbers of a sweep (not its shard count), the
    order of the grid's axes (the file's dims) included."""
    d = {k: v for k, v in sweep.items() if k not in ("shards", "description")}
    d["grid_dims"] = list(sweep["grid"])
    return hashlib.sha256(_canonical(d).encode()).hexdigest()


def global_attrs(sweep: dict, model) -> dict[str, Any]:
    """The global attributes of every shard of ``sweep`` (``model``: its base model)."""
    r = model.reading
    return {
        "Conventions": CONVENTIONS,
        "title": f"DSAC sweep {sweep['name']}",
        "summary": sweep.get("description", "") or f"sweep {sweep['name']}",
        "source": f"dsac {__version__} (dsac.study)",
        "dsac_version": str(__version__),
        "sweep_name": sweep["name"],
        "grid_dims": " ".join(sweep["grid"]),
        "model_reading": _canonical({"leg": r.leg, "body": r.body, "phase_sign": r.phase_sign,
                                     "wall_gap": r.wall_gap}),
        "release_rule": r.release,
        "jacobian": sweep.get("jacobian", "exact"),
        "tolerances": _canonical(model.options.as_dict()),
        "physical_set": _canonical({"g": (model.physical or Physical()).g,
                                    "d_wall": (model.physical or Physical()).d_wall}),
        "fixed_params": _canonical(sweep["fixed"]),
        "analyses": " ".join(sweep["analysis"]),
        "sweep_config": ordered_json(sweep),
        "sweep_fingerprint": sweep_fingerprint(sweep),
    }


#: the global attributes of one shard file, not of the sweep: kept in the file's own group
#: (:data:`dsac.io.FILE_GROUP`), so that ``xr.open_mfdataset`` of the shards does not carry
#: them into the combination; :func:`dsac.io.read_dataset` returns them among the attributes
SHARD_ATTRS = ("shard_index", "shard_count", "shard_rows", "cells_failed", "cell_faults",
               "cell_fault_reasons")
#: what a sweep's ``on_cell_error`` may say: an exception inside a cell fails the shard
#: (``fail``, the default) or is recorded as the cell's status ``exception`` (``record``)
ON_CELL_ERROR = ("fail", "record")


class CellFault(RuntimeError):
    """An exception inside a cell: a software fault, not a physical outcome. Under
    ``on_cell_error: fail`` it fails the shard with one line naming the cell (``cell``: its
    grid values), the analysis and the exception (``reason``); nothing of the shard is written,
    so the next run computes it again."""

    def __init__(self, message: str, cell: dict[str, float], reason: str) -> None:
        super().__init__(message)
        self.cell = cell
        self.reason = reason


def _reason(e: BaseException, where: str) -> str:
    """``<analysis>: <exception type>: <first line of its message>`` (one line)."""
    text = " ".join((str(e).splitlines() or [""])[0].split())[:200]
    return f"{where}: {type(e).__name__}" + (f": {text}" if text else "")


def _origin(e: BaseException) -> str:
    """Where ``e`` was raised: `` (at <file>:<line>)`` of its innermost frame."""
    tb = traceback.extract_tb(e.__traceback__)
    return f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""


def _run_cell(base, cell: dict[str, float], sweep: dict, dim: int,
              faults: dict[str, int]) -> dict[str, Any]:
    """One cell's analyses (:func:`dsac.study.cells.analyse_cell`): the one place of a sweep
    that catches an exception. ``on_cell_error: fail`` raises :class:`CellFault`; ``record``
    gives the cell status ``exception`` and fill values, and counts the reason in ``faults``."""
    out: dict[str, Any] = {"_running": "parameters"}  # building the model
    try:
        model = cell_model(base, cell, sweep.get("l_body"))
        return analyse_cell(model, sweep["analysis"], dim, sweep.get("jacobian", "exact"), out)
    except Exception as e:  # noqa: BLE001 - every fault of a cell: named, then fail or record
        if in_chain(e, (SystemExit, KeyboardInterrupt)) is not None:
            raise  # a signal raised inside a compiled call (numba wraps it): the job stops
        reason = _reason(e, out["_running"])
        if sweep.get("on_cell_error", "fail") == "fail":
            where = ", ".join(f"{k} = {v:g}" for k, v in cell.items())
            raise CellFault(f"cell {where}: {reason}{_origin(e)}; the shard is not written "
                            "(on_cell_error: fail)", cell, reason) from e
        faults[reason] = faults.get(reason, 0) + 1
        return {"status": CELL_STATUSES.index("exception"), "_errors": [reason]}


def continued(sweep: dict) -> set[str]:
    """The parameters a sweep's continuation varies within each cell (omega and gamma are one
    parameter): no scalar coordinate holds them, the continuation's own variables do."""
    param = (sweep["analysis"].get("continuation") or {}).get("param")
    return {"omega", "gamma"} if param in ("omega", "gamma") else ({param} if param else set())


def fixed_coords(sweep: dict, model) -> dict[str, tuple]:
    """Every model parameter the grid does not sweep, and omega, as a scalar coordinate
    (``ds.omega`` of a sweep at fixed omega; ``fixed_params`` keeps the config's JSON); a
    parameter a continuation varies is none (:func:`continued`)."""
    grid = set(sweep["grid"]) | continued(sweep)
    phys = model.physical or Physical()
    out: dict[str, tuple] = {}
    for name in MODEL_PARAMS:
        if name in grid or (name == "gamma" and "omega" in grid):
            continue
        out[name] = ((), float(getattr(model.params, name)), param_attrs(name))
    if not grid & {"omega", "gamma"}:
        w = omega_from_gamma(float(model.params.gamma), phys.g, phys.d_wall)
        out["omega"] = ((), float(w), {**param_attrs("omega"),
                                       "comment": "omega = sqrt(g / (d_wall gamma))"})
    return out


def run_shard(sweep: dict, shard: int = 0, n_shards: int | None = None,
              log: Callable[[str], None] | None = None) -> Any:
    """Compute shard ``shard`` of ``n_shards`` (default ``sweep["shards"]``) of a resolved sweep.

    Returns an ``xarray.Dataset`` with dims named after the swept parameters (the outer one
    restricted to this shard's rows) plus the analyses' own dims (``map``, ``multiplier``, ...).
    A cell whose analyses failed numerically has status ``analysis_error``, one whose analyses
    ended numerically (a leap used up the stance's step budget, a spectrum of too few samples)
    ``step_limit`` / ``too_few_samples``; all count in ``cells_failed`` (``log`` gets the first
    20 such cells with the reasons, and the progress). An exception in a cell (its model cannot
    be built, an analysis raised: a software fault) raises :class:`CellFault` naming the cell,
    unless the sweep's ``on_cell_error`` is ``record``: then the cell holds fill values and
    status ``exception``, and the attributes ``cell_faults`` (how many) and
    ``cell_fault_reasons`` (JSON: reason -> cells) say so.
    """
    import xarray as xr

    n_shards = int(n_shards if n_shards is not None else sweep["shards"])
    coords = grid_coords(sweep)
    dims = list(coords)
    outer = dims[0]
    if not (0 <= shard < n_shards):
        raise ValueError(f"shard = {shard} must be in [0, {n_shards})")
    if sweep.get("on_cell_error", "fail") not in ON_CELL_ERROR:
        raise ValueError(f"on_cell_error = {sweep['on_cell_error']!r}; allowed: "
                         f"{', '.join(ON_CELL_ERROR)}")
    rows = shard_indices(len(coords[outer]), n_shards)[shard]
    local = dict(coords)
    local[outer] = coords[outer][rows]
    base = base_model(sweep)
    dim = base.state_dim
    extra = extra_dims(sweep, dim)
    specs = variables(sweep, dim)
    shape = tuple(len(local[d]) for d in dims)
    data = {v.name: np.full(shape + tuple(extra[e].size for e in v.extra), v.fill, dtype=v.dtype)
            for v in specs}
    n_cells = int(np.prod(shape))
    t0 = time.perf_counter()
    n_err = 0
    faults: dict[str, int] = {}
    for flat in range(n_cells):
        idx = np.unravel_index(flat, shape)
        cell = {d: float(local[d][i]) for d, i in zip(dims, idx, strict=True)}
        res = _run_cell(base, cell, sweep, dim, faults)
        if res["status"] != 0:  # failed numerically, hit a step limit, or raised (record)
            n_err += 1
            if log is not None and n_err <= 20:
                log(f"cell {cell}: " + "; ".join(res["_errors"] + [m for _s, m in
                                                                   res.get("_limits", [])]))
        for name, val in res.items():
            if name.startswith("_") or name not in data:
                continue
            data[name][idx] = val
        if log is not None and (flat + 1) % max(1, n_cells // 10) == 0:
            dt = time.perf_counter() - t0
            log(f"{flat + 1}/{n_cells} cells, {dt:.1f} s, {dt / (flat + 1) * 1e3:.1f} ms/cell")
    ds = xr.Dataset()
    for d in dims:
        ds.coords[d] = (d, local[d], param_attrs(d))
    phys = base.physical or Physical()
    for name, value in fixed_coords(sweep, base).items():
        ds.coords[name] = value
    if "omega" in dims:
        g = gamma_from_omega(local["omega"], phys.g, phys.d_wall)
        ds.coords["gamma"] = ("omega", g, {**param_attrs("gamma"),
                                           "comment": "gamma = g / (d_wall omega^2)"})
    if "gamma" in dims:
        w = omega_from_gamma(local["gamma"], phys.g, phys.d_wall)
        ds.coords["omega"] = ("gamma", w, {**param_attrs("omega"),
                                           "comment": "omega = sqrt(g / (d_wall gamma))"})
    for e, d in extra.items():
        values = d.values if d.values is not None else np.arange(d.size, dtype=np.int32)
        ds.coords[e] = (e, values, {"units": "1", "long_name": d.long_name})
    for v in specs:
        attrs = {**cf_units(v.units, phys.d_wall), "long_name": v.long_name}
        if np.dtype(v.dtype).kind == "i":  # its fill -1 ("no value") lies below: no _FillValue,
            attrs["valid_min"] = np.dtype(v.dtype).type(0)  # so xarray keeps it an integer
        if v.flags is not None:
            if v.name == "attractor_flags":  # a bit set: one mask per flag
                attrs["flag_masks"] = np.array([1 << i for i in range(len(v.flags))], dtype=v.dtype)
            else:
                attrs["flag_values"] = np.arange(len(v.flags), dtype=v.dtype)
            attrs["flag_meanings"] = " ".join(v.flags)
        comment = [v.comment] if v.comment else []
        if np.dtype(v.dtype).kind == "i":
            comment.append("-1: no value (the analysis did not reach it)")
        if comment:
            attrs["comment"] = "; ".join(comment)
        where = ds.coords if v.coord else ds
        where[v.name] = (tuple(dims) + v.extra, data[v.name], attrs)
    ds.attrs.update(global_attrs(sweep, base))
    ds.attrs.update({"shard_index": int(shard), "shard_count": int(n_shards),
                     "shard_rows": f"{outer}[{int(rows[0])}:{int(rows[-1]) + 1}]",
                     "cells_failed": int(n_err)})
    if sweep.get("on_cell_error", "fail") == "record":
        ds.attrs.update({"cell_faults": int(sum(faults.values())),
                         "cell_fault_reasons": _canonical(faults)})
    ds.encoding[FILE_ATTRS] = SHARD_ATTRS
    return ds
