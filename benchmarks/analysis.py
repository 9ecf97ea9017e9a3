"""Analysis speed, side by side in one run: the exact Jacobian path against the forward-difference
path (this code, Newton and Lyapunov in numba) and against the code before it (Newton and
finite differences in Python, forward differences made its default: the paper's method).

Run: ``.venv/bin/python benchmarks/analysis.py [--baseline REV] [--no-baseline]``.
Rows: seconds per classification cell (a 12 x 12 grid of Fig. 3's plane, A 0.1-1.25, omega
5-80 rad/s, the sweep's n_transient 200 / n_keep 100), the fixed point from 0.05 away, the
continuation of the A-omega period-doubling boundary (continuation along A at 4 omegas), and
the wall time of ``dsac fixed-point --json`` in a fresh process with a warm numba cache.
Each column is measured in its own fresh process (``--measure``); process time, best of 3
(the cells) or median (the rest), and the columns are measured in interleaved rounds (A B C,
A B C, ...; ``--rounds``), each row's best round kept. Numbers, not assertions.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

from baseline import ROOT, baseline_env, default_rev, run_python

GUESS = (-0.33, 0.42)  # ~0.05 from the Table I gait (-0.387448, 0.371349)
PD_OMEGAS = (20.0, 25.0, 30.0, 40.0)  # rad/s: the doubling along A at each


def _cells(Model):
    import numpy as np

    m = Model()
    return [m.replace(A=a, omega=w) for a in np.linspace(0.1, 1.25, 12)
            for w in np.linspace(5.0, 80.0, 12)]


def measure(method: str, legacy: bool) -> dict:
    """The rows for one column, in this process."""
    from dsac import Model
    from dsac.analysis import classify, continuation, fixed_point

    if legacy:  # the code before: its Newton's default becomes `method`; classify has no option
        import dsac.analysis.fixed_points as F

        F.fixed_point.__kwdefaults__["jacobian"] = method
        ckw: dict = {}
    else:
        ckw = {"jacobian": method}
    kw = {"jacobian": method}
    out: dict = {"method": method, "legacy": legacy}
    cells = _cells(Model)
    for m in cells[:6]:
        classify(m, n_transient=200, n_keep=100, **ckw)  # JIT / cache load
    best = float("inf")
    regimes = []
    for _ in range(3):
        t0 = time.process_time()
        regimes = [classify(m, n_transient=200, n_keep=100, **ckw).regime for m in cells]
        best = min(best, time.process_time() - t0)
    out["cell_s"] = best / len(cells)
    out["regimes"] = {r: regimes.count(r) for r in sorted(set(regimes))}
    m = Model()
    fp = fixed_point(m, GUESS, **kw)
    ts = []
    for _ in range(200):
        t0 = time.process_time()
        fixed_point(m, GUESS, **kw)
        ts.append(time.process_time() - t0)
    out["fp_s"] = statistics.median(ts)
    out["fp_iterations"] = int(fp.iterations)
    lam = max(fp.multipliers, key=lambda v: v.imag)
    out["multiplier"] = [float(lam.real), float(lam.imag)]
    pd = []
    continuation(m.replace(omega=PD_OMEGAS[0]), "A", 0.8, 1.3, **kw)  # warm
    t0 = time.process_time()
    for w in PD_OMEGAS:
        c = continuation(m.replace(omega=w), "A", 0.8, 1.3, **kw)
        # a Boundary; the code before (legacy) gives each boundary as a dict
        b = [b if legacy else b.to_dict() for b in c.boundaries]
        b = [b for b in b if b["kind"] == "period_doubling"]
        pd.append(float(b[0]["value"]) if b else float("nan"))
    out["pd_s"] = time.process_time() - t0
    out["pd"] = pd
    return out


def cli_seconds(env: dict | None, jacobian: str | None, repeat: int = 5) -> float:
    """Median wall time of `dsac fixed-point --json [--jacobian J]` in a fresh process (cache
    warmed first)."""
    args = ["-m", "dsac", "fixed-point", "--json"] + (["--jacobian", jacobian] if jacobian else [])
    p = run_python(args, env)
    if p.returncode != 0:
        raise SystemExit(f"dsac fixed-point failed: {p.stderr[-400:]}")
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run_python(args, env)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def column(method: str, legacy: bool, env: dict | None) -> dict:
    args = [str(ROOT / "benchmarks" / "analysis.py"), "--measure", method]
    if legacy:
        args.append("--legacy")
    p = run_python(args, env)
    if p.returncode != 0:
        raise SystemExit(f"measuring {method} (legacy={legacy}) failed:\n{p.stderr[-2000:]}")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    out["cli_s"] = cli_seconds(env, None if legacy else method)  # before: its default
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--measure", help=argparse.SUPPRESS)
    ap.add_argument("--legacy", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--baseline", default=None,
                    help="git revision of the code before (default: baseline.BEFORE_NEWTON, "
                         "Newton in Python)")
    ap.add_argument("--no-baseline", action="store_true", help="this code's two paths only")
    ap.add_argument("--rounds", type=int, default=3,
                    help="rounds of all columns, interleaved; the best round per row (3)")
    a = ap.parse_args()
    if a.measure:
        print(json.dumps(measure(a.measure, a.legacy)))
        return
    here = {**os.environ, "PYTHONPATH": str(ROOT)}
    specs = [("exact (this code)", "exact", False, here),
             ("forward (this code)", "forward", False, here)]
    if not a.no_baseline:
        rev = a.baseline or default_rev()
        specs.append((f"before ({rev[:8]}): Newton and forward differences in Python",
                      "forward", True, baseline_env(rev)))
    # rounds A B C, A B C, ...: each row's best round per column (the VM's speed drifts)
    runs = [[column(m, legacy, env) for _n, m, legacy, env in specs] for _ in range(a.rounds)]
    cols = []
    for j, (name, *_rest) in enumerate(specs):
        best = dict(runs[0][j])
        for key in ("cell_s", "fp_s", "pd_s", "cli_s"):
            best[key] = min(r[j][key] for r in runs)
        cols.append((name, best))
    ex = cols[0][1]
    rows = [("classification, ms per cell (144 cells)", "cell_s", 1e3),
            ("fixed point from 0.05 away, us", "fp_s", 1e6),
            (f"PD boundary along A at {len(PD_OMEGAS)} omegas, s", "pd_s", 1.0),
            ("`dsac fixed-point --json`, fresh process, s", "cli_s", 1.0)]
    tags = "ABC"[: len(cols)]
    print("# the machine may be shared: read the ratios within this run")
    print("# columns: " + "; ".join(f"{t} = {n}" for t, (n, _c) in zip(tags, cols, strict=True)))
    print(f"{'':46s}" + "".join(f"{t:>10s}" for t in tags)
          + "".join(f"{t + '/A':>8s}" for t in tags[1:]))
    for label, key, scale in rows:
        vals = [c[key] for _n, c in cols]
        print(f"{label:46s}" + "".join(f"{v * scale:10.3f}" for v in vals)
              + "".join(f"{v / ex[key]:7.2f}x" for v in vals[1:]))
    for (_name, c), t in zip(cols, tags, strict=True):
        print(f"# {t}: regimes {c['regimes']}; fixed point {c['fp_iterations']} iterations, "
              f"multiplier {c['multiplier'][0]:.9f} {c['multiplier'][1]:+.9f}i; "
              f"PD at A = " + ", ".join(f"{v:.6f}" for v in c["pd"])
              + f" (omega = {', '.join(f'{w:g}' for w in PD_OMEGAS)} rad/s)")
    print(f"# target: `dsac fixed-point` <= 0.5 s; got {ex['cli_s']:.2f} s (exact)")


if __name__ == "__main__":
    main()
