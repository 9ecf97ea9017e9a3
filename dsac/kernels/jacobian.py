"""The exact Jacobian of one leap (docs/MODEL.md §4-§6): the derivative of the map the kernels
compute, (theta, theta', tau) at a release -> (theta, theta', tau) at the next one.

The chain, phase by phase (z = (theta, theta', tau) at release, columns in that order):

* flight (closed form, §4): the release constants (H_c, C0, V0) and theta(tau) differentiated
  with respect to z at fixed tau;
* wall hit: the guard g(tau, z) = P_x(tau; z) + D/2 = 0 gives, by the implicit function
  theorem, dtau_hit/dz = -(dg/dz) / (dg/dtau) with dg/dtau = P_x'(tau_hit);
* impact (§5): theta'_+ = (H_P - m'(l'^2 + L'l'c) s phi') / I_P with H_P = H_c + (C - P) x V_C,
  a function of z and tau_hit, differentiated in both (the time derivative times dtau_hit);
* flip: (tau, theta, theta') -> (tau + pi, -theta, -theta'), linear;
* stance (§3): the variational equations ride on the same DOP853 steps
  (:func:`dsac.kernels.stance._stance` with ``var``), so Phi is the derivative of the discrete
  stance at fixed landing and release times; the moving landing time enters through the
  saltation term, the tangent at landing being dx_land/dz - f(x_land, tau_land) dtau_land/dz;
* release (§6): "paper" ends at the fixed tau = 2 pi (nothing to add; the tau row of J is 0);
  "contact" ends where lambda_n = 0, so dtau_rel/dz = -(grad lambda_n . dx)/(dlambda_n/dtau)
  along the flow, and the state moves by f(x_rel, tau_rel) dtau_rel/dz.

What is not differentiated: the step sizes that the step control picks (they depend on the
state through the error estimate; their effect is of the order of the tolerance) and the
re-step that locates a contact release, taken as the exact crossing of the flow.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..params import Q_A, Q_COS_B0, Q_DL, Q_GAMMA, Q_J, Q_JB, Q_LE, Q_M1, Q_MU, Q_REL, Q_S
from .equations import (
    FLAGGED,
    OK,
    TWO_PI,
    _joint_terms,
    _stance_terms,
    coupling,
    flight_inertia,
    flight_integrals,
    inertia,
    links,
    stance_accel,
    wrap_2pi,
)
from .flight import flight_angles, flight_state, flight_theta
from .leap import _orbit_arrays, _phases, _record, _store


# ----------------------------------------------------------------------------- flight, impact
@njit(cache=True, error_model="numpy")
def flight_jacobian(tau0, theta0, theta_dot0, t, q, out):
    """Derivatives of the flight's end with respect to the release (theta0, theta_dot0, tau0).

    ``t`` is the wall hit of the flight released at tau0 (:func:`wall_guard`). Writes into
    ``out`` (3 x 3) the rows d tau_hit, d theta_hit, d theta'_+ (after the impact, before the
    flip), columns (theta0, theta_dot0, tau0). Returns theta'_+ (as the derivative sees it).
    """
    A = q[Q_A]
    s = q[Q_S]
    _mj, mb, _L, l = links(q)
    ms = mb
    le = q[Q_LE]  # C - P = L_e e(aL) + m'l' e(beta)
    d = q[Q_DL]
    mu = q[Q_MU]
    g = q[Q_GAMMA]
    ml2 = mu * l * l + q[Q_JB]  # N with the leg's mass at the joint
    den = q[Q_J] + ml2
    # release (docs/MODEL.md §4): C = P + L_e e(aL) + m'l' e(beta), tip at rest
    hc, _cx0, _cy0, vx0, vy0 = flight_state(tau0, theta0, theta_dot0, q)
    phi0, phid0, sl0, cl0, sb0, cb0, bd0 = flight_angles(tau0, theta0, theta_dot0, q)
    c0 = q[Q_COS_B0] * math.cos(phi0)
    c0_t = -q[Q_COS_B0] * math.sin(phi0) * phid0
    # at the hit
    dt = t - tau0
    th, thd = flight_theta(t, tau0, theta0, hc, q)
    if d != 0.0:
        df, _dw, _r1, _r2 = flight_integrals(t, tau0, q)
        ic0, n0, _ic0_t, _n0_t = flight_inertia(tau0, q)
    phi, phid, sl, cl, sb, cb, bd = flight_angles(t, th, thd, q)
    pxd = vx0 + ms * l * cb * bd + le * cl * thd  # dg/dtau
    vy = vy0 - g * dt
    rx = -(ms * l * sb + le * sl)  # C - P
    ry = ms * l * cb + le * cl
    hp = hc + rx * vy - ry * vx0
    c = q[Q_COS_B0] * math.cos(phi)  # cos(b0 + s phi)
    mLl = mb * _L * l
    ip = inertia(c, q)
    num = hp - coupling(c, q) * s * phid
    thdp = num / ip
    # d/dtau at fixed release
    rx_t = -(ms * l * cb * bd + le * cl * thd)
    ry_t = -(ms * l * sb * bd + le * sl * thd)
    hp_t = rx_t * vy - rx * g - ry_t * vx0
    c_t = -q[Q_COS_B0] * math.sin(phi) * phid
    num_t = hp_t - mb * _L * l * c_t * s * phid + coupling(c, q) * s * phi
    thdp_t = (num_t - thdp * 2.0 * mLl * c_t) / ip
    for j in range(3):
        # unit vectors of (theta0, theta_dot0, tau0)
        e_th = 1.0 if j == 0 else 0.0
        e_thd = 1.0 if j == 1 else 0.0
        e_tau = 1.0 if j == 2 else 0.0
        dbe0 = e_th + s * phid0 * e_tau
        dbd0 = e_thd - s * phi0 * e_tau
        # H_c = J' theta' + N0 beta' + mu d (d + l c) theta' (flight_state); the last terms
        # vanish with the leg's mass at the joint
        dhc = (q[Q_J] * e_thd + ml2 * dbd0
               + mu * d * ((d + l * c0) * e_thd + l * c0_t * e_tau * (theta_dot0 + bd0)
                           + l * c0 * dbd0))
        dvx0 = (le * sl0 * theta_dot0 * e_th - le * cl0 * e_thd
                + ms * l * sb0 * bd0 * dbe0 - ms * l * cb0 * dbd0)
        dvy0 = (-le * cl0 * theta_dot0 * e_th - le * sl0 * e_thd
                - ms * l * cb0 * bd0 * dbe0 - ms * l * sb0 * dbd0)
        dcx0 = -le * cl0 * e_th - ms * l * cb0 * dbe0
        # at fixed tau: d(tau - tau0) = -e_tau
        if d == 0.0:
            dth = e_th + (dhc * dt - hc * e_tau + ml2 * s * A * math.cos(tau0) * e_tau) / den
        else:  # theta = theta0 + H_c (F(t) - F(tau0)) - s (W(t) - W(tau0))
            dth = e_th + dhc * df - (hc - n0 * s * phid0) / ic0 * e_tau
        dpx = dcx0 + dvx0 * dt - vx0 * e_tau + (ms * l * cb + le * cl) * dth
        dthit = -dpx / pxd
        # impact at fixed tau, then the moving hit time
        drx = -(ms * l * cb + le * cl) * dth
        dry = -(ms * l * sb + le * sl) * dth
        dvy = dvy0 + g * e_tau
        dhp = dhc + drx * vy + rx * dvy - dry * vx0 - ry * dvx0
        out[0, j] = dthit
        out[1, j] = dth + thd * dthit
        out[2, j] = dhp / ip + thdp_t * dthit
    return thdp


# ----------------------------------------------------------------------------- contact release
@njit(cache=True, error_model="numpy")
def lambda_n_gradient(tau, theta, theta_dot, q):
    """(lambda_n, d/dtheta, d/dtheta', d/dtau at fixed state, theta'') of the stance's normal
    force (docs/MODEL.md §3), with theta'' from the stance equation."""
    s = q[Q_S]
    _mj, mb, L, l = links(q)
    mt = q[Q_M1]  # M' r + m' (docs/MODEL.md §3)
    thdd, sL, cL, sB, cB, phid, phidd = _stance_terms(tau, theta, theta_dot, q)
    # theta'' = rhs / I_P and its partial derivatives
    _phid, _phidd, _sp, _cp, c, c_phi = _joint_terms(tau, q)
    mLl = mb * L * l
    ip = inertia(c, q)
    c_t = c_phi * phid
    cphi_t = -c * phid
    rhs_t = (-2.0 * mLl * theta_dot * (cphi_t * phid + c_phi * phidd)
             - mLl * s * (cphi_t * phid * phid + 2.0 * c_phi * phid * phidd)
             - mb * L * l * c_t * s * phidd + coupling(c, q) * s * phid
             + q[Q_GAMMA] * mb * l * cB * s * phid)
    T_t = (rhs_t - thdd * 2.0 * mLl * c_t) / ip
    T_th = q[Q_GAMMA] * (mt * L * cL + mb * l * cB) / ip
    T_thd = -2.0 * mLl * c_phi * phid / ip
    # lambda_n = Lambda(tau, theta, theta', T) at T = theta''
    bd = theta_dot + s * phid
    bdd = thdd + s * phidd
    lam = mt * L * (-cL * thdd + sL * theta_dot * theta_dot) + mb * l * (-cB * bdd + sB * bd * bd)
    lam_T = -mt * L * cL - mb * l * cB
    lam_th = mt * L * (sL * thdd + cL * theta_dot * theta_dot) + mb * l * (sB * bdd + cB * bd * bd)
    lam_thd = 2.0 * mt * L * sL * theta_dot + 2.0 * mb * l * sB * bd
    lam_tau = mb * l * s * (sB * phid * bdd + cB * phid + cB * phid * bd * bd
                            + 2.0 * sB * bd * phidd)
    return (lam, lam_th + lam_T * T_th, lam_thd + lam_T * T_thd, lam_tau + lam_T * T_t, thdd)


# ----------------------------------------------------------------------------- one leap
@njit(cache=True, error_model="numpy")
def _leap_jacobian(theta, theta_dot, tau, q, J):
    """:func:`dsac.kernels.leap._leap` (the same :data:`Leap`, bit for bit) and its Jacobian
    written into ``J`` (3 x 3): rows (theta1, theta_dot1, tau1), columns (theta, theta_dot, tau).
    Release "paper": the tau row is 0. A leap whose state is undefined: J all NaN."""
    J[:, :] = math.nan
    ph = _phases(theta, theta_dot, tau, q, np.empty((1, 4)), True)
    r = ph.leap
    if r.status != OK and r.status != FLAGGED:
        return r
    # the state at landing, and at the release: the next Poincaré point (ok or flagged)
    t_land, th_l, thd_l = r.t_land, r.theta_land, r.theta_dot_land
    th_end, thd_end = r.theta, r.theta_dot
    F = np.empty((3, 3))
    flight_jacobian(wrap_2pi(tau), theta, theta_dot, ph.t_hit, q, F)
    # flip, then the tangent at landing corrected for the moving landing time
    f_l = stance_accel(t_land, th_l, thd_l, q)
    contact = q[Q_REL] == 1.0
    for j in range(3):
        dtl = F[0, j]
        dth = -F[1, j]
        dthd = -F[2, j]
        if contact and ph.t_release == t_land:  # released at landing (lambda_n >= 0 there)
            J[0, j] = dth
            J[1, j] = dthd
            J[2, j] = dtl
            continue
        x0 = dth - thd_l * dtl
        x1 = dthd - f_l * dtl
        y0 = ph.p00 * x0 + ph.p01 * x1
        y1 = ph.p10 * x0 + ph.p11 * x1
        if contact:
            _lam, l_th, l_thd, l_tau, f_r = lambda_n_gradient(ph.t_release, th_end, thd_end, q)
            rate = l_tau + l_th * thd_end + l_thd * f_r
            dtr = -(l_th * y0 + l_thd * y1) / rate
            J[0, j] = y0 + thd_end * dtr
            J[1, j] = y1 + f_r * dtr
            J[2, j] = dtr
        else:
            J[0, j] = y0
            J[1, j] = y1
            J[2, j] = 0.0
    return r


@njit(cache=True, error_model="numpy")
def leap_jacobian(theta, theta_dot, tau, q):
    """One leap and its exact Jacobian: (the :data:`Leap` that ``_leap`` returns, J (3 x 3)).

    J = d(theta1, theta_dot1, tau1)/d(theta, theta_dot, tau). Release "paper": tau1 = 0 is
    fixed, J's last row is 0 and the 2-D map's Jacobian is J[:2, :2]; "contact": the 3-D map's.
    J is all NaN when the leap's state is undefined (a status other than ok / flagged)."""
    J = np.empty((3, 3))
    r = _leap_jacobian(theta, theta_dot, tau, q, J)
    return r, J


@njit(cache=True, error_model="numpy")
def leap_jacobian_kernel(theta, theta_dot, tau, q):
    """:func:`leap_jacobian` for a caller in Python: (the LEAP_KERNEL_FIELDS as a plain tuple,
    J) (as :func:`dsac.kernels.leap.leap_kernel`)."""
    r, J = leap_jacobian(theta, theta_dot, tau, q)
    return (r.theta, r.theta_dot, r.tau, r.climb, r.flight_time, r.stance_time, r.max_lambda_n,
            r.friction_demand, r.status, r.flags), J


@njit(cache=True, error_model="numpy")
def leap_many_jacobian_kernel(theta, theta_dot, tau, q):
    """:func:`dsac.kernels.leap.leap_many_kernel` with each leap's Jacobian: (vals, status,
    flags, jac (N x 3 x 3))."""
    n = theta.shape[0]
    vals = np.empty((n, 8))
    status = np.empty(n, dtype=np.int8)
    flags = np.empty(n, dtype=np.int8)
    jac = np.empty((n, 3, 3))
    for i in range(n):
        r = _leap_jacobian(theta[i], theta_dot[i], tau[i], q, jac[i])
        _store(vals, i, r)
        status[i] = r.status
        flags[i] = r.flags
    return vals, status, flags, jac


@njit(cache=True, error_model="numpy")
def iterate_jacobian_kernel(theta, theta_dot, tau, q, n):
    """:func:`dsac.kernels.leap.iterate_kernel` with each leap's Jacobian: (vals, status, flags,
    n_ok, jac (n x 3 x 3), NaN after the last ok leap). The Jacobian of P^k along the orbit is
    jac[k-1] ... jac[0]."""
    vals, status, flags = _orbit_arrays(n)
    jac = np.full((n, 3, 3), np.nan)
    tau0 = tau % TWO_PI
    th, thd, ta = theta, theta_dot, tau0
    t_real = 0.0
    n_ok = 0
    for i in range(n):
        r = _leap_jacobian(th, thd, ta, q, jac[i])
        t_real = _record(vals, status, flags, i, r, tau0, t_real)
        if r.status != OK:
            jac[i, :, :] = math.nan
            break
        th, thd, ta = r.theta, r.theta_dot, r.tau
        n_ok += 1
    return vals, status, flags, n_ok, jac
