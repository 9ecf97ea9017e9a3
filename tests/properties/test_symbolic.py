"""The model's equations against a symbolic derivation (docs/MODEL.md §3-§5), with the mass
layout general: the leg's mass M' at K, the fraction r (``leg_com``) of the leg from the tip,
with its inertia J' about K; the body's mass m' at B with its own inertia J_B' (``J_Bs``)
about B, turning with alpha_B.

sympy derives, from the geometry of docs/MODEL.md §2 with every parameter a symbol,

* the Euler-Lagrange equation of the pinned robot (tip P at the origin),

      T = 1/2 M'|K'|^2 + 1/2 J' theta'^2 + 1/2 m'|B'|^2 + 1/2 J_B' alpha_B'^2,
      V = g'(M' K_y + m' B_y),   K = r L' e(alpha_L),  B = L' e(alpha_L) + l' e(alpha_B),
      alpha_L = theta + a0,  alpha_B = alpha_L + b0 + s phi,  phi = A sin(tau),

  and the wall force F = M' K'' + m' B'' + (M' + m') g' y_hat (total mass M' + m' = 1);
* the free robot of the flight (the joint's x, y and theta as coordinates, phi imposed): its
  Euler-Lagrange equations, its centre of mass C = M'K + m'B, the angular momenta about C and
  about the tip, M'(K - X) x K' + m'(B - X) x B' + J' theta' + J_B' alpha_B'.

``dsac.kernels.stance_accel`` / ``wall_force`` and the reference's stance equation and wall force
must equal the first for all 8 combinations of leg below/above (a0 = pi/0), body
folded/straight (b0 = pi/0) and phase sign s = +-1, at random states and random admissible
parameters, half of them with the leg's mass off the joint (r < 1) and a body inertia. The
reference's flight (theta'' of the free robot, H_c, the tip) and impact (H_P conserved,
H_P = I_P theta'+ + (m'(l'^2 + L'l'c) + J_B') s phi'), the kernels' H_c at release and the
kernels' theta'+ at a wall hit must equal the second.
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
from dsac.reference import flight as rflight
from dsac.reference import geometry as rgeometry
from dsac.reference import stance as rstance

GEOMETRIES = list(itertools.product(("below", "above"), ("folded", "straight"), (1, -1)))
#: Symbols of the constants, in the order of the numeric functions' trailing arguments.
CONSTS = "A M m L l J g a0 b0 s r JB"


def _e(a):
    return sp.Matrix([-sp.sin(a), sp.cos(a)])


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


@pytest.fixture(scope="module")
def derivation():
    """Numeric functions (tau, theta, theta', theta'', *consts) of the symbolic stance theta''
    (theta'' argument ignored), of the wall force (F_x, F_y) and of the pinned robot's angular
    momentum about the tip (dT/dtheta')."""
    t = sp.symbols("t")
    A, Mj, mb, L, l, Jl, g, a0, b0, s, r, JB = sp.symbols(CONSTS)
    th = sp.Function("theta")(t)
    phi = A * sp.sin(t)
    aL = th + a0
    aB = aL + b0 + s * phi

    Kp = r * L * _e(aL)  # the tip P is pinned at the origin
    B = L * _e(aL) + l * _e(aB)
    Kd, Bd = Kp.diff(t), B.diff(t)
    T = (Mj * Kd.dot(Kd) + Jl * th.diff(t) ** 2 + mb * Bd.dot(Bd) + JB * aB.diff(t) ** 2) / 2
    V = g * (Mj * Kp[1] + mb * B[1])
    Lag = T - V
    el = sp.diff(Lag.diff(th.diff(t)), t) - Lag.diff(th)
    F = Mj * Kp.diff(t, 2) + mb * B.diff(t, 2) + sp.Matrix([0, (Mj + mb) * g])
    H_P = T.diff(th.diff(t))

    x, xd, xdd = sp.symbols("x xd xdd")

    def plain(expr):
        return expr.subs(th.diff(t, 2), xdd).subs(th.diff(t), xd).subs(th, x)

    el = plain(el)
    # the equation is linear in theta'': el = a theta'' + b
    a, b = el.diff(xdd), el.subs(xdd, 0)
    assert sp.simplify(a.diff(xdd)) == 0
    thdd = -b / a
    args = (t, x, xd, xdd, A, Mj, mb, L, l, Jl, g, a0, b0, s, r, JB)
    f_thdd = sp.lambdify(args, thdd, "math")
    f_force = sp.lambdify(args, [plain(F[0]), plain(F[1])], "math")
    f_hp = sp.lambdify(args, plain(H_P), "math")
    return f_thdd, f_force, f_hp


@pytest.fixture(scope="module")
def free_robot():
    """The free robot of the flight, coordinates z = (x, y, theta) of the joint and the leg
    angle; numeric functions of (tau, z, z', *consts) giving the Euler-Lagrange mass matrix and
    the rest (M z'' + rest = 0), the centre of mass and its velocity (Cx, Cy, Vx, Vy), the tip
    (Px, Py), H_c (about C) and H_tip (about the tip P)."""
    t = sp.symbols("t")
    A, Mj, mb, L, l, Jl, g, a0, b0, s, r, JB = sp.symbols(CONSTS)
    x, y, th = (sp.Function(n)(t) for n in ("x", "y", "theta"))
    aL = th + a0
    aB = aL + b0 + s * A * sp.sin(t)
    J = sp.Matrix([x, y])
    P = J - L * _e(aL)
    Kp = P + r * L * _e(aL)
    B = J + l * _e(aB)
    Kd, Bd, Pd = Kp.diff(t), B.diff(t), P.diff(t)
    T = (Mj * Kd.dot(Kd) + Jl * th.diff(t) ** 2 + mb * Bd.dot(Bd) + JB * aB.diff(t) ** 2) / 2
    V = g * (Mj * Kp[1] + mb * B[1])
    Lag = T - V
    C = Mj * Kp + mb * B  # total mass 1 (M' = 1 - m' below)
    Cd = C.diff(t)

    def about(X, Xd):
        return (Mj * _cross(Kp - X, Kd - Xd) + mb * _cross(B - X, Bd - Xd) + Jl * th.diff(t)
                + JB * aB.diff(t))

    H_c = about(C, Cd)
    H_tip = about(P, sp.zeros(2, 1))  # about the fixed point where the tip is now
    coords = [x, y, th]
    qs = sp.symbols("qx qy qth")
    vs = sp.symbols("vx vy vth")
    acc = sp.symbols("ax ay ath")
    rep = {c.diff(t, 2): a_ for c, a_ in zip(coords, acc, strict=True)}
    rep2 = {c.diff(t): v_ for c, v_ in zip(coords, vs, strict=True)}
    rep3 = dict(zip(coords, qs, strict=True))

    def plain(expr):
        return expr.subs(rep).subs(rep2).subs(rep3).subs(Mj, 1 - mb)

    el = [plain(sp.diff(Lag.diff(c.diff(t)), t) - Lag.diff(c)) for c in coords]
    mass = sp.Matrix([[e.diff(a_) for a_ in acc] for e in el])
    rest = sp.Matrix([e.subs(dict.fromkeys(acc, 0)) for e in el])
    args = (t, *qs, *vs, A, Mj, mb, L, l, Jl, g, a0, b0, s, r, JB)
    return {
        "mass": sp.lambdify(args, mass, "numpy"),
        "rest": sp.lambdify(args, rest, "numpy"),
        "com": sp.lambdify(args, [plain(C[0]), plain(C[1]), plain(Cd[0]), plain(Cd[1])], "math"),
        "tip": sp.lambdify(args, [plain(P[0]), plain(P[1]), plain(Pd[0]), plain(Pd[1])], "math"),
        "H_c": sp.lambdify(args, plain(H_c), "math"),
        "H_tip": sp.lambdify(args, plain(H_tip), "math"),
    }


def _random_case(rng, leg, body, s, layout: bool):
    """Random admissible parameters; ``layout``: also a leg_com in [0.2, 1) and J_Bs in
    (0, 0.05) (else the defaults 1 and 0). Returns (q, consts, reference model)."""
    kw = dict(A=rng.uniform(0.05, 2.0), gamma=rng.uniform(0.001, 0.5), l_s=rng.uniform(0.2, 2.0),
              m_s=rng.uniform(0.05, 0.95), L_s=rng.uniform(0.5, 3.0), J_Ls=rng.uniform(0.0, 0.05))
    if layout:
        kw.update(leg_com=rng.uniform(0.2, 1.0), J_Bs=rng.uniform(0.0, 0.05))
    p = Params(**kw)
    q = pack(p, Reading(leg=leg, body=body, phase_sign=s))
    consts = (p.A, 1 - p.m_s, p.m_s, p.L_s, p.l_s * p.L_s, p.J_Ls * p.L_s**2, p.gamma,
              math.pi if leg == "below" else 0.0, math.pi if body == "folded" else 0.0, float(s),
              p.leg_com, p.J_Bs * p.L_s**2)
    ref = rgeometry._make_model(p.A, p.gamma, p.l_s, p.m_s, p.L_s, p.J_Ls, leg, body, s, 1.0,
                                p.leg_com, p.J_Bs)
    return q, consts, ref


def _cases(rng, leg, body, s, n=8):
    """n random cases, the odd ones with the mass layout off its defaults."""
    return [_random_case(rng, leg, body, s, layout=bool(k % 2)) for k in range(n)]


@pytest.mark.nojit
@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_stance_accel_is_euler_lagrange(derivation, leg, body, s):
    """stance_accel(tau, theta, theta', q) (kernels) and the reference's stance theta'' equal
    the sympy Euler-Lagrange theta'' to 1e-12 (relative), at 40 random states over 8 random
    parameter sets (4 with r < 1 and J_B' > 0)."""
    f_thdd, _, _ = derivation
    rng = np.random.default_rng(GEOMETRIES.index((leg, body, s)))
    worst = {"kernels": 0.0, "reference": 0.0}
    for q, consts, ref in _cases(rng, leg, body, s):
        for tau, theta, theta_dot in rng.uniform([-10, -4, -3], [10, 4, 3], (5, 3)):
            sym = f_thdd(tau, theta, theta_dot, 0.0, *consts)
            for side, mine in (
                ("kernels", K.stance_accel(tau, theta, theta_dot, q)),
                ("reference", rstance._stance_theta_ddot(ref, tau, theta, theta_dot)),
            ):
                worst[side] = max(worst[side], abs(mine - sym) / (1.0 + abs(sym)))
    assert max(worst.values()) < 1e-12, worst


@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_wall_force_is_newton(derivation, leg, body, s):
    """wall_force(tau, theta, theta', theta'', q) equals F = M'K'' + m'B'' + g'y from sympy to
    1e-12 (relative): at arbitrary theta'' (the kinematics) and at the stance theta''; the
    reference's wall force (at its own stance theta'') too; 8 parameter sets, 4 with r < 1 and
    J_B' > 0."""
    f_thdd, f_force, _ = derivation
    rng = np.random.default_rng(100 + GEOMETRIES.index((leg, body, s)))
    worst = {"kernels": 0.0, "reference": 0.0}
    for q, consts, ref in _cases(rng, leg, body, s):
        for tau, theta, theta_dot, free in rng.uniform([-10, -4, -3, -3], [10, 4, 3, 3], (5, 4)):
            stance = f_thdd(tau, theta, theta_dot, 0.0, *consts)
            for thdd in (free, stance):
                mine = np.array(K.wall_force(tau, theta, theta_dot, thdd, q))
                sym = np.array(f_force(tau, theta, theta_dot, thdd, *consts))
                worst["kernels"] = max(worst["kernels"],
                                       float(np.max(np.abs(mine - sym) / (1.0 + np.abs(sym)))))
            mine = rstance._wall_force(ref, tau, theta, theta_dot)
            sym = np.array(f_force(tau, theta, theta_dot, stance, *consts))
            worst["reference"] = max(worst["reference"],
                                     float(np.max(np.abs(mine - sym) / (1.0 + np.abs(sym)))))
    assert max(worst.values()) < 1e-12, worst


def test_gait_normal_force_sign(gait, derivation):
    """At the Table I gait's paper release (tau = 2 pi) the symbolic normal force is -0.39:
    the wall still pushes (docs/MODEL.md §6); the kernels agree."""
    f_thdd, f_force, _ = derivation
    q = pack()
    consts = (0.8, 0.3, 0.7, 5 / 3, 0.8 * 5 / 3, 0.00355 * (5 / 3) ** 2, 0.03486, math.pi, math.pi,
              1.0, 1.0, 0.0)
    theta, theta_dot = gait
    tau = 2 * math.pi
    thdd = f_thdd(tau, theta, theta_dot, 0.0, *consts)
    fx, _fy = f_force(tau, theta, theta_dot, thdd, *consts)
    assert fx == pytest.approx(-0.390, abs=1e-3)
    mine = K.wall_force(tau, theta, theta_dot, K.stance_accel(tau, theta, theta_dot, q), q)[0]
    assert mine == pytest.approx(fx, abs=1e-12)


def _free_state(rng, f, consts):
    """A random state (tau, z, z') of the free robot and the reference's flight state
    (Cx, Cy, Vx, Vy, theta, theta') of it, C and V_C from the symbolic centre of mass."""
    tau = rng.uniform(-10.0, 10.0)
    z = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-4, 4)])
    zd = rng.uniform(-2, 2, 3)
    cx, cy, vx, vy = f["com"](tau, *z, *zd, *consts)
    return tau, z, zd, np.array([cx, cy, vx, vy, z[2], zd[2]])


@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_flight_is_the_free_robot(free_robot, leg, body, s):
    """The reference's flight equations against the free robot's Euler-Lagrange equations,
    at random states and parameters (8 sets, 4 with r < 1 and J_B' > 0), to 1e-12 relative:
    the free robot's COM falls freely (C'' = -g' y); theta'' of its equations is the
    reference's flight theta'' (from dH_c/dtau = 0); its H_c and tip are the reference's. The
    kernels' H_c at release (flight_state, the tip at rest on the right wall) is the free
    robot's too."""
    f = free_robot
    rng = np.random.default_rng(200 + GEOMETRIES.index((leg, body, s)))
    worst = {"kernels": 0.0, "reference": 0.0}

    def check(side, mine, sym):
        err = float(np.max(np.abs(np.subtract(mine, sym)) / (1.0 + np.abs(sym))))
        worst[side] = max(worst[side], err)

    for q, consts, ref in _cases(rng, leg, body, s):
        for _ in range(5):
            tau, z, zd, y = _free_state(rng, f, consts)
            at = (tau, *z, *zd, *consts)
            M = np.asarray(f["mass"](*at), dtype=float)
            rest = np.asarray(f["rest"](*at), dtype=float).ravel()
            zdd = np.linalg.solve(M, -rest)
            # C'' of the free robot from its accelerations: second difference of C along them
            h = 1e-4
            c_of = [np.array(f["com"](tau + k * h, *(z + zd * k * h + 0.5 * zdd * (k * h) ** 2),
                                      *(zd + zdd * k * h), *consts)[:2]) for k in (-1, 0, 1)]
            ddC = (c_of[2] - 2 * c_of[1] + c_of[0]) / h**2
            assert np.abs(ddC - [0.0, -consts[6]]).max() < 1e-6  # the difference's own error
            check("reference", rflight._flight_theta_ddot(ref, tau, zd[2]), zdd[2])
            check("reference", rflight._flight_H_c(ref, tau, y), f["H_c"](*at))
            check("reference", rflight._flight_tip(ref, tau, y), f["tip"](*at)[:2])
            check("reference", rflight._flight_tip_velocity(ref, tau, y), f["tip"](*at)[2:])
        # a release: the tip at rest at (D/2, 0) = (0.5, 0)
        tau0, th0, thd0 = rng.uniform([-10, -4, -2], [10, 4, 2])
        y0 = rflight._release_state(ref, th0, thd0, tau0)
        assert np.abs(rflight._flight_tip_velocity(ref, tau0, y0)).max() < 1e-14
        assert np.abs(rflight._flight_tip(ref, tau0, y0) - [0.5, 0.0]).max() < 1e-14
        L, aL = consts[3], th0 + consts[7]
        at = (tau0, 0.5 - L * math.sin(aL), L * math.cos(aL), th0,
              -L * math.cos(aL) * thd0, -L * math.sin(aL) * thd0, thd0, *consts)
        check("kernels", K.flight_state(tau0, th0, thd0, q)[0], f["H_c"](*at))
        check("reference", rflight._flight_H_c(ref, tau0, y0), f["H_c"](*at))
        check("reference", y0[:4], f["com"](*at))
    assert max(worst.values()) < 1e-12, worst


@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_impact_conserves_momentum_about_the_tip(derivation, free_robot, leg, body, s):
    """The impact: the reference's theta'+ makes the pinned robot's angular momentum about the
    tip (sympy, dT/dtheta') equal the free robot's just before (sympy, about the point where
    the tip is), to 1e-12 relative; the pinned momentum is I_P theta' + (m'(l'^2 + L'l'c) +
    J_B') s phi' (the reference's _I_P and _coupling_P) at any theta'."""
    _, _, f_hp = derivation
    f = free_robot
    rng = np.random.default_rng(300 + GEOMETRIES.index((leg, body, s)))
    worst = 0.0
    for _q, consts, ref in _cases(rng, leg, body, s):
        for _ in range(5):
            tau, z, zd, y = _free_state(rng, f, consts)
            before = f["H_tip"](tau, *z, *zd, *consts)
            thd_plus = rflight._impact(ref, tau, y)
            after = f_hp(tau, z[2], thd_plus, 0.0, *consts)
            worst = max(worst, abs(after - before) / (1.0 + abs(before)))
            c, _ = rgeometry._c(ref, ref.A * math.sin(tau))
            for w in (thd_plus, rng.uniform(-3, 3)):
                formula = (rgeometry._I_P(ref, c) * w
                           + rgeometry._coupling_P(ref, c) * ref.s * ref.A * math.cos(tau))
                sym = f_hp(tau, z[2], w, 0.0, *consts)
                worst = max(worst, abs(formula - sym) / (1.0 + abs(sym)))
    assert worst < 1e-12, worst


@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_kernels_impact_conserves_momentum_about_the_tip(derivation, free_robot, leg, body, s):
    """The kernels' impact with the mass layout off its defaults: for releases whose flight
    (dsac.kernels.flight) reaches the far wall, the free robot's angular momentum about the
    contact point just before the hit (sympy; the state at the kernels' hit time from the
    reference's ODE flight, whose tip sympy checks above) equals the pinned robot's after it at
    the kernels' theta'+ (sympy dT/dtheta'), to 1e-12 relative (measured 8e-15); 3 hits per
    geometry, r < 1 and J_B' > 0 each."""
    _, _, f_hp = derivation
    f = free_robot
    rng = np.random.default_rng(400 + GEOMETRIES.index((leg, body, s)))
    worst, hits = 0.0, 0
    for _ in range(2000):
        if hits >= 3:
            break
        q, consts, ref = _random_case(rng, leg, body, s, layout=True)
        tau0, th0, thd0 = rng.uniform([0.0, -math.pi, -1.5], [2 * math.pi, math.pi, 1.5])
        status, t_hit, th_hit, thd_plus, _climb, _flags = K.flight(tau0, th0, thd0, q)
        if status != K.OK:
            continue
        y0 = rflight._release_state(ref, th0, thd0, tau0)
        hit, sol, _ = rflight._fly(ref, y0, tau0, 4 * math.pi, 1e-12, 1e-12)
        if hit is None or abs(hit[0] - t_hit) > 1e-9:
            continue  # a grazing hit the two flights resolve differently
        y = sol(t_hit)
        assert y[4] == pytest.approx(th_hit, abs=1e-10)
        L, aL = consts[3], y[4] + consts[7]
        jx, jy = rflight._flight_tip(ref, t_hit, y) + L * np.array([-math.sin(aL), math.cos(aL)])
        vx, vy = (rflight._flight_tip_velocity(ref, t_hit, y)
                  + L * np.array([-math.cos(aL), -math.sin(aL)]) * y[5])
        before = f["H_tip"](t_hit, jx, jy, y[4], vx, vy, y[5], *consts)
        after = f_hp(t_hit, th_hit, thd_plus, 0.0, *consts)
        worst = max(worst, abs(after - before) / (1.0 + abs(before)))
        hits += 1
    assert hits == 3
    assert worst < 1e-12, worst
