"""The cell analysis orbit -- the forward orbit at the section."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...analysis import detect_period, orbit
from ...params import Options
from .registry import ORBIT_STATUSES, Dim, Var, cell_analysis, code, defaults_of, limit


def _orbit_vars(cfg: dict, dim: int) -> list[Var]:
    V = [
        Var("orbit_theta", ("map",), "f8", "rad",
            "theta at release on the forward orbit (transients dropped)"),
        Var("orbit_theta_dot", ("map",), "f8", "1",
            "d theta / d tau at release on the forward orbit"),
        Var("orbit_climb", ("map",), "f8", "d_wall", "climb of each leap on the forward orbit"),
        Var("orbit_status", (), "i1", "1",
            "status of the last leap of the forward orbit", ORBIT_STATUSES),
        Var("orbit_n_ok", (), "i4", "1",
            "number of ok leaps of the forward orbit, transients included"),
        Var("orbit_period", (), "i2", "1",
            "period detected on the kept points of the forward orbit (0: none)"),
    ]
    if dim == 3:
        V += [Var("orbit_tau", ("map",), "f8", "rad",
                  "frame phase tau at release on the forward orbit")]
    return V


def _orbit_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"map": Dim(int(cfg["n_maps"]), "index of the kept map (leap) on the forward orbit")}


@cell_analysis("orbit", defaults_of(orbit, "n_maps", "n_transient"), _orbit_vars, _orbit_dims)
def _cell_orbit(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    r = orbit(model, n_maps=cfg["n_maps"], n_transient=cfg["n_transient"], jacobian=cfg["jacobian"])
    n = len(r.theta)
    for values, var in ((r.theta, "orbit_theta"), (r.theta_dot, "orbit_theta_dot"),
                        (r.climb, "orbit_climb")) + (((r.tau, "orbit_tau"),) if dim == 3 else ()):
        a = np.full(int(cfg["n_maps"]), np.nan)
        a[:n] = values
        out[var] = a
    out["orbit_status"] = code(ORBIT_STATUSES, r.status, "no_ok_leap")
    limit(out, "orbit", r.status)
    out["orbit_n_ok"] = r.n_ok
    if n:
        pts = np.column_stack([r.theta, r.theta_dot] + ([r.tau] if dim == 3 else []))
        out["orbit_period"] = int(detect_period(pts))
    else:
        out["orbit_period"] = 0
