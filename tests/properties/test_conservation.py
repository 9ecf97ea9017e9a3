"""docs/MODEL.md §9: the conservation laws and symmetries any implementation must obey.

* Flight: the angular momentum about the COM, computed from the point masses with velocities
  taken by finite differences of the kernel's positions, is constant and equals
  ``flight_state``'s H_c; the COM (from the kernel's J and B) is on the parabola set by the
  release geometry; the tip leaves at rest; the closed-form motion equals an integration of
  the 6-D Euler-Lagrange equations of the free robot (derived here with sympy).
* Impact: the angular momentum about the contact point, from the point masses before and from
  the pinned robot after, is equal (and equals docs/MODEL.md §5's two formulas).
* Mirror: the equations are equivariant under (tau, theta, theta') -> (tau + pi, -theta,
  -theta'); the robot with phase sign -s is the robot with +s shifted by pi; integrating the
  stance in the real (unflipped) frame on the left wall and mirroring afterwards gives the
  kernel's flipped map.
* Stance integrator: halving rtol changes a leap's state by less than rtol; the fixed point
  converges as the tolerance shrinks.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from conftest import GAIT
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from dsac import Model, Options, Params, Reading
from dsac import kernels as K
from dsac.params import Q_A, Q_A0, Q_B0, Q_GAMMA, Q_J, Q_L, Q_LB, Q_MB, Q_MJ, Q_S, Q_WALL_GAP

TWO_PI = 2.0 * math.pi
GEOMETRIES = list(itertools.product(("below", "above"), ("folded", "straight"), (1, -1)))


def _gid(g) -> str:
    return f"{g[0]}-{g[1]}-s{g[2]:+d}"


def _e(a):
    return np.array([-math.sin(a), math.cos(a)])


def _n(a):
    return np.array([-math.cos(a), -math.sin(a)])


def _cross(u, v) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def _fd5(f, t, h=1e-3):
    """Derivative of the vector function f at t by the 5-point central stencil (error ~h^4)."""
    return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h)


# states whose flights reach the far wall, one per geometry (found by a search at Table I)
@pytest.fixture(scope="module")
def flights():
    """Per geometry: (model, tau0, theta0, theta_dot0) of a few releases whose leap is ok."""
    rng = np.random.default_rng(9)
    out = {}
    for g in GEOMETRIES:
        m = Model(Params(A=1.0), Reading(leg=g[0], body=g[1], phase_sign=g[2]))
        found = []
        while len(found) < 3:
            th, thd = rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5)
            tau = rng.uniform(0, TWO_PI)
            if m.leap(th, thd, tau).status == "ok":
                found.append((tau, th, thd))
        out[g] = (m, found)
    return out


def _points(q, tau0, th0, thd0):
    """tau -> flight_points(...) of the flight released at (tau0, th0, thd0)."""
    hc, cx0, cy0, vx0, vy0 = K.flight_state(tau0, th0, thd0, q)

    def at(t):
        return np.array(K.flight_points(t, tau0, th0, hc, cx0, cy0, vx0, vy0, q))

    return hc, at


# --------------------------------------------------------------------------------------------
# flight
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
@pytest.mark.parametrize("g", GEOMETRIES, ids=_gid)
def test_flight_momentum_and_parabola(g, flights):
    """Along the flight, H_c = M'(J-C) x J' + m'(B-C) x B' + J' theta' with every velocity a
    finite difference of the kernel's positions is constant and equal to flight_state's H_c
    (to 5e-12, the 5-point stencil's error); the COM M'J + m'B is on the parabola fixed by the
    release geometry (computed here, tip at rest at (D/2, 0)) to 1e-12; the tip leaves at rest."""
    m, found = flights[g]
    q = m.q
    Mj, mb, Jl = q[Q_MJ], q[Q_MB], q[Q_J]
    for tau0, th0, thd0 in found:
        hc, at = _points(q, tau0, th0, thd0)
        r = K.flight(tau0, th0, thd0, q)
        t_hit = r[1]
        # release geometry, independently of flight_state
        phi, phid = q[Q_A] * math.sin(tau0), q[Q_A] * math.cos(tau0)
        aL = th0 + q[Q_A0]
        aB = aL + q[Q_B0] + q[Q_S] * phi
        P0 = np.array([0.5 * q[Q_WALL_GAP], 0.0])
        J0 = P0 + q[Q_L] * _e(aL)
        B0 = J0 + q[Q_LB] * _e(aB)
        vJ0 = q[Q_L] * _n(aL) * thd0
        vB0 = vJ0 + q[Q_LB] * _n(aB) * (thd0 + q[Q_S] * phid)
        C0, V0 = Mj * J0 + mb * B0, Mj * vJ0 + mb * vB0
        p0 = at(tau0)
        assert np.abs(p0[4:6] - P0).max() < 1e-14  # tip on the right wall
        assert np.abs(_fd5(at, tau0)[4:6]).max() < 1e-11  # and at rest
        hcs = []
        for t in np.linspace(tau0, t_hit, 25):
            p = at(t)
            J, B = p[6:8], p[8:10]
            C = Mj * J + mb * B
            dt = t - tau0
            parabola = C0 + V0 * dt - np.array([0.0, 0.5 * q[Q_GAMMA] * dt * dt])
            assert np.abs(C - parabola).max() < 1e-12
            d = _fd5(at, t)  # time derivatives of all the kernel's flight outputs
            vJ, vB, thd = d[6:8], d[8:10], d[0]
            hcs.append(Mj * _cross(J - C, vJ) + mb * _cross(B - C, vB) + Jl * thd)
            assert thd == pytest.approx(p[1], abs=1e-11)  # theta' is the derivative of theta
        assert np.abs(np.array(hcs) - hc).max() < 5e-12


@pytest.fixture(scope="module")
def free_robot_equations():
    """The 6-D Euler-Lagrange equations of the free robot (joint (x, y), leg angle theta),
    derived with sympy from T = 1/2 M'|K'|^2 + 1/2 J' theta'^2 + 1/2 m'|B'|^2 + 1/2 J_B'
    alpha_B'^2, V = g'(M' K_y + m' B_y), the leg's mass at K = J - (1 - r) L' e(alpha_L) (r = 1:
    at the joint), phi = A sin t imposed; returns (mass matrix, rest) as numeric functions of
    (t, z, z', A, M', m', L', l', J', g', a0, b0, s, r, J_B')."""
    import sympy as sp
    t = sp.symbols("t")
    A, Mj, mb, L, l, Jl, g, a0, b0, s, r, JB = sp.symbols("A M m L l J g a0 b0 s r JB")
    x, y, th = (sp.Function(n)(t) for n in ("x", "y", "theta"))
    aL = th + a0
    aB = aL + b0 + s * A * sp.sin(t)
    J = sp.Matrix([x, y])
    Kp = J - (1 - r) * L * sp.Matrix([-sp.sin(aL), sp.cos(aL)])
    B = J + l * sp.Matrix([-sp.sin(aB), sp.cos(aB)])
    Kd, Bd = Kp.diff(t), B.diff(t)
    T = (Mj * Kd.dot(Kd) + Jl * th.diff(t) ** 2 + mb * Bd.dot(Bd) + JB * aB.diff(t) ** 2) / 2
    V = g * (Mj * Kp[1] + mb * B[1])
    Lag = T - V
    coords = [x, y, th]
    qs = sp.symbols("qx qy qth")
    vs = sp.symbols("vx vy vth")
    acc = sp.symbols("ax ay ath")
    rep = {c.diff(t, 2): a_ for c, a_ in zip(coords, acc, strict=True)}
    rep2 = {c.diff(t): v_ for c, v_ in zip(coords, vs, strict=True)}
    rep3 = dict(zip(coords, qs, strict=True))
    el = [sp.diff(Lag.diff(c.diff(t)), t) - Lag.diff(c) for c in coords]
    el = [e.subs(rep).subs(rep2).subs(rep3) for e in el]
    mass = sp.Matrix([[e.diff(a_) for a_ in acc] for e in el])
    rest = sp.Matrix([e.subs(dict.fromkeys(acc, 0)) for e in el])
    args = (t, *qs, *vs, A, Mj, mb, L, l, Jl, g, a0, b0, s, r, JB)
    return sp.lambdify(args, mass, "numpy"), sp.lambdify(args, rest, "numpy")


@pytest.mark.parametrize("g", GEOMETRIES, ids=_gid)
def test_flight_equals_6d_lagrangian(g, flights, free_robot_equations):
    """The closed-form flight (theta, joint, body and tip) equals an integration of the free
    robot's 6-D Euler-Lagrange equations (solve_ivp, rtol 1e-12) to 1e-10, and the 6-D tip
    meets the far wall at the kernel's impact time to 1e-10."""
    m, found = flights[g]
    q = m.q
    tau0, th0, thd0 = found[0]
    hc, at = _points(q, tau0, th0, thd0)
    t_hit = K.flight(tau0, th0, thd0, q)[1]
    rhs, z0 = _free_robot(free_robot_equations, q, th0, thd0)
    ts = np.linspace(tau0, t_hit, 9)
    sol = solve_ivp(rhs, (tau0, t_hit), z0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=ts,
                    dense_output=True)
    assert sol.success
    for k, t in enumerate(ts):
        p = at(t)
        x, y, th = sol.y[0:3, k]
        assert abs(th - p[0]) < 1e-10
        assert abs(x - p[6]) < 1e-10 and abs(y - p[7]) < 1e-10
    # the tip of the 6-D solution at the kernel's impact time is on the far wall
    x, y, th = sol.sol(t_hit)[0:3]
    tip_x = x + q[Q_L] * math.sin(th + q[Q_A0])
    v = rhs(t_hit, sol.sol(t_hit))
    tip_vx = v[0] + q[Q_L] * math.cos(th + q[Q_A0]) * v[2]
    assert abs(tip_x + 0.5 * q[Q_WALL_GAP]) / abs(tip_vx) < 1e-10  # time offset of the crossing


@given(th=st.floats(-math.pi, math.pi), thd=st.floats(-1.5, 1.5), tau=st.floats(0, TWO_PI),
       gi=st.integers(0, len(GEOMETRIES) - 1))
@settings(max_examples=60, deadline=None)
def test_flight_wall_hit_is_first_crossing(th, thd, tau, gi):
    """For any release (hypothesis): when the kernel reports a wall hit, the tip is on the far
    wall then (1e-12) and strictly inside the channel on a grid 1e-3 fine before it."""
    g = GEOMETRIES[gi]
    m = Model(Params(A=1.0), Reading(leg=g[0], body=g[1], phase_sign=g[2]))
    q = m.q
    r = K.flight(tau, th, thd, q)
    if r[0] != K.OK:
        return
    _hc, at = _points(q, tau, th, thd)
    t_hit = r[1]
    assert at(t_hit)[4] == pytest.approx(-0.5 * q[Q_WALL_GAP], abs=1e-12)
    grid = np.arange(tau + 1e-3, t_hit - 1e-6, 1e-3)
    xs = np.array([at(t)[4] for t in grid])
    assert np.all(xs > -0.5 * q[Q_WALL_GAP])


# --------------------------------------------------------------------------------------------
# flight with the mass layout off its defaults, along Model.trajectory
# --------------------------------------------------------------------------------------------
#: (leg_com, J_Bs, reading): the leg's mass off the joint, with and without a body inertia
LAYOUTS = [(0.5, 0.02, ("below", "folded", 1)), (0.3, 0.0, ("below", "folded", 1)),
           (0.8, 0.05, ("below", "folded", -1)), (0.6, 0.01, ("above", "straight", 1))]
LAYOUT_DT = 0.002


def _free_robot(free_robot_equations, q, th0, thd0, r=1.0, jb=0.0):
    """(right-hand side of the free robot's 6-D Euler-Lagrange equations (x, y, theta of the
    joint and their rates), its state at a release (th0, thd0) with the tip at rest on the
    wall) for the kernels' parameter vector q; ``r``, ``jb`` the mass layout (leg_com, J_B')."""
    mass_f, rest_f = free_robot_equations
    consts = (q[Q_A], q[Q_MJ], q[Q_MB], q[Q_L], q[Q_LB], q[Q_J], q[Q_GAMMA], q[Q_A0], q[Q_B0],
              q[Q_S], r, jb)

    def rhs(t, y):
        M = np.asarray(mass_f(t, *y, *consts), dtype=float)
        rest = np.asarray(rest_f(t, *y, *consts), dtype=float).ravel()
        return np.concatenate([y[3:], np.linalg.solve(M, -rest)])

    aL = th0 + q[Q_A0]
    J0 = np.array([0.5 * q[Q_WALL_GAP], 0.0]) + q[Q_L] * _e(aL)
    vJ0 = q[Q_L] * _n(aL) * thd0
    return rhs, [J0[0], J0[1], th0, vJ0[0], vJ0[1], thd0]


def _rot(u):
    """n(a) from e(a): a quarter turn counter-clockwise."""
    return np.stack([-u[..., 1], u[..., 0]], axis=-1)


@pytest.fixture(scope="module")
def layout_flights():
    """Per layout: (model, release state, trajectory over 2 leaps at dt = LAYOUT_DT) from a
    release near the gait whose first 2 leaps are ok (numba search)."""
    rng = np.random.default_rng(15)
    out = {}
    for r, jb, (leg, body, s) in LAYOUTS:
        m = Model(Params(leg_com=r, J_Bs=jb), Reading(leg=leg, body=body, phase_sign=s))
        for _ in range(4000):
            z = (float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-1.0, 1.0)),
                 float(rng.uniform(0.0, TWO_PI)))
            if m.iterate(*z, n=2).n_ok == 2:
                break
        else:
            raise AssertionError(f"no release leaps twice at leg_com {r}, J_Bs {jb}")
        out[(r, jb)] = (m, z, m.trajectory(*z, n_leaps=2, dt=LAYOUT_DT))
    return out


def _cross_rows(u, v):
    return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]


def _flight_segments(tr):
    """Index arrays of the flight samples of each leap (stance == 0), at least 30 samples."""
    segs = []
    for i in np.unique(tr.leap):
        idx = np.flatnonzero((tr.leap == i) & (tr.stance == 0))
        if len(idx) >= 30:
            assert np.all(np.diff(idx) == 1)
            segs.append(idx)
    return segs


@pytest.mark.parametrize(("r", "jb"), [x[:2] for x in LAYOUTS], ids=lambda v: f"{v}")
def test_layout_flight_momentum_and_parabola(layout_flights, r, jb):
    """The leg's mass at K = P + r (J - P) off the joint, a body inertia J_B': along the flight
    samples of Model.trajectory (real frame, 2 leaps), the centre of mass C = M'K + m'B is a
    parabola with C'' = -g' y (a quadratic fit: residual 1e-12, coefficients 1e-12), and the
    angular momentum about it, H_c = M'(K - C) x K' + m'(B - C) x B' + J' theta' + J_B' beta',
    is constant (1e-12; measured 2e-14), with the rates theta' and beta' = theta' + s phi'
    confirmed by 5-point differences of the sampled angles (1e-7, the stencil's error). In the
    first flight C, V_C and H_c at the release equal the SciPy reference's release state (1e-12,
    independent code)."""
    from dsac.reference import flight as rflight
    from dsac.reference import geometry as rgeometry

    m, z, tr = layout_flights[(r, jb)]
    q = m.q
    Mj, mb, L, l, Jl, A, s = q[Q_MJ], q[Q_MB], q[Q_L], q[Q_LB], q[Q_J], q[Q_A], q[Q_S]
    JB = jb * m.params.L_s**2
    d = (1.0 - r) * L  # from the leg's mass K back to the joint
    t = tr.t
    assert np.abs(tr.phi - A * np.sin(z[2] + t)).max() < 1e-13  # the real drive phase
    P = np.column_stack([tr.tip_x, tr.tip_y])
    J = np.column_stack([tr.joint_x, tr.joint_y])
    B = np.column_stack([tr.body_x, tr.body_y])
    segs = _flight_segments(tr)
    assert len(segs) == 2
    for k, idx in enumerate(segs):
        eL, eB = (J[idx] - P[idx]) / L, (B[idx] - J[idx]) / l
        for e in (eL, eB):  # the links keep their lengths
            assert np.abs(np.hypot(*e.T) - 1).max() < 1e-13
        Kp = P[idx] + r * (J[idx] - P[idx])
        C = Mj * Kp + mb * B[idx]
        tt = t[idx] - t[idx[0]]
        for axis, curvature in ((0, 0.0), (1, -q[Q_GAMMA])):
            coef, res, *_ = np.polyfit(tt, C[:, axis], 2, full=True)
            fit = np.polyval(coef, tt)
            assert np.abs(C[:, axis] - fit).max() < 1e-12
            assert abs(2 * coef[0] - curvature) < 1e-12
        VC = np.column_stack([np.polyval(np.polyder(np.polyfit(tt, C[:, a], 2)), tt)
                              for a in (0, 1)])
        thd = tr.theta_dot[idx]
        bd = thd + s * A * np.cos(z[2] + t[idx])
        # the rates against differences of the sampled angles (interior samples)
        ang_L = np.unwrap(np.arctan2(-eL[:, 0], eL[:, 1]))
        ang_B = np.unwrap(np.arctan2(-eB[:, 0], eB[:, 1]))
        for ang, rate in ((ang_L, thd), (ang_B, bd)):
            fd = (-ang[4:] + 8 * ang[3:-1] - 8 * ang[1:-3] + ang[:-4]) / (12 * LAYOUT_DT)
            assert np.abs(fd - rate[2:-2]).max() < 1e-7  # the stencil's own error, h^4
        R = B[idx] - Kp  # K - C = -m'R, B - C = M'R
        assert np.abs(R - (d * eL + l * eB)).max() < 1e-13
        dR = d * _rot(eL) * thd[:, None] + l * _rot(eB) * bd[:, None]
        vK, vB = VC - mb * dR, VC + Mj * dR
        hc = Mj * _cross_rows(Kp - C, vK) + mb * _cross_rows(B[idx] - C, vB) + Jl * thd + JB * bd
        assert np.abs(hc - hc[0]).max() < 1e-12, np.abs(hc - hc[0]).max()
        if k == 0:
            leg, body, sign = next(x[2] for x in LAYOUTS if x[:2] == (r, jb))
            p = rgeometry._make_model(*(getattr(m.params, n) for n in
                                        ("A", "gamma", "l_s", "m_s", "L_s", "J_Ls")),
                                      leg, body, sign, 1.0, r, jb)
            y0 = rflight._release_state(p, z[0], z[1], z[2])
            assert np.abs(C[0] - y0[0:2]).max() < 1e-12
            assert np.abs(VC[0] - y0[2:4]).max() < 1e-10
            assert abs(hc[0] - rflight._flight_H_c(p, z[2], y0)) < 1e-12


@pytest.mark.parametrize(("r", "jb"), [x[:2] for x in LAYOUTS], ids=lambda v: f"{v}")
def test_layout_flight_equals_6d_lagrangian(layout_flights, free_robot_equations, r, jb):
    """Off the default layout the flight's theta follows from a quadrature (no closed form): its
    first flight in Model.trajectory (theta, joint) equals an integration of the free robot's
    6-D Euler-Lagrange equations (sympy, leg's mass at K, J' about K, J_B' about B; solve_ivp
    rtol 1e-12) to 1e-10, and the 6-D tip reaches the far wall at the leap's flight time
    (1e-10)."""
    m, z, tr = layout_flights[(r, jb)]
    q = m.q
    th0, thd0, tau0 = z
    t_flight = m.leap(*z).flight_time
    rhs, z0 = _free_robot(free_robot_equations, q, th0, thd0, r, jb * m.params.L_s**2)
    idx = _flight_segments(tr)[0]
    ts = tr.t[idx][::40]
    sol = solve_ivp(rhs, (tau0, tau0 + t_flight), z0,
                    method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    assert sol.success
    for t in ts:
        x, y, th = sol.sol(tau0 + t)[0:3]
        k = int(round(t / LAYOUT_DT))
        assert abs(th - tr.theta[k]) < 1e-10
        assert abs(x - tr.joint_x[k]) < 1e-10 and abs(y - tr.joint_y[k]) < 1e-10
    yy = sol.sol(tau0 + t_flight)
    tip_x = yy[0] + q[Q_L] * math.sin(yy[2] + q[Q_A0])
    v = rhs(tau0 + t_flight, yy)
    tip_vx = v[0] + q[Q_L] * math.cos(yy[2] + q[Q_A0]) * v[2]
    assert abs(tip_x + 0.5 * q[Q_WALL_GAP]) / abs(tip_vx) < 1e-10


# --------------------------------------------------------------------------------------------
# impact
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
@pytest.mark.parametrize("g", GEOMETRIES, ids=_gid)
def test_impact_conserves_momentum_about_contact(g, flights):
    """H_P before the impact, M'(J-P) x J' + m'(B-P) x B' + J' theta'- (flight velocities),
    equals H_c + (C-P) x V_C, and equals H_P after the impact both from the pinned robot's
    point-mass velocities and as I_P theta'+ + m'(l'^2 + L'l'c) s phi' (docs/MODEL.md §5), to
    1e-12."""
    m, found = flights[g]
    q = m.q
    Mj, mb, L, l, Jl, s = q[Q_MJ], q[Q_MB], q[Q_L], q[Q_LB], q[Q_J], q[Q_S]
    for tau0, th0, thd0 in found:
        hc, at = _points(q, tau0, th0, thd0)
        _hc, cx0, cy0, vx0, vy0 = K.flight_state(tau0, th0, thd0, q)
        status, t, th_hit, thd_plus, _climb, _flags = K.flight(tau0, th0, thd0, q)
        assert status == K.OK
        p = at(t)
        assert p[0] == pytest.approx(th_hit, abs=1e-14)
        P, J, B, C = p[4:6], p[6:8], p[8:10], p[2:4]
        phid = q[Q_A] * math.cos(t)
        aL, aB = th_hit + q[Q_A0], th_hit + q[Q_A0] + q[Q_B0] + s * q[Q_A] * math.sin(t)
        # before: velocities of the free flight
        VC = np.array([vx0, vy0 - q[Q_GAMMA] * (t - tau0)])
        thd_minus, bd = p[1], p[11]
        vJ = VC - mb * l * _n(aB) * bd
        vB = vJ + l * _n(aB) * bd
        hp_before = Mj * _cross(J - P, vJ) + mb * _cross(B - P, vB) + Jl * thd_minus
        assert hp_before == pytest.approx(hc + _cross(C - P, VC), abs=1e-12)
        # after: the tip is pinned at P
        vJp = L * _n(aL) * thd_plus
        vBp = vJp + l * _n(aB) * (thd_plus + s * phid)
        hp_after = Mj * _cross(J - P, vJp) + mb * _cross(B - P, vBp) + Jl * thd_plus
        c = math.cos(aB - aL)
        ip = (Mj + mb) * L**2 + Jl + mb * l**2 + 2 * mb * L * l * c
        hp_formula = ip * thd_plus + mb * (l**2 + L * l * c) * s * phid
        assert hp_after == pytest.approx(hp_before, abs=1e-12)
        assert hp_formula == pytest.approx(hp_before, abs=1e-12)


# --------------------------------------------------------------------------------------------
# mirror
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
@pytest.mark.parametrize("layout", [(1.0, 0.0), (0.6, 0.02)], ids=lambda v: f"r{v[0]}-JB{v[1]}")
@pytest.mark.parametrize("g", GEOMETRIES, ids=_gid)
def test_equations_mirror_equivariant(g, layout):
    """The mirror x -> -x maps every angle a -> -a, i.e. theta -> -theta and phi -> -phi, and
    phi(tau + pi) = -phi(tau): so theta''(tau + pi, -theta, -theta') = -theta''(tau, theta,
    theta') and the wall force mirrors, (lambda_n, lambda_t) -> (-lambda_n, lambda_t); and the
    robot of phase sign -s at tau is the robot of +s at tau + pi (1e-13); with the leg's mass at
    the joint and off it (r = 0.6, J_Bs = 0.02)."""
    pk = dict(A=1.1, l_s=0.9, J_Ls=0.004, leg_com=layout[0], J_Bs=layout[1])
    q = Model(Params(**pk), Reading(leg=g[0], body=g[1], phase_sign=g[2])).q
    qm = Model(Params(**pk), Reading(leg=g[0], body=g[1], phase_sign=-g[2])).q
    rng = np.random.default_rng(5)
    for tau, th, thd, thdd in rng.uniform([0, -3, -2, -2], [TWO_PI, 3, 2, 2], (50, 4)):
        a = K.stance_accel(tau, th, thd, q)
        assert K.stance_accel(tau + math.pi, -th, -thd, q) == pytest.approx(-a, abs=1e-13)
        assert K.stance_accel(tau + math.pi, th, thd, qm) == pytest.approx(a, abs=1e-13)
        ln, lt = K.wall_force(tau, th, thd, thdd, q)
        ln_m, lt_m = K.wall_force(tau + math.pi, -th, -thd, -thdd, q)
        assert ln_m == pytest.approx(-ln, abs=1e-13) and lt_m == pytest.approx(lt, abs=1e-13)


@pytest.mark.nojit
@pytest.mark.parametrize("g", GEOMETRIES, ids=_gid)
@pytest.mark.parametrize("gap", (1.0, 2.0))
def test_mirrored_robot_commutes_with_map(g, gap, flights):
    """The phase-sign mirror: P_{-s}(theta, theta', tau) = P_s(theta, theta', tau + pi) - (0, 0,
    pi) for the contact release (1e-9, same status and flags), and the flight (time, climb) is
    the same for the paper release (whose stances end at different phases)."""
    _m, found = flights[g]
    for rel in ("contact", "paper"):
        mk = {s: Model(Params(A=1.0), Reading(leg=g[0], body=g[1], phase_sign=s, wall_gap=gap,
                                              release=rel)) for s in (1, -1)}
        s = g[2]
        for tau0, th0, thd0 in found:
            a = mk[-s].leap(th0, thd0, tau0)
            b = mk[s].leap(th0, thd0, tau0 + math.pi)
            assert a.status == b.status
            if a.status != "ok":
                continue
            assert a.flight_time == pytest.approx(b.flight_time, abs=1e-9)
            assert a.climb == pytest.approx(b.climb, abs=1e-9)
            if rel == "contact":
                assert set(a.flags) == set(b.flags)
                assert a.theta == pytest.approx(b.theta, abs=1e-9)
                assert a.theta_dot == pytest.approx(b.theta_dot, abs=1e-9)
                d = (a.tau - (b.tau - math.pi) + math.pi) % TWO_PI - math.pi
                assert abs(d) < 1e-9


@pytest.mark.parametrize(("r", "jb"), [x[:2] for x in LAYOUTS], ids=lambda v: f"{v}")
def test_mirrored_robot_commutes_with_map_mass_layout(layout_flights, r, jb):
    """The phase-sign mirror with the leg's mass off the joint and a body inertia: P_{-s}(theta,
    theta', tau + pi) = P_s(theta, theta', tau) + (0, 0, pi) for the contact release, same
    status and flags, to 1e-9 (at the release of each layout's flights)."""
    m, z, _tr = layout_flights[(r, jb)]
    leg, body, s = next(x[2] for x in LAYOUTS if x[:2] == (r, jb))
    mk = {sg: Model(m.params, Reading(leg=leg, body=body, phase_sign=sg, release="contact"))
          for sg in (1, -1)}
    a = mk[-s].leap(z[0], z[1], z[2] + math.pi)
    b = mk[s].leap(z[0], z[1], z[2])
    assert a.status == b.status == "ok"
    assert set(a.flags) == set(b.flags)
    for key in ("theta", "theta_dot", "flight_time", "climb", "stance_time"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), abs=1e-9), key
    assert abs((a.tau - (b.tau + math.pi) + math.pi) % TWO_PI - math.pi) < 1e-9


@pytest.mark.nojit
@pytest.mark.parametrize("z0", [GAIT, (-0.35, 0.33)], ids=["gait", "near-gait"])
def test_flip_equals_real_frame_stance(z0):
    """The flip is the mirror: integrate the stance in the real frame on the left wall (same
    theta equation, solve_ivp) from the kernel's unflipped impact state (tau_hit, theta_hit,
    theta'+) to the real-frame release tau = pi (mod 2 pi), mirror it, and get the kernel's
    map (1e-9). There the left wall pushes toward +x (F_x > 0), the mirror of the flipped
    frame's lambda_n < 0."""
    th0, thd0 = z0
    m = Model()
    q = m.q
    status, t_hit, th_hit, thd_plus, _climb, _flags = K.flight(0.0, th0, thd0, q)
    assert status == K.OK
    t_rel = math.pi + TWO_PI * math.ceil((t_hit - math.pi) / TWO_PI)  # first pi + 2k pi after
    assert t_hit < t_rel <= t_hit + TWO_PI
    sol = solve_ivp(lambda t, y: [y[1], K.stance_accel(t, y[0], y[1], q)], (t_hit, t_rel),
                    [th_hit, thd_plus], method="DOP853", rtol=1e-12, atol=1e-13)
    th_real, thd_real = sol.y[:, -1]
    r = m.leap(th0, thd0, 0.0)
    assert r.theta == pytest.approx(-th_real, abs=1e-9)
    assert r.theta_dot == pytest.approx(-thd_real, abs=1e-9)
    assert r.stance_time == pytest.approx(t_rel - t_hit, abs=1e-12)
    a = K.stance_accel(t_rel, th_real, thd_real, q)
    fx_real = K.wall_force(t_rel, th_real, thd_real, a, q)[0]
    fx_flip = K.wall_force(t_rel + math.pi, -th_real, -thd_real, -a, q)[0]
    assert fx_flip == pytest.approx(-fx_real, abs=1e-12)
    assert fx_real > 0.0 > fx_flip


# --------------------------------------------------------------------------------------------
# stance integrator convergence
# --------------------------------------------------------------------------------------------
CONVERGENCE_STATES = [
    ("paper", (*GAIT, 0.0)),
    ("paper", (-0.5, 0.2, 0.0)),
    ("contact", (*GAIT, 0.0)),
    ("contact", (-0.2673241663000548, 0.2743356177227444, 0.35647361365040453)),
]


@pytest.mark.nojit
@pytest.mark.parametrize(("release", "z"), CONVERGENCE_STATES)
def test_stance_tolerance_convergence(release, z):
    """Halving rtol (atol = rtol/100) changes the leap's state (theta, theta', tau, stance time)
    by less than rtol, and the state is within rtol of the rtol = 1e-13 answer, for rtol from
    1e-6 to 1e-12."""
    def state(rtol):
        m = Model(reading=Reading(release=release), options=Options(rtol=rtol, atol=rtol * 1e-2))
        r = m.leap(*z)
        assert r.status == "ok"
        return np.array([r.theta, r.theta_dot, r.tau, r.stance_time])

    best = state(1e-13)
    for rtol in 10.0 ** -np.arange(6, 13):
        a, b = state(rtol), state(rtol / 2)
        assert np.abs(a - b).max() < rtol, rtol
        assert np.abs(a - best).max() < rtol, rtol


def test_fixed_point_converges_with_tolerance():
    """The period-1 fixed point at rtol 1e-8, 1e-10, 1e-12 approaches the rtol 1e-13 one: the
    default rtol 1e-10 gives it to 1e-9 (Newton on the map, central-difference Jacobian)."""
    def fixed_point(rtol):
        m = Model(options=Options(rtol=rtol, atol=rtol * 1e-2))
        z = np.array(GAIT)
        for _ in range(20):
            jac = np.empty((2, 2))
            for j in range(2):
                dz = np.zeros(2)
                dz[j] = 1e-6
                jac[:, j] = (m.map(z + dz).z - m.map(z - dz).z) / 2e-6
            step = np.linalg.solve(np.eye(2) - jac, z - m.map(z).z)
            z = z - step
            if np.abs(step).max() < 1e-15:
                break
        return z

    best = fixed_point(1e-13)
    errs = {rtol: np.abs(fixed_point(rtol) - best).max() for rtol in (1e-8, 1e-10, 1e-12)}
    assert errs[1e-8] < 1e-7
    assert errs[1e-10] < 1e-9
    assert errs[1e-12] < 1e-11
