"""Bifurcation curves, side by side in one run: the period-doubling curve of the Table I gait in
the A-omega plane by pseudo-arclength continuation (``dsac.analysis.dsac_curves.continue_curve``,
~200 points) against the per-row boundary search it replaces (``dsac.analysis.continuation``
along A at each omega of the curve's own points, bisected to the same tolerance in A).

Run: ``.venv/bin/python benchmarks/bench_curves.py [--step 0.004] [--rounds 3]``.
Rows: seconds per curve and per point (process time, best of ``--rounds``, after a warm-up);
the largest difference in A between a row's boundary and the curve's point at that omega; the
codimension-2 points on the curve; peak memory (ru_maxrss). Numbers, not assertions.
"""

from __future__ import annotations

import argparse
import json
import resource
import time

PLANE = {"omega": (20.0, 200.0)}  # rad/s; A: the parameter table's range
START = {"A": 0.8, "omega": 65.0}
ROW_A = (0.6, 1.8, 24)  # the rows' A range (rad) and continuation steps: 0.05 rad apart
TOL_A = 1e-9  # rad: the rows' bisection tolerance; the curve's corrector reaches ~1e-9 in A
STEP = 0.004  # the curve's first arclength step (scaled): ~200 points


def _curve(Model, step: float):
    from dsac.analysis.dsac_curves import continue_curve

    return continue_curve(Model(), "pd", 1, ("A", "omega"), START, bounds=PLANE,
                          direction="both", max_points=1000, step=step, tol=1e-9)


def _rows(Model, omegas, gait) -> list[float]:
    """The PD boundary in A at each omega by the per-row search (NaN where none)."""
    from dsac.analysis import continuation

    out = []
    m = Model()
    for w in omegas:
        c = continuation(m.replace(omega=float(w)), "A", ROW_A[0], ROW_A[1], ROW_A[2],
                         guess=gait, tol=TOL_A)
        pds = [b.value for b in c.boundaries if b.kind == "period_doubling"]
        out.append(min(pds, key=lambda a: abs(a - 0.8)) if pds else float("nan"))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=STEP, help="first arclength step (scaled)")
    ap.add_argument("--rounds", type=int, default=3, help="timed rounds (best kept)")
    a = ap.parse_args()

    import numpy as np

    from dsac import Model
    from dsac.analysis import TABLE_I_GAIT

    _curve(Model, 0.05)  # JIT / cache load
    _rows(Model, [65.0], TABLE_I_GAIT)
    best_c = best_r = float("inf")
    for _ in range(a.rounds):
        t0 = time.process_time()
        c = _curve(Model, a.step)
        best_c = min(best_c, time.process_time() - t0)
        omegas = c.values[:, 1]
        t0 = time.process_time()
        rows = _rows(Model, omegas, TABLE_I_GAIT)
        best_r = min(best_r, time.process_time() - t0)
    n = len(c)
    diff = np.abs(np.array(rows) - c.values[:, 0])
    found = np.isfinite(diff)
    out = {
        "points": n, "status_first": c.status_first, "status": c.status,
        "first": c.values[0].tolist(), "last": c.values[-1].tolist(),
        "curve_s": best_c, "curve_ms_per_point": 1e3 * best_c / n,
        "rows_s": best_r, "rows_ms_per_point": 1e3 * best_r / n, "ratio": best_r / best_c,
        "rows_found": int(found.sum()), "max_abs_diff_A": float(diff[found].max()),
        "special": [(sp.kind, sp.values.tolist()) for sp in c.special],
        "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
    print(json.dumps(out, indent=1))
    print(f"\n| PD curve, A-omega plane omega {PLANE['omega'][0]:g}-{PLANE['omega'][1]:g} rad/s, "
          f"{n} points | curve {best_c:.3f} s ({1e3 * best_c / n:.2f} ms/point) | per-row "
          f"search at the same omegas, tol {TOL_A:g} in A: {best_r:.3f} s "
          f"({1e3 * best_r / n:.2f} ms/point): {best_r / best_c:.1f}x | max |dA| "
          f"{out['max_abs_diff_A']:.2g} | peak {out['peak_rss_MB']:.0f} MB |")


if __name__ == "__main__":
    main()
