"""The cell analysis classify -- fixed points P1 / P2 and the attractor's regime."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...analysis import FIXED_POINT_STATUSES, REGIMES, classify
from ...params import FLAG, FLAGS, Options
from .registry import ORBIT_STATUSES, Dim, Var, cell_analysis, code, defaults_of, limit

#: Newton outcomes (the analysis layer's FIXED_POINT_STATUSES) plus "not_found" (no point reached)
FIXED_POINT_CODES: tuple[str, ...] = tuple(FIXED_POINT_STATUSES) + ("not_found",)


def _classify_vars(cfg: dict, dim: int) -> list[Var]:
    V = [
        Var("regime", (), "i1", "1", "dynamical regime of the parameter point", tuple(REGIMES),
            "dsac.analysis.classify: Newton search for the period-1 point, then forward iteration"),
        Var("period", (), "i2", "1", "period of the attractor in leaps (0: none found)"),
        Var("lyapunov", (), "f8", "1", "largest Lyapunov exponent of the Poincare map (per leap)"),
        Var("attractor_climb_per_leap", (), "f8", "d_wall", "mean climb per leap on the attractor"),
        Var("theta_star", (), "f8", "rad",
            "leg angle theta of the period-1 fixed point P1 (at release)"),
        Var("theta_dot_star", (), "f8", "1",
            "d theta / d tau of the period-1 fixed point P1 (at release)"),
        Var("multipliers_re", ("multiplier",), "f8", "1",
            "real part of the multipliers of P1 (eigenvalues of DP), largest modulus first"),
        Var("multipliers_im", ("multiplier",), "f8", "1",
            "imaginary part of the multipliers of P1 (eigenvalues of DP), largest modulus first"),
        Var("max_modulus", (), "f8", "1", "largest multiplier modulus of P1"),
        Var("stable", (), "i1", "1",
            "P1 is orbitally stable (all multipliers inside the unit circle)",
            ("no", "yes")),
        Var("p1_status", (), "i1", "1", "outcome of the Newton search for P1", FIXED_POINT_CODES),
        Var("p1_climb_per_leap", (), "f8", "d_wall", "climb per leap on P1"),
        Var("theta_p2", ("p2_point",), "f8", "rad",
            "leg angle theta of the two points of the stable period-2 orbit P2"),
        Var("theta_dot_p2", ("p2_point",), "f8", "1",
            "d theta / d tau of the two points of the stable period-2 orbit P2"),
        Var("multipliers_p2_re", ("multiplier",), "f8", "1",
            "real part of the multipliers of P2 (eigenvalues of DP^2)"),
        Var("multipliers_p2_im", ("multiplier",), "f8", "1",
            "imaginary part of the multipliers of P2 (eigenvalues of DP^2)"),
        Var("stable_p2", (), "i1", "1", "a stable period-2 orbit P2 was found", ("no", "yes")),
        Var("p2_climb_per_leap", (), "f8", "d_wall", "mean climb per leap on P2"),
        Var("classify_orbit_status", (), "i1", "1", "how the classification's forward orbit ended",
            ORBIT_STATUSES),
        Var("attractor_flags", (), "i2", "1",
            "flags seen on the attractor's leaps (bit set)", FLAGS),
    ]
    if dim == 3:
        V += [Var("tau_star", (), "f8", "rad", "frame phase tau of P1 at release"),
              Var("tau_p2", ("p2_point",), "f8", "rad", "frame phase tau of the points of P2")]
    return V


def _classify_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"multiplier": Dim(dim, "index of the multiplier, largest modulus first"),
            "p2_point": Dim(2, "index of the point on the period-2 orbit")}


@cell_analysis("classify", defaults_of(classify, "n_transient", "n_keep", "max_period"),
               _classify_vars, _classify_dims)
def _cell_classify(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    c = classify(model, n_transient=cfg["n_transient"], n_keep=cfg["n_keep"],
                 max_period=cfg["max_period"], jacobian=cfg["jacobian"])
    if c.regime == "failed" and c.orbit_status == "step_limit":
        limit(out, "classify", c.orbit_status)
    elif c.regime == "failed" and c.message:
        out["_errors"].append(f"classify: {c.message}")
    out["regime"] = REGIMES.index(c.regime)
    out["period"] = int(c.period)
    out["lyapunov"] = float(c.lyapunov)
    out["attractor_climb_per_leap"] = float(c.climb_per_leap)
    out["classify_orbit_status"] = code(ORBIT_STATUSES, c.orbit_status, "no_ok_leap")
    out["attractor_flags"] = int(sum(FLAG[f] for f in c.flags if f in FLAG))
    p1 = c.p1
    if p1 is not None:
        out["p1_status"] = code(FIXED_POINT_CODES, p1.status, "not_found")
    else:
        out["p1_status"] = FIXED_POINT_CODES.index("not_found")
    if p1 is not None and p1.ok:
        out["theta_star"] = float(p1.z[0])
        out["theta_dot_star"] = float(p1.z[1])
        if dim == 3:
            out["tau_star"] = float(p1.z[2])
        m = np.full(dim, np.nan, complex)
        m[: len(p1.multipliers)] = p1.multipliers[:dim]
        out["multipliers_re"] = m.real
        out["multipliers_im"] = m.imag
        out["max_modulus"] = float(p1.max_modulus)
        out["stable"] = int(bool(p1.stable))
        out["p1_climb_per_leap"] = float(p1.climb_per_leap)
    p2 = c.p2
    out["stable_p2"] = 0
    if p2 is not None and p2.ok and p2.period == 2:
        orb = np.asarray(p2.orbit)
        out["theta_p2"] = orb[:2, 0]
        out["theta_dot_p2"] = orb[:2, 1]
        if dim == 3:
            out["tau_p2"] = orb[:2, 2]
        m = np.full(dim, np.nan, complex)
        m[: len(p2.multipliers)] = p2.multipliers[:dim]
        out["multipliers_p2_re"] = m.real
        out["multipliers_p2_im"] = m.imag
        out["stable_p2"] = int(bool(p2.stable))
        out["p2_climb_per_leap"] = float(p2.climb_per_leap)
