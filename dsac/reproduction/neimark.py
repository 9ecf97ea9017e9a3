"""Looking for Neimark-Sacker bifurcations (issue #15): where a complex pair of multipliers of
P1 or P2 leaves the unit circle, the one way to the paper's quasi-periodic motion (Fig. 6).

:data:`NS_SCANS` lists continuations of P1 and of P2 (started just past P1's doubling) along
A, omega, l_s, the leg's mass position ``leg_com`` and the body's inertia ``J_Bs``, each at a
few fixed values of the others (paper units: omega in rad/s, no scale). :func:`ns_scan` runs
them and returns one row per scan: every stability boundary, the first Neimark-Sacker one
(where, the angle of the pair), the largest modulus a complex pair reaches on the branch
(how near the circle it comes), and, at a Neimark-Sacker boundary, :func:`torus_test`: a long
orbit (20000 leaps) from next to the unstable point just past it, whose distance from that
point either stops growing (a torus: supercritical) or does not (subcritical: it escapes or
the gait fails).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from ..analysis import cell_regime, diff, find_p1, fixed_point, follow
from ..params import Reading
from .setups import OMEGA_TABLE_I, TABLE_I, Setup

#: a multiplier counts as complex when its imaginary part exceeds this
COMPLEX_IMAG = 1e-7
#: the leaps of the torus test, and the windows whose largest distances are compared
TORUS_LEAPS = 20000
TORUS_OFFSET = 1e-3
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


def torus_test(make: Callable[[float], Any], value: float, z, period: int,
               n: int = TORUS_LEAPS) -> dict[str, Any]:
    """A long orbit next to the unstable period-``period`` point at ``value``: the distance
    from it (nearest orbit point) in the first, middle and last tenth of ``n`` leaps; a torus
    when the orbit survives and the distance stops growing (last tenth's largest below 1.5 x
    the middle tenth's, and above 10 x the offset: it did leave the point)."""
    m = make(value)
    fp = fixed_point(m, z, period)
    if not fp.ok:
        return {"torus": "no point", "value": value}
    z0 = np.asarray(fp.z, dtype=float) + TORUS_OFFSET * np.eye(fp.z.size)[0]
    it = m.iterate(float(z0[0]), float(z0[1]), 0.0, n)
    n_ok = int(it["n_ok"])
    pts = np.column_stack([it["theta"][:n_ok], it["theta_dot"][:n_ok]])
    orb = np.asarray(fp.orbit, dtype=float)[:, :2]
    d = (np.min(np.stack([np.hypot(*diff(pts, o).T) for o in orb]), axis=0)
         if n_ok else np.array([math.nan]))
    tenth = max(1, n // 10)

    def peak(a, b):
        seg = d[a:b]
        return float(np.max(seg)) if seg.size else math.nan

    first, middle, last = peak(0, tenth), peak(n // 2 - tenth, n // 2), peak(n - tenth, n)
    if n_ok < n:
        verdict = f"escapes (the gait fails after {n_ok} leaps)"
    elif last < 1.5 * middle and last > 10 * TORUS_OFFSET:
        verdict = "torus (distance saturates)"
    elif last <= 10 * TORUS_OFFSET:
        verdict = "returns (no growth)"
    else:
        verdict = "escapes (distance still growing)"
    return {"torus": verdict, "value": float(value), "leaps_ok": n_ok, "d_first": first,
            "d_middle": middle, "d_last": last,
            "moduli": [float(x) for x in fp.moduli]}


def _p2_start(make, start: float, stop: float, p1_cont) -> tuple[float, Any] | None:
    """Where P2 is followed from: just past P1's first doubling on the branch."""
    for b in p1_cont.boundaries:
        if b["kind"] == "period_doubling" and b["direction"] == "loses_stability":
            v = b["value"] + 0.01 * (stop - start)
            reg, p1, p2 = cell_regime(make(v), [p.z for p in p1_cont.points if p.ok][-1:])
            if p2 is not None:
                return v, p2
            return None
    return None


def run_scan(scan: dict[str, Any], n_steps: int = 40, tol: float = 1e-4) -> list[dict]:
    """One scan's rows: P1 along the parameter, then P2 from just past P1's doubling."""
    make = family(scan["param"], scan["fixed"], ls_mode=scan.get("ls_mode", "L_s_fixed"))
    start, stop = scan["start"], scan["stop"]
    rows = []
    p1 = find_p1(make(start), wide=True)
    conts = []
    if p1 is not None:
        c1 = follow(make, start, stop, p1.z, n_steps, tol)
        conts.append(("P1", start, c1, 1))
        s2 = _p2_start(make, start, stop, c1)
        if s2 is not None:
            c2 = follow(make, s2[0], stop, s2[1].z, n_steps, tol, period=2)
            conts.append(("P2", s2[0], c2, 2))
    else:
        rows.append(_row(scan, "P1", start, None, 1, make))
    for orbit, v0, c, k in conts:
        rows.append(_row(scan, orbit, v0, c, k, make))
    return rows


def _row(scan, orbit, v0, cont, k, make) -> dict[str, Any]:
    out = {"orbit": orbit, "param": scan["param"], "ls_mode": scan.get("ls_mode", "L_s_fixed"),
           "start": float(v0), "stop": scan["stop"],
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
    # past it, on the unstable side, at a few distances (near the bifurcation the spiral is
    # slow: |lambda| - 1 ~ 1e-4 needs ~1e4 leaps to grow, so one point is not enough)
    lo, hi = ns["bracket"]
    towards = 1.0 if scan["stop"] > scan["start"] else -1.0
    side = towards if ns["direction"] == "loses_stability" else -towards
    edge = hi if side > 0 else lo
    tries = []
    for frac in TORUS_STEPS:
        v_u = edge + side * frac * abs(scan["stop"] - scan["start"])
        tries.append(torus_test(make, v_u, _nearest(cont, v_u), k))
    best = next((t for t in tries if t["torus"].startswith("torus")), tries[0])
    out["torus"] = best["torus"]
    out.update({f"torus_{k_}": v for k_, v in best.items() if k_ not in ("torus", "moduli")})
    out["torus_tries"] = "; ".join(f"{t['value']:.5g}: {t['torus']}"
                                   + (f", d {t['d_last']:.3g}" if "d_last" in t else "")
                                   for t in tries)
    return out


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
NS_COLUMNS = ("orbit", "param", "ls_mode", "start", "stop", "fixed_A", "fixed_omega", "fixed_l_s",
              "fixed_leg_com", "fixed_J_Bs", "boundaries", "ns_value", "ns_direction",
              "ns_angle_deg", "max_complex_modulus", "max_complex_at", "max_complex_angle_deg",
              "torus", "torus_value", "torus_leaps_ok", "torus_d_first", "torus_d_middle",
              "torus_d_last", "torus_tries")


__all__ = ["NS_RANGES", "NS_LAYOUTS", "NS_POINTS", "NS_COLUMNS", "TORUS_LEAPS", "ns_scans",
           "family", "torus_test", "run_scan", "ns_scan"]
