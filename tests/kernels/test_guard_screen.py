"""The wall guard's Hermite screen (dsac/kernels/flight.py, ``_screened_scan``) decides as the
plain 0.05 grid does: the same outcome, the same bracketing grid points and their g (to the
bit: Newton starts from them), the same flags, on
random flights and on flights built to graze a threshold at one grid point (a brief dip of the
tip to the far wall, of the body or joint past it, the tip's deepest point in the wall it leaves
against ``blocked_depth``), just on either side of it."""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

from dsac import Model, Options, Params
from dsac.params import Q_BDEPTH, Q_FLIGHT_GRID, Q_FLIM, Q_WALL_GAP

F = importlib.import_module("dsac.kernels.flight")  # dsac.kernels.flight is also a function


def _scan(q, tau0, theta, theta_dot, screened):
    flow = F.flight_state(tau0, theta, theta_dot, q)
    out, tb, gb, ta, ga, flags = F._guard_scan(tau0, theta, flow, q, screened)
    return out, tb, ta, flags, gb, ga


def _agree(q, tau0, theta, theta_dot):
    """The screened and the plain scan's (outcome, tb, ta, flags, gb, ga); asserts they agree:
    to the bit where the far wall was found (the bracket Newton starts from)."""
    a = _scan(q, tau0, theta, theta_dot, True)
    b = _scan(q, tau0, theta, theta_dot, False)
    assert a[0] == b[0] and a[3] == b[3], (a, b)
    assert a[1] == b[1] and a[2] == b[2], (a, b)
    if a[0] == F._G_FOUND:
        assert a[4] == b[4] and a[5] == b[5], (a, b)
    return a


def _grid_positions(q, tau0, theta, theta_dot):
    """Tip, joint and body x minus D/2 at the grid points of the whole flight limit (they do
    not depend on D: the flight starts with the tip at D/2)."""
    hc, cx0, _cy0, vx0, _vy0 = F.flight_state(tau0, theta, theta_dot, q)
    n = int(q[Q_FLIM] / q[Q_FLIGHT_GRID])
    rows = []
    for k in range(1, n):
        t = tau0 + k * q[Q_FLIGHT_GRID]
        p = F.flight_points(t, tau0, theta, hc, cx0, 0.0, vx0, 0.0, q)
        rows.append((p.tip_x, p.joint_x, p.body_x))
    return np.array(rows) - 0.5 * q[Q_WALL_GAP]


def _flights(n, seed):
    rng = np.random.default_rng(seed)
    models = [Model(), Model(Params(A=1.02)), Model(Params(A=0.6)), Model(Params(gamma=0.06))]
    for i in range(n):
        m = models[i % len(models)]
        th, thd = -0.387 + 0.15 * rng.standard_normal(), 0.371 + 0.15 * rng.standard_normal()
        yield m, float(rng.uniform(-0.3, 0.3)) % (2 * math.pi), th, thd


def test_screen_agrees_with_the_grid_on_random_flights():
    rng = np.random.default_rng(5)
    outcomes = set()
    for m in (Model(), Model(Params(A=1.1)), Model(options=Options(blocked_depth=0.01)),
              Model(options=Options(flight_limit=0.93))):  # the plain grid near the limit
        for _ in range(400):
            th, thd = rng.uniform(-1.5, 1.5), rng.uniform(-2.0, 2.0)
            outcomes.add(_agree(m.q, rng.uniform(0.0, 2 * math.pi), th, thd)[0])
    assert {F._G_FOUND, F._G_BLOCKED, F._G_END} <= outcomes


@pytest.mark.parametrize("delta", [1e-10, 1e-7, 1e-5, 1e-3])
def test_screen_catches_brief_dips(delta):
    """At each flight, D (the far wall) or blocked_depth is set so that one grid point, the
    extreme of the tip, joint or body x, lies delta past (or short of) the threshold: the
    neighbouring points miss it, the screen must not."""
    toggled = 0
    for m, tau0, th, thd in _flights(24, seed=int(-math.log10(delta))):
        q0 = m.q
        if _scan(q0, tau0, th, thd, False)[0] != F._G_FOUND:
            continue
        x = _grid_positions(q0, tau0, th, thd)
        base = _scan(q0, tau0, th, thd, False)
        k_hit = int(round((base[1] - tau0) / q0[Q_FLIGHT_GRID]))
        seen = x[:k_hit]
        for side in (1.0, -1.0):
            cases = []
            # the tip's closest approach to the far wall before the hit: g = x_tip + D
            q = q0.copy()
            q[Q_WALL_GAP] = -seen[:, 0].min() + side * delta
            cases.append(q)
            # the body's and the joint's (x < -D/2 - eps); the hit moves with D
            for col in (1, 2):
                q = q0.copy()
                q[Q_WALL_GAP] = -seen[:, col].min() - 1e-12 + side * delta
                cases.append(q)
            # the tip's deepest point in the wall it leaves against blocked_depth
            depth = seen[:, 0].max()
            if depth > 1e-12:
                q = q0.copy()
                q[Q_BDEPTH] = depth - side * delta
                cases.append(q)
            for q in cases:
                _agree(q, tau0, th, thd)
        # the construction does move decisions: some flights differ between the two sides
        for col in (1, 2):
            qa, qb = q0.copy(), q0.copy()
            qa[Q_WALL_GAP] = -seen[:, col].min() - 1e-12 + delta
            qb[Q_WALL_GAP] = -seen[:, col].min() - 1e-12 - delta
            toggled += _scan(qa, tau0, th, thd, True)[3] != _scan(qb, tau0, th, thd, True)[3]
    assert toggled > 0
