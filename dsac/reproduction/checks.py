"""The claims of one setup: :func:`check_setup` runs one check per claim
(:data:`dsac.reproduction.claims.CLAIM_ROWS`) and returns one row per claim.

The checks share a context dict: the Table I period-1 point (``p1``) found first warm-starts
the later searches, and the doublings along omega and A (``pd_omega``, ``pd_A``) start the
climb-jump and Feigenbaum checks (:mod:`.cascades`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..analysis import (
    CELL_REGIMES,
    TWO_PI,
    cell_regime,
    diff,
    find_fixed_points,
    fixed_point,
    follow,
    iterate_map,
    preferred_p1,
    release_force,
)
from ..model import Model
from ..results import plain
from .cascades import check_feigenbaum, check_ls
from .claims import (
    CLAIM_ROWS,
    INADMISSIBLE,
    classify_point,
    climbs,
    fmt,
    gait_admissibility,
    judge,
    period_of,
    regime_text,
    row,
)
from .setups import OMEGA_TABLE_I, Setup, first_loss, gait_before

#: Fig. 3's coarse grid for the region check (paper units)
REGION_A = (0.15, 0.4, 0.65, 0.85, 1.0, 1.2)
REGION_OMEGA = (6.0, 10.0, 18.0, 30.0, 50.0, 80.0)
#: omega values (paper units) at A = 0.8 where a stable P1 is looked for before continuation
OMEGA_SCAN = (8.0, 12.0, 15.0, 19.0, 25.0, 30.0, 40.0, 55.0, 70.0, 90.0)


def check_setup(setup: Setup, progress: Callable[[str], None] | None = None) -> list[dict]:
    """Run every claim check (:data:`CLAIM_ROWS`) for one setup; one row dict per claim.

    Row keys: :meth:`Setup.describe` plus ``claim``, ``title``, ``paper``, ``ours``,
    ``verdict`` (:data:`dsac.reproduction.claims.VERDICTS`), ``value`` (the main number, NaN if
    none), ``evidence`` and ``data`` (numbers behind ``ours``); no wall-clock time (the rows of
    the same setup are the same bytes in every run; ``progress`` gets the time of each check).
    """
    t0 = time.perf_counter()
    s = setup.resolved()
    log = progress or (lambda _m: None)
    rows: list[dict] = []
    ctx: dict[str, Any] = {}

    def add(rows_or_row):
        rows.extend(rows_or_row if isinstance(rows_or_row, list) else [rows_or_row])

    for name, fn in (("table1_p1", check_table1), ("fig3_regions", check_regions),
                     ("pd_omega", check_pd_omega), ("pd_A", check_pd_A),
                     ("fig6", check_fig6), ("climb_jump", check_climb_jump),
                     ("ls", check_ls), ("feigenbaum", check_feigenbaum),
                     ("eq3", check_eq3), ("experiment", check_experiment)):
        t = time.perf_counter()
        add(fn(s, ctx))
        log(f"  {s.name}: {name} {time.perf_counter() - t:.2f} s")
    order = {rid: i for i, rid in enumerate(CLAIM_ROWS)}
    rows.sort(key=lambda r: order[r["claim"]])
    log(f"  {s.name}: {time.perf_counter() - t0:.2f} s in all")
    return rows


def _wrap(x: float) -> float:
    return (x + math.pi) % TWO_PI - math.pi


def check_table1(s: Setup, ctx: dict) -> dict:
    m = s.model()
    p1 = preferred_p1(m, wide=True)
    ctx["p1"] = p1
    if p1 is None:
        return row(s, "table1_p1", "no period-1 point found", "not reproducible")
    mult = [complex(v) for v in p1.multipliers]
    data = {"z": [float(x) for x in p1.z], "moduli": [float(x) for x in p1.moduli],
            "multipliers": [[v.real, v.imag] for v in mult], "climb": p1.climb_per_leap,
            "stable": bool(p1.stable)}
    txt = (f"{'stable' if p1.stable else 'unstable'} P1 at theta={p1.z[0]:.4f}, "
           f"theta'={p1.z[1]:.4f}, |lambda|={p1.max_modulus:.4f}, climb {p1.climb_per_leap:.4f}")
    ok = p1.stable and p1.climb_per_leap > 0
    ctx["p1_adm"] = adm = gait_admissibility(m, p1)
    verdict, txt = judge("agree" if ok else "differ", txt, [adm], data)
    return row(s, "table1_p1", txt, verdict, p1.max_modulus, data)


def check_regions(s: Setup, ctx: dict) -> dict:
    grid = np.empty((len(REGION_A), len(REGION_OMEGA)), dtype=object)
    bad = np.zeros(grid.shape, dtype=bool)  # the cell's gait is inadmissible
    why: set[str] = set()
    p1t = ctx.get("p1")
    prev_col: list[Any] = [None] * len(REGION_A)
    for j, w in enumerate(REGION_OMEGA):
        prev = None
        for i, a in enumerate(REGION_A):
            warm = [x.z for x in (prev, prev_col[i], p1t) if x is not None]
            m = s.model(A=a, omega=w)
            cell = cell_regime(m, warm)
            reg, p1 = cell.regime, cell.p1
            gait = p1 if reg == "stable_p1" else cell.p2
            if gait is not None and not gait.climb_per_leap > 0:
                reg = "descending"  # the paper's regions are of climbing gaits
            if reg in ("stable_p1", "p2"):
                adm = gait_admissibility(m, gait)
                bad[i, j] = not adm.admissible
                why.update(adm.why)
            grid[i, j] = reg
            prev = p1
            prev_col[i] = p1
    counts = {k: int(np.sum(grid == k)) for k in (*CELL_REGIMES, "descending")}
    ii, jj = np.indices(grid.shape)
    rank = ii / (grid.shape[0] - 1) + jj / (grid.shape[1] - 1)

    def mean_rank(k):
        sel = grid == k
        return float(np.mean(rank[sel])) if np.any(sel) else math.nan

    ranks = {k: mean_rank(k) for k in ("no_fp", "stable_p1", "p2")}
    data = {"A": list(REGION_A), "omega": list(REGION_OMEGA), "grid": grid.tolist(),
            "counts": counts, "mean_rank": ranks, "inadmissible": bad.tolist(),
            "inadmissible_cells": int(bad.sum()), "admissible": not bad.any(),
            "inadmissible_why": sorted(why), "friction_demand": math.nan,
            "max_lambda_n": math.nan}
    txt = (f"{counts['no_fp']} no-fp / {counts['stable_p1']} stable P1 / {counts['p2']} P2 / "
           f"{counts['unstable']} unstable-no-P2 / {counts['descending']} descending of "
           f"{grid.size} cells")
    present = all(counts[k] > 0 for k in ("no_fp", "stable_p1", "p2"))
    ordered = present and ranks["no_fp"] < ranks["stable_p1"] < ranks["p2"]
    if ordered:
        verdict = "agree"
        if bad.any():
            txt += f" ({int(bad.sum())} with an inadmissible gait)"
            good = np.where(bad, "inadmissible", grid)
            if not _ordered(good, rank):
                verdict = INADMISSIBLE
                txt += "; without them the regions are " + ("out of order" if all(
                    np.any(good == k) for k in ("no_fp", "stable_p1", "p2")) else "missing")
    elif counts["stable_p1"] > 0:
        verdict = "differ"
        txt += "; regions " + ("out of order" if present else "missing")
    else:
        verdict = "not reproducible"
    ctx["regions"] = grid
    return row(s, "fig3_regions", txt, verdict, float(counts["stable_p1"]), data)


def _ordered(grid: np.ndarray, rank: np.ndarray) -> bool:
    """The no-fp, stable-P1 and P2 cells are all present and in that order along the diagonal."""
    sel = {k: grid == k for k in ("no_fp", "stable_p1", "p2")}
    if not all(np.any(v) for v in sel.values()):
        return False
    r = [float(np.mean(rank[v])) for v in sel.values()]
    return r[0] < r[1] < r[2]


def _pd_along(s: Setup, ctx: dict, make: Callable[[float], Model], values: Sequence[float],
              stop: float, tol: float, target: float, key: str, unit: str) -> dict:
    """First loss of stability of a stable P1 along one control, from the first scanned value
    where it is stable; verdict against ``target`` (agree within 20 %)."""
    p1t = ctx.get("p1")
    start, fp = None, None
    prev = None
    for v in values:
        fp = preferred_p1(make(v), [x.z for x in (prev, p1t) if x is not None], wide=p1t is None)
        if fp is not None and fp.stable and fp.climb_per_leap > 0:
            start = v
            break
        prev = fp
    if start is None:
        ctx[key] = None
        return row(s, key, f"no stable climbing period-1 gait at the scanned {unit} values",
                   "not reproducible")
    c = follow(make, start, stop, fp.z, 40, tol)
    b = first_loss(c)
    ctx[key] = {"start": start, "boundary": b, "p1": fp}
    if b is None:
        return row(s, key, f"stable P1 from {start:g} to {stop:g} {unit}: no loss of stability",
                   "differ", math.nan, {"start": start})
    v = float(b.value)
    data = {"start": start, "value": v, "kind": b.kind, "direction": b.direction,
            "multipliers": plain(b.multipliers), "leap_status": b.leap_status}
    if b.kind == "period_doubling" and b.direction == "loses_stability":
        rel = v / target - 1.0
        txt = f"period doubling at {v:.4g} {unit} ({rel:+.0%} vs paper)"
        gait = gait_before(c, v)
        adm = [gait_admissibility(make(gait[0]), gait[1])] if gait is not None else []
        verdict, txt = judge("agree" if abs(rel) <= 0.2 else "differ", txt, adm, data)
        return row(s, key, txt, verdict, v, data)
    what = "branch ends" if b.direction == "ends" else f"{b.kind}"
    return row(s, key, f"P1 (stable from {start:g}) loses stability by {what} at {v:.4g} {unit}",
               "differ", v, data)


def check_pd_omega(s: Setup, ctx: dict) -> dict:
    return _pd_along(s, ctx, lambda w: s.model(omega=w), OMEGA_SCAN, 200.0, 0.01, 25.0,
                     "pd_omega", "rad/s")


def check_pd_A(s: Setup, ctx: dict) -> dict:
    a_max = 3.0 / float(s.A_scale)
    return _pd_along(s, ctx, lambda a: s.model(A=a, omega=OMEGA_TABLE_I),
                     (0.8, 0.6, 0.4, 0.3, 0.2), a_max, 1e-4, 0.8, "pd_A", "rad")


def check_fig6(s: Setup, ctx: dict) -> list[dict]:
    out = []
    for rid, w, want in (("qp_55", 55.0, "quasi_periodic"), ("p10_60", 60.0, 10)):
        cl = classify_point(s.model(omega=w))
        txt = regime_text(cl)
        per = period_of(cl)
        if per is None:
            verdict = "not reproducible"
        elif want == "quasi_periodic":
            verdict = "agree" if cl.regime == "quasi_periodic" and climbs(cl) else "differ"
        else:
            verdict = "agree" if per == want and climbs(cl) else "differ"
        data = {"regime": cl.regime, "period": int(cl.period), "lyapunov": cl.lyapunov,
                "climb": cl.climb_per_leap}
        if math.isfinite(cl.lyapunov):
            txt += f" (Lyapunov {fmt(cl.lyapunov)} per leap)"
        if per is not None:
            verdict, txt = judge(verdict, txt, [gait_admissibility(s.model(omega=w), cl)], data)
        out.append(row(s, rid, txt, verdict, float(per) if per is not None else math.nan, data))
    return out


def check_climb_jump(s: Setup, ctx: dict) -> dict:
    pd = ctx.get("pd_omega")
    if not pd or pd["boundary"] is None or pd["boundary"].kind != "period_doubling":
        return row(s, "climb_jump", "no period doubling along omega to test", "not reproducible")
    w0 = float(pd["boundary"].value)
    res = {}
    adms = []
    for tag, f in (("below", 0.99), ("above", 1.01), ("above5", 1.05)):
        cl = classify_point(s.model(omega=w0 * f))
        res[tag] = (cl.climb_per_leap, period_of(cl), cl)
        if tag != "above5":
            adms.append(gait_admissibility(s.model(omega=w0 * f), cl))
    c_lo, c_hi = res["below"][0], res["above"][0]
    jump = (c_hi - c_lo) / abs(c_lo) if math.isfinite(c_lo) and c_lo != 0 else math.nan
    split = math.nan
    cl5 = res["above5"][2]
    if cl5.attractor is not None and cl5.attractor.period == 2:
        _st, cl_leaps, _s, n_ok = iterate_map(s.model(omega=w0 * 1.05), cl5.attractor.z, 2)
        if n_ok == 2:
            split = float(abs(cl_leaps[0] - cl_leaps[1]) / np.mean(np.abs(cl_leaps)))
    data = {"omega_pd": w0, "climb_below": c_lo, "climb_above": c_hi, "relative_jump": jump,
            "p2_leap_split_at_1.05": split}
    if not math.isfinite(jump):
        txt = (f"mean climb {fmt(c_lo, 4)} at 0.99 omega_pd; no gait past the doubling "
               f"({regime_text(res['above'][2])} at 1.01 omega_pd)")
        return row(s, "climb_jump", txt, "not reproducible", jump, data)
    txt = (f"mean climb {fmt(c_lo, 4)} at 0.99 omega_pd, {fmt(c_hi, 4)} at 1.01 omega_pd "
           f"({jump:+.2%}{': continuous' if abs(jump) <= 0.02 else ''})")
    if math.isfinite(split):
        txt += f"; the two P2 leaps climb {100 * split:.0f} % apart at 1.05 omega_pd"
    verdict, txt = judge("agree" if abs(jump) > 0.02 else "differ", txt, adms, data)
    return row(s, "climb_jump", txt, verdict, jump, data)


def check_eq3(s: Setup, ctx: dict) -> dict:
    p1 = ctx.get("p1")
    if s.reading.release != "paper":
        return row(s, "eq3", "this setup is the eq. (2) release itself", "not reproducible")
    if p1 is None:
        return row(s, "eq3", "no period-1 point to compare", "not reproducible")
    m = s.model()
    force = release_force(m, p1.z)
    lam, lt = force.lambda_n, force.lambda_t
    pr = m.stance_profile(p1.z)
    lam_min = float(np.min(pr.lambda_n)) if pr.lambda_n.size else math.nan
    mc = Model(m.params, m.reading.replace(release="contact"), m.options)
    r = mc.leap(float(p1.z[0]), float(p1.z[1]), 0.0)
    dtau = _wrap(r.tau) if r.ok else math.nan
    fc = fixed_point(mc, (r.theta, r.theta_dot, r.tau)) if r.ok else None
    if fc is None or not fc.ok:
        fcs = find_fixed_points(mc, 1)
        fc = fcs[0] if fcs else None
    data = {"lambda_n_2pi": lam, "lambda_t_2pi": lt, "lambda_n_min": lam_min,
            "release_delay": dtau, "paper_stable": bool(p1.stable)}
    txt = (f"lambda_n(2pi) = {lam:.3f} (stance min {lam_min:.3f}); lambda_n = 0 is "
           f"{dtau:+.3f} rad later")
    if fc is None:
        txt += "; no period-1 point with release at lambda_n = 0"
        return row(s, "eq3", txt, "differ", lam, data)
    dz = diff(fc.z[:2], p1.z[:2])
    data.update({"contact_z": [float(x) for x in fc.z], "contact_stable": bool(fc.stable),
                 "contact_moduli": [float(x) for x in fc.moduli],
                 "contact_climb": fc.climb_per_leap, "shift": [float(x) for x in dz]})
    txt += (f"; contact P1 ({fc.z[0]:.3f}, {fc.z[1]:.3f}, tau={fc.z[2]:.3f}) "
            f"{'stable' if fc.stable else 'unstable'} |lambda|={fc.max_modulus:.3f}, "
            f"climb {fc.climb_per_leap:.3f} vs {p1.climb_per_leap:.3f}")
    near = (abs(lam) <= 0.1 * abs(lam_min) and fc.stable == p1.stable
            and float(np.max(np.abs(dz))) < 0.05)
    verdict, txt = judge("agree" if near else "differ", txt,
                         [ctx.get("p1_adm") or gait_admissibility(m, p1)], data)
    return row(s, "eq3", txt, verdict, lam, data)


def check_experiment(s: Setup, ctx: dict) -> list[dict]:
    out = []
    for rid, w, want in (("exp_15_3", 15.3, 1), ("exp_19", 19.0, 2)):
        cl = classify_point(s.model(omega=w))
        per = period_of(cl)
        verdict = ("not reproducible" if per is None
                   else "agree" if per == want and climbs(cl) else "differ")
        data = {"regime": cl.regime, "period": int(cl.period), "climb": cl.climb_per_leap}
        verdict, txt = judge(verdict, regime_text(cl),
                             [gait_admissibility(s.model(omega=w), cl)], data)
        out.append(row(s, rid, txt, verdict, float(per) if per is not None else math.nan, data))
    return out


__all__ = ["REGION_A", "REGION_OMEGA", "OMEGA_SCAN", "check_setup", "check_table1",
           "check_regions", "check_pd_omega", "check_pd_A", "check_fig6",
           "check_climb_jump", "check_eq3", "check_experiment"]
