"""Sweep speed and memory: cells/s on 1 and 2 cores, cost growth, and `make paper` per rule.

Run: ``.venv/bin/python benchmarks/sweep.py [--cells 10000] [--paper]``.

* classification sweep of an A-omega grid (the Fig. 3 analysis: P1/P2 Newton + forward
  iteration per cell): cells/s with 1 worker process and with 2 (two shards side by side), the
  speed-up, and each worker's peak memory;
* cost growth: time against grid size (1k, 4k, 16k cells, 1 worker) and against orbit length
  (maps per cell), with the time per unit, which stays flat when the cost is linear;
* with ``--paper``: the per-rule wall and CPU time and peak memory of the last `make paper`
  (Snakemake's ``benchmark:`` files under results/benchmarks/) and their totals;
* with ``--paths``: the same classification sweep computed, side by side in one run, with the
  exact Jacobians, with forward differences (this code: Newton and Lyapunov in numba both), and
  by the code before (``--baseline REV``, default baseline.BEFORE_NEWTON: Newton and forward
  differences in Python), 2 workers each; ``--only-paths`` skips the rest.

Every worker is a fresh process (as a Snakemake job is) that computes its shard with
``dsac.study.run_shard``; numba's on-disk cache is warm after the first.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

WORKER = r"""
import json, os, resource, sys, time
from dsac.study import check_config, resolve_sweep, run_shard
legacy = os.environ.get("DSAC_BENCH_LEGACY_JACOBIAN")
if legacy:  # the code before: its Newton's default (central) becomes this one
    import dsac.analysis.fixed_points as F
    F.fixed_point.__kwdefaults__["jacobian"] = legacy
cfg, shard, n_shards = json.loads(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
check_config(cfg, sys.argv[4])
sweep = resolve_sweep(cfg, "bench")
t0, c0 = time.perf_counter(), time.process_time()
ds = run_shard(sweep, shard, n_shards)
dt, cpu = time.perf_counter() - t0, time.process_time() - c0
cells = 1
for d in sweep["grid"]:
    cells *= ds.sizes[d]
print(json.dumps({"seconds": dt, "cpu": cpu, "cells": cells,
                  "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def config(n_a: int, n_w: int, analysis: dict) -> dict:
    return {
        "model": {"params": {"A": 0.8, "gamma": 0.03486, "l_s": 0.8}},
        "sweeps": {"bench": {
            "grid": {"A": {"start": 0.1, "stop": 1.25, "num": n_a},
                     "omega": {"start": 5.0, "stop": 80.0, "num": n_w}},
            "analysis": analysis,
            "shards": 1,
        }},
    }


def run_workers(cfg: dict, n_workers: int, n_shards: int | None = None, env: dict | None = None,
                root: Path = ROOT) -> tuple[float, list[dict]]:
    """Wall time of computing n_shards shards (default n_workers) with n_workers processes at a
    time, each shard a fresh process taking the next shard when one finishes (as Snakemake's
    scheduler does with --cores n_workers), and each shard's report. ``env`` / ``root``: the
    environment and source tree of the workers (default this one's)."""
    from concurrent.futures import ThreadPoolExecutor

    n_shards = n_shards or n_workers
    schema = str(root / "workflow" / "schemas" / "config.schema.yaml")
    env = env if env is not None else {**os.environ, "PYTHONPATH": str(ROOT)}

    def one(i: int) -> dict:
        p = subprocess.run([sys.executable, "-c", WORKER, json.dumps(cfg), str(i), str(n_shards),
                            schema], capture_output=True, text=True, env=env,
                           cwd=tempfile.gettempdir())
        if p.returncode != 0:
            raise SystemExit(f"worker failed ({p.returncode}): {p.stderr[-500:]}")
        return json.loads(p.stdout.strip().splitlines()[-1])

    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=n_workers) as pool:
        reports = list(pool.map(one, range(n_shards)))
    return time.perf_counter() - t0, reports


CLASSIFY = {"classify": {"n_transient": 200, "n_keep": 100}}

SPIN = r"""
import sys, time
from dsac import Model
m = Model()
m.iterate(-0.387448, 0.371349, n=10)
t0 = time.perf_counter()
m.iterate(-0.387448, 0.371349, n=int(sys.argv[1]))
print(time.perf_counter() - t0)
"""


def machine_ceiling(n_leaps: int = 300_000) -> tuple[float, float]:
    """What this machine gives two processes at once: the same numba work (an orbit of
    ``n_leaps`` leaps, no I/O) timed alone and as two concurrent processes. Returns (slowdown of
    each of the two, ceiling of the 2-core speed-up = 2 / slowdown)."""
    def start() -> subprocess.Popen:
        return subprocess.Popen([sys.executable, "-c", SPIN, str(n_leaps)], stdout=subprocess.PIPE,
                                text=True)

    p = start()
    alone = float(p.communicate()[0])
    ps = [start(), start()]
    both = max(float(q.communicate()[0]) for q in ps)
    return both / alone, 2.0 * alone / both


def bench_cores(n_cells: int, n_shards: int = 16, abba: bool = True) -> None:
    side = int(round(math.sqrt(n_cells)))
    cfg = config(side, side, CLASSIFY)
    run_workers(config(4, 4, CLASSIFY), 1)  # warm the numba cache
    print(f"# classification sweep, {side} x {side} = {side * side} cells (A 0.1-1.25, "
          f"omega 5-80 rad/s), {n_shards} shards (contiguous blocks of A: the cost per cell")
    print("# varies ~10x along A, many shards even it out; scheduled as in Snakemake)")
    print("# wall: from the first worker's start to the last one's exit (imports included)")
    print(f"{'workers':>7s} {'wall s':>8s} {'cells/s':>9s} {'speed-up':>9s} {'ms/cell':>8s} "
          f"{'peak MiB/worker':>16s}")
    slow0, ceil0 = machine_ceiling()
    walls: dict[int, list[float]] = {1: [], 2: []}
    # 1, 2, 2, 1 workers (ABBA): a drift of the VM's speed during the runs cancels in the ratio
    for n in (1, 2, 2, 1) if abba else (1, 2):
        wall, reps = run_workers(cfg, n, n_shards)
        walls[n].append(wall)
        rate = side * side / wall
        peak = max(r["peak_mib"] for r in reps)
        per = 1e3 * sum(r["seconds"] for r in reps) / (side * side)
        print(f"{n:7d} {wall:8.2f} {rate:9.0f} {walls[1][0] / wall:9.2f} {per:8.2f} {peak:16.0f}")
    speedup = sum(walls[1]) / sum(walls[2])
    if abba:
        print(f"# speed-up from the ABBA runs: {speedup:.2f}x")
    slow1, ceil1 = machine_ceiling()
    print(f"# the machine itself, same numba work alone vs two processes at once (before / after"
          f" the sweep): each of two runs {slow0:.2f}x / {slow1:.2f}x slower, so a 2-core"
          f" speed-up can reach {ceil0:.2f}x / {ceil1:.2f}x; the sweep got {speedup:.2f}x ="
          f" {100 * speedup / (0.5 * (ceil0 + ceil1)):.0f}% of that")


def bench_growth() -> None:
    print("# cost growth with grid size (1 worker, classification)")
    print(f"{'cells':>7s} {'compute s':>10s} {'ms/cell':>8s} {'peak MiB':>9s}")
    for side in (32, 64, 128):
        _wall, (r,) = run_workers(config(side, side, CLASSIFY), 1)
        print(f"{r['cells']:7d} {r['seconds']:10.2f} {1e3 * r['seconds'] / r['cells']:8.3f} "
              f"{r['peak_mib']:9.0f}")
    print("# cost growth with orbit length (1 worker, 16 x 16 cells, orbit analysis)")
    print(f"{'maps':>7s} {'compute s':>10s} {'us/map':>8s} {'peak MiB':>9s}")
    for n_maps in (500, 2000, 8000):
        cfg = config(16, 16, {"orbit": {"n_maps": n_maps, "n_transient": 0}})
        _wall, (r,) = run_workers(cfg, 1)
        print(f"{n_maps:7d} {r['seconds']:10.2f} {1e6 * r['seconds'] / (r['cells'] * n_maps):8.2f} "
              f"{r['peak_mib']:9.0f}")


def bench_paths(n_cells: int, n_shards: int = 16, rev: str | None = None) -> None:
    """The classification sweep by each Jacobian path, 2 workers each, in one run."""
    from baseline import baseline_env, baseline_tree, default_rev

    side = int(round(math.sqrt(n_cells)))
    here = {**os.environ, "PYTHONPATH": str(ROOT)}
    rev = rev or default_rev()
    legacy = {**baseline_env(rev), "DSAC_BENCH_LEGACY_JACOBIAN": "forward"}

    def cfg(n: int, jac: str | None) -> dict:
        c = config(n, n, CLASSIFY)
        if jac is not None:
            c["model"]["jacobian"] = jac
        return c

    paths = [("exact", "exact", here, ROOT), ("forward", "forward", here, ROOT),
             (f"before ({rev[:8]}), forward", None, legacy, baseline_tree(rev))]
    print(f"# classification sweep by Jacobian path: {side} x {side} = {side * side} cells, "
          f"{n_shards} shards, 2 workers; runs in the order A B C C B A (the VM's speed "
          "drifts: each path's two runs are summed); the machine may be shared")
    for _name, jac, env, root in paths:
        run_workers(cfg(4, jac), 1, env=env, root=root)  # warm (or fill) its numba cache
    walls = {name: 0.0 for name, *_ in paths}
    cpus = {name: 0.0 for name, *_ in paths}
    for name, jac, env, root in [*paths, *paths[::-1]]:
        wall, reps = run_workers(cfg(side, jac), 2, n_shards, env=env, root=root)
        walls[name] += wall
        cpus[name] += sum(r.get("cpu", r["seconds"]) for r in reps)
        print(f"#   {name}: {wall:.2f} s")
    print(f"{'path':28s} {'wall s':>8s} {'cells/s':>9s} {'CPU ms/cell':>12s} "
          f"{'wall vs exact':>14s} {'CPU vs exact':>13s}")
    w0, c0 = walls[paths[0][0]], cpus[paths[0][0]]
    for name, *_ in paths:
        w, c = walls[name] / 2, cpus[name] / 2
        print(f"{name:28s} {w:8.2f} {side * side / w:9.0f} {1e3 * c / (side * side):12.3f} "
              f"{2 * w / w0:13.2f}x {2 * c / c0:12.2f}x")
    print("# wall: first worker start to last exit (start-up included), mean of the two runs; "
          "CPU: the workers' process time inside run_shard (no start-up)")


def paper_table() -> None:
    bdir = ROOT / "results" / "benchmarks"
    files = sorted(bdir.rglob("*.tsv"))
    if not files:
        print("# no results/benchmarks/*.tsv: run `make paper` first")
        return
    by_rule: dict[str, list[dict]] = {}
    for f in files:
        rel = f.relative_to(bdir)
        rule = rel.parts[0] if len(rel.parts) > 1 else rel.stem
        with f.open() as fh:
            row = next(csv.DictReader(fh, delimiter="\t"))
        by_rule.setdefault(rule, []).append(row)
    print("# make paper: Snakemake benchmark files (per rule: jobs, summed wall s, summed CPU s, "
          "largest peak RSS)")
    print(f"{'rule':16s} {'jobs':>5s} {'wall s':>8s} {'cpu s':>8s} {'peak MiB':>9s}")
    tw = tc = 0.0
    for rule, rows in sorted(by_rule.items()):
        w = sum(float(r["s"]) for r in rows)
        c = sum(float(r["cpu_time"]) for r in rows)
        m = max(float(r["max_rss"]) for r in rows)
        tw += w
        tc += c
        print(f"{rule:16s} {len(rows):5d} {w:8.1f} {c:8.1f} {m:9.0f}")
    print(f"{'all jobs':16s} {sum(len(v) for v in by_rule.values()):5d} {tw:8.1f} {tc:8.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=10000)
    ap.add_argument("--shards", type=int, default=16)
    ap.add_argument("--no-growth", action="store_true")
    ap.add_argument("--no-abba", action="store_true", help="1 then 2 workers only (half the time)")
    ap.add_argument("--paper", action="store_true", help="also summarise results/benchmarks")
    ap.add_argument("--paths", action="store_true",
                    help="also the sweep by Jacobian path: exact, forward, the code before")
    ap.add_argument("--only-paths", action="store_true", help="only that comparison")
    ap.add_argument("--baseline", default=None, help="git revision of the code before")
    a = ap.parse_args()
    if a.paths or a.only_paths:
        bench_paths(a.cells, a.shards, a.baseline)
    if a.only_paths:
        return
    bench_cores(a.cells, a.shards, abba=not a.no_abba)
    if not a.no_growth:
        bench_growth()
    if a.paper:
        paper_table()


if __name__ == "__main__":
    main()
