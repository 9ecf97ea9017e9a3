"""Analysis speed: fixed points, classification, and the `dsac fixed-point` command.

Run: ``.venv/bin/python benchmarks/analysis.py``. Prints medians of repeated calls (one core)
and the wall time of the CLI in a fresh process with a warm numba cache (issue #3: < 2 s).
"""

from __future__ import annotations

import resource
import statistics
import subprocess
import sys
import time

from dsac import Model
from dsac.analysis import classify, find_fixed_points, fixed_point

Z_STAR = (-0.387448, 0.371349)


def median_ms(fn, repeat: int = 7) -> float:
    fn()  # warm-up (JIT)
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(ts)


def cli_seconds(args: list[str], repeat: int = 3) -> float:
    cmd = [sys.executable, "-m", "dsac", *args]
    subprocess.run(cmd, check=True, capture_output=True)  # warm the cache
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main() -> None:
    m = Model()
    fp = fixed_point(m, Z_STAR)
    rows = [
        ("fixed_point, Table I (P1)", median_ms(lambda: fixed_point(m, Z_STAR)),
         f"{fp.iterations} Newton iterations"),
        ("find_fixed_points, Table I (all guesses)", median_ms(lambda: find_fixed_points(m, 1)), ""),
        ("classify, Table I (stable P1)", median_ms(lambda: classify(m)), classify(m).regime),
        ("classify, A = 1.03 (P2)", median_ms(lambda: classify(m.replace(A=1.03))),
         classify(m.replace(A=1.03)).regime),
        ("classify, A = 1.3, no tip-depth limit (chaos)",
         median_ms(lambda: classify(m.replace(A=1.3, blocked_depth=1e9)), repeat=3),
         classify(m.replace(A=1.3, blocked_depth=1e9)).regime),
    ]
    print(f"{'call':48s} {'median ms':>10s}  note")
    for name, ms, note in rows:
        print(f"{name:48s} {ms:10.2f}  {note}")
    t_cli = cli_seconds(["fixed-point", "--json"])
    print(f"`dsac fixed-point --json`, fresh process, warm cache: {t_cli:.2f} s (target < 2 s)")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak memory (RSS): {peak:.0f} MiB")


if __name__ == "__main__":
    main()
