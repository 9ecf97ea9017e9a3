"""The stance equation and wall force of the kernels against a symbolic derivation (docs/MODEL.md §3).

sympy derives, from the geometry of docs/MODEL.md §2 with every parameter a symbol, the
Euler-Lagrange equation of the pinned robot,

    T = 1/2 M'|J'|^2 + 1/2 J' theta'^2 + 1/2 m'|B'|^2,   V = g'(M' J_y + m' B_y),
    J = L' e(alpha_L),  B = J + l' e(alpha_B),  alpha_L = theta + a0,  alpha_B = alpha_L + b0 + s phi,
    phi = A sin(tau),

and the wall force F = M' J'' + m' B'' + (M' + m') g' y_hat. ``dsac.kernels.stance_accel`` and
``dsac.kernels.wall_force`` must equal them for all 8 combinations of leg below/above
(a0 = pi/0), body folded/straight (b0 = pi/0) and phase sign s = +-1, at random states and
random admissible parameters.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import sympy as sp

from dsac import Params, Reading
from dsac import kernels as K
from dsac.params import pack

GEOMETRIES = list(itertools.product(("below", "above"), ("folded", "straight"), (1, -1)))


@pytest.fixture(scope="module")
def derivation():
    """Numeric functions (tau, theta, theta', theta'', A, M', m', L', l', J', g', a0, b0, s) of
    the symbolic theta'' (theta'' argument ignored) and of the wall force (F_x, F_y)."""
    t = sp.symbols("t")
    A, Mj, mb, L, l, Jl, g, a0, b0, s = sp.symbols("A M m L l J g a0 b0 s")
    th = sp.Function("theta")(t)
    phi = A * sp.sin(t)
    aL = th + a0
    aB = aL + b0 + s * phi

    def e(a):
        return sp.Matrix([-sp.sin(a), sp.cos(a)])

    J = L * e(aL)  # the tip P is pinned at the origin
    B = J + l * e(aB)
    Jd, Bd = J.diff(t), B.diff(t)
    T = (Mj * Jd.dot(Jd) + Jl * th.diff(t) ** 2 + mb * Bd.dot(Bd)) / 2
    V = g * (Mj * J[1] + mb * B[1])
    Lag = T - V
    el = sp.diff(Lag.diff(th.diff(t)), t) - Lag.diff(th)
    F = Mj * J.diff(t, 2) + mb * B.diff(t, 2) + sp.Matrix([0, (Mj + mb) * g])

    x, xd, xdd = sp.symbols("x xd xdd")

    def plain(expr):
        return expr.subs(th.diff(t, 2), xdd).subs(th.diff(t), xd).subs(th, x)

    el = plain(el)
    # the equation is linear in theta'': el = a theta'' + b
    a, b = el.diff(xdd), el.subs(xdd, 0)
    assert sp.simplify(a.diff(xdd)) == 0
    thdd = -b / a
    args = (t, x, xd, xdd, A, Mj, mb, L, l, Jl, g, a0, b0, s)
    f_thdd = sp.lambdify(args, thdd, "math")
    f_force = sp.lambdify(args, [plain(F[0]), plain(F[1])], "math")
    return f_thdd, f_force


def _random_case(rng, leg, body, s):
    p = Params(A=rng.uniform(0.05, 2.0), gamma=rng.uniform(0.001, 0.5), l_s=rng.uniform(0.2, 2.0),
               m_s=rng.uniform(0.05, 0.95), L_s=rng.uniform(0.5, 3.0), J_Ls=rng.uniform(0.0, 0.05))
    q = pack(p, Reading(leg=leg, body=body, phase_sign=s))
    consts = (p.A, 1 - p.m_s, p.m_s, p.L_s, p.l_s * p.L_s, p.J_Ls * p.L_s**2, p.gamma,
              math.pi if leg == "below" else 0.0, math.pi if body == "folded" else 0.0, float(s))
    return q, consts


@pytest.mark.nojit
@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_stance_accel_is_euler_lagrange(derivation, leg, body, s):
    """stance_accel(tau, theta, theta', q) equals the sympy Euler-Lagrange theta'' to 1e-12
    (relative), at 40 random states over 8 random parameter sets."""
    f_thdd, _ = derivation
    rng = np.random.default_rng(GEOMETRIES.index((leg, body, s)))
    worst = 0.0
    for _ in range(8):
        q, consts = _random_case(rng, leg, body, s)
        for tau, theta, theta_dot in rng.uniform([-10, -4, -3], [10, 4, 3], (5, 3)):
            mine = K.stance_accel(tau, theta, theta_dot, q)
            sym = f_thdd(tau, theta, theta_dot, 0.0, *consts)
            worst = max(worst, abs(mine - sym) / (1.0 + abs(sym)))
    assert worst < 1e-12


@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_wall_force_is_newton(derivation, leg, body, s):
    """wall_force(tau, theta, theta', theta'', q) equals F = M'J'' + m'B'' + g'y from sympy to
    1e-12 (relative): at arbitrary theta'' (the kinematics) and at the stance theta''."""
    f_thdd, f_force = derivation
    rng = np.random.default_rng(100 + GEOMETRIES.index((leg, body, s)))
    worst = 0.0
    for _ in range(8):
        q, consts = _random_case(rng, leg, body, s)
        for tau, theta, theta_dot, free in rng.uniform([-10, -4, -3, -3], [10, 4, 3, 3], (5, 4)):
            stance = f_thdd(tau, theta, theta_dot, 0.0, *consts)
            for thdd in (free, stance):
                mine = np.array(K.wall_force(tau, theta, theta_dot, thdd, q))
                sym = np.array(f_force(tau, theta, theta_dot, thdd, *consts))
                worst = max(worst, float(np.max(np.abs(mine - sym) / (1.0 + np.abs(sym)))))
    assert worst < 1e-12


def test_gait_normal_force_sign(derivation):
    """At the Table I gait's paper release (tau = 2 pi) the symbolic normal force is -0.39:
    the wall still pushes (docs/MODEL.md §6); the kernels agree."""
    f_thdd, f_force = derivation
    q = pack()
    consts = (0.8, 0.3, 0.7, 5 / 3, 0.8 * 5 / 3, 0.00355 * (5 / 3) ** 2, 0.03486, math.pi, math.pi, 1.0)
    theta, theta_dot = -0.387448, 0.371349
    tau = 2 * math.pi
    thdd = f_thdd(tau, theta, theta_dot, 0.0, *consts)
    fx, _fy = f_force(tau, theta, theta_dot, thdd, *consts)
    assert fx == pytest.approx(-0.390, abs=1e-3)
    mine = K.wall_force(tau, theta, theta_dot, K.stance_accel(tau, theta, theta_dot, q), q)[0]
    assert mine == pytest.approx(fx, abs=1e-12)
