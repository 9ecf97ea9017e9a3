"""The arithmetic limit of one leap, and the measured fraction of it.

Counts, for leaps near the Table I gait at the default tolerance, how often each kernel piece
runs (by running the pure-Python versions of the kernels with counters), multiplies by the
transcendental calls and multiply-add instructions each piece needs, and prices them with
this machine's measured throughput of ``sin`` and of multiply-adds in a numba loop. The ratio of
that price to the measured time per leap is how close the kernels are to the arithmetic limit.

Run: ``.venv/bin/python benchmarks/limit.py``.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time

import numpy as np


def _rk_step_ops() -> int:
    """Multiply-adds of one DOP853 step (dsac/kernels/dop853.py, by tools/gen_rk_step.py),
    from the coefficient tables: each stage combines 3 components (theta', sin theta,
    cos theta) over its nonzero coefficients and adds h times the sum; 2 products per stage
    for (sin theta)' and (cos theta)'; the 8-term weights of 2 components; 2 error estimators
    of 8 terms x 2 components plus scaling."""
    from dsac.kernels import dop853

    a, b, e5, e3 = dop853.A, dop853.B, dop853.E5, dop853.E3
    stages = 3 * int((a != 0).sum()) + 3 * (a.shape[0] - 1) + 2 * (a.shape[0] - 2)
    weights = 2 * int((b != 0).sum()) + 2
    error = 2 * (int((e5 != 0).sum()) + int((e3 != 0).sum())) + 12
    return stages + weights + error


# cost model of each piece: (transcendental calls, multiply-add instructions), read off
# dsac/kernels/; a 4-wide vector multiply-add counts as one instruction (the throughput of
# one scalar multiply-add on this core); loads, index arithmetic and branches are not counted
PIECES = {
    # table lookup: 8 vector multiply-adds (4 interleaved degree-7 polynomials, Horner),
    # then a theta' + b + G1 sin theta + G2 cos theta
    "_stage_rhs": (0, 8 + 4),
    # sin/cos theta, both table blocks (2 x 8 vector multiply-adds), theta'', wall force, crossing x
    "_stance_observe": (2, 16 + 40),
    "_rk_step": (0, _rk_step_ops()),
    # the wall guard: an interval end of the Hermite screen (sin, cos of aL and beta; sin and
    # cos tau by rotation), then a grid point the screen cannot clear (sin tau by rotation on
    # the plain grid, the leg's mass off the joint)
    "_guard_node": (4, 18),
    "_flight_grid_point": (2, 14),
    "flight_points": (8, 30),
}

COUNT_SCRIPT = r"""
import json, sys, numpy as np
import dsac.kernels as K
from dsac import Model
counts = {k: 0 for k in %r}
mods = [m for n, m in list(sys.modules.items()) if n.startswith("dsac.kernels.")]
def wrap(name):  # in every kernel module that calls the piece
    f = next(getattr(m, name) for m in mods if hasattr(m, name))
    def g(*a):
        counts[name] += 1
        return f(*a)
    for m in mods:
        if getattr(m, name, None) is f:
            setattr(m, name, g)
for name in %r:
    wrap(name)
m = Model()
q = m.q
rng = np.random.default_rng(1)
n = 20
for i in range(n):
    th, thd = -0.387448 + 0.02 * rng.standard_normal(), 0.371349 + 0.02 * rng.standard_normal()
    K._leap(th, thd, 0.0, q, np.empty((1, 4)))
print(json.dumps({k: v / n for k, v in counts.items()}))
"""


def count_calls() -> dict[str, float]:
    """Per-leap call counts, from the kernels run as plain Python (NUMBA_DISABLE_JIT=1)."""
    import json

    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", COUNT_SCRIPT % (list(PIECES), list(PIECES))],
                         env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def machine_throughput() -> tuple[float, float]:
    """(ns per sin call, ns per multiply-add) in numba loops on this machine (multiply-adds
    fused, as the kernels' explicit ``_fma``: here by LLVM contraction, which is fine for a
    throughput loop)."""
    from numba import njit

    @njit(fastmath={"contract"})
    def sins(n):
        s = 0.0
        x = 0.1
        for _ in range(n):
            s += math.sin(x)
            x += 1e-7
        return s

    @njit(fastmath={"contract"})
    def fmas(n):
        a = b = c = d = 1.0
        e = f = g = h = 1.0
        for _ in range(n):  # eight independent chains: throughput, not latency
            a = a * 0.999999 + 1e-9
            b = b * 0.999998 + 1e-9
            c = c * 0.999997 + 1e-9
            d = d * 0.999996 + 1e-9
            e = e * 0.999995 + 1e-9
            f = f * 0.999994 + 1e-9
            g = g * 0.999993 + 1e-9
            h = h * 0.999992 + 1e-9
        return a + b + c + d + e + f + g + h

    sins(10)
    fmas(10)
    n = 20_000_000
    t0 = time.process_time()
    sins(n)
    t_sin = (time.process_time() - t0) / n * 1e9
    t0 = time.process_time()
    fmas(n)
    t_fma = (time.process_time() - t0) / (8 * n) * 1e9
    return t_sin, t_fma


def measured_leap() -> float:
    from dsac import Model

    m = Model()
    m.iterate(-0.387448, 0.371349, n=10)
    best = math.inf
    for _ in range(5):
        t0 = time.process_time()
        m.iterate(-0.387448, 0.371349, n=5000)
        best = min(best, (time.process_time() - t0) / 5000)
    return best * 1e9


def main() -> None:
    counts = count_calls()
    t_sin, t_fma = machine_throughput()
    print(f"# machine: {t_sin:.1f} ns per sin, {t_fma:.2f} ns per multiply-add (numba loops)")
    print(f"{'piece':20s} {'calls/leap':>10s} {'trig':>6s} {'fma':>6s} {'ns/leap':>9s}")
    total_trig = total_ops = total_ns = 0.0
    for name, (trig, ops) in PIECES.items():
        c = counts.get(name, 0.0)
        ns = c * (trig * t_sin + ops * t_fma)
        total_trig += c * trig
        total_ops += c * ops
        total_ns += ns
        print(f"{name:20s} {c:10.1f} {trig:6d} {ops:6d} {ns:9.0f}")
    meas = measured_leap()
    print(f"per leap: {total_trig:.0f} transcendental calls, "
          f"{total_ops:.0f} multiply-add instructions")
    print(f"arithmetic limit {total_ns / 1e3:.2f} us/leap; measured {meas / 1e3:.2f} us/leap "
          f"(process time): {100 * total_ns / meas:.0f}% of the limit")
    print(f"  -> limit {1e9 / total_ns:,.0f} leaps/s/core, measured {1e9 / meas:,.0f} leaps/s/core")
    print(f"peak memory {__import__('resource').getrusage(0).ru_maxrss / 1024:.0f} MiB; "
          f"numpy {np.__version__}")


if __name__ == "__main__":
    main()
