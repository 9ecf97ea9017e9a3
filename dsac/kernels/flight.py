"""Flight (docs/MODEL.md §4-§5): the closed-form flow from a release, the wall guard that
finds where it ends, the impact on the far wall and the flip back onto the right wall."""

from __future__ import annotations

import math
from collections import namedtuple

from numba import njit

from ..params import (
    Q_A,
    Q_A0,
    Q_B0,
    Q_BDEPTH,
    Q_D,
    Q_DL,
    Q_DTG,
    Q_FLIM,
    Q_G,
    Q_J,
    Q_JB,
    Q_KB,
    Q_L,
    Q_LB,
    Q_LE,
    Q_MB,
    Q_MJ,
    Q_MU,
    Q_S,
)
from .equations import (
    _WALL_EPS,
    BLOCKED,
    F_TIP_INTO_WALL,
    NO_WALL,
    NONFINITE,
    OK,
    TWO_PI,
    _crossing_flags,
    coupling,
    flight_inertia,
    flight_integrals,
    inertia,
    joint_angle,
    links,
)

#: Angles and positions in flight (COM C, tip P, joint J, body B), the tip's x velocity and
#: beta' = theta' + s phi'.
FlightPoints = namedtuple("FlightPoints", ("theta", "theta_dot", "com_x", "com_y", "tip_x", "tip_y",
                                           "joint_x", "joint_y", "body_x", "body_y", "tip_x_dot",
                                           "beta_dot"))


@njit(cache=True, error_model="numpy")
def flight_angles(tau, theta, theta_dot, q):
    """The robot's angles at tau with leg angle theta and theta' (docs/MODEL.md §2): (phi, phi',
    sin aL, cos aL, sin beta, cos beta, beta') with aL = theta + a0, beta = aL + b0 + s phi the
    body's direction and beta' = theta' + s phi'."""
    s = q[Q_S]
    phi, phid, _phidd = joint_angle(tau, q)
    aL = theta + q[Q_A0]
    beta = aL + q[Q_B0] + s * phi
    return (phi, phid, math.sin(aL), math.cos(aL), math.sin(beta), math.cos(beta),
            theta_dot + s * phid)


@njit(cache=True, error_model="numpy")
def flight_state(tau0, theta0, theta_dot0, q):
    """Constants of a flight released at tau0 with the tip at rest at (D/2, 0).

    Returns (H_c, Cx0, Cy0, Vx0, Vy0): angular momentum about the COM and the COM's position
    and velocity at release.
    """
    _mj, ms, _L, l = links(q)
    phi, _phid, sl, cl, sb, cb, bd = flight_angles(tau0, theta0, theta_dot0, q)
    # C = P + L_e e(aL) + ms l e(beta), L_e = (M' r + m') L'; velocities with the tip at rest
    le = q[Q_LE]
    cx = 0.5 * q[Q_D] - le * sl - ms * l * sb
    cy = le * cl + ms * l * cb
    vx = -le * cl * theta_dot0 - ms * l * cb * bd
    vy = -le * sl * theta_dot0 - ms * l * sb * bd
    # H_c = J' theta' + J_B' beta' + mu (l^2 beta' + d^2 theta' + d l c (theta' + beta')); the
    # terms past the first two are 0 for today's model (leg mass at the joint, point body)
    d = q[Q_DL]
    c = q[Q_KB] * math.cos(phi)
    hc = (q[Q_J] * theta_dot0 + q[Q_MU] * l * l * bd
          + (q[Q_JB] * bd + q[Q_MU] * d * (d * theta_dot0 + l * c * (theta_dot0 + bd))))
    return hc, cx, cy, vx, vy


@njit(cache=True, error_model="numpy")
def flight_theta(tau, tau0, theta0, hc, q):
    """theta(tau), theta'(tau) in flight (docs/MODEL.md §4): closed form with the leg's mass at
    the joint, theta0 + H_c dF - s dW (:func:`flight_integrals`) otherwise."""
    s = q[Q_S]
    if q[Q_DL] == 0.0:
        A = q[Q_A]
        ml2 = q[Q_MU] * q[Q_LB] ** 2 + q[Q_JB]
        den = q[Q_J] + ml2
        th = theta0 + (hc * (tau - tau0) - ml2 * s * A * (math.sin(tau) - math.sin(tau0))) / den
        thd = (hc - ml2 * s * A * math.cos(tau)) / den
        return th, thd
    df, dw, r1, r2 = flight_integrals(tau, tau0, q)
    return theta0 + hc * df - s * dw, hc * r1 - s * r2


@njit(cache=True, error_model="numpy")
def flight_points(tau, tau0, theta0, hc, cx0, cy0, vx0, vy0, q):
    """Angles and positions in flight at tau: a :data:`FlightPoints`."""
    _mj, ms, L, l = links(q)
    dt = tau - tau0
    th, thd = flight_theta(tau, tau0, theta0, hc, q)
    _phi, _phid, sl, cl, sb, cb, bd = flight_angles(tau, th, thd, q)
    md = q[Q_MJ] * q[Q_DL]  # J = C + M'd e(aL) - ms l e(beta)
    cx = cx0 + vx0 * dt
    cy = cy0 + vy0 * dt - 0.5 * q[Q_G] * dt * dt
    jx = cx + ms * l * sb - md * sl
    jy = cy - ms * l * cb + md * cl
    px = jx + L * sl
    py = jy - L * cl
    bx = jx - l * sb
    by = jy + l * cb
    pxd = vx0 + ms * l * cb * bd + q[Q_LE] * cl * thd
    return FlightPoints(th, thd, cx, cy, px, py, jx, jy, bx, by, pxd, bd)


@njit(cache=True, error_model="numpy")
def _flight_grid_point(tau, st, tau0, th0, hc, c1, c2, st0, cx0, vx0, q):
    """Tip, joint and body x in flight at tau, st = sin(tau) (3 transcendental calls, no
    division with the leg's mass at the joint): the wall guard.

    With the leg's mass at the joint theta(tau) = th0 + c1 (tau - tau0) - c2 (sin tau -
    sin tau0), c1 = H_c/(J' + N), c2 = N s A/(J' + N), st0 = sin(tau0) (flight_theta, factored).
    """
    if q[Q_DL] == 0.0:
        aL = th0 + c1 * (tau - tau0) - c2 * (st - st0) + q[Q_A0]
    else:
        aL = flight_theta(tau, tau0, th0, hc, q)[0] + q[Q_A0]
    sb = math.sin(aL + q[Q_B0] + q[Q_S] * q[Q_A] * st)
    sl = math.sin(aL)
    jx = cx0 + vx0 * (tau - tau0) + q[Q_MB] * q[Q_LB] * sb - q[Q_MJ] * q[Q_DL] * sl
    return jx + q[Q_L] * sl, jx, jx - q[Q_LB] * sb


@njit(cache=True, error_model="numpy")
def _tip_x_accel_at_release(tau0, theta0, theta_dot0, q):
    """Tip acceleration along x just after release (tip at rest): > 0 moves into the wall."""
    s = q[Q_S]
    _mj, ms, _L, l = links(q)
    phi, phid, sl, cl, sb, cb, bd = flight_angles(tau0, theta0, theta_dot0, q)
    phidd = -phi
    if q[Q_DL] == 0.0:
        ml2 = q[Q_MU] * l * l + q[Q_JB]
        thdd = -ml2 * s * phidd / (q[Q_J] + ml2)
    else:  # d/dtau of theta' = (H_c - N s phi')/I_c
        ic, n, ic_t, n_t = flight_inertia(tau0, q)
        thdd = -(n_t * s * phid + n * s * phidd + ic_t * theta_dot0) / ic
    bdd = thdd + s * phidd
    # P_x = C_x + ms l sin(beta) + L_e sin(aL), C_x'' = 0
    return (ms * l * (cb * bdd - sb * bd * bd)
            + q[Q_LE] * (cl * thdd - sl * theta_dot0 * theta_dot0))


@njit(cache=True, error_model="numpy")
def wall_guard(tau0, theta0, theta_dot0, flow, q):
    """Where the flight from a release at tau0 ends (docs/MODEL.md §4, §7): at the first crossing
    of the far wall's plane by the tip, P_x = -D/2 (status ok), where the tip is deeper than
    ``blocked_depth`` in the wall it leaves (blocked; with depth 0, as soon as its acceleration
    at release points into that wall), or at ``flight_limit`` (no_wall). ``flow`` is
    :func:`flight_state`'s.

    A grid of step ``flight_grid`` brackets the crossing, Newton on the analytic P_x' refines it.
    Returns (status, t, theta, Cx, Cy, Px, Py, flags) at the end (NaN positions unless ok).
    """
    nan = math.nan
    half = 0.5 * q[Q_D]
    depth_max = q[Q_BDEPTH]
    if depth_max == 0.0 and _tip_x_accel_at_release(tau0, theta0, theta_dot0, q) > 0.0:
        return BLOCKED, tau0, nan, nan, nan, nan, nan, F_TIP_INTO_WALL
    hc, cx0, cy0, vx0, vy0 = flow
    ml2 = q[Q_MU] * q[Q_LB] ** 2 + q[Q_JB]
    c1 = hc / (q[Q_J] + ml2)
    c2 = ml2 * q[Q_S] * q[Q_A] / (q[Q_J] + ml2)
    st0 = math.sin(tau0)
    dtg = q[Q_DTG]
    t_end = tau0 + q[Q_FLIM]
    # sin(tau) on the grid by rotation (rounding grows ~1 ulp per point: <= 1e-13 at the
    # flight limit; the bracket only needs its sign, Newton then uses exact values)
    sd = math.sin(dtg)
    cd = math.cos(dtg)
    sk = st0
    ck = math.cos(tau0)
    flags = 0
    # bracket the first crossing of P_x = -D/2 on a grid
    ta = tau0
    ga = q[Q_D]
    tb = tau0
    gb = ga
    found = False
    k = 0
    while True:
        k += 1
        tb = tau0 + k * dtg
        sk, ck = sk * cd + ck * sd, ck * cd - sk * sd
        if tb > t_end:
            tb = t_end
            sk = math.sin(tb)
        px, xj, xb = _flight_grid_point(tb, sk, tau0, theta0, hc, c1, c2, st0, cx0, vx0, q)
        gb = px + half
        flags |= _crossing_flags(xj, xb, half)
        if not math.isfinite(gb):
            return NONFINITE, tb, nan, nan, nan, nan, nan, flags
        depth = px - half  # > 0: the tip is inside the wall it leaves
        if depth > _WALL_EPS:
            flags |= F_TIP_INTO_WALL
            if depth > depth_max:
                return BLOCKED, tb, nan, nan, nan, nan, nan, flags
        if gb <= 0.0:
            found = True
            break
        if tb >= t_end:
            break
        ta = tb
        ga = gb
    if not found:
        return NO_WALL, t_end, nan, nan, nan, nan, nan, flags
    # refine: Newton on the analytic derivative, safeguarded by the bracket [ta, tb]
    t = tb - gb * (tb - ta) / (gb - ga)
    r = flight_points(t, tau0, theta0, hc, cx0, cy0, vx0, vy0, q)  # r always holds the points at t
    for _ in range(60):
        g = r.tip_x + half
        if g > 0.0:
            ta = t
        else:
            tb = t
        dg = r.tip_x_dot
        if g == 0.0:
            break
        tn = t - g / dg if dg != 0.0 else 0.5 * (ta + tb)
        if abs(tn - t) < 1e-15 * max(1.0, abs(t)):  # converged (test before the bracket:
            break  # a last Newton step of one ulp may land on the bracket's end)
        if not (ta < tn < tb):
            tn = 0.5 * (ta + tb)
        t = tn
        r = flight_points(t, tau0, theta0, hc, cx0, cy0, vx0, vy0, q)
        if tb - ta < 1e-15 * max(1.0, abs(t)):
            break
    flags |= _crossing_flags(r.joint_x, r.body_x, half)
    return OK, t, r.theta, r.com_x, r.com_y, r.tip_x, r.tip_y, flags


@njit(cache=True, error_model="numpy")
def impact(t, tau0, flow, cx, cy, px, py, q):
    """theta' just after the tip sticks to the far wall at t (docs/MODEL.md §5): the angular
    momentum about the new contact point P, H_P = H_c + (C - P) x V_C (total mass 1), is
    conserved; (Cx, Cy, Px, Py) at t are :func:`wall_guard`'s."""
    hc, _cx0, _cy0, vx0, vy0 = flow
    vx = vx0
    vy = vy0 - q[Q_G] * (t - tau0)
    hp = hc + (cx - px) * vy - (cy - py) * vx
    s = q[Q_S]
    phi, phid, _phidd = joint_angle(t, q)
    c = math.cos(q[Q_B0] + s * phi)
    return (hp - coupling(c, q) * s * phid) / inertia(c, q)


@njit(cache=True, error_model="numpy")
def flip(t_hit, theta, theta_dot):
    """Mirror about the centre line (docs/MODEL.md §5): the robot again stands on the right wall.
    x -> -x, theta -> -theta, theta' -> -theta', and the frame phase moves on by pi (reduced
    into [0, 2 pi)). Returns (tau, theta, theta') at landing."""
    return (t_hit + math.pi) % TWO_PI, -theta, -theta_dot


@njit(cache=True, error_model="numpy")
def flight(tau0, theta0, theta_dot0, q):
    """Flight, wall guard and impact in one call (the tests' view of docs/MODEL.md §4-§5).

    Returns (status, t_hit, theta_hit, theta_dot_plus, climb, flags): the impact time, the
    angle and the post-impact angular velocity, both *before* the flip; (theta0, theta_dot0,
    0) in their place unless the status is ok.
    """
    flow = flight_state(tau0, theta0, theta_dot0, q)
    st, t, th, cx, cy, px, py, flags = wall_guard(tau0, theta0, theta_dot0, flow, q)
    if st != OK:
        return st, t, theta0, theta_dot0, 0.0, flags
    return OK, t, th, impact(t, tau0, flow, cx, cy, px, py, q), py, flags
