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
    Q_COS_B0,
    Q_DL,
    Q_FLIGHT_GRID,
    Q_FLIM,
    Q_GAMMA,
    Q_J,
    Q_JB,
    Q_L,
    Q_LB,
    Q_LE,
    Q_MB,
    Q_MJ,
    Q_MU,
    Q_S,
    Q_WALL_GAP,
)
from .equations import (
    _WALL_EPS,
    BLOCKED,
    F_BODY_CROSSES,
    F_JOINT_CROSSES,
    F_TIP_INTO_WALL,
    NO_WALL,
    NONFINITE,
    OK,
    _crossing_flags,
    coupling,
    flight_inertia,
    flight_integrals,
    inertia,
    joint_angle,
    links,
    wrap_2pi,
)

#: Angles and positions in flight (COM C, tip P, joint J, body B), the tip's x velocity and
#: beta' = theta' + s phi'.
FlightPoints = namedtuple("FlightPoints", ("theta", "theta_dot", "com_x", "com_y", "tip_x", "tip_y",
                                           "joint_x", "joint_y", "body_x", "body_y", "tip_x_dot",
                                           "beta_dot"))
#: Where the wall guard ends a flight (:func:`wall_guard`): its status, the frame phase t, and at
#: t theta, the centre of mass C and the tip P (NaN unless ok), the flags of the flight.
Guard = namedtuple("Guard", ("status", "t", "theta", "com_x", "com_y", "tip_x", "tip_y", "flags"))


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
    cx = 0.5 * q[Q_WALL_GAP] - le * sl - ms * l * sb
    cy = le * cl + ms * l * cb
    vx = -le * cl * theta_dot0 - ms * l * cb * bd
    vy = -le * sl * theta_dot0 - ms * l * sb * bd
    # H_c = J' theta' + J_B' beta' + mu (l^2 beta' + d^2 theta' + d l c (theta' + beta')); the
    # terms past the first two are 0 at the default mass layout (leg mass at the joint, point
    # body)
    d = q[Q_DL]
    c = q[Q_COS_B0] * math.cos(phi)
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
    cy = cy0 + vy0 * dt - 0.5 * q[Q_GAMMA] * dt * dt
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


_GUARD_SUB = 8  # grid steps per screened interval of the wall guard (Hermite screen)
_SCREEN_TOL = 1e-12  # the screen's margin for rounding (positions are O(1))
# the outcomes of one grid point of the wall guard
_G_ON, _G_FOUND, _G_NONFINITE, _G_BLOCKED, _G_END = range(5)


@njit(cache=True, error_model="numpy")
def _grid_point_check(tb, px, xj, xb, flags, half, depth_max, t_end):
    """One point of the wall guard's grid (P_x, joint and body x at tb): (outcome, flags).
    The far wall reached (g <= 0) is _G_FOUND; the flight limit reached is _G_END."""
    gb = px + half
    flags |= _crossing_flags(xj, xb, half)
    if not math.isfinite(gb):
        return _G_NONFINITE, flags
    depth = px - half  # > 0: the tip is inside the wall it leaves
    if depth > _WALL_EPS:
        flags |= F_TIP_INTO_WALL
        if depth > depth_max:
            return _G_BLOCKED, flags
    if gb <= 0.0:
        return _G_FOUND, flags
    if tb >= t_end:
        return _G_END, flags
    return _G_ON, flags


@njit(cache=True, error_model="numpy")
def _grid_scan(k, sk, ck, ta, ga, flags, tau0, theta0, hc, c1, c2, st0, cx0, vx0, t_end, q):
    """The wall guard's grid from point k + 1 on, every point evaluated (sk, ck = sin, cos of
    point k's tau; sin tau on the grid by rotation: rounding grows ~1 ulp per point, <= 1e-13
    at the flight limit; the bracket only needs its sign, Newton then uses exact values).
    Returns (outcome, tb, gb, ta, ga, flags): the last point and the one before it."""
    half = 0.5 * q[Q_WALL_GAP]
    depth_max = q[Q_BDEPTH]
    dtg = q[Q_FLIGHT_GRID]
    sd = math.sin(dtg)
    cd = math.cos(dtg)
    while True:
        k += 1
        tb = tau0 + k * dtg
        sk, ck = sk * cd + ck * sd, ck * cd - sk * sd
        if tb > t_end:
            tb = t_end
            sk = math.sin(tb)
        px, xj, xb = _flight_grid_point(tb, sk, tau0, theta0, hc, c1, c2, st0, cx0, vx0, q)
        out, flags = _grid_point_check(tb, px, xj, xb, flags, half, depth_max, t_end)
        if out != _G_ON:
            return out, tb, px + half, ta, ga, flags
        ta = tb
        ga = px + half


@njit(cache=True, error_model="numpy")
def _guard_node(tau, st, ct, tau0, theta0, c1, c2, st0, cx0, vx0, q):
    """Tip, joint and body x in flight at tau (:func:`_flight_grid_point`'s values, the leg's
    mass at the joint; st, ct = sin, cos tau) and their tau-derivatives: (px, xj, xb, px', xj',
    xb')."""
    aL = theta0 + c1 * (tau - tau0) - c2 * (st - st0) + q[Q_A0]
    sa = q[Q_S] * q[Q_A]
    beta = aL + q[Q_B0] + sa * st
    sb = math.sin(beta)
    sl = math.sin(aL)
    dl = math.cos(aL) * (c1 - c2 * ct)  # d sin(aL) / dtau
    db = math.cos(beta) * (c1 - (c2 - sa) * ct)
    mbl = q[Q_MB] * q[Q_LB]
    jx = cx0 + vx0 * (tau - tau0) + mbl * sb - q[Q_MJ] * q[Q_DL] * sl
    djx = vx0 + mbl * db
    return (jx + q[Q_L] * sl, jx, jx - q[Q_LB] * sb, djx + q[Q_L] * dl, djx,
            djx - q[Q_LB] * db)


@njit(cache=True, error_model="numpy")
def _d4_sin_bound(x1, x2):
    """A bound of |d^4/dtau^4 sin(x(tau))| from a bound x1 of |x'| and x2 of |x''|, |x'''| and
    |x''''| (Faa di Bruno; |sin|, |cos| <= 1)."""
    return x1 ** 4 + 6.0 * x1 * x1 * x2 + 4.0 * x1 * x2 + 3.0 * x2 * x2 + x2


@njit(cache=True, error_model="numpy")
def _hermite3(f0, d0, f1, d1, h, s):
    """The cubic Hermite interpolant on an interval of length h at s in [0, 1]."""
    s1 = 1.0 - s
    return (s1 * s1 * ((1.0 + 2.0 * s) * f0 + s * h * d0)
            + s * s * ((3.0 - 2.0 * s) * f1 - s1 * h * d1))


@njit(cache=True, error_model="numpy")
def _hull(f0, d0, f1, d1, h):
    """(min, max) of the cubic Hermite interpolant's Bernstein coefficients on an interval of
    length h: bounds of the cubic on it."""
    b1 = f0 + h / 3.0 * d0
    b2 = f1 - h / 3.0 * d1
    return min(min(f0, b1), min(b2, f1)), max(max(f0, b1), max(b2, f1))


@njit(cache=True, error_model="numpy")
def _clear(p_lo, p_hi, j_lo, j_hi, b_lo, b_hi, flags, half, depth_max):
    """Whether no test of a grid point (:func:`_grid_point_check`) can fire with the tip, joint
    and body x within these bounds. False when unsure (and for NaN)."""
    if not (p_lo + half > 0.0):  # the far wall may be reached
        return False
    up = p_hi - half  # the deepest the tip may be in the wall it leaves
    if not (up <= _WALL_EPS or ((flags & F_TIP_INTO_WALL) != 0 and up <= depth_max)):
        return False
    lo = -half - _WALL_EPS
    hi = half + _WALL_EPS
    if (flags & F_BODY_CROSSES) == 0 and not (b_hi <= hi and b_lo >= lo):
        return False
    if (flags & F_JOINT_CROSSES) == 0 and not (j_hi <= hi and j_lo >= lo):
        return False
    return True


@njit(cache=True, error_model="numpy")
def _screened_scan(tau0, theta0, hc, c1, c2, st0, cx0, vx0, t_end, q):
    """:func:`_grid_scan` from release with the leg's mass at the joint: the same outcome,
    decided by the same grid points with the same bits, without evaluating the points that
    cannot decide.

    The grid is visited in intervals of _GUARD_SUB steps whose ends are evaluated with their
    tau-derivatives. The cubic Hermite interpolant of each position between the ends, widened
    by its error bound (max |f^(4)| (t - a)^2 (t - b)^2 / 24, f^(4) bounded from the closed-form
    flight, plus a rounding margin), clears the inner points where no test can fire; only
    the others are evaluated. sin tau follows the plain grid's rotation point by point, so
    every evaluated point (and the point before the bracket, evaluated at the end when it was
    cleared) has the plain grid's bits, and so has Newton's start. Near the flight limit the
    plain grid takes over."""
    half = 0.5 * q[Q_WALL_GAP]
    depth_max = q[Q_BDEPTH]
    dtg = q[Q_FLIGHT_GRID]
    m = _GUARD_SUB
    hh = m * dtg
    # the error bounds at (s (1 - s))^2 = 1 of sin(beta) and sin(aL): aL = theta0 + a0 +
    # c1 (tau - tau0) - c2 (sin tau - sin tau0), beta = aL + b0 + s A sin tau
    e2 = abs(c2 - q[Q_S] * q[Q_A])
    h4 = hh ** 4 / 24.0
    eb = _d4_sin_bound(abs(c1) + e2, e2) * h4
    el = _d4_sin_bound(abs(c1) + abs(c2), abs(c2)) * h4
    mbl = abs(q[Q_MB] * q[Q_LB])
    e_px = mbl * eb + abs(q[Q_L]) * el
    e_xj = mbl * eb
    e_xb = abs((q[Q_MB] - 1.0) * q[Q_LB]) * eb
    tol = _SCREEN_TOL
    sd = math.sin(dtg)
    cd = math.cos(dtg)
    sk = st0  # sin, cos tau at grid point k (the plain grid's rotation)
    ck = math.cos(tau0)
    ta = tau0
    ga = q[Q_WALL_GAP]
    s_ta = st0  # sin tau at ta; ga exact unless ta was cleared
    ga_ok = True
    flags = 0
    pa, ja, ba, dpa, dja, dba = _guard_node(tau0, sk, ck, tau0, theta0, c1, c2, st0, cx0, vx0, q)
    k = 0
    while True:
        tn = tau0 + (k + m) * dtg
        if tn > t_end:
            if not ga_ok:
                ga = _flight_grid_point(ta, s_ta, tau0, theta0, hc, c1, c2, st0, cx0, vx0,
                                        q)[0] + half
            return _grid_scan(k, sk, ck, ta, ga, flags, tau0, theta0, hc, c1, c2, st0, cx0,
                              vx0, t_end, q)
        sn, cn = sk, ck
        s_last = sk
        for _i in range(m):
            s_last = sn
            sn, cn = sn * cd + cn * sd, cn * cd - sn * sd
        pb, jb, bb, dpb, djb, dbb = _guard_node(tn, sn, cn, tau0, theta0, c1, c2, st0, cx0,
                                                vx0, q)
        # the whole interval at once: the cubics' hulls widened by the largest error, 1/16
        p_lo, p_hi = _hull(pa, dpa, pb, dpb, hh)
        j_lo, j_hi = _hull(ja, dja, jb, djb, hh)
        b_lo, b_hi = _hull(ba, dba, bb, dbb, hh)
        ep = e_px / 16.0 + tol
        ej = e_xj / 16.0 + tol
        eb_ = e_xb / 16.0 + tol
        if _clear(p_lo - ep, p_hi + ep, j_lo - ej, j_hi + ej, b_lo - eb_, b_hi + eb_, flags,
                  half, depth_max):
            ta = tau0 + (k + m - 1) * dtg
            s_ta = s_last
            ga_ok = False
        else:  # point by point
            si, ci = sk, ck
            for i in range(1, m):
                si, ci = si * cd + ci * sd, ci * cd - si * sd
                tb = tau0 + (k + i) * dtg
                s = i / m
                w = (s * (1.0 - s)) ** 2
                p = _hermite3(pa, dpa, pb, dpb, hh, s)
                xj = _hermite3(ja, dja, jb, djb, hh, s)
                xb = _hermite3(ba, dba, bb, dbb, hh, s)
                ep = e_px * w + tol
                ej = e_xj * w + tol
                eb_ = e_xb * w + tol
                if _clear(p - ep, p + ep, xj - ej, xj + ej, xb - eb_, xb + eb_, flags, half,
                          depth_max):
                    ta = tb
                    s_ta = si
                    ga_ok = False
                    continue
                p, xj, xb = _flight_grid_point(tb, si, tau0, theta0, hc, c1, c2, st0, cx0, vx0,
                                               q)
                out, flags = _grid_point_check(tb, p, xj, xb, flags, half, depth_max, t_end)
                if out != _G_ON:
                    if out == _G_FOUND and not ga_ok:
                        ga = _flight_grid_point(ta, s_ta, tau0, theta0, hc, c1, c2, st0, cx0,
                                                vx0, q)[0] + half
                    return out, tb, p + half, ta, ga, flags
                ta = tb
                ga = p + half
                ga_ok = True
        # the interval's end is a grid point too
        out, flags = _grid_point_check(tn, pb, jb, bb, flags, half, depth_max, t_end)
        if out != _G_ON:
            if out == _G_FOUND and not ga_ok:
                ga = _flight_grid_point(ta, s_ta, tau0, theta0, hc, c1, c2, st0, cx0, vx0,
                                        q)[0] + half
            return out, tn, pb + half, ta, ga, flags
        ta = tn
        ga = pb + half
        ga_ok = True
        k += m
        sk, ck = sn, cn
        pa, ja, ba, dpa, dja, dba = pb, jb, bb, dpb, djb, dbb


@njit(cache=True, error_model="numpy")
def _guard_scan(tau0, theta0, flow, q, screened):
    """The wall guard's grid from a release at tau0: :func:`_screened_scan` (the leg's mass at
    the joint only) or every point (:func:`_grid_scan`). Returns (outcome, tb, gb, ta, ga,
    flags): the point that ended the scan, the grid point before it, the flags."""
    hc, cx0, _cy0, vx0, _vy0 = flow
    ml2 = q[Q_MU] * q[Q_LB] ** 2 + q[Q_JB]
    c1 = hc / (q[Q_J] + ml2)
    c2 = ml2 * q[Q_S] * q[Q_A] / (q[Q_J] + ml2)
    st0 = math.sin(tau0)
    t_end = tau0 + q[Q_FLIM]
    if screened:
        return _screened_scan(tau0, theta0, hc, c1, c2, st0, cx0, vx0, t_end, q)
    return _grid_scan(0, st0, math.cos(tau0), tau0, q[Q_WALL_GAP], 0, tau0, theta0, hc, c1, c2, st0,
                      cx0, vx0, t_end, q)


@njit(cache=True, error_model="numpy")
def wall_guard(tau0, theta0, theta_dot0, flow, q):
    """Where the flight from a release at tau0 ends (docs/MODEL.md §4, §7): at the first crossing
    of the far wall's plane by the tip, P_x = -D/2 (status ok), where the tip is deeper than
    ``blocked_depth`` in the wall it leaves (blocked; with depth 0, as soon as its acceleration
    at release points into that wall), or at ``flight_limit`` (no_wall). ``flow`` is
    :func:`flight_state`'s.

    A grid of step ``flight_grid`` brackets the crossing (with the leg's mass at the joint only
    the points a Hermite screen cannot clear are evaluated, :func:`_screened_scan`), Newton on
    the analytic P_x' refines it.
    Returns a :data:`Guard` at the end (NaN positions unless ok).
    """
    nan = math.nan
    if q[Q_BDEPTH] == 0.0 and _tip_x_accel_at_release(tau0, theta0, theta_dot0, q) > 0.0:
        return Guard(BLOCKED, tau0, nan, nan, nan, nan, nan, F_TIP_INTO_WALL)
    out, tb, gb, ta, ga, flags = _guard_scan(tau0, theta0, flow, q, q[Q_DL] == 0.0)
    if out == _G_NONFINITE:
        return Guard(NONFINITE, tb, nan, nan, nan, nan, nan, flags)
    if out == _G_BLOCKED:
        return Guard(BLOCKED, tb, nan, nan, nan, nan, nan, flags)
    if out == _G_END:
        return Guard(NO_WALL, tau0 + q[Q_FLIM], nan, nan, nan, nan, nan, flags)
    t, r = _refine_crossing(tau0, theta0, flow, tb, gb, ta, ga, q)
    flags |= _crossing_flags(r.joint_x, r.body_x, 0.5 * q[Q_WALL_GAP])
    return Guard(OK, t, r.theta, r.com_x, r.com_y, r.tip_x, r.tip_y, flags)


@njit(cache=True, error_model="numpy")
def _refine_crossing(tau0, theta0, flow, tb, gb, ta, ga, q):
    """The tip's crossing of the far wall's plane, P_x = -D/2, inside the grid's bracket [ta,
    tb] (P_x + D/2 = ga > 0 at ta, gb <= 0 at tb): Newton on the analytic P_x', safeguarded by
    the bracket. Returns (t, the :func:`flight_points` at t)."""
    hc, cx0, cy0, vx0, vy0 = flow
    half = 0.5 * q[Q_WALL_GAP]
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
    return t, r


@njit(cache=True, error_model="numpy")
def impact(t, tau0, flow, cx, cy, px, py, q):
    """theta' just after the tip sticks to the far wall at t (docs/MODEL.md §5): the angular
    momentum about the new contact point P, H_P = H_c + (C - P) x V_C (total mass 1), is
    conserved; (Cx, Cy, Px, Py) at t are :func:`wall_guard`'s."""
    hc, _cx0, _cy0, vx0, vy0 = flow
    vx = vx0
    vy = vy0 - q[Q_GAMMA] * (t - tau0)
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
    return wrap_2pi(t_hit + math.pi), -theta, -theta_dot


@njit(cache=True, error_model="numpy")
def flight(tau0, theta0, theta_dot0, q):
    """Flight, wall guard and impact in one call (the tests' view of docs/MODEL.md §4-§5).

    Returns (status, t_hit, theta_hit, theta_dot_plus, climb, flags): the impact time, the
    angle and the post-impact angular velocity, both *before* the flip; (theta0, theta_dot0,
    0) in their place unless the status is ok.
    """
    flow = flight_state(tau0, theta0, theta_dot0, q)
    g = wall_guard(tau0, theta0, theta_dot0, flow, q)
    if g.status != OK:
        return g.status, g.t, theta0, theta_dot0, 0.0, g.flags
    thd_plus = impact(g.t, tau0, flow, g.com_x, g.com_y, g.tip_x, g.tip_y, q)
    return OK, g.t, g.theta, thd_plus, g.tip_y, g.flags
