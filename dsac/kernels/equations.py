"""The stance equation and the wall force (docs/MODEL.md §3), the table of their time-only
coefficients that the RK stages read instead of calling sin/cos, the joint's and body's
wall-crossing test, and the status codes and flag bits of dsac.params as kernel constants.
Also the pieces flight and stance share: the imposed joint angle (:func:`joint_angle`), the
links' constants (:func:`links`) and the inertia about the tip (:func:`inertia`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..params import (
    FLAG,
    NQ,
    Q_A,
    Q_A0,
    Q_B0,
    Q_COS_A0,
    Q_COS_B0,
    Q_DL,
    Q_FK,
    Q_GAMMA,
    Q_J,
    Q_JB,
    Q_L,
    Q_LB,
    Q_M1,
    Q_M2,
    Q_MB,
    Q_MJ,
    Q_MU,
    Q_NTAB,
    Q_S,
    Q_WALL_GAP,
    STATUS,
)
from .intrinsics import NCHEB, _fma, _horner4
from .table_nodes import (
    FIT,
    INT_TO_NODE,
    INT_WHOLE,
    NODE_COS,
    NODE_SIN,
    NODE_TAU,
    NTAB_INTERVALS,
    TWO_PI,
)

# status codes and flag bits of dsac.params as module constants (numba freezes globals)
OK = STATUS["ok"]
NO_WALL = STATUS["no_wall"]
BLOCKED = STATUS["blocked"]
FALL = STATUS["fall"]
NONFINITE = STATUS["nonfinite"]
FLAGGED = STATUS["flagged"]
NOT_RUN = STATUS["not_run"]
STEP_LIMIT = STATUS["step_limit"]
F_TENSION_LANDING = FLAG["tension_landing"]
F_TENSION_STANCE = FLAG["tension_stance"]
F_BODY_CROSSES = FLAG["body_crosses_wall"]
F_JOINT_CROSSES = FLAG["joint_crosses_wall"]
F_TIP_INTO_WALL = FLAG["tip_into_wall"]

_WALL_EPS = 1e-12  # a point is "past the wall" when beyond it by more than this


@njit(cache=True, error_model="numpy")
def wrap_2pi(x):
    """x % 2 pi, the same bits (a float % in numba costs ~14 ns, a call to fmod; here ~2 ns
    where x lies in [0, 4 pi): the subtraction is exact there, as fmod's result)."""
    if 0.0 < x < TWO_PI:
        return x
    if TWO_PI <= x < 2.0 * TWO_PI:
        return x - TWO_PI
    if x == 0.0:
        return 0.0  # +0, as % gives for -0 too
    return x % TWO_PI


# ----------------------------------------------------------------------------- geometry, stance
@njit(cache=True, error_model="numpy")
def joint_angle(tau, q):
    """The imposed joint angle phi = A sin(tau) and its derivatives: (phi, phi', phi'')."""
    A = q[Q_A]
    phi = A * math.sin(tau)
    return phi, A * math.cos(tau), -phi


@njit(cache=True, error_model="numpy")
def links(q):
    """The links' constants (M', m', L', l'): the joint's and the body's mass, the leg's and
    the body's length (docs/MODEL.md §1)."""
    return q[Q_MJ], q[Q_MB], q[Q_L], q[Q_LB]


@njit(cache=True, error_model="numpy")
def inertia(c, q):
    """I_P, the inertia about the pinned tip, at c = cos(alpha_B - alpha_L) (docs/MODEL.md §3):
    (M' r^2 + m') L'^2 + J' + m' l'^2 + J_B' + 2 m' L' l' c."""
    _mj, mb, L, l = links(q)
    return q[Q_M2] * L * L + q[Q_J] + mb * l * l + q[Q_JB] + 2.0 * (mb * L * l) * c


@njit(cache=True, error_model="numpy")
def coupling(c, q):
    """The coefficient of s phi' in the pinned robot's angular momentum about the tip
    (docs/MODEL.md §3): m'(l'^2 + L'l'c) + J_B'."""
    _mj, mb, L, l = links(q)
    return mb * (l * l + L * l * c) + q[Q_JB]


# ----------------------------------------------------------------------------- flight inertia
# In flight the angular momentum about the centre of mass is H_c = I_c theta' + N s phi' with
# I_c = J' + N + mu d (d + l' c) and N = J_B' + mu l' (l' + d c), d = (1 - r) L' the leg's
# centre of mass's distance from the joint (docs/MODEL.md §4). With d = 0 both are constant and
# theta(tau) has a closed form; otherwise theta = theta0 + H_c dF - s dW with F' = 1/I_c and
# W' = N phi'/I_c, functions of tau alone: tabulated with the stance coefficients (block 2 of
# :func:`build_table`) or, without a table, by Gauss-Legendre quadrature.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)
_GL_PANEL = 0.1  # panels of 12-point Gauss-Legendre: error far below rounding for these integrands


@njit(cache=True, error_model="numpy")
def flight_inertia(tau, q):
    """(I_c, N, dI_c/dtau, dN/dtau) at tau (docs/MODEL.md §4)."""
    l = q[Q_LB]
    mu = q[Q_MU]
    d = q[Q_DL]
    phi, phid, _phidd = joint_angle(tau, q)
    c = q[Q_COS_B0] * math.cos(phi)
    c_t = -q[Q_COS_B0] * math.sin(phi) * phid
    n = q[Q_JB] + mu * l * (l + d * c)
    return q[Q_J] + n + mu * d * (d + l * c), n, 2.0 * mu * d * l * c_t, mu * d * l * c_t


@njit(cache=True, error_model="numpy")
def flight_rates(tau, q):
    """(F', W') = (1/I_c, N phi'/I_c) at tau."""
    ic, n, _ic_t, _n_t = flight_inertia(tau, q)
    return 1.0 / ic, n * q[Q_A] * math.cos(tau) / ic


@njit(cache=True, error_model="numpy")
def flight_quadrature(t0, t1, q):
    """(F(t1) - F(t0), W(t1) - W(t0)) by Gauss-Legendre on panels of at most 0.1."""
    n = max(1, int(math.ceil(abs(t1 - t0) / _GL_PANEL)))
    h = (t1 - t0) / n
    f = 0.0
    w = 0.0
    for i in range(n):
        a = t0 + i * h
        for k in range(_GL_X.size):
            r1, r2 = flight_rates(a + 0.5 * h * (1.0 + _GL_X[k]), q)
            f += _GL_W[k] * r1
            w += _GL_W[k] * r2
    return 0.5 * h * f, 0.5 * h * w


@njit(cache=True, error_model="numpy")
def flight_integrals(tau, tau0, q):
    """(F(tau) - F(tau0), W(tau) - W(tau0), F'(tau), W'(tau)) for d != 0: from the table's block
    2 (F = kappa tau + a periodic part, W periodic) or by quadrature without a table."""
    if q[Q_NTAB] == 0.0:
        df, dw = flight_quadrature(tau0, tau, q)
        r1, r2 = flight_rates(tau, q)
        return df, dw, r1, r2
    o, u, blk = _table_offset(tau, q)
    fp, w, r1, r2 = _horner4(q, o + 2 * blk, u)
    o0, u0, _blk = _table_offset(tau0, q)
    fp0, w0, _r1, _r2 = _horner4(q, o0 + 2 * blk, u0)
    return q[Q_FK] * (tau - tau0) + (fp - fp0), w - w0, r1, r2


@njit(cache=True, error_model="numpy")
def _joint_terms(tau, q):
    """The time-only terms of the stance equation: (phi', phi'', sin phi, cos phi, c, dc/dphi)
    with c = cos(alpha_B - alpha_L) = cos(b0) cos(phi)."""
    kb = q[Q_COS_B0]  # cos(b0) = +-1: alpha_B - alpha_L = b0 + s phi
    phi, phid, phidd = joint_angle(tau, q)
    sp = math.sin(phi)
    cp = math.cos(phi)
    return phid, phidd, sp, cp, kb * cp, -kb * sp


@njit(cache=True, error_model="numpy")
def _stance_terms(tau, theta, theta_dot, q):
    """Trigonometry shared by the stance equation and the wall force (6 transcendental calls).

    Returns (theta'', sin aL, cos aL, sin aB, cos aB, phi', phi'').
    """
    s = q[Q_S]
    ka = q[Q_COS_A0]  # cos(a0) = +-1: alpha_L = theta + a0
    kb = q[Q_COS_B0]
    _mj, mb, L, l = links(q)
    phid, phidd, sp, cp, c, c_phi = _joint_terms(tau, q)
    sth = math.sin(theta)
    cth = math.cos(theta)
    sL = ka * sth
    cL = ka * cth
    sB = ka * kb * (sth * cp + s * cth * sp)
    cB = ka * kb * (cth * cp - s * sth * sp)
    mLl = mb * L * l
    ip = inertia(c, q)
    rhs = (-2.0 * mLl * c_phi * phid * theta_dot
           - mLl * s * c_phi * phid * phid
           - coupling(c, q) * s * phidd
           + q[Q_GAMMA] * (q[Q_M1] * L * sL + mb * l * sB))
    return rhs / ip, sL, cL, sB, cB, phid, phidd


@njit(cache=True, error_model="numpy")
def stance_accel(tau, theta, theta_dot, q):
    """theta'' in stance (docs/MODEL.md §3), tip pinned; phi = A sin(tau) imposed."""
    return _stance_terms(tau, theta, theta_dot, q)[0]


# ----------------------------------------------------------------------------- coefficient table
# theta'' = a(tau) theta' + b(tau) + G1(tau) sin(theta) + G2(tau) cos(theta): the four
# coefficients depend on time only (phi is imposed). A table of local polynomials of them
# (256 intervals of [0, 2 pi), degree 7, fitted at Chebyshev nodes), built once per parameter
# vector and appended to q, replaces 4 of the 6 transcendental calls of each RK stage and the
# division by I_P. Accuracy ~1e-15 (tests/kernels/test_kernels.py); q without a table (Q_NTAB = 0)
# evaluates the coefficients directly.
@njit(cache=True, error_model="numpy")
def time_coefficients(tau, q):
    """(a, b, G1, G2) of theta'' = a theta' + b + G1 sin(theta) + G2 cos(theta), evaluated
    directly."""
    phid, phidd, sp, cp, _c, _c_phi = _joint_terms(tau, q)
    return _coefficients(phid, phidd, sp, cp, q)


@njit(cache=True, error_model="numpy")
def _coefficients(phid, phidd, sp, cp, q):
    """:func:`time_coefficients` from phi', phi'', sin phi, cos phi (the same operations)."""
    s = q[Q_S]
    ka = q[Q_COS_A0]
    kb = q[Q_COS_B0]
    _mj, mb, L, l = links(q)
    c = kb * cp
    c_phi = -kb * sp
    mLl = mb * L * l
    inv = 1.0 / inertia(c, q)
    a = -2.0 * mLl * c_phi * phid * inv
    b = (-mLl * s * c_phi * phid * phid - coupling(c, q) * s * phidd) * inv
    g1 = q[Q_GAMMA] * ka * (q[Q_M1] * L + mb * l * kb * cp) * inv
    g2 = q[Q_GAMMA] * ka * mb * l * kb * s * sp * inv
    return a, b, g1, g2


@njit(cache=True, error_model="numpy")
def build_table(q):
    """q with the polynomial tables appended (Q_NTAB set): block 0 holds the coefficients of
    :func:`time_coefficients` (a, b, G1, G2), block 1 (sin tau, cos tau, sin phi, cos phi) for
    the wall force at the step ends (:func:`_stance_observe`), block 2 the flight's (F - kappa
    tau, W, F', W') when the leg's centre of mass is off the joint (:func:`flight_integrals`)."""
    n = NTAB_INTERVALS
    blk = n * 4 * NCHEB
    out = np.zeros(NQ + 3 * blk)
    out[:NQ] = q[:NQ]
    out[Q_NTAB] = n
    w = TWO_PI / n
    vals = np.empty((NCHEB, 8))  # node-major: the fit's inner loop runs along a row
    acc = np.empty(8)
    A = q[Q_A]
    for i in range(n):
        for k in range(NCHEB):
            # the calls time_coefficients would make, made once for both blocks (the same
            # values, so the same table bits), sin tau and cos tau once for all models
            st = NODE_SIN[i, k]
            ct = NODE_COS[i, k]
            phi = A * st
            sp = math.sin(phi)
            cp = math.cos(phi)
            a, b, g1, g2 = _coefficients(A * ct, -phi, sp, cp, q)
            vals[k, 0] = a
            vals[k, 1] = b
            vals[k, 2] = g1
            vals[k, 3] = g2
            vals[k, 4] = st
            vals[k, 5] = ct
            vals[k, 6] = sp
            vals[k, 7] = cp
        # the fit, with the 8 fields innermost (independent sums LLVM vectorises); each sum
        # still adds its terms in node order k = 0, 1, ..., so the bits are those of one sum
        # per field and coefficient
        for j in range(NCHEB):
            acc[:] = 0.0
            for k in range(NCHEB):
                c = FIT[j, k]
                for f in range(8):
                    acc[f] += c * vals[k, f]
            o = NQ + (i * NCHEB + j) * 4
            for f in range(4):
                out[o + f] = acc[f]
                out[o + blk + f] = acc[4 + f]
    if q[Q_DL] != 0.0:
        _flight_table(out, n, w)
    return out


@njit(cache=True, error_model="numpy")
def _flight_table(out, n, w):
    """Block 2 of :func:`build_table`: F - kappa tau, W, F', W' (kappa = F(2 pi)/(2 pi) makes
    the first periodic); the integrals from the rates at each interval's nodes
    (:data:`INT_TO_NODE`), the interval starts summed from 0."""
    rates = np.empty((n, 2, NCHEB))
    f_start = np.empty(n)
    w_start = np.empty(n)
    f_cum = 0.0
    w_cum = 0.0
    half = 0.5 * w
    for i in range(n):
        for k in range(NCHEB):
            r1, r2 = flight_rates(NODE_TAU[i, k], out)
            rates[i, 0, k] = r1
            rates[i, 1, k] = r2
        f_start[i] = f_cum
        w_start[i] = w_cum
        df = 0.0
        dw = 0.0
        for k in range(NCHEB):
            df += INT_WHOLE[k] * rates[i, 0, k]
            dw += INT_WHOLE[k] * rates[i, 1, k]
        f_cum += half * df
        w_cum += half * dw
    kappa = f_cum / TWO_PI
    out[Q_FK] = kappa
    base = NQ + 2 * n * 4 * NCHEB
    vals = np.empty((4, NCHEB))
    for i in range(n):
        for k in range(NCHEB):
            tau = NODE_TAU[i, k]
            df = 0.0
            dw = 0.0
            for m in range(NCHEB):
                df += INT_TO_NODE[k, m] * rates[i, 0, m]
                dw += INT_TO_NODE[k, m] * rates[i, 1, m]
            vals[0, k] = f_start[i] + half * df - kappa * tau
            vals[1, k] = w_start[i] + half * dw
            vals[2, k] = rates[i, 0, k]
            vals[3, k] = rates[i, 1, k]
        for f in range(4):
            for j in range(NCHEB):
                acc = 0.0
                for k in range(NCHEB):
                    acc += FIT[j, k] * vals[f, k]
                out[base + (i * NCHEB + j) * 4 + f] = acc


@njit(cache=True, error_model="numpy")
def _table_offset(tau, q):
    """(offset in q of tau's interval in table block 0, local coordinate u in [-1, 1), length
    of one block)."""
    n = int(q[Q_NTAB])  # a power of two
    x = tau * (n / TWO_PI)
    fi = np.floor(x)
    i = int(fi) & (n - 1)  # interval index, periodic in tau
    return NQ + i * 4 * NCHEB, 2.0 * (x - fi) - 1.0, n * 4 * NCHEB


@njit(cache=True, error_model="numpy")
def _table_coefficients(tau, q):
    """(a, b, G1, G2) at tau from the table of :func:`build_table`."""
    o, u, _blk = _table_offset(tau, q)
    return _horner4(q, o, u)


@njit(cache=True, error_model="numpy")
def _table_all(tau, q):
    """Both table blocks at tau: (a, b, G1, G2, sin tau, cos tau, sin phi, cos phi)."""
    o, u, blk = _table_offset(tau, q)
    a, b, g1, g2 = _horner4(q, o, u)
    st, ct, sp, cp = _horner4(q, o + blk, u)
    return a, b, g1, g2, st, ct, sp, cp


@njit(cache=True, error_model="numpy")
def _stage_rhs(tau, s, c, theta_dot, q):
    """theta'' for an RK stage from sin theta = s, cos theta = c (no transcendental call with a
    table: q from :func:`build_table`)."""
    if q[Q_NTAB] == 0.0:
        a, b, g1, g2 = time_coefficients(tau, q)
    else:
        a, b, g1, g2 = _table_coefficients(tau, q)
    # theta' last: it is the newest value of an RK stage, so one multiply-add follows it
    return _fma(a, theta_dot, _fma(g2, c, _fma(g1, s, b)))


@njit(cache=True, error_model="numpy")
def _stage_coef(tau, q):
    """(a, G1, G2) at tau: d(theta'')/d(theta', sin theta, cos theta) of :func:`_stage_rhs` (the
    variational stages of the exact Jacobian, dsac/kernels/jacobian.py)."""
    if q[Q_NTAB] == 0.0:
        a, _b, g1, g2 = time_coefficients(tau, q)
    else:
        a, _b, g1, g2 = _table_coefficients(tau, q)
    return a, g1, g2


@njit(cache=True, error_model="numpy")
def _stage_rhs_var(tau, s, c, theta_dot, q):
    """:func:`_stage_rhs` (the same operations, the same bits) and its (a, G1, G2)."""
    if q[Q_NTAB] == 0.0:
        a, b, g1, g2 = time_coefficients(tau, q)
    else:
        a, b, g1, g2 = _table_coefficients(tau, q)
    return _fma(a, theta_dot, _fma(g2, c, _fma(g1, s, b))), a, g1, g2


@njit(cache=True, error_model="numpy")
def _force_from_terms(theta_dot, thdd, sL, cL, sB, cB, phid, phidd, q):
    s = q[Q_S]
    mj, mb, L, l = links(q)
    m1 = q[Q_M1]  # M' r + m': the leg's centre of mass moves with r times the joint
    bd = theta_dot + s * phid
    bdd = thdd + s * phidd
    # J'' = L (n(aL) th'' - e(aL) th'^2), n = (-cos, -sin), e = (-sin, cos)
    jx = L * (-cL * thdd + sL * theta_dot * theta_dot)
    jy = L * (-sL * thdd - cL * theta_dot * theta_dot)
    bx = l * (-cB * bdd + sB * bd * bd)
    by = l * (-sB * bdd - cB * bd * bd)
    return m1 * jx + mb * bx, m1 * jy + mb * by + (mj + mb) * q[Q_GAMMA]


@njit(cache=True, error_model="numpy")
def wall_force(tau, theta, theta_dot, theta_ddot, q):
    """Wall force on the robot in stance, F = M' K'' + m' B'' + g' y with K = P + r (J - P) the
    leg's centre of mass (docs/MODEL.md §3).

    Returns (lambda_n, lambda_t) = (F_x, F_y); lambda_n <= 0 is compression.
    """
    _a, sL, cL, sB, cB, phid, phidd = _stance_terms(tau, theta, theta_dot, q)
    return _force_from_terms(theta_dot, theta_ddot, sL, cL, sB, cB, phid, phidd, q)


@njit(cache=True, error_model="numpy")
def stance_force(tau, theta, theta_dot, q):
    """(lambda_n, lambda_t) of :func:`wall_force` at a stance state, theta'' from the stance
    equation."""
    return wall_force(tau, theta, theta_dot, stance_accel(tau, theta, theta_dot, q), q)


@njit(cache=True, error_model="numpy")
def _stance_observe(tau, theta, theta_dot, q):
    """theta'', lambda_n, lambda_t, crossing flags, sin theta and cos theta at one stance point:
    sin/cos theta and, from the tables (or directly without them), the time-only terms."""
    if q[Q_NTAB] == 0.0:
        thdd, sL, cL, sB, cB, phid, phidd = _stance_terms(tau, theta, theta_dot, q)
    else:
        a, b, g1, g2, st, ct, sp, cp = _table_all(tau, q)
        sth = math.sin(theta)
        cth = math.cos(theta)
        thdd = a * theta_dot + b + g1 * sth + g2 * cth
        ka = q[Q_COS_A0]
        kb = q[Q_COS_B0]
        s = q[Q_S]
        sL = ka * sth
        cL = ka * cth
        sB = ka * kb * (sth * cp + s * cth * sp)
        cB = ka * kb * (cth * cp - s * sth * sp)
        phid = q[Q_A] * ct
        phidd = -q[Q_A] * st
    lam, lt = _force_from_terms(theta_dot, thdd, sL, cL, sB, cB, phid, phidd, q)
    half = 0.5 * q[Q_WALL_GAP]
    xj = half - q[Q_L] * sL
    xb = xj - q[Q_LB] * sB
    ka = q[Q_COS_A0]  # sin(alpha_L) = ka sin(theta), ka = +-1: exact
    return thdd, lam, lt, _crossing_flags(xj, xb, half), ka * sL, ka * cL


@njit(cache=True, error_model="numpy")
def stance_points(tau, theta, q):
    """Joint and body positions relative to the pinned tip: (Jx, Jy, Bx, By)."""
    aL = theta + q[Q_A0]
    aB = aL + q[Q_B0] + q[Q_S] * q[Q_A] * math.sin(tau)
    jx = -q[Q_L] * math.sin(aL)
    jy = q[Q_L] * math.cos(aL)
    return jx, jy, jx - q[Q_LB] * math.sin(aB), jy + q[Q_LB] * math.cos(aB)


@njit(cache=True, error_model="numpy")
def _crossing_flags(x_joint, x_body, half):
    f = 0
    if x_body > half + _WALL_EPS or x_body < -half - _WALL_EPS:
        f |= F_BODY_CROSSES
    if x_joint > half + _WALL_EPS or x_joint < -half - _WALL_EPS:
        f |= F_JOINT_CROSSES
    return f


