"""``Model.leap_many`` on broadcast inputs warns nothing: a scalar ``tau`` (or ``theta``)
broadcast against arrays, inputs that are themselves read-only broadcast views, a 2-D
broadcast, with and without the Jacobian, all under ``warnings.simplefilter("error")`` (numpy's
and numba's FutureWarning, DeprecationWarning, NumbaPendingDeprecationWarning, ... raise)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from dsac import Model


def _cases(gait):
    th = gait[0] + np.linspace(-0.02, 0.02, 5)
    thd = gait[1] + np.linspace(-0.02, 0.02, 5)
    return {
        "scalar tau": (th, thd, 0.0),
        "scalar tau, nonzero": (th, thd, 0.05),
        "scalar theta": (gait[0], thd, 0.0),
        "broadcast views": (np.broadcast_to(gait[0], (5,)), thd, np.broadcast_to(0.0, (5,))),
        "2-D": (th[:, None], thd[None, :3], 0.0),
        "list tau": (list(th), list(thd), [0.0] * 5),
    }


@pytest.mark.parametrize("jacobian", [False, True])
def test_broadcast_inputs_warn_nothing(gait, jacobian):
    m = Model()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = {name: m.leap_many(*args, jacobian=jacobian)
               for name, args in _cases(gait).items()}
    for name, args in _cases(gait).items():
        th, thd, ta = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in args))
        r = got[name]
        assert r.theta.shape == th.shape == r.status_codes.shape, name
        if jacobian:
            assert r.jacobian.shape == (*th.shape, m.state_dim, m.state_dim)
        for idx in [(0,) * th.ndim, tuple(s - 1 for s in th.shape)]:  # first and last leap
            one = m.leap(float(th[idx]), float(thd[idx]), float(ta[idx]))
            assert r.theta[idx] == one.theta and r.theta_dot[idx] == one.theta_dot, name
            assert r.status_codes[idx] == 0  # ok, near the gait
