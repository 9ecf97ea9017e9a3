"""The kernels' bits do not depend on the order in which numba compiles them.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import GAIT, GAIT_4
from support import count as _count

pytestmark = pytest.mark.usefixtures("reliability_tally")


# -- bits do not depend on how the kernels were compiled ---------------------------------------
COMPILE_ORDER_SCRIPT = f"GAIT, GAIT_4 = {GAIT!r}, {GAIT_4!r}\n" + r"""
import sys
import numpy as np
from dsac import Model
from dsac import kernels as K
m = Model(); q = m.q
if sys.argv[1] == "callees-first":  # compile the pieces on their own before the leap kernels
    K._stance_observe(1.0, -0.3, 0.3, q)
    K._rk_step(1.0, -0.3, 0.3, 0.1, np.sin(-0.3), np.cos(-0.3), 0.1, q)
    K.flight(0.0, *GAIT, q)
    K.stance(1.7, 0.38, -0.37, q, np.empty((1, 4)))
    K.leap_kernel(*GAIT, 0.0, q)
it = m.iterate(*GAIT_4, n=50)
many = m.leap_many(np.linspace(-0.42, -0.36, 7), np.linspace(0.34, 0.40, 7))
sys.stdout.write(np.concatenate([it.theta, it.theta_dot, it.climb, many.theta,
                                 many.theta_dot]).tobytes().hex())
"""


@pytest.mark.slow
def test_bits_do_not_depend_on_the_compile_order(tmp_path):
    """Fresh processes give the same leaps to the bit whether the kernels were just compiled
    (empty numba cache), loaded from the cache that run wrote, or compiled piece by piece in
    another order. (With LLVM free to contract multiply-adds itself, fastmath "contract", a
    process loading the cache would get other bits than the one that wrote it, and a sweep from
    a cold cache differ from the same sweep in-process; the kernels fuse explicitly,
    dsac.kernels.intrinsics.)"""
    runs = [("direct", "shared"), ("direct", "shared"), ("callees-first", "other")]
    out = []
    for order, cache in runs:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / cache))
        env.pop("NUMBA_DISABLE_JIT", None)
        p = subprocess.run([sys.executable, "-c", COMPILE_ORDER_SCRIPT, order], env=env,
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-2000:]
        out.append(p.stdout)
    assert len(out[0]) == 16 * (3 * 50 + 2 * 7)
    assert out[1] == out[0], "loaded from the numba cache != just compiled"
    assert out[2] == out[0], "compiled in another order != compiled directly"
    _count("kernel compile paths compared (fresh, cached, other order)", 3)
