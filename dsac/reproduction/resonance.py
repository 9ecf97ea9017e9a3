"""Where the 1:2 resonance of P1 lies (both multipliers -1), and the period-2 Neimark-Sacker
bifurcation next to it: the one place where the paper's route P1 -> P2 -> a torus around each
P2 point could start.

:func:`solve_1to2` is Newton's method in (leg_com, A) at fixed omega and J_Bs on the two
conditions of a double multiplier -1 of the 2-D map, tr J = -2 and det J = 1, with the P1
(fixed point of P) solved anew at every step: four equations (z = P(z), tr, det) in four
unknowns (theta, theta', leg_com, A). :func:`resonance_table` solves it along
:data:`RESONANCE_POINTS` (each from the previous solution), then follows the P2 along A at
leg_com :data:`P2_OFFSET` below the 1:2 point (:func:`dsac.reproduction.neimark.run_scan`),
and writes one row per point (``results/reproduction/resonance_1to2.csv``, rule
``reproduction_resonance``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..analysis import fixed_point, preferred_p1
from ..params import ParameterError
from .neimark import family, run_scan

#: (omega rad/s, J_Bs) of the table, in the order they are solved (each from the last)
RESONANCE_POINTS: tuple[tuple[float, float], ...] = (
    (25.0, 0.0), (15.0, 0.0), (40.0, 0.0), (60.0, 0.0), (120.0, 0.0), (300.0, 0.0),
    (1000.0, 0.0), (1000.0, 0.02), (60.0, 0.02))
#: the first guess (leg_com, A) at omega 25, J_Bs 0: where the P1 scan (leg_com 0.6 along A)
#: sees its complex pair reach the real axis next to -1 (A ~ 1.14)
FIRST_GUESS = (0.6, 1.14)
#: an independent audit's values (leg_com, A) of the 1:2 point, J_Bs 0, computed outside this
#: project (docs/REPRODUCTION.md §9); for J_Bs 0.02 the audit gives A only
AUDIT_1TO2: dict[tuple[float, float], tuple[float, float]] = {
    (15.0, 0.0): (0.6415, 1.4748), (25.0, 0.0): (0.6049, 1.1364),
    (40.0, 0.0): (0.5940, 1.0253), (60.0, 0.0): (0.5900, 0.9848),
    (1000.0, 0.0): (0.5867, 0.9518), (60.0, 0.02): (math.nan, 0.966),
    (1000.0, 0.02): (math.nan, 0.936)}
#: the P2 is followed along A at leg_com this much below the 1:2 point, over A +- P2_SPAN
P2_OFFSET = 0.005
P2_SPAN = 0.2
#: Newton's tolerance on max(|tr J + 2|, |det J - 1|), its steps, the difference step
TOL_1TO2 = 1e-10
MAX_ITER = 30
FD_STEP = 1e-6


def _conditions(omega: float, J_Bs: float, lc: float, a: float, z) -> tuple[np.ndarray, Any]:
    """(tr J + 2, det J - 1) of the P1 near ``z`` at (leg_com, A) = (lc, a), and that P1."""
    try:
        m = family("A", {"omega": omega, "l_s": 0.8, "leg_com": lc, "J_Bs": J_Bs})(a)
    except ParameterError:  # a Newton step out of the model's range: backtrack
        return np.array([math.nan, math.nan]), None
    fp = fixed_point(m, z, 1)
    if not fp.ok or fp.period != 1:
        return np.array([math.nan, math.nan]), fp
    j = fp.jacobian
    return np.array([np.trace(j) + 2.0, np.linalg.det(j) - 1.0]), fp


def solve_1to2(omega: float, J_Bs: float = 0.0, guess=FIRST_GUESS, z=None) -> dict[str, Any]:
    """The 1:2 point (leg_com, A) at ``omega`` (rad/s) and ``J_Bs``: damped Newton from
    ``guess`` with the Jacobian of (tr + 2, det - 1) by forward differences (step
    :data:`FD_STEP`) and the P1 from ``z`` (default: :func:`dsac.analysis.preferred_p1` there).
    Returns ``leg_com``, ``A``, ``theta``, ``theta_dot``, ``multipliers``, ``residual``,
    ``iterations``, ``flags`` (of the P1's leap), ``status`` ("ok" or why not)."""
    x = np.array(guess, dtype=float)
    if z is None:
        make = family("A", {"omega": omega, "l_s": 0.8, "leg_com": x[0], "J_Bs": J_Bs})
        p1 = preferred_p1(make(x[1]), wide=True)
        if p1 is None:
            return {"status": "no period-1 point at the guess"}
        z = p1.z
    g, fp = _conditions(omega, J_Bs, x[0], x[1], z)
    for it in range(MAX_ITER):
        if not np.all(np.isfinite(g)):
            return {"status": "P1 lost", "iterations": it}
        if float(np.max(np.abs(g))) < TOL_1TO2:
            break
        jac = np.empty((2, 2))
        for k in range(2):
            dx = np.zeros(2)
            dx[k] = FD_STEP
            gk, _f = _conditions(omega, J_Bs, *(x + dx), fp.z)
            jac[:, k] = (gk - g) / FD_STEP
        step = np.linalg.solve(jac, -g)
        t = 1.0
        while t > 1e-3:  # backtrack until the residual falls
            g2, f2 = _conditions(omega, J_Bs, *(x + t * step), fp.z)
            if np.all(np.isfinite(g2)) and np.max(np.abs(g2)) < np.max(np.abs(g)):
                break
            t *= 0.5
        if f2 is None or not f2.ok:
            return {"status": "P1 lost", "iterations": it + 1}
        x, g, fp = x + t * step, g2, f2
    else:
        return {"status": "no convergence", "iterations": MAX_ITER}
    return {"status": "ok", "leg_com": float(x[0]), "A": float(x[1]),
            "theta": float(fp.z[0]), "theta_dot": float(fp.z[1]),
            "multipliers": [complex(v) for v in fp.multipliers],
            "residual": float(np.max(np.abs(g))), "iterations": it, "flags": fp.flags}


def p2_neimark_sacker(omega: float, J_Bs: float, lc: float, a: float) -> dict[str, Any]:
    """The first P2 row with a Neimark-Sacker boundary of the scan along A in
    [a - P2_SPAN, a + P2_SPAN] at leg_com ``lc`` (empty dict if none)."""
    scan = {"param": "A", "start": a - P2_SPAN, "stop": a + P2_SPAN, "ls_mode": "L_s_fixed",
            "fixed": {"omega": omega, "l_s": 0.8, "leg_com": lc, "J_Bs": J_Bs}}
    rows = [r for r in run_scan(scan) if r["orbit"] == "P2" and r["ns_direction"]]
    if not rows:
        return {}
    return rows[0]


def resonance_table(progress=None) -> list[dict[str, Any]]:
    """One row per :data:`RESONANCE_POINTS`: the 1:2 point, the audit's, the P2's
    Neimark-Sacker next to it (columns :data:`RESONANCE_COLUMNS`)."""
    rows, last = [], {}
    for omega, jb in RESONANCE_POINTS:
        prev = last.get(jb) or last.get(0.0)
        r = solve_1to2(omega, jb, (prev["leg_com"], prev["A"]) if prev else FIRST_GUESS)
        ref = AUDIT_1TO2.get((omega, jb), (math.nan, math.nan))
        row: dict[str, Any] = {"omega": omega, "J_Bs": jb, "status": r["status"],
                               "audit_leg_com": ref[0], "audit_A": ref[1]}
        if r["status"] == "ok":
            last[jb] = r
            lam = r["multipliers"][0]
            row.update({k: r[k] for k in ("leg_com", "A", "theta", "theta_dot", "residual",
                                          "iterations")})
            row.update(mult_re=lam.real, mult_im=abs(lam.imag), p1_flags=" ".join(r["flags"]),
                       d_leg_com=r["leg_com"] - ref[0], d_A=r["A"] - ref[1])
            ns = p2_neimark_sacker(omega, jb, r["leg_com"] - P2_OFFSET, r["A"])
            row.update(p2_leg_com=r["leg_com"] - P2_OFFSET,
                       p2_born_at=ns.get("born_at", math.nan),
                       p2_ns_A=ns.get("ns_value", math.nan),
                       p2_ns_direction=ns.get("ns_direction", "none found"),
                       p2_ns_angle_deg=ns.get("ns_angle_deg", math.nan),
                       p2_ns_criticality=ns.get("criticality", ""),
                       p2_ns_l1=ns.get("l1", math.nan), p2_flags=ns.get("ns_flags", ""))
        rows.append(row)
        if progress:
            progress(f"  1:2 at omega {omega}, J_Bs {jb}: {row}")
    return rows


#: the columns of results/reproduction/resonance_1to2.csv
RESONANCE_COLUMNS = ("omega", "J_Bs", "status", "leg_com", "A", "audit_leg_com", "audit_A",
                     "d_leg_com", "d_A", "theta", "theta_dot", "mult_re", "mult_im",
                     "residual", "iterations", "p1_flags", "p2_leg_com", "p2_born_at",
                     "p2_ns_A", "p2_ns_direction", "p2_ns_angle_deg", "p2_ns_criticality",
                     "p2_ns_l1", "p2_flags")


__all__ = ["RESONANCE_POINTS", "AUDIT_1TO2", "RESONANCE_COLUMNS", "P2_OFFSET", "solve_1to2",
           "p2_neimark_sacker", "resonance_table"]
