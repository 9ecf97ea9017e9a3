"""The cell analysis continuation -- stability boundaries along one parameter."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...analysis import BOUNDARY_KINDS as _BOUNDARY_KINDS
from ...analysis import continuation
from ...params import MODEL_PARAMS, Options
from .registry import Dim, Var, cell_analysis, code, defaults_of, limit

#: kinds of a stability boundary along a continuation (the analysis layer's BOUNDARY_KINDS)
BOUNDARY_KINDS: tuple[str, ...] = tuple(_BOUNDARY_KINDS)
BOUNDARY_DIRECTIONS: tuple[str, ...] = ("loses_stability", "gains_stability", "ends")


def _continuation_vars(cfg: dict, dim: int) -> list[Var]:
    unit = "rad s-1" if cfg["param"] == "omega" else MODEL_PARAMS[cfg["param"]].unit
    return [
        Var("boundary_value", ("boundary",), "f8", unit,
            f"{cfg['param']} where the followed period-{cfg['period']} orbit changes stability "
            f"or is lost, from {cfg['start']:g} to {cfg['stop']:g}"),
        Var("boundary_kind", ("boundary",), "i1", "1", "kind of the boundary", BOUNDARY_KINDS),
        Var("boundary_direction", ("boundary",), "i1", "1",
            "direction of the boundary along the parameter", BOUNDARY_DIRECTIONS),
        Var("boundary_count", (), "i2", "1",
            "number of boundaries found (those beyond max_boundaries are dropped)"),
    ]


def _continuation_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"boundary": Dim(int(cfg["max_boundaries"]),
                            "index of the boundary along the continuation")}


@cell_analysis("continuation", {"param": "omega", "start": 5.0, "stop": 60.0,
                                **defaults_of(continuation, "n_steps", "tol", "period"),
                                "max_boundaries": 4},
               _continuation_vars, _continuation_dims)
def _cell_continuation(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    c = continuation(model, cfg["param"], cfg["start"], cfg["stop"], n_steps=int(cfg["n_steps"]),
                     tol=float(cfg["tol"]), period=int(cfg["period"]),
                     jacobian=cfg["jacobian"])
    nb = int(cfg["max_boundaries"])
    val = np.full(nb, np.nan)
    kind = np.full(nb, -1, np.int8)
    dirn = np.full(nb, -1, np.int8)
    for i, b in enumerate(c.boundaries[:nb]):
        val[i] = float(b.value)
        kind[i] = code(BOUNDARY_KINDS, b.kind, None)
        dirn[i] = code(BOUNDARY_DIRECTIONS, b.direction, None)
    out["boundary_value"] = val
    out["boundary_kind"] = kind
    out["boundary_direction"] = dirn
    out["boundary_count"] = len(c.boundaries)
    ends = {b.leap_status or "ok" for b in c.boundaries} | {p.leap_status for p in c.points}
    limit(out, "continuation", "step_limit" if "step_limit" in ends else "ok")
