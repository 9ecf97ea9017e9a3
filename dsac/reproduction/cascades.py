"""The period-doubling cascades: the paper's l_s cascade (Figs. 8-9) and the first l_s doubling,
checked once per way of varying l_s, and the cascade along A whose spacing gives the Feigenbaum
ratio (the paper's l_s sample values imply one; ours comes from the A cascade).
"""

from __future__ import annotations

import math

from ..analysis import classify, follow, preferred_p1
from .claims import (
    LS_PD_WINDOW,
    PAPER_LS_CASCADE,
    classify_point,
    climbs,
    gait_admissibility,
    judge,
    period_of,
    regime_text,
    row,
)
from .setups import OMEGA_TABLE_I, TABLE_I, Setup, first_loss, gait_before


def check_ls(s: Setup, ctx: dict) -> list[dict]:
    """``ls_cascade[mode]`` and ``ls_pd[mode]`` for each of the setup's l_s modes
    (:attr:`Setup.ls_modes`: both of :data:`LS_MODES` unless the setup names one)."""
    out = []
    p1t = ctx.get("p1")
    for mode in s.ls_modes:
        periods, texts, hit, adms = [], [], [], []
        warm = None
        for ls, want in PAPER_LS_CASCADE:
            m = s.model(l_s=ls, ls_mode=mode)
            cl = classify_point(m, warm)
            warm = cl if cl.regime not in ("failed",) else None
            periods.append(period_of(cl))
            hit.append(period_of(cl) == want and climbs(cl))
            adms.append(gait_admissibility(m, cl) if hit[-1] else None)
            texts.append(f"{ls:g}: {regime_text(cl)}")
        hits = sum(hit)
        # a sample matches only with an admissible gait (the score's ``partial``)
        good = sum(1 for a in adms if a is not None and a["admissible"])
        data = {"periods": periods, "l_s": [c[0] for c in PAPER_LS_CASCADE],
                "matches": hits, "admissible_matches": good}
        txt = "; ".join(texts) + f" ({hits}/5 match" + (
            f", {good} with an admissible gait)" if good < hits else ")")
        if all(p is None for p in periods):
            verdict = "not reproducible"
        else:
            verdict = "agree" if hits == len(PAPER_LS_CASCADE) else "differ"
        verdict, txt = judge(verdict, txt, [a for a in adms if a is not None], data)
        out.append(row(s, f"ls_cascade[{mode}]", txt, verdict, float(good), data))
        # first doubling as l_s decreases from 1.0 (the paper's direction), and increasing
        make = (lambda mode_: (lambda v: s.model(l_s=v, ls_mode=mode_)))(mode)
        p1 = preferred_p1(make(1.0), [p1t.z] if p1t is not None else [], wide=True)
        if p1 is None:
            out.append(row(s, f"ls_pd[{mode}]", "no period-1 point at l_s = 1", "not reproducible"))
            continue
        down = follow(make, 1.0, 0.6, p1.z, 40, 1e-4)
        up = follow(make, 1.0, 1.3, p1.z, 30, 1e-4)
        bd = [(b["kind"], round(b["value"], 4), b["direction"]) for b in down.boundaries]
        bu = [(b["kind"], round(b["value"], 4), b["direction"]) for b in up.boundaries]
        data = {"p1_at_1_stable": bool(p1.stable), "decreasing": bd, "increasing": bu}
        first = down.boundaries[0] if down.boundaries else None
        txt = (f"P1 at l_s=1 {'stable' if p1.stable else 'unstable'}"
               f"{'' if p1.climb_per_leap > 0 else ' (descending)'}; as l_s decreases: "
               f"{_boundaries_text(bd)}; as l_s increases: {_boundaries_text(bu)}")
        ok = (p1.stable and p1.climb_per_leap > 0 and first is not None
              and first["kind"] == "period_doubling" and first["direction"] == "loses_stability"
              and LS_PD_WINDOW[0] <= first["value"] <= LS_PD_WINDOW[1])
        val = float(first["value"]) if first is not None else math.nan
        gait = gait_before(down, val) if ok else None
        adm = [gait_admissibility(make(gait[0]), gait[1])] if gait is not None else []
        verdict, txt = judge("agree" if ok else "differ", txt, adm, data)
        out.append(row(s, f"ls_pd[{mode}]", txt, verdict, val, data))
    return out


_DIRECTION_WORD = {"loses_stability": "loses", "gains_stability": "gains"}


def _boundaries_text(bl: list[tuple[str, float, str]]) -> str:
    """``period doubling at 0.81 (loses), ...`` or ``none``."""
    return ", ".join(f"{k.replace('_', ' ')} at {v:g} ({_DIRECTION_WORD.get(d, 'ends')})"
                     for k, v, d in bl) or "none"


def cascade_along_A(s: Setup, omega: float = OMEGA_TABLE_I, n_max: int = 4,
                    blocked_depth: float = math.inf, a_stop: float = 2.0,
                    guess=None, a_start: float = TABLE_I.A) -> list[float]:
    """Period-doubling points A_1 < A_2 < ... of the P1 -> P2 -> P4 ... cascade along A at
    ``omega`` (paper units), by continuation of each orbit and bisection (tolerance shrinking
    with the spacing); ``blocked_depth`` lifted by default (docs/MODEL.md §7: with 0.1 the P2
    orbit digs into the wall before it doubles again). Stops when an orbit is lost."""

    def make(a):
        return s.model(A=a, omega=omega, blocked_depth=blocked_depth)

    p1 = preferred_p1(make(a_start), [guess] if guess is not None else [], wide=guess is None)
    if p1 is None or not p1.stable:
        return []
    pts: list[float] = []
    start, z, k, tol = a_start, p1.z, 1, 1e-4
    stop = a_stop
    while len(pts) < n_max:
        c = follow(make, start, stop, z, 30 if k == 1 else 25, tol, period=k)
        b = first_loss(c)
        if b is None or b["kind"] != "period_doubling" or b["direction"] != "loses_stability":
            break
        pts.append(float(b["value"]))
        gap = pts[-1] - pts[-2] if len(pts) > 1 else 0.2
        a_next = pts[-1] + 0.1 * gap
        cl = classify(make(a_next), n_transient=400, n_keep=200)
        if cl.attractor is None or cl.attractor.period != 2 * k:
            break
        # small steps: the next doubling is expected within ~gap / 4.7 (Feigenbaum)
        start, z, k, tol = a_next, cl.attractor.z, 2 * k, max(gap * 1e-4, 1e-8)
        stop = min(a_stop, pts[-1] + (1.5 if len(pts) > 1 else 2.0) * gap)
    return pts


def check_feigenbaum(s: Setup, ctx: dict) -> dict:
    pd = ctx.get("pd_A")
    if not pd or pd["boundary"] is None or pd["boundary"]["kind"] != "period_doubling":
        return row(s, "feigenbaum", "no period doubling along A to start a cascade",
                   "not reproducible")
    pts = cascade_along_A(s, guess=pd["p1"].z, a_start=pd["start"],
                          a_stop=min(2.0, 3.0 / float(s.A_scale)))
    deltas = [(pts[i + 1] - pts[i]) / (pts[i + 2] - pts[i + 1]) for i in range(len(pts) - 2)]
    data = {"A_pd": pts, "deltas": deltas, "blocked_depth": "inf"}
    txt = ("no cascade along l_s; along A at omega=25 (blocked_depth lifted): "
           + ("doublings at A = " + ", ".join(f"{a:.5f}" for a in pts) if pts
              else "no doubling found")
           + ("; delta = " + ", ".join(f"{d:.2f}" for d in deltas) if deltas else ""))
    if not deltas:
        return row(s, "feigenbaum", txt, "not reproducible", math.nan, data)
    return row(s, "feigenbaum", txt, "differ", deltas[-1], data)


__all__ = ["check_ls", "cascade_along_A", "check_feigenbaum"]
