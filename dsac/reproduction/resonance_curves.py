"""The 1:2 resonance of P1 read off its bifurcation curves: the codimension-2 point "1:2" of
the P1's period-doubling curve and of its Neimark-Sacker curve, each continued in (A,
leg_com) at the fixed omega and J_Bs of :data:`dsac.reproduction.resonance.RESONANCE_POINTS`
(:func:`dsac.analysis.continue_curve`).

Each curve is seeded by a one-parameter continuation of P1 along A (:data:`A_RANGE`): the
doubling curve at leg_com :data:`PD_SEED_LEG_COM`, the Neimark-Sacker curve at leg_com
:data:`NS_OFFSET` below the doubling curve's 1:2 point (where the P1's complex pair crosses
the circle); each is continued both ways within :data:`BOUNDS`, through gaits whose flags
change (the resonance lies among inadmissible gaits). :func:`resonance_curves_table` writes
one row per (omega, J_Bs, curve) (``results/reproduction/resonance_curves.csv``, rule
``reproduction_resonance_curves``), beside the audit's values
(:data:`dsac.reproduction.resonance.AUDIT_1TO2`) and the direct Newton solution of
:func:`dsac.reproduction.resonance.solve_1to2` (``resonance_1to2.csv``'s method) started from
the curve's point, and whether the P1 there is a gait at all (``admissible``,
``inadmissible_why``, ``friction_demand``, ``max_lambda_n``: :func:`dsac.analysis.admissibility`
of its leap; ``admissible_points``: how many of the curve's points are admissible).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..analysis import admissibility, continuation, continue_curve
from ..model import Model
from .resonance import AUDIT_1TO2, RESONANCE_POINTS, solve_1to2

#: the seeds' continuation along A: from, to, steps, bisection tolerance
A_RANGE = (0.8, 1.6, 16, 1e-6)
#: the doubling curve's seed: the P1's doubling along A at this leg_com (docs/REPRODUCTION.md
#: §8: A = 1.079 at omega 25 rad/s)
PD_SEED_LEG_COM = 0.7
#: the Neimark-Sacker curve's seed: this far below the doubling curve's 1:2 point in leg_com
NS_OFFSET = 0.01
#: where the curves stop (A rad, leg_com)
BOUNDS = {"A": (0.8, 1.6), "leg_com": (0.45, 0.75)}
#: points at most per curve
MAX_POINTS = 200


def _model(omega: float, J_Bs: float, leg_com: float) -> Model:
    return Model().replace(omega=float(omega), leg_com=float(leg_com), J_Bs=float(J_Bs))


def seed_A(omega: float, J_Bs: float, leg_com: float, kind: str) -> float:
    """A of the P1's first boundary of ``kind`` ("period_doubling", "neimark_sacker") along
    :data:`A_RANGE` at ``leg_com`` (NaN: none)."""
    a0, a1, n, tol = A_RANGE
    c = continuation(_model(omega, J_Bs, leg_com), "A", a0, a1, n_steps=n, tol=tol)
    found = [float(b.value) for b in c.boundaries if b.kind == kind]
    return found[0] if found else math.nan


def curve_1to2(omega: float, J_Bs: float, kind: str, leg_com: float) -> dict[str, Any]:
    """The ``kind`` curve ("pd", "ns") of P1 in (A, leg_com) at ``omega`` (rad/s) and
    ``J_Bs``, seeded along A at ``leg_com``, and its first 1:2 point: a row of
    :data:`CURVE_COLUMNS` (NaN where there is none; ``status`` says why)."""
    boundary = {"pd": "period_doubling", "ns": "neimark_sacker"}[kind]
    a = seed_A(omega, J_Bs, leg_com, boundary)
    row: dict[str, Any] = {"omega": omega, "J_Bs": J_Bs, "curve": kind,
                           "seed_leg_com": leg_com, "seed_A": a}
    if not math.isfinite(a):
        return {**row, "status": f"no {boundary} along A at the seed"}
    c = continue_curve(_model(omega, J_Bs, leg_com), kind, 1, ("A", "leg_com"),
                       {"A": a, "leg_com": leg_com}, bounds=BOUNDS, max_points=MAX_POINTS,
                       direction="both", stop_on_flags=False)
    row.update(points=len(c), curve_status=c.status,
               admissible_points=int(np.sum(np.asarray(c.admissible, dtype=bool))),
               specials=" ".join(s.kind for s in c.special))
    hits = [s for s in c.special if s.kind == "1:2"]
    if not hits:
        return {**row, "status": "no 1:2 point on the curve"}
    s = hits[0]
    m = np.asarray(s.multipliers, dtype=complex)
    ref = AUDIT_1TO2.get((omega, J_Bs), (math.nan, math.nan))
    gait = admissibility(_model(omega, J_Bs, float(s.values[1])).replace(
        A=float(s.values[0])), np.asarray(s.z, dtype=float)[None, :])  # the P1's one leap
    newton = solve_1to2(omega, J_Bs, (float(s.values[1]), float(s.values[0])))
    if newton["status"] == "ok":  # the direct solution, from the curve's point
        row.update(newton_leg_com=newton["leg_com"], newton_A=newton["A"],
                   d_newton_leg_com=float(s.values[1]) - newton["leg_com"],
                   d_newton_A=float(s.values[0]) - newton["A"])
    row.update(status="ok", A=float(s.values[0]), leg_com=float(s.values[1]),
               theta=float(s.z[0]), theta_dot=float(s.z[1]),
               mult1_re=float(m[0].real), mult1_im=float(abs(m[0].imag)),
               mult2_re=float(m[1].real), mult2_im=float(abs(m[1].imag)),
               audit_leg_com=ref[0], audit_A=ref[1],
               d_leg_com=float(s.values[1]) - ref[0], d_A=float(s.values[0]) - ref[1],
               admissible=str(gait.admissible).lower(), inadmissible_why=" ".join(gait.why),
               friction_demand=float(gait.friction_demand),
               max_lambda_n=float(gait.max_lambda_n))
    return row


def resonance_curves_table(progress=None) -> list[dict[str, Any]]:
    """Two rows per :data:`RESONANCE_POINTS` entry: the doubling curve's 1:2 point, then the
    Neimark-Sacker curve's (seeded :data:`NS_OFFSET` below the first in leg_com)."""
    rows = []
    for omega, jb in RESONANCE_POINTS:
        pd = curve_1to2(omega, jb, "pd", PD_SEED_LEG_COM)
        rows.append(pd)
        if pd["status"] == "ok":
            rows.append(curve_1to2(omega, jb, "ns", pd["leg_com"] - NS_OFFSET))
        else:
            rows.append({"omega": omega, "J_Bs": jb, "curve": "ns",
                         "status": "not seeded (no 1:2 point on the doubling curve)"})
        if progress:
            for r in rows[-2:]:
                progress(f"  1:2 on the {r['curve']} curve at omega {omega}, J_Bs {jb}: "
                         f"{r['status']}, leg_com {r.get('leg_com', math.nan):.6g}, "
                         f"A {r.get('A', math.nan):.6g}")
    return rows


#: the columns of results/reproduction/resonance_curves.csv
CURVE_COLUMNS = ("omega", "J_Bs", "curve", "status", "leg_com", "A", "audit_leg_com",
                 "audit_A", "d_leg_com", "d_A", "newton_leg_com", "newton_A",
                 "d_newton_leg_com", "d_newton_A", "theta", "theta_dot", "mult1_re", "mult1_im",
                 "mult2_re", "mult2_im", "admissible", "inadmissible_why",
                 "friction_demand", "max_lambda_n", "seed_leg_com", "seed_A", "points",
                 "admissible_points", "curve_status", "specials")


__all__ = ["A_RANGE", "PD_SEED_LEG_COM", "NS_OFFSET", "BOUNDS", "MAX_POINTS", "CURVE_COLUMNS",
           "seed_A", "curve_1to2", "resonance_curves_table"]
