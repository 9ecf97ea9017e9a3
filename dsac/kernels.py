"""Numba kernels of the DSAC hybrid model (docs/MODEL.md §2-§7).

One leap, read top to bottom:

    release (tip at rest on the right wall, x = +D/2)
      -> flight: closed form (COM parabola, conserved angular momentum), wall guard P_x = -D/2
      -> impact: angular momentum about the new contact point conserved
      -> flip:   x -> -x, theta -> -theta, theta' -> -theta', tau -> tau + pi
      -> stance: theta'' from the Lagrangian, DOP853 adaptive Runge-Kutta
      -> release guard: tau = 0 (mod 2 pi) ("paper") or lambda_n = 0 upward ("contact")

Kernels use numba's "numpy" error model: a division by zero gives inf/nan (then status
``nonfinite``), never an exception inside a sweep. Every kernel takes the parameter vector ``q`` built by :func:`dsac.params.pack` (indices
``Q_*``); nothing is read from module globals except constants (codes, RK coefficients).
A leap never raises: it returns a status code and a flag bit set (``dsac.params.STATUS`` /
``FLAG``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import config as _numba_config
from numba import njit

from .params import (
    NQ,
    Q_A,
    Q_A0,
    Q_ATOL,
    Q_B0,
    Q_BDEPTH,
    Q_D,
    Q_DTG,
    Q_FLIM,
    Q_G,
    Q_HMAX,
    Q_J,
    Q_KA,
    Q_KB,
    Q_L,
    Q_LB,
    Q_MB,
    Q_MJ,
    Q_MU,
    Q_NTAB,
    Q_REL,
    Q_RTOL,
    Q_S,
    Q_SLIM,
    Q_STRICT,
)

TWO_PI = 2.0 * math.pi

# status codes and flag bits (mirrors dsac.params.STATUSES / FLAGS)
OK, NO_WALL, BLOCKED, FALL, NONFINITE, FLAGGED, NOT_RUN = 0, 1, 2, 3, 4, 5, 6
F_TENSION_LANDING, F_TENSION_STANCE, F_BODY_CROSSES, F_JOINT_CROSSES, F_TIP_INTO_WALL = 1, 2, 4, 8, 16

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 6.0  # step growth capped at 6 as in Hairer's DOP853
_KEEP_HMAX = 0.43  # < _SAFETY ** 8 = 0.4305: below it the step factor exceeds 1
_MAX_STEPS = 100000
_WALL_EPS = 1e-12  # a point is "past the wall" when beyond it by more than this

# columns of the per-leap float output of iterate_kernel
LEAP_FIELDS = ("theta", "theta_dot", "tau", "climb", "flight_time", "stance_time",
               "max_lambda_n", "friction_demand", "t_release", "phase_release")
NLF = len(LEAP_FIELDS)
# columns of a trajectory sample row
TRAJ_FIELDS = ("t", "theta", "theta_dot", "phi", "tip_x", "tip_y", "joint_x", "joint_y",
               "body_x", "body_y", "lambda_n", "leap", "stance", "theta_frame")
NTF = len(TRAJ_FIELDS)


# ----------------------------------------------------------------------------- geometry, stance
@njit(cache=True, error_model="numpy")
def _stance_terms(tau, theta, theta_dot, q):
    """Trigonometry shared by the stance equation and the wall force (6 transcendental calls).

    Returns (theta'', sin aL, cos aL, sin aB, cos aB, phi', phi'').
    """
    A = q[Q_A]
    s = q[Q_S]
    ka = q[Q_KA]  # cos(a0) = +-1: alpha_L = theta + a0
    kb = q[Q_KB]  # cos(b0) = +-1: alpha_B - alpha_L = b0 + s phi
    mj = q[Q_MJ]
    mb = q[Q_MB]
    L = q[Q_L]
    l = q[Q_LB]
    st = math.sin(tau)
    phi = A * st
    phid = A * math.cos(tau)
    phidd = -phi
    sp = math.sin(phi)
    cp = math.cos(phi)
    sth = math.sin(theta)
    cth = math.cos(theta)
    c = kb * cp  # cos(alpha_B - alpha_L)
    c_phi = -kb * sp  # dc/dphi
    sL = ka * sth
    cL = ka * cth
    sB = ka * kb * (sth * cp + s * cth * sp)
    cB = ka * kb * (cth * cp - s * sth * sp)
    mLl = mb * L * l
    ip = (mj + mb) * L * L + q[Q_J] + mb * l * l + 2.0 * mLl * c
    rhs = (-2.0 * mLl * c_phi * phid * theta_dot
           - mLl * s * c_phi * phid * phid
           - mb * (l * l + L * l * c) * s * phidd
           + q[Q_G] * ((mj + mb) * L * sL + mb * l * sB))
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
# division by I_P. Accuracy ~1e-15 (tests/test_kernels.py); q without a table (Q_NTAB = 0)
# evaluates the coefficients directly.
NTAB_INTERVALS = 256  # a power of two (periodic index by bit mask)
NCHEB = 8  # _table_coefficients is written out for degree 7
_CHEB_X = np.cos(np.pi * (np.arange(NCHEB) + 0.5) / NCHEB)
_CHEB_T = np.cos(np.pi * np.outer(np.arange(NCHEB), np.arange(NCHEB) + 0.5) / NCHEB) * (2.0 / NCHEB)
_CHEB_T[0, :] *= 0.5
# Chebyshev -> monomial coefficients on [-1, 1]: column j holds T_j's monomial coefficients
_C2M = np.zeros((NCHEB, NCHEB))
for _j in range(NCHEB):
    _m = np.polynomial.chebyshev.cheb2poly(np.eye(NCHEB)[_j])
    _C2M[: len(_m), _j] = _m
_FIT = _C2M @ _CHEB_T  # node values -> monomial coefficients


@njit(cache=True, error_model="numpy")
def time_coefficients(tau, q):
    """(a, b, G1, G2) of theta'' = a theta' + b + G1 sin(theta) + G2 cos(theta), evaluated directly."""
    A = q[Q_A]
    s = q[Q_S]
    ka = q[Q_KA]
    kb = q[Q_KB]
    mj = q[Q_MJ]
    mb = q[Q_MB]
    L = q[Q_L]
    l = q[Q_LB]
    phi = A * math.sin(tau)
    phid = A * math.cos(tau)
    phidd = -phi
    sp = math.sin(phi)
    cp = math.cos(phi)
    c = kb * cp
    c_phi = -kb * sp
    mLl = mb * L * l
    inv = 1.0 / ((mj + mb) * L * L + q[Q_J] + mb * l * l + 2.0 * mLl * c)
    a = -2.0 * mLl * c_phi * phid * inv
    b = (-mLl * s * c_phi * phid * phid - mb * (l * l + L * l * c) * s * phidd) * inv
    g1 = q[Q_G] * ka * ((mj + mb) * L + mb * l * kb * cp) * inv
    g2 = q[Q_G] * ka * mb * l * kb * s * sp * inv
    return a, b, g1, g2


@njit(cache=True, error_model="numpy")
def build_table(q):
    """q with the polynomial tables appended (Q_NTAB set): block 0 holds the coefficients of
    :func:`time_coefficients` (a, b, G1, G2), block 1 (sin tau, cos tau, sin phi, cos phi) for
    the wall force at the step ends (:func:`_stance_observe`)."""
    n = NTAB_INTERVALS
    blk = n * 4 * NCHEB
    out = np.empty(NQ + 2 * blk)
    out[:NQ] = q[:NQ]
    out[Q_NTAB] = n
    w = TWO_PI / n
    vals = np.empty((8, NCHEB))
    A = q[Q_A]
    for i in range(n):
        for k in range(NCHEB):
            tau = w * (i + 0.5) + 0.5 * w * _CHEB_X[k]
            a, b, g1, g2 = time_coefficients(tau, q)
            vals[0, k] = a
            vals[1, k] = b
            vals[2, k] = g1
            vals[3, k] = g2
            st = math.sin(tau)
            vals[4, k] = st
            vals[5, k] = math.cos(tau)
            vals[6, k] = math.sin(A * st)
            vals[7, k] = math.cos(A * st)
        for f in range(8):
            for j in range(NCHEB):
                acc = 0.0
                for k in range(NCHEB):
                    acc += _FIT[j, k] * vals[f, k]
                out[NQ + (f // 4) * blk + (i * NCHEB + j) * 4 + f % 4] = acc
    return out


def _horner4_py(q, o, u):
    """Four interleaved polynomials of degree NCHEB - 1 at u: coefficient j of polynomial f at
    q[o + 4 j + f]. Returns their four values (Horner)."""
    r = [q[o + 4 * (NCHEB - 1) + f] for f in range(4)]
    for j in range(NCHEB - 2, -1, -1):
        for f in range(4):
            r[f] = r[f] * u + q[o + 4 * j + f]
    return r[0], r[1], r[2], r[3]


def _fma_py(a, b, c):
    """a * b + c (rounded twice: the plain-Python stand-in of :func:`_fma`)."""
    return a * b + c


if _numba_config.DISABLE_JIT:
    _horner4 = _horner4_py
    _fma = _fma_py
else:
    from llvmlite import ir as _ir
    from numba.core import cgutils as _cgutils
    from numba.core import types as _types
    from numba.core.extending import intrinsic as _intrinsic

    @_intrinsic
    def _horner4(typingctx, q, o, u):
        """:func:`_horner4_py` on 4-wide vectors: the four polynomials share one vector load
        and one fused multiply-add per degree (numba does not vectorise the scalar form; a
        stage's table lookup drops from ~22 to ~6 ns)."""
        sig = _types.UniTuple(_types.float64, 4)(q, o, u)

        def codegen(context, builder, signature, args):
            qv, ov, uv = args
            base = context.make_array(signature.args[0])(context, builder, qv).data
            v4 = _ir.VectorType(_ir.DoubleType(), 4)
            fma = _cgutils.get_or_insert_function(builder.module, _ir.FunctionType(v4, [v4, v4, v4]),
                                                  "llvm.fma.v4f64")
            i32 = _ir.IntType(32)
            uvec = _cgutils.get_null_value(v4)
            for k in range(4):
                uvec = builder.insert_element(uvec, uv, _ir.Constant(i32, k))

            def load(j):
                ptr = builder.gep(base, [builder.add(ov, _ir.Constant(ov.type, 4 * j))])
                return builder.load(builder.bitcast(ptr, v4.as_pointer()), align=8)

            acc = load(NCHEB - 1)
            for j in range(NCHEB - 2, -1, -1):
                acc = builder.call(fma, [acc, uvec, load(j)])
            vals = [builder.extract_element(acc, _ir.Constant(i32, k)) for k in range(4)]
            return context.make_tuple(builder, signature.return_type, vals)

        return sig, codegen

    @_intrinsic
    def _fma(typingctx, a, b, c):
        """a * b + c rounded once (llvm.fma.f64). Explicit, so the bits never depend on how
        numba inlines or LLVM optimises a kernel: letting LLVM contract multiply-adds itself
        (fastmath "contract") gave a process that loaded the numba cache other bits than the
        process that compiled it (tests/test_reliability.py, compile-order test)."""
        sig = _types.float64(_types.float64, _types.float64, _types.float64)

        def codegen(context, builder, signature, args):
            f64 = _ir.DoubleType()
            fma = _cgutils.get_or_insert_function(builder.module,
                                                  _ir.FunctionType(f64, [f64, f64, f64]), "llvm.fma.f64")
            return builder.call(fma, list(args))

        return sig, codegen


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
def _force_from_terms(theta_dot, thdd, sL, cL, sB, cB, phid, phidd, q):
    s = q[Q_S]
    L = q[Q_L]
    l = q[Q_LB]
    mb = q[Q_MB]
    mt = q[Q_MJ] + mb
    bd = theta_dot + s * phid
    bdd = thdd + s * phidd
    # J'' = L (n(aL) th'' - e(aL) th'^2), n = (-cos, -sin), e = (-sin, cos)
    jx = L * (-cL * thdd + sL * theta_dot * theta_dot)
    jy = L * (-sL * thdd - cL * theta_dot * theta_dot)
    bx = l * (-cB * bdd + sB * bd * bd)
    by = l * (-sB * bdd - cB * bd * bd)
    return mt * jx + mb * bx, mt * jy + mb * by + mt * q[Q_G]


@njit(cache=True, error_model="numpy")
def wall_force(tau, theta, theta_dot, theta_ddot, q):
    """Wall force on the robot in stance, F = M' J'' + m' B'' + g' y (docs/MODEL.md §3).

    Returns (lambda_n, lambda_t) = (F_x, F_y); lambda_n <= 0 is compression.
    """
    _a, sL, cL, sB, cB, phid, phidd = _stance_terms(tau, theta, theta_dot, q)
    return _force_from_terms(theta_dot, theta_ddot, sL, cL, sB, cB, phid, phidd, q)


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
        ka = q[Q_KA]
        kb = q[Q_KB]
        s = q[Q_S]
        sL = ka * sth
        cL = ka * cth
        sB = ka * kb * (sth * cp + s * cth * sp)
        cB = ka * kb * (cth * cp - s * sth * sp)
        phid = q[Q_A] * ct
        phidd = -q[Q_A] * st
    lam, lt = _force_from_terms(theta_dot, thdd, sL, cL, sB, cB, phid, phidd, q)
    half = 0.5 * q[Q_D]
    xj = half - q[Q_L] * sL
    xb = xj - q[Q_LB] * sB
    ka = q[Q_KA]  # sin(alpha_L) = ka sin(theta), ka = +-1: exact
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


# ----------------------------------------------------------------------------- flight
@njit(cache=True, error_model="numpy")
def flight_state(tau0, theta0, theta_dot0, q):
    """Constants of a flight released at tau0 with the tip at rest at (D/2, 0).

    Returns (H_c, Cx0, Cy0, Vx0, Vy0): angular momentum about the COM and the COM's position
    and velocity at release.
    """
    A = q[Q_A]
    s = q[Q_S]
    L = q[Q_L]
    l = q[Q_LB]
    ms = q[Q_MB]
    phi = A * math.sin(tau0)
    phid = A * math.cos(tau0)
    aL = theta0 + q[Q_A0]
    beta = aL + q[Q_B0] + s * phi
    bd = theta_dot0 + s * phid
    # J = P + L e(aL), C = J + ms l e(beta); velocities with the tip at rest
    cx = 0.5 * q[Q_D] - L * math.sin(aL) - ms * l * math.sin(beta)
    cy = L * math.cos(aL) + ms * l * math.cos(beta)
    vx = -L * math.cos(aL) * theta_dot0 - ms * l * math.cos(beta) * bd
    vy = -L * math.sin(aL) * theta_dot0 - ms * l * math.sin(beta) * bd
    hc = q[Q_J] * theta_dot0 + q[Q_MU] * l * l * bd
    return hc, cx, cy, vx, vy


@njit(cache=True, error_model="numpy")
def flight_theta(tau, tau0, theta0, hc, q):
    """theta(tau), theta'(tau) in flight (closed form, docs/MODEL.md §4)."""
    A = q[Q_A]
    s = q[Q_S]
    ml2 = q[Q_MU] * q[Q_LB] ** 2
    den = q[Q_J] + ml2
    th = theta0 + (hc * (tau - tau0) - ml2 * s * A * (math.sin(tau) - math.sin(tau0))) / den
    thd = (hc - ml2 * s * A * math.cos(tau)) / den
    return th, thd


@njit(cache=True, error_model="numpy")
def flight_points(tau, tau0, theta0, hc, cx0, cy0, vx0, vy0, q):
    """Positions in flight: (theta, theta', Cx, Cy, Px, Py, Jx, Jy, Bx, By, Px', beta')."""
    A = q[Q_A]
    s = q[Q_S]
    L = q[Q_L]
    l = q[Q_LB]
    ms = q[Q_MB]
    dt = tau - tau0
    th, thd = flight_theta(tau, tau0, theta0, hc, q)
    aL = th + q[Q_A0]
    beta = aL + q[Q_B0] + s * A * math.sin(tau)
    bd = thd + s * A * math.cos(tau)
    cx = cx0 + vx0 * dt
    cy = cy0 + vy0 * dt - 0.5 * q[Q_G] * dt * dt
    sb, cb = math.sin(beta), math.cos(beta)
    sl, cl = math.sin(aL), math.cos(aL)
    jx = cx + ms * l * sb
    jy = cy - ms * l * cb
    px = jx + L * sl
    py = jy - L * cl
    bx = jx - l * sb
    by = jy + l * cb
    pxd = vx0 + ms * l * cb * bd + L * cl * thd
    return th, thd, cx, cy, px, py, jx, jy, bx, by, pxd, bd


@njit(cache=True, error_model="numpy")
def _flight_grid_point(tau, st, tau0, th0, c1, c2, st0, cx0, vx0, q):
    """Tip, joint and body x in flight at tau, st = sin(tau) (2 transcendental calls, no
    division): the wall guard.

    theta(tau) = th0 + c1 (tau - tau0) - c2 (sin tau - sin tau0) with c1 = H_c/(J' + mu l'^2),
    c2 = mu l'^2 s A/(J' + mu l'^2), st0 = sin(tau0) (flight_theta, factored).
    """
    aL = th0 + c1 * (tau - tau0) - c2 * (st - st0) + q[Q_A0]
    sb = math.sin(aL + q[Q_B0] + q[Q_S] * q[Q_A] * st)
    jx = cx0 + vx0 * (tau - tau0) + q[Q_MB] * q[Q_LB] * sb
    return jx + q[Q_L] * math.sin(aL), jx, jx - q[Q_LB] * sb


@njit(cache=True, error_model="numpy")
def _tip_x_accel_at_release(tau0, theta0, theta_dot0, q):
    """Tip acceleration along x just after release (tip at rest): > 0 moves into the wall."""
    A = q[Q_A]
    s = q[Q_S]
    L = q[Q_L]
    l = q[Q_LB]
    ms = q[Q_MB]
    ml2 = q[Q_MU] * l * l
    phi = A * math.sin(tau0)
    phid = A * math.cos(tau0)
    phidd = -phi
    thdd = -ml2 * s * phidd / (q[Q_J] + ml2)
    aL = theta0 + q[Q_A0]
    beta = aL + q[Q_B0] + s * phi
    bd = theta_dot0 + s * phid
    bdd = thdd + s * phidd
    # P_x = C_x + ms l sin(beta) + L sin(aL), C_x'' = 0
    return (ms * l * (math.cos(beta) * bdd - math.sin(beta) * bd * bd)
            + L * (math.cos(aL) * thdd - math.sin(aL) * theta_dot0 * theta_dot0))


@njit(cache=True, error_model="numpy")
def flight(tau0, theta0, theta_dot0, q):
    """Flight from release to the far wall, then the impact (docs/MODEL.md §4-§5).

    Returns (status, t_hit, theta_hit, theta_dot_plus, climb, flags): the impact time, the
    angle and the post-impact angular velocity, both *before* the flip.
    """
    half = 0.5 * q[Q_D]
    depth_max = q[Q_BDEPTH]
    if depth_max == 0.0 and _tip_x_accel_at_release(tau0, theta0, theta_dot0, q) > 0.0:
        return BLOCKED, tau0, theta0, theta_dot0, 0.0, F_TIP_INTO_WALL
    hc, cx0, cy0, vx0, vy0 = flight_state(tau0, theta0, theta_dot0, q)
    ml2 = q[Q_MU] * q[Q_LB] ** 2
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
        px, xj, xb = _flight_grid_point(tb, sk, tau0, theta0, c1, c2, st0, cx0, vx0, q)
        gb = px + half
        flags |= _crossing_flags(xj, xb, half)
        if not math.isfinite(gb):
            return NONFINITE, tb, theta0, theta_dot0, 0.0, flags
        depth = px - half  # > 0: the tip is inside the wall it leaves
        if depth > _WALL_EPS:
            flags |= F_TIP_INTO_WALL
            if depth > depth_max:
                return BLOCKED, tb, theta0, theta_dot0, 0.0, flags
        if gb <= 0.0:
            found = True
            break
        if tb >= t_end:
            break
        ta = tb
        ga = gb
    if not found:
        return NO_WALL, t_end, theta0, theta_dot0, 0.0, flags
    # refine: Newton on the analytic derivative, safeguarded by the bracket [ta, tb]
    t = tb - gb * (tb - ta) / (gb - ga)
    r = flight_points(t, tau0, theta0, hc, cx0, cy0, vx0, vy0, q)  # r always holds the points at t
    for _ in range(60):
        g = r[4] + half
        if g > 0.0:
            ta = t
        else:
            tb = t
        dg = r[10]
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
    th, cx, cy, px, py = r[0], r[2], r[3], r[4], r[5]
    flags |= _crossing_flags(r[6], r[8], half)
    # impact: H_P = H_c + (C - P) x V_C (total mass 1), conserved
    vx = vx0
    vy = vy0 - q[Q_G] * (t - tau0)
    hp = hc + (cx - px) * vy - (cy - py) * vx
    A = q[Q_A]
    s = q[Q_S]
    L = q[Q_L]
    l = q[Q_LB]
    mb = q[Q_MB]
    phi = A * math.sin(t)
    phid = A * math.cos(t)
    c = math.cos(q[Q_B0] + s * phi)
    ip = (q[Q_MJ] + mb) * L * L + q[Q_J] + mb * l * l + 2.0 * mb * L * l * c
    thd_plus = (hp - mb * (l * l + L * l * c) * s * phid) / ip
    return OK, t, th, thd_plus, py, flags


# ----------------------------------------------------------------------------- DOP853 stance
# <rk-step> (generated by tools/gen_rk_step.py; do not edit by hand)
@njit(cache=True, error_model="numpy")
def _rk_step(t, y0, y1, f1, s0, c0, h, q):
    """One DOP853 step of (theta, theta') from t with derivative (y1, f1), sin/cos theta = (s0, c0).

    The stages integrate (theta', sin theta, cos theta) as one system, (sin theta)' = cos theta
    theta', (cos theta)' = -sin theta theta': a stage costs a table lookup and a few
    multiply-adds, no transcendental call. theta itself is the quadrature of theta'; sin and
    cos are taken afresh from theta at the end of the step (_stance_observe), so they never
    drift. Stages and error estimate unrolled, coefficients inline (generated by
    tools/gen_rk_step.py). Returns (theta, theta', theta'', lambda_n, lambda_t, crossing
    flags, sin theta, cos theta) at t + h and the scaled error norm of DOP853 on (theta,
    theta') (accept when < 1)."""
    v0 = y1
    k0 = f1
    a0 = c0 * y1
    b0 = -s0 * y1
    v1 = _fma(h, 0.05260015195876773 * k0, y1)
    u1 = _fma(h, 0.05260015195876773 * a0, s0)
    w1 = _fma(h, 0.05260015195876773 * b0, c0)
    k1 = _stage_rhs(t + 0.05260015195876773 * h, u1, w1, v1, q)
    a1 = w1 * v1
    b1 = -u1 * v1
    v2 = _fma(h, _fma(0.0591751709536137, k1, 0.0197250569845379 * k0), y1)
    u2 = _fma(h, _fma(0.0591751709536137, a1, 0.0197250569845379 * a0), s0)
    w2 = _fma(h, _fma(0.0591751709536137, b1, 0.0197250569845379 * b0), c0)
    k2 = _stage_rhs(t + 0.0789002279381516 * h, u2, w2, v2, q)
    a2 = w2 * v2
    b2 = -u2 * v2
    v3 = _fma(h, _fma(0.08876275643042054, k2, 0.02958758547680685 * k0), y1)
    u3 = _fma(h, _fma(0.08876275643042054, a2, 0.02958758547680685 * a0), s0)
    w3 = _fma(h, _fma(0.08876275643042054, b2, 0.02958758547680685 * b0), c0)
    k3 = _stage_rhs(t + 0.1183503419072274 * h, u3, w3, v3, q)
    a3 = w3 * v3
    b3 = -u3 * v3
    v4 = _fma(h, _fma(0.924834003261792, k3, _fma(-0.8845494793282861, k2, 0.2413651341592667 * k0)), y1)
    u4 = _fma(h, _fma(0.924834003261792, a3, _fma(-0.8845494793282861, a2, 0.2413651341592667 * a0)), s0)
    w4 = _fma(h, _fma(0.924834003261792, b3, _fma(-0.8845494793282861, b2, 0.2413651341592667 * b0)), c0)
    k4 = _stage_rhs(t + 0.2816496580927726 * h, u4, w4, v4, q)
    a4 = w4 * v4
    b4 = -u4 * v4
    v5 = _fma(h, _fma(0.12546768756682242, k4, _fma(0.17082860872947386, k3, 0.037037037037037035 * k0)), y1)
    u5 = _fma(h, _fma(0.12546768756682242, a4, _fma(0.17082860872947386, a3, 0.037037037037037035 * a0)), s0)
    w5 = _fma(h, _fma(0.12546768756682242, b4, _fma(0.17082860872947386, b3, 0.037037037037037035 * b0)), c0)
    k5 = _stage_rhs(t + 0.3333333333333333 * h, u5, w5, v5, q)
    a5 = w5 * v5
    b5 = -u5 * v5
    v6 = _fma(h, _fma(-0.017578125, k5, _fma(0.06021653898045596, k4, _fma(0.17025221101954405, k3, 0.037109375 * k0))), y1)
    u6 = _fma(h, _fma(-0.017578125, a5, _fma(0.06021653898045596, a4, _fma(0.17025221101954405, a3, 0.037109375 * a0))), s0)
    w6 = _fma(h, _fma(-0.017578125, b5, _fma(0.06021653898045596, b4, _fma(0.17025221101954405, b3, 0.037109375 * b0))), c0)
    k6 = _stage_rhs(t + 0.25 * h, u6, w6, v6, q)
    a6 = w6 * v6
    b6 = -u6 * v6
    v7 = _fma(h, _fma(0.008273789163814023, k6, _fma(-0.015319437748624402, k5, _fma(0.10726203044637328, k4, _fma(0.17038392571223998, k3, 0.03709200011850479 * k0)))), y1)
    u7 = _fma(h, _fma(0.008273789163814023, a6, _fma(-0.015319437748624402, a5, _fma(0.10726203044637328, a4, _fma(0.17038392571223998, a3, 0.03709200011850479 * a0)))), s0)
    w7 = _fma(h, _fma(0.008273789163814023, b6, _fma(-0.015319437748624402, b5, _fma(0.10726203044637328, b4, _fma(0.17038392571223998, b3, 0.03709200011850479 * b0)))), c0)
    k7 = _stage_rhs(t + 0.3076923076923077 * h, u7, w7, v7, q)
    a7 = w7 * v7
    b7 = -u7 * v7
    v8 = _fma(h, _fma(-43.48988418106996, k7, _fma(20.154067550477894, k6, _fma(27.59209969944671, k5, _fma(-0.868219346841726, k4, _fma(-3.3608926294469414, k3, 0.6241109587160757 * k0))))), y1)
    u8 = _fma(h, _fma(-43.48988418106996, a7, _fma(20.154067550477894, a6, _fma(27.59209969944671, a5, _fma(-0.868219346841726, a4, _fma(-3.3608926294469414, a3, 0.6241109587160757 * a0))))), s0)
    w8 = _fma(h, _fma(-43.48988418106996, b7, _fma(20.154067550477894, b6, _fma(27.59209969944671, b5, _fma(-0.868219346841726, b4, _fma(-3.3608926294469414, b3, 0.6241109587160757 * b0))))), c0)
    k8 = _stage_rhs(t + 0.6512820512820513 * h, u8, w8, v8, q)
    a8 = w8 * v8
    b8 = -u8 * v8
    v9 = _fma(h, _fma(-0.020331201708508627, k8, _fma(-33.28821096898486, k7, _fma(15.279233632882423, k6, _fma(21.230051448181193, k5, _fma(-0.590290826836843, k4, _fma(-2.4881146199716677, k3, 0.47766253643826434 * k0)))))), y1)
    u9 = _fma(h, _fma(-0.020331201708508627, a8, _fma(-33.28821096898486, a7, _fma(15.279233632882423, a6, _fma(21.230051448181193, a5, _fma(-0.590290826836843, a4, _fma(-2.4881146199716677, a3, 0.47766253643826434 * a0)))))), s0)
    w9 = _fma(h, _fma(-0.020331201708508627, b8, _fma(-33.28821096898486, b7, _fma(15.279233632882423, b6, _fma(21.230051448181193, b5, _fma(-0.590290826836843, b4, _fma(-2.4881146199716677, b3, 0.47766253643826434 * b0)))))), c0)
    k9 = _stage_rhs(t + 0.6 * h, u9, w9, v9, q)
    a9 = w9 * v9
    b9 = -u9 * v9
    v10 = _fma(h, _fma(-3.0467644718982196, k9, _fma(2.4936055526796523, k8, _fma(22.739487099350505, k7, _fma(-18.52006565999696, k6, _fma(-8.149787010746927, k5, _fma(1.0914373489967295, k4, _fma(5.186372428844064, k3, -0.9371424300859873 * k0))))))), y1)
    u10 = _fma(h, _fma(-3.0467644718982196, a9, _fma(2.4936055526796523, a8, _fma(22.739487099350505, a7, _fma(-18.52006565999696, a6, _fma(-8.149787010746927, a5, _fma(1.0914373489967295, a4, _fma(5.186372428844064, a3, -0.9371424300859873 * a0))))))), s0)
    w10 = _fma(h, _fma(-3.0467644718982196, b9, _fma(2.4936055526796523, b8, _fma(22.739487099350505, b7, _fma(-18.52006565999696, b6, _fma(-8.149787010746927, b5, _fma(1.0914373489967295, b4, _fma(5.186372428844064, b3, -0.9371424300859873 * b0))))))), c0)
    k10 = _stage_rhs(t + 0.8571428571428571 * h, u10, w10, v10, q)
    a10 = w10 * v10
    b10 = -u10 * v10
    v11 = _fma(h, _fma(0.6433927460157636, k10, _fma(12.360567175794303, k9, _fma(-8.87285693353063, k8, _fma(-2.8589982771350235, k7, _fma(27.94888452941996, k6, _fma(-17.9589318631188, k5, _fma(-2.0008720582248625, k4, _fma(-10.53449546673725, k3, 2.273310147516538 * k0)))))))), y1)
    u11 = _fma(h, _fma(0.6433927460157636, a10, _fma(12.360567175794303, a9, _fma(-8.87285693353063, a8, _fma(-2.8589982771350235, a7, _fma(27.94888452941996, a6, _fma(-17.9589318631188, a5, _fma(-2.0008720582248625, a4, _fma(-10.53449546673725, a3, 2.273310147516538 * a0)))))))), s0)
    w11 = _fma(h, _fma(0.6433927460157636, b10, _fma(12.360567175794303, b9, _fma(-8.87285693353063, b8, _fma(-2.8589982771350235, b7, _fma(27.94888452941996, b6, _fma(-17.9589318631188, b5, _fma(-2.0008720582248625, b4, _fma(-10.53449546673725, b3, 2.273310147516538 * b0)))))))), c0)
    k11 = _stage_rhs(t + 1.0 * h, u11, w11, v11, q)
    yn0 = _fma(h, _fma(0.04471061572777259, v11, _fma(0.20136540080403034, v10, _fma(-0.1521609496625161, v9, _fma(0.3111643669578199, v8, _fma(-5.801203960010585, v7, _fma(1.8915178993145003, v6, _fma(4.450312892752409, v5, 0.054293734116568765 * v0))))))), y0)
    yn1 = _fma(h, _fma(0.04471061572777259, k11, _fma(0.20136540080403034, k10, _fma(-0.1521609496625161, k9, _fma(0.3111643669578199, k8, _fma(-5.801203960010585, k7, _fma(1.8915178993145003, k6, _fma(4.450312892752409, k5, 0.054293734116568765 * k0))))))), y1)
    fn, lam, lt, fl, sn, cn = _stance_observe(t + h, yn0, yn1, q)
    rtol = q[Q_RTOL]
    atol = q[Q_ATOL]
    sc0 = atol + max(abs(y0), abs(yn0)) * rtol
    sc1 = atol + max(abs(y1), abs(yn1)) * rtol
    e50 = (0.01312004499419488 * v0 + -1.2251564463762044 * v5 + -0.4957589496572502 * v6 + 1.6643771824549864 * v7 + -0.35032884874997366 * v8 + 0.3341791187130175 * v9 + 0.08192320648511571 * v10 + -0.022355307863886294 * v11) / sc0
    e51 = (0.01312004499419488 * k0 + -1.2251564463762044 * k5 + -0.4957589496572502 * k6 + 1.6643771824549864 * k7 + -0.35032884874997366 * k8 + 0.3341791187130175 * k9 + 0.08192320648511571 * k10 + -0.022355307863886294 * k11) / sc1
    e30 = (-0.18980075407240762 * v0 + 4.450312892752409 * v5 + 1.8915178993145003 * v6 + -5.801203960010585 * v7 + -0.4226823213237919 * v8 + -0.1521609496625161 * v9 + 0.20136540080403034 * v10 + 0.02265179219836082 * v11) / sc0
    e31 = (-0.18980075407240762 * k0 + 4.450312892752409 * k5 + 1.8915178993145003 * k6 + -5.801203960010585 * k7 + -0.4226823213237919 * k8 + -0.1521609496625161 * k9 + 0.20136540080403034 * k10 + 0.02265179219836082 * k11) / sc1
    e5 = e50 * e50 + e51 * e51
    e3 = e30 * e30 + e31 * e31
    if e5 == 0.0 and e3 == 0.0:
        err = 0.0
    else:
        err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * 2.0)
    return yn0, yn1, fn, lam, lt, fl, sn, cn, err
# </rk-step>


@njit(cache=True, error_model="numpy")
def _err_factor(err):
    """err ** (-1/8), the step factor of DOP853's 7th-order error estimator, as three square
    roots (a pow call costs as much as a quarter of an RK step)."""
    return 1.0 / math.sqrt(math.sqrt(math.sqrt(err)))


@njit(cache=True, error_model="numpy")
def _initial_step(t, y0, y1, f1, q):
    """Hairer's starting step (as scipy.integrate's select_initial_step)."""
    rtol = q[Q_RTOL]
    atol = q[Q_ATOL]
    sc0 = atol + abs(y0) * rtol
    sc1 = atol + abs(y1) * rtol
    d0 = math.sqrt(((y0 / sc0) ** 2 + (y1 / sc1) ** 2) / 2.0)
    d1 = math.sqrt(((y1 / sc0) ** 2 + (f1 / sc1) ** 2) / 2.0)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    z0 = y0 + h0 * y1
    z1 = y1 + h0 * f1
    g1 = stance_accel(t + h0, z0, z1, q)
    d2 = math.sqrt((((z1 - y1) / sc0) ** 2 + ((g1 - f1) / sc1) ** 2) / 2.0) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = math.sqrt(math.sqrt(math.sqrt(0.01 / max(d1, d2))))  # ** (1/8), no pow call
    # Hairer's estimate is conservative for this smooth forced pendulum: x3 saves the usual
    # rejected second step (benchmarks/README.md: 20 -> 18.5 RK steps per leap at rtol 1e-10)
    return 3.0 * min(100.0 * h0, h1)


@njit(cache=True, error_model="numpy")
def _locate_release(t, y0, y1, f1, s0, c0, a, ga, b, gb, q):
    """lambda_n = 0 inside the step from t: lambda_n(t + a) = ga < 0 <= gb = lambda_n(t + b).

    Illinois regula falsi on the step length; each trial re-steps from t (one DOP853 step from
    t is as accurate as the full step). Returns (d, theta, theta', theta'', flags) at t + d.
    """
    side = 0
    d = b
    z0, z1, zf, gd, _lt, zfl, _s, _c, _err = _rk_step(t, y0, y1, f1, s0, c0, b, q)
    for _it in range(100):
        d = (a * gb - b * ga) / (gb - ga)
        if not (a < d < b):
            d = 0.5 * (a + b)
        z0, z1, zf, gd, _lt, zfl, _s, _c, _err = _rk_step(t, y0, y1, f1, s0, c0, d, q)
        if gd < 0.0:
            a = d
            ga = gd
            if side == -1:
                gb *= 0.5
            side = -1
        else:
            b = d
            gb = gd
            if side == 1:
                ga *= 0.5
            side = 1
        if b - a < 2e-15 * max(1.0, abs(t)) or gd == 0.0:
            break
    return d, z0, z1, zf, zfl


@njit(cache=True, error_model="numpy")
def _parabola_peak(t0, g0, t1, g1, t2, g2):
    """Vertex (t, g) of the parabola through three samples; (nan, nan) unless a maximum."""
    d1 = (g1 - g0) / (t1 - t0)
    d2 = (g2 - g1) / (t2 - t1)
    c = (d2 - d1) / (t2 - t0)
    if not (c < 0.0):
        return math.nan, math.nan
    ts = 0.5 * (t0 + t1) - d1 / (2.0 * c)
    return ts, g0 + d1 * (ts - t0) + c * (ts - t0) * (ts - t1)


@njit(cache=True, error_model="numpy")
def stance(t0, theta, theta_dot, q, rec):
    """Integrate stance from landing at frame phase t0 to the release (docs/MODEL.md §3, §6).

    ``rec`` (m x 4) receives accepted points (tau, theta, theta', theta'') when m > 1.
    Returns (status, t_release, theta, theta_dot, max_lambda_n, friction_demand, flags, n_rec).

    lambda_n is sampled at every accepted step (at most ``max_step`` apart); where a parabola
    through three samples peaks between them, the peak is estimated, and if it reaches
    lambda_n >= 0 it is checked by re-stepping to it: a brief tension between two samples is
    caught (flag tension_stance, or the release under "contact").
    """
    contact = q[Q_REL] == 1.0
    nrec_max = rec.shape[0]
    y0 = theta
    y1 = theta_dot
    t = t0
    f1, lam, lt, flags, sn0, cn0 = _stance_observe(t, y0, y1, q)
    max_lam = lam
    fric = abs(lt) / abs(lam) if lam != 0.0 else math.inf
    if lam > 0.0:
        flags |= F_TENSION_LANDING
    nrec = 0
    if nrec_max > 1:
        rec[0, 0] = t
        rec[0, 1] = y0
        rec[0, 2] = y1
        rec[0, 3] = f1
        nrec = 1
    if contact:
        if lam >= 0.0:  # the wall pulls at once: zero-length stance
            return OK, t, y0, y1, max_lam, fric, flags, nrec
        t_end = t0 + q[Q_SLIM]
    else:
        t_end = TWO_PI  # t0 is reduced into [0, 2 pi)
        if t_end - t0 > q[Q_SLIM]:
            return FALL, t0 + q[Q_SLIM], y0, y1, max_lam, fric, flags, nrec
    hmax = q[Q_HMAX]
    h = min(_initial_step(t, y0, y1, f1, q), hmax)
    if not (h > 0.0):
        return NONFINITE, t, y0, y1, max_lam, fric, flags, nrec
    rejected = False
    # the previous sample and the start of the previous step (for the peak check)
    tp = math.nan
    lamp = math.nan
    ps0 = y0
    ps1 = y1
    psf = f1
    pss = sn0
    psc = cn0
    for _ in range(_MAX_STEPS):
        last = False
        if t + h >= t_end - 1e-14 * max(1.0, abs(t_end)):
            h = t_end - t
            last = True
        if h <= 1e-14:
            return NONFINITE, t, y0, y1, max_lam, fric, flags, nrec
        yn0, yn1, fn, lam_n, lt_n, fl_n, snn, cnn, err = _rk_step(t, y0, y1, f1, sn0, cn0, h, q)
        if not math.isfinite(err):
            if h < 1e-12:
                return NONFINITE, t, y0, y1, max_lam, fric, flags, nrec
            h *= _MIN_FACTOR
            rejected = True
            continue
        if err >= 1.0:
            h *= max(_MIN_FACTOR, _SAFETY * _err_factor(err))
            rejected = True
            continue
        # accepted
        tn = t_end if last else t + h
        if contact and lam_n >= 0.0:
            d, z0, z1, zf, zfl = _locate_release(t, y0, y1, f1, sn0, cn0, 0.0, lam, tn - t,
                                                 lam_n, q)
            if nrec_max > 1 and nrec < nrec_max:
                rec[nrec, 0] = t + d
                rec[nrec, 1] = z0
                rec[nrec, 2] = z1
                rec[nrec, 3] = zf
                nrec += 1
            if max_lam < 0.0:
                max_lam = 0.0  # the release point itself
            return OK, t + d, z0, z1, max_lam, fric, flags | zfl, nrec
        # a peak of lambda_n between samples?
        if math.isfinite(tp):
            tv, gv = _parabola_peak(tp, lamp, t, lam, tn, lam_n)
            if tp < tv < tn and gv > max(max_lam, lam_n):
                # check it: re-step from the start of the step that holds the peak
                if tv > t:
                    s_t, s0, s1, sf, ss, sc, s_lam = t, y0, y1, f1, sn0, cn0, lam
                else:
                    s_t, s0, s1, sf, ss, sc, s_lam = tp, ps0, ps1, psf, pss, psc, lamp
                v0, v1, vf, gvv, _lt, vfl, _s, _c, _e = _rk_step(s_t, s0, s1, sf, ss, sc,
                                                                 tv - s_t, q)
                # one more parabola through the checked point and the step's two ends
                e_t = tn if tv > t else t
                e_lam = lam_n if tv > t else lam
                tv2, gv2 = _parabola_peak(s_t, s_lam, tv, gvv, e_t, e_lam)
                if s_t < tv2 < e_t:
                    w0, w1, wf, gw, _lt, wfl, _s, _c, _e = _rk_step(s_t, s0, s1, sf, ss, sc,
                                                                    tv2 - s_t, q)
                    if gw > gvv:
                        tv = tv2
                        gvv = gw
                if gvv >= 0.0 and lam_n < 0.0:
                    if contact:
                        d, z0, z1, zf, zfl = _locate_release(s_t, s0, s1, sf, ss, sc, 0.0,
                                                             s_lam, tv - s_t, gvv, q)
                        if max_lam < 0.0:
                            max_lam = 0.0
                        return OK, s_t + d, z0, z1, max_lam, fric, flags | zfl, nrec
                    flags |= F_TENSION_STANCE
                if gvv > max_lam:
                    max_lam = gvv
        tp = t
        lamp = lam
        ps0 = y0
        ps1 = y1
        psf = f1
        pss = sn0
        psc = cn0
        t = tn
        y0 = yn0
        y1 = yn1
        f1 = fn
        sn0 = snn
        cn0 = cnn
        if not (math.isfinite(y0) and math.isfinite(y1)):
            return NONFINITE, t, y0, y1, max_lam, fric, flags, nrec
        if lam_n > max_lam:
            max_lam = lam_n
        if lam_n > 0.0:
            flags |= F_TENSION_STANCE
        if not (last and lam_n == 0.0):
            fd = abs(lt_n) / abs(lam_n) if lam_n != 0.0 else math.inf
            if fd > fric:
                fric = fd
        lam = lam_n
        flags |= fl_n
        if nrec_max > 1 and nrec < nrec_max:
            rec[nrec, 0] = t
            rec[nrec, 1] = y0
            rec[nrec, 2] = y1
            rec[nrec, 3] = f1
            nrec += 1
        if last:
            if contact:
                return FALL, t, y0, y1, max_lam, fric, flags, nrec
            return OK, t, y0, y1, max_lam, fric, flags, nrec
        if h == hmax and err <= _KEEP_HMAX:
            # the step factor would be >= 1: h stays at max_step. A compare the CPU predicts
            # instead of a chain of square roots the next step waits for (same h as below)
            rejected = False
            continue
        if err == 0.0:
            factor = _MAX_FACTOR
        else:
            factor = min(_MAX_FACTOR, _SAFETY * _err_factor(err))
        if rejected:
            factor = min(1.0, factor)
        rejected = False
        h = min(h * factor, hmax)
    return NONFINITE, t, y0, y1, max_lam, fric, flags, nrec


# ----------------------------------------------------------------------------- one leap, N leaps
@njit(cache=True, error_model="numpy")
def _leap(theta, theta_dot, tau, q, rec):
    """One Poincaré map. Returns (theta, theta', tau, climb, t_flight, t_stance, max_lambda_n,
    friction_demand, status, flags, t_land, theta_land, theta_dot_land, n_rec)."""
    nan = math.nan
    if not (math.isfinite(theta) and math.isfinite(theta_dot) and math.isfinite(tau)):
        return nan, nan, nan, nan, nan, nan, nan, nan, NONFINITE, 0, nan, nan, nan, 0
    tau0 = tau % TWO_PI
    st, t_hit, th_hit, thd_plus, climb, flags = flight(tau0, theta, theta_dot, q)
    tf = t_hit - tau0
    if st != OK:
        return nan, nan, nan, nan, tf, nan, nan, nan, st, flags, nan, nan, nan, 0
    # flip: the robot again stands on the right wall
    t_land = (t_hit + math.pi) % TWO_PI
    th_l = -th_hit
    thd_l = -thd_plus
    st, t_rel, th1, thd1, max_lam, fric, sflags, nrec = stance(t_land, th_l, thd_l, q, rec)
    flags |= sflags
    ts = t_rel - t_land
    if st == OK and not (math.isfinite(th1) and math.isfinite(thd1)):
        st = NONFINITE
    if st == OK and (flags & int(q[Q_STRICT])) != 0:
        st = FLAGGED
    if st != OK and st != FLAGGED:  # the state after a failed stance means nothing
        return nan, nan, nan, climb, tf, ts, max_lam, fric, st, flags, t_land, th_l, thd_l, nrec
    return (th1, thd1, t_rel % TWO_PI, climb, tf, ts, max_lam, fric, st, flags,
            t_land, th_l, thd_l, nrec)


@njit(cache=True, error_model="numpy")
def leap_kernel(theta, theta_dot, tau, q):
    """One leap: (theta, theta', tau, climb, flight_time, stance_time, max_lambda_n,
    friction_demand, status, flags)."""
    r = _leap(theta, theta_dot, tau, q, np.empty((1, 4)))
    return r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9]


@njit(cache=True, error_model="numpy")
def map_kernel(theta, theta_dot, tau, q):
    """The Poincaré map alone: (theta, theta', tau, climb, status)."""
    r = _leap(theta, theta_dot, tau, q, np.empty((1, 4)))
    return r[0], r[1], r[2], r[3], r[8]


@njit(cache=True, error_model="numpy")
def leap_many_kernel(theta, theta_dot, tau, q):
    """One leap from each of N states (1-D arrays of one length) in one call, no Python per
    leap. Returns (vals (N x 8 float: the first 8 of LEAP_FIELDS), status (N int8), flags
    (N int8)); a failed leap's row is what :func:`leap_kernel` gives (NaN where undefined)."""
    n = theta.shape[0]
    vals = np.empty((n, 8))
    status = np.empty(n, dtype=np.int8)
    flags = np.empty(n, dtype=np.int8)
    rec = np.empty((1, 4))
    for i in range(n):
        r = _leap(theta[i], theta_dot[i], tau[i], q, rec)
        vals[i, 0] = r[0]
        vals[i, 1] = r[1]
        vals[i, 2] = r[2]
        vals[i, 3] = r[3]
        vals[i, 4] = r[4]
        vals[i, 5] = r[5]
        vals[i, 6] = r[6]
        vals[i, 7] = r[7]
        status[i] = r[8]
        flags[i] = r[9]
    return vals, status, flags


@njit(cache=True, error_model="numpy")
def iterate_kernel(theta, theta_dot, tau, q, n):
    """N leaps without Python in the loop.

    Returns (vals (n x NLF float, columns LEAP_FIELDS), status (n int8), flags (n int8),
    n_ok). Entries after a leap that is not ``ok`` are NaN with status ``not_run``.
    ``t_release`` is the real time (in tau units) of the release ending each leap, counted from
    the first release; ``phase_release`` the real-frame phase omega t mod 2 pi at that release
    (the frame phase minus pi per flip).
    """
    vals = np.full((n, NLF), np.nan)
    status = np.full(n, NOT_RUN, dtype=np.int8)
    flags = np.zeros(n, dtype=np.int8)
    rec = np.empty((1, 4))
    th = theta
    thd = theta_dot
    tau0 = tau % TWO_PI
    ta = tau0
    t_real = 0.0
    n_ok = 0
    for i in range(n):
        r = _leap(th, thd, ta, q, rec)
        status[i] = r[8]
        flags[i] = r[9]
        vals[i, 4] = r[4]
        if r[8] != OK:
            break
        t_real += r[4] + r[5]
        vals[i, 0] = r[0]
        vals[i, 1] = r[1]
        vals[i, 2] = r[2]
        vals[i, 3] = r[3]
        vals[i, 5] = r[5]
        vals[i, 6] = r[6]
        vals[i, 7] = r[7]
        vals[i, 8] = t_real
        vals[i, 9] = (tau0 + t_real) % TWO_PI
        th = r[0]
        thd = r[1]
        ta = r[2]
        n_ok += 1
    return vals, status, flags, n_ok


@njit(cache=True, error_model="numpy")
def _hermite5(t, t0, t1, y0, d0, dd0, y1, d1, dd1):
    """Quintic Hermite interpolation of y with y, y', y'' at both ends; returns (y, y')."""
    h = t1 - t0
    if h <= 0.0:
        return y0, d0
    s = (t - t0) / h
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    h00 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h10 = s - 6 * s3 + 8 * s4 - 3 * s5
    h20 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    h01 = 10 * s3 - 15 * s4 + 6 * s5
    h11 = -4 * s3 + 7 * s4 - 3 * s5
    h21 = 0.5 * s3 - s4 + 0.5 * s5
    y = (h00 * y0 + h * h10 * d0 + h * h * h20 * dd0
         + h01 * y1 + h * h11 * d1 + h * h * h21 * dd1)
    # derivative
    g00 = -30 * s2 + 60 * s3 - 30 * s4
    g10 = 1 - 18 * s2 + 32 * s3 - 15 * s4
    g20 = s - 4.5 * s2 + 6 * s3 - 2.5 * s4
    g01 = 30 * s2 - 60 * s3 + 30 * s4
    g11 = -12 * s2 + 28 * s3 - 15 * s4
    g21 = 1.5 * s2 - 4 * s3 + 2.5 * s4
    yd = (g00 * y0 / h + g10 * d0 + h * g20 * dd0
          + g01 * y1 / h + g11 * d1 + h * g21 * dd1)
    return y, yd


@njit(cache=True, error_model="numpy")
def sample_kernel(theta, theta_dot, tau, q, n_leaps, dt, out):
    """Sample the motion on the uniform real-time grid t = k dt into ``out`` (m x NTF).

    Columns TRAJ_FIELDS; positions and angles in the real (unflipped) frame, ``theta_frame`` in
    the flipped one. Returns the number of rows filled (stops at a non-ok leap or when full).
    """
    m = out.shape[0]
    rec = np.empty((4096, 4))
    half = 0.5 * q[Q_D]
    A = q[Q_A]
    th = theta
    thd = theta_dot
    ta = tau % TWO_PI
    t_real = 0.0  # real time at the current release
    y_base = 0.0  # tip height at the current release
    sign = 1.0
    k = 0  # next sample index
    for i in range(n_leaps):
        r = _leap(th, thd, ta, q, rec)
        st = r[8]
        tf = r[4]
        if st != OK:
            break
        # flight samples: t in [t_real, t_real + tf)
        hc, cx0, cy0, vx0, vy0 = flight_state(ta, th, thd, q)
        while k < m and k * dt < t_real + tf:
            tt = ta + (k * dt - t_real)
            p = flight_points(tt, ta, th, hc, cx0, cy0, vx0, vy0, q)
            phi = A * math.sin(tt)
            out[k, 0] = k * dt
            out[k, 1] = sign * p[0]
            out[k, 2] = sign * p[1]
            out[k, 3] = sign * phi
            out[k, 4] = sign * p[4]
            out[k, 5] = y_base + p[5]
            out[k, 6] = sign * p[6]
            out[k, 7] = y_base + p[7]
            out[k, 8] = sign * p[8]
            out[k, 9] = y_base + p[9]
            out[k, 10] = math.nan
            out[k, 11] = i
            out[k, 12] = 0.0
            out[k, 13] = p[0]
            k += 1
        y_base += r[3]
        sign = -sign
        t_land_real = t_real + tf
        t_land = r[10]
        nrec = r[13]
        ts = r[5]
        j = 0
        while k < m and k * dt < t_land_real + ts:
            tt = t_land + (k * dt - t_land_real)
            while j < nrec - 2 and rec[j + 1, 0] < tt:
                j += 1
            if nrec >= 2:
                y, yd = _hermite5(tt, rec[j, 0], rec[j + 1, 0], rec[j, 1], rec[j, 2], rec[j, 3],
                                  rec[j + 1, 1], rec[j + 1, 2], rec[j + 1, 3])
            else:
                y, yd = rec[0, 1], rec[0, 2]
            ydd = stance_accel(tt, y, yd, q)
            lam, _lt = wall_force(tt, y, yd, ydd, q)
            jx, jy, bx, by = stance_points(tt, y, q)
            phi = A * math.sin(tt)
            out[k, 0] = k * dt
            out[k, 1] = sign * y
            out[k, 2] = sign * yd
            out[k, 3] = sign * phi
            out[k, 4] = sign * half
            out[k, 5] = y_base
            out[k, 6] = sign * (half + jx)
            out[k, 7] = y_base + jy
            out[k, 8] = sign * (half + bx)
            out[k, 9] = y_base + by
            out[k, 10] = lam
            out[k, 11] = i
            out[k, 12] = 1.0
            out[k, 13] = y
            k += 1
        t_real = t_land_real + ts
        th = r[0]
        thd = r[1]
        ta = r[2]
        if k >= m:
            break
    return k
