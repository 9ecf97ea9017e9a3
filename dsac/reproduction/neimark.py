"""Looking for Neimark-Sacker bifurcations: where a complex pair of multipliers of P1 or P2
leaves the unit circle, the one way to the paper's quasi-periodic motion (Fig. 6).

:func:`ns_scans` lists continuations along A, omega, l_s, the leg's mass position ``leg_com``
and the body's inertia ``J_Bs``, each at a few fixed values of the others (paper units: omega
in rad/s, no scale). :func:`run_scan` follows every P1 branch found at the start
(:func:`p1_branches`) and, from every doubling of each, stable or not (a real multiplier
through -1, :func:`doublings`), the P2 found on either side of it (:func:`p2_starts`). One row
per followed orbit: every stability boundary, the first Neimark-Sacker one (where, the angle
of the pair, its criticality from the first Lyapunov coefficient of the normal form,
:func:`dsac.analysis.ns_criticality`), the largest modulus a complex pair reaches on the
branch, and the torus test (:func:`dsac.reproduction.torus.torus_test`) past the boundary.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from ..analysis import (
    P2_OFFSETS,
    SCAN_THETA,
    SCAN_THETA_DOT,
    Continuation,
    default_guesses,
    diff,
    find_fixed_points,
    first_orbit,
    fixed_point,
    follow,
    grid_candidates,
    ns_criticality,
    preferred_p1,
)
from ..params import Reading
from .setups import OMEGA_TABLE_I, TABLE_I, Setup
from .torus import torus_test

#: a multiplier counts as complex when its imaginary part exceeds this
COMPLEX_IMAG = 1e-7
#: where past a Neimark-Sacker boundary the torus test runs (fractions of the scan's range)
TORUS_STEPS = (0.02, 0.05, 0.1)

_FIXED = {"A": TABLE_I.A, "omega": OMEGA_TABLE_I, "l_s": TABLE_I.l_s,
          "leg_com": TABLE_I.leg_com, "J_Bs": TABLE_I.J_Bs}
#: the ranges of each continuation parameter
NS_RANGES: dict[str, tuple[float, float]] = {
    "A": (0.3, 1.5), "omega": (10.0, 120.0), "l_s": (1.0, 0.6),
    "leg_com": (1.0, 0.3), "J_Bs": (0.0, 0.2),
}
#: the mass layouts at which A, omega and l_s are followed, and the (A, omega) points at
#: which the mass layout is followed
NS_LAYOUTS: tuple[tuple[float, float], ...] = (
    (1.0, 0.0), (0.85, 0.0), (0.7, 0.0), (0.6, 0.0), (0.57, 0.0), (0.55, 0.0), (0.5, 0.0),
    (0.5, 0.02), (1.0, 0.02), (1.0, 0.05), (1.0, 0.1))
NS_POINTS: tuple[tuple[float, float], ...] = ((0.8, 25.0), (0.8, 55.0), (1.0, 25.0))


def ns_scans() -> list[dict[str, Any]]:
    """The continuations of the scan: ``param``, ``start``, ``stop``, ``fixed`` (the others)."""
    out = []
    for param, mode in (("A", "L_s_fixed"), ("omega", "L_s_fixed"), ("l_s", "L_s_fixed"),
                        ("l_s", "l_fixed")):
        for lc, jb in NS_LAYOUTS:
            out.append({"param": param, "ls_mode": mode,
                        "fixed": {**_FIXED, "leg_com": lc, "J_Bs": jb}})
    for param in ("leg_com", "J_Bs"):
        for a, w in NS_POINTS:
            out.append({"param": param, "ls_mode": "L_s_fixed",
                        "fixed": {**_FIXED, "A": a, "omega": w}})
    for s in out:
        s["start"], s["stop"] = NS_RANGES[s["param"]]
        s["fixed"] = {k: v for k, v in s["fixed"].items() if k != s["param"]}
    return out


def family(param: str, fixed: dict[str, float], reading: Reading | None = None,
           ls_mode: str = "L_s_fixed") -> Callable[[float], Any]:
    """``v -> Model`` with ``param = v`` and the others at ``fixed`` (paper units)."""
    base = Setup("ns", reading or Reading())

    def make(v: float):
        vals = {**fixed, param: float(v)}
        su = replace(base, leg_com=vals["leg_com"], J_Bs=vals["J_Bs"])
        return su.model(A=vals["A"], omega=vals["omega"], l_s=vals["l_s"], ls_mode=ls_mode)

    return make


def _complex_max(cont) -> tuple[float, float, float]:
    """(largest modulus of a complex pair on the branch, where, its angle in degrees)."""
    best = (math.nan, math.nan, math.nan)
    for v, p in zip(cont.values, cont.points, strict=True):
        if not p.ok:
            continue
        for lam in p.multipliers:
            lam = complex(lam)
            if abs(lam.imag) > COMPLEX_IMAG and not abs(lam) <= best[0]:
                best = (abs(lam), float(v), abs(math.degrees(math.atan2(lam.imag, lam.real))))
    return best


def p1_branches(m) -> list:
    """Every distinct period-1 point of ``m`` reached from the preferred one's search
    (:func:`dsac.analysis.preferred_p1`, wide), the default guesses and the wide grid's best
    starts: the preferred first, then stable first and by largest modulus."""
    first = preferred_p1(m, wide=True)
    guesses = ([first.z] if first is not None else []) + default_guesses(m, 1, n_grid=8) \
        + grid_candidates(m, 10, SCAN_THETA, SCAN_THETA_DOT, phase=False)
    found = [f for f in find_fixed_points(m, 1, guesses) if f.period == 1]
    if first is not None:
        found = [first] + [f for f in found if np.max(np.abs(diff(f.z, first.z))) > 1e-6]
    return found


def _pd_poly(fp) -> float:
    """det(I + J) at a fixed point: the characteristic polynomial at -1 (up to sign), which
    changes sign where a real multiplier crosses -1, whether the point is stable or not."""
    return float(np.linalg.det(np.eye(fp.jacobian.shape[0]) + fp.jacobian))


def doublings(make, cont, period: int = 1, tol: float = 1e-4) -> list[float]:
    """Every value on a branch where a real multiplier crosses -1 (a period doubling of a
    stable or an unstable orbit): sign changes of :func:`_pd_poly` between neighbouring points,
    bisected to ``tol``."""
    pts = [(float(v), p) for v, p in zip(cont.values, cont.points, strict=True)
           if p.ok and p.jacobian is not None]
    out = []
    for (a, fa), (b, fb) in zip(pts, pts[1:], strict=False):
        ga, gb = _pd_poly(fa), _pd_poly(fb)
        if not (ga * gb < 0):
            continue
        while abs(b - a) > tol:
            c = 0.5 * (a + b)
            fc = fixed_point(make(c), fa.z, period)
            if not fc.ok or fc.period != period:
                break
            if _pd_poly(fc) * ga > 0:
                a, fa = c, fc
            else:
                b, fb = c, fc
        out.append(0.5 * (a + b))
    return out


def p2_starts(make, start: float, stop: float, cont) -> list[tuple[float, float, Any]]:
    """(doubling value, start value, period-2 orbit) for each doubling of the P1 branch
    ``cont`` (:func:`doublings`) and each side of it: Newton on P^2 from the P1 at 1 % of the
    range before and past it, moved along each of its eigenvectors (near a 1:2 resonance both
    multipliers are near -1, and the P2 grows fast: offsets up to :data:`P2_REACH`), then from
    the end of a forward orbit next to it (where a stable P2 attracts); the first period-2
    orbit found, stable or not."""
    out = []
    span = stop - start
    lo, hi = min(start, stop), max(start, stop)
    for v_pd in doublings(make, cont):
        for side in (1.0, -1.0):
            for frac in P2_STEPS:
                v = v_pd + side * frac * span
                if not lo <= v <= hi:
                    continue
                m = make(v)
                p1 = fixed_point(m, _nearest(cont, v), 1)
                f2 = _p2_near(m, p1) if p1.ok and p1.period == 1 else None
                if f2 is not None:
                    out.append((v_pd, v, f2))
                    break
    return out


#: where past a doubling the P2 is looked for (fractions of the range): at 1 % it is far
#: enough from the P1 for Newton on P^2 not to slide back onto it; it is then followed back
#: to its birth as well (:func:`_both_ways`)
P2_STEPS = (0.01, 0.003)
#: a P2 is followed with this many times the P1's steps: near a 1:2 resonance it grows fast
#: past its birth (at leg_com 0.6, A 1.142 it is lost in one step of 1/40 of the range)
P2_STEPS_FACTOR = 5


#: offsets (state units) along each eigenvector of the P1 where Newton on P^2 starts
P2_REACH = (*P2_OFFSETS, 0.15, -0.15, 0.3, -0.3)


def _p2_near(m, p1):
    """A period-2 orbit next to ``p1`` (:func:`p2_starts`), or None."""
    w, v = np.linalg.eig(p1.jacobian)
    vecs = [np.real(v[:, i]) for i in range(w.size)] + [np.imag(v[:, i]) for i in range(w.size)
                                                         if abs(w[i].imag) > COMPLEX_IMAG]
    vecs = [x / np.linalg.norm(x) for x in vecs if np.linalg.norm(x) > 1e-9]
    starts = [p1.z + c * x for c in P2_REACH for x in vecs]
    it = m.iterate(float(p1.z[0]) + 1e-3, float(p1.z[1]),
                   float(p1.z[2]) if p1.z.size > 2 else 0.0, 2000)
    if int(it["n_ok"]) == 2000:
        last = [it["theta"][-1], it["theta_dot"][-1]] + ([it["tau"][-1]] if p1.z.size > 2
                                                         else [])
        starts.append(np.array(last))
    _i, f2 = first_orbit(m, starts, 2, avoid=p1.z)
    return f2


def _both_ways(make, v_pd: float, v0: float, end: float, z, n_steps: int, tol: float):
    """The P2 from ``v0`` back to its birth at ``v_pd`` (``n_steps``) and on to ``end``
    (:data:`P2_STEPS_FACTOR` x n_steps), as one :class:`dsac.analysis.Continuation` from
    ``v_pd`` to ``end``: the backward piece's boundaries with their direction as seen going
    towards ``end``."""
    back = follow(make, v0, v_pd, z, n_steps, tol, period=2)
    fwd = follow(make, v0, end, z, P2_STEPS_FACTOR * n_steps, tol, period=2)
    flip = {"loses_stability": "gains_stability", "gains_stability": "loses_stability"}
    bounds = [{**b, "direction": flip.get(b["direction"], b["direction"])}
              for b in reversed(back.boundaries) if b["direction"] != "ends"]
    keep = [(v, p) for v, p in zip(back.values, back.points, strict=True)
            if p.ok and p.period == 2][::-1]
    values = np.array([v for v, _p in keep] + list(fwd.values[1:]))
    points = [p for _v, p in keep] + list(fwd.points[1:])
    return Continuation(param=fwd.param, values=values, points=points,
                        boundaries=bounds + fwd.boundaries, period=2)


def run_scan(scan: dict[str, Any], n_steps: int = 40, tol: float = 1e-4) -> list[dict]:
    """One scan's rows: every P1 branch along the parameter (:func:`p1_branches` at the
    start), then, from each doubling of each (stable or not) and on each side of it, the P2
    followed away from the doubling to the end of the range on that side."""
    make = family(scan["param"], scan["fixed"], ls_mode=scan.get("ls_mode", "L_s_fixed"))
    start, stop = scan["start"], scan["stop"]
    branches = p1_branches(make(start))
    if not branches:
        return [_row(scan, "P1", start, None, 1, make)]
    rows, p2s = [], []
    for i, p1 in enumerate(branches):
        c1 = follow(make, start, stop, p1.z, n_steps, tol)
        rows.append(_row(scan, "P1", start, c1, 1, make, branch=i))
        for v_pd, v0, f2 in p2_starts(make, start, stop, c1):
            end = stop if (v0 - v_pd) * (stop - start) > 0 else start
            c2 = _both_ways(make, v_pd, v0, end, f2.z, n_steps, tol)
            p2s.append(_row(scan, "P2", c2.values[0], c2, 2, make, branch=i, born_at=v_pd,
                            stop=end))
    return rows + p2s


def _row(scan, orbit, v0, cont, k, make, branch: int = 0, born_at: float = math.nan,
         stop: float | None = None) -> dict[str, Any]:
    stop = scan["stop"] if stop is None else stop
    out = {"orbit": orbit, "branch": branch, "born_at": float(born_at),
           "param": scan["param"], "ls_mode": scan.get("ls_mode", "L_s_fixed"),
           "start": float(v0), "stop": float(stop),
           **{f"fixed_{k_}": v for k_, v in scan["fixed"].items()}}
    if cont is None:
        out.update({"boundaries": "no period-1 point at the start", "ns_value": math.nan,
                    "ns_direction": "", "ns_angle_deg": math.nan, "max_complex_modulus":
                    math.nan, "max_complex_at": math.nan, "max_complex_angle_deg": math.nan,
                    "torus": ""})
        return out
    bl = cont.boundaries
    out["boundaries"] = "; ".join(f"{b['kind']} at {b['value']:.5g} ({b['direction']})"
                                  for b in bl) or "none"
    ns = next((b for b in bl if b["kind"] == "neimark_sacker"
               or b.get("multiplier_kind") == "neimark_sacker"), None)
    mod, at, ang = _complex_max(cont)
    out.update({"max_complex_modulus": mod, "max_complex_at": at, "max_complex_angle_deg": ang})
    if ns is None:
        out.update({"ns_value": math.nan, "ns_direction": "", "ns_angle_deg": math.nan,
                    "torus": ""})
        return out
    lam = complex(*ns["multipliers"][0])
    out.update({"ns_value": float(ns["value"]), "ns_direction": ns["direction"],
                "ns_angle_deg": abs(math.degrees(math.atan2(lam.imag, lam.real)))})
    out.update(_criticality(make, ns, _nearest(cont, ns["value"]), k))
    # past it, on the unstable side, at a few distances (the test's leaps grow with
    # 1 / ln|lambda|, and farther points show whether the curve persists or locks)
    lo, hi = ns["bracket"]
    towards = 1.0 if out["stop"] > out["start"] else -1.0
    side = towards if ns["direction"] == "loses_stability" else -towards
    edge = hi if side > 0 else lo
    ok = [float(x) for x, p in zip(cont.values, cont.points, strict=True) if p.ok]
    lo_ok, hi_ok = min(ok), max(ok)
    vals = [v for v in (edge + side * f * abs(scan["stop"] - scan["start"]) for f in TORUS_STEPS)
            if lo_ok <= v <= hi_ok]
    if not vals:  # the unstable side is shorter than 2 % of the range: its middle
        vals = [0.5 * (edge + (hi_ok if side > 0 else lo_ok))]
    tries = [torus_test(make, v_u, _nearest(cont, v_u), k) for v_u in vals]
    best = next((t for t in tries if t["torus"].startswith("quasi")), tries[0])
    out["torus"] = best["torus"]
    out.update({f"torus_{k_}": v for k_, v in best.items() if k_ not in ("torus", "moduli")})
    out["torus_tries"] = "; ".join(f"{t['value']:.5g}: {t['torus']}"
                                   + (f", d {t['d_last']:.3g}" if "d_last" in t else "")
                                   for t in tries)
    return out


def _criticality(make, ns: dict, z, k: int) -> dict[str, Any]:
    """The first Lyapunov coefficient at the boundary (:func:`dsac.analysis.ns_criticality`)
    and the flags of the orbit's leaps there (docs/MODEL.md §7); "not determined" at a
    nonsmooth boundary (the multipliers jump: no normal form)."""
    if ns["kind"] == "nonsmooth":
        return {"criticality": "not determined (nonsmooth: the leap's events change)",
                "l1": math.nan, "l1_error": math.nan}
    m = make(ns["value"])
    fp = fixed_point(m, z, k)
    if not fp.ok or fp.period != k:
        return {"criticality": "not determined (no point at the boundary)", "l1": math.nan,
                "l1_error": math.nan}
    r = ns_criticality(m, fp.z, k)
    return {**{key: r[key] for key in ("criticality", "l1", "l1_error")},
            "ns_flags": " ".join(fp.flags)}


def _nearest(cont, v: float):
    """The state of the branch's point nearest ``v`` (a Newton guess there)."""
    pts = [(abs(x - v), p.z) for x, p in zip(cont.values, cont.points, strict=True) if p.ok]
    return min(pts, key=lambda t: t[0])[1]


def ns_scan(scans: list[dict] | None = None, progress=None) -> list[dict]:
    """Every scan of :func:`ns_scans` (or ``scans``): one row per followed orbit."""
    rows = []
    for s in scans or ns_scans():
        rows += run_scan(s)
        if progress:
            progress(f"  {s['param']} at {s['fixed']}: {rows[-1]['boundaries']}")
    return rows


#: the columns of the Neimark-Sacker table (results/reproduction/neimark_sacker.csv)
NS_COLUMNS = ("orbit", "branch", "born_at", "param", "ls_mode", "start", "stop", "fixed_A",
              "fixed_omega", "fixed_l_s", "fixed_leg_com", "fixed_J_Bs", "boundaries",
              "ns_value", "ns_direction", "ns_angle_deg", "criticality", "l1", "l1_error", "ns_flags",
              "max_complex_modulus", "max_complex_at", "max_complex_angle_deg", "torus",
              "torus_value", "torus_leaps", "torus_leaps_ok", "torus_period", "torus_rotation",
              "torus_gap_deg", "torus_d_first", "torus_d_middle", "torus_d_last", "torus_tries")


__all__ = ["NS_RANGES", "NS_LAYOUTS", "NS_POINTS", "NS_COLUMNS", "ns_scans", "family",
           "p1_branches", "doublings", "p2_starts", "torus_test", "run_scan", "ns_scan"]
