"""One leap and what is built on it (docs/MODEL.md §4-§7).

:func:`_phases` (behind :func:`_leap`) reads top to bottom through the phases of a leap:
flight (the closed-form flow) -> wall guard -> impact -> flip (dsac/kernels/flight.py) -> stance
to the release guard (dsac/kernels/stance.py) -> release. Then N leaps (leap_many_kernel,
iterate_kernel), the trajectory sampler and the stance record's Hermite sampling.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..params import Q_STRICT, Q_WALL_GAP
from .equations import (
    FLAGGED,
    NONFINITE,
    NOT_RUN,
    OK,
    TWO_PI,
    joint_angle,
    stance_force,
    stance_points,
    wrap_2pi,
)
from .flight import flight_points, flight_state, flip, impact, wall_guard
from .stance import _stance

#: What one leap gives (:func:`_leap`): the next Poincaré point, the leap's readings, its
#: status and flags, the landing state after the flip and how many stance points were recorded.
Leap = namedtuple("Leap", ("theta", "theta_dot", "tau", "climb", "flight_time", "stance_time",
                           "max_lambda_n", "friction_demand", "status", "flags", "t_land",
                           "theta_land", "theta_dot_land", "n_rec"))
#: What :func:`_phases` gives: the :data:`Leap`, the impact and release times (t_hit,
#: t_release) and the stance's variational matrix row by row (p00, p01, p10, p11).
Phases = namedtuple("Phases", ("leap", "t_hit", "t_release", "p00", "p01", "p10", "p11"))
#: What leap_kernel returns, in this order.
LEAP_KERNEL_FIELDS = Leap._fields[:10]
#: Columns of the per-leap float output of iterate_kernel (leap_many_kernel: the first 8).
LEAP_FIELDS = (*Leap._fields[:8], "t_release", "phase_release")
N_LEAP_FIELDS = len(LEAP_FIELDS)
_FLIGHT_TIME, _T_RELEASE, _PHASE_RELEASE = (LEAP_FIELDS.index(f) for f in
                                            ("flight_time", "t_release", "phase_release"))
# columns of a trajectory sample row
TRAJ_FIELDS = ("t", "theta", "theta_dot", "phi", "tip_x", "tip_y", "joint_x", "joint_y",
               "body_x", "body_y", "lambda_n", "leap", "stance", "theta_frame")
N_TRAJ_FIELDS = len(TRAJ_FIELDS)


# ----------------------------------------------------------------------------- one leap
@njit(cache=True, error_model="numpy")
def _leap(theta, theta_dot, tau, q, rec):
    """One Poincaré map from a release at frame phase tau (docs/MODEL.md §4-§7): the
    :data:`Leap` of :func:`_phases`.

    ``rec`` (m x 4) receives the stance record when m > 1 (:func:`dsac.kernels.stance.stance`).
    """
    return _phases(theta, theta_dot, tau, q, rec, False).leap


@njit(cache=True, error_model="numpy")
def _phases(theta, theta_dot, tau, q, rec, var):
    """One leap, phase by phase: flight, wall guard, impact, flip, stance, release.

    Returns :data:`Phases`: the :data:`Leap`, the impact and release times and, with ``var``,
    the stance's variational matrix d(theta, theta')_release / d(theta, theta')_landing
    (:func:`dsac.kernels.stance._stance`; what the exact Jacobian, dsac/kernels/jacobian.py,
    builds on). NaN where the leap did not get there.
    """
    nan = math.nan
    if not (math.isfinite(theta) and math.isfinite(theta_dot) and math.isfinite(tau)):
        return Phases(_no_stance(NONFINITE, nan, 0), nan, nan, nan, nan, nan, nan)
    tau0 = wrap_2pi(tau)
    # flight: the closed-form flow from the release, the tip at rest on the right wall
    flow = flight_state(tau0, theta, theta_dot, q)
    # the wall guard: the tip reaches the far wall (or the flight is blocked, or too long)
    g = wall_guard(tau0, theta, theta_dot, flow, q)
    tf = g.t - tau0
    if g.status != OK:
        return Phases(_no_stance(g.status, tf, g.flags), g.t, nan, nan, nan, nan, nan)
    # impact: the tip sticks; the angular momentum about it is conserved
    thd_plus = impact(g.t, tau0, flow, g.com_x, g.com_y, g.tip_x, g.tip_y, q)
    # flip: the robot again stands on the right wall
    t_land, th_l, thd_l = flip(g.t, g.theta, thd_plus)
    # stance: pinned at the tip until the release guard
    s = _stance(t_land, th_l, thd_l, q, rec, var)
    flags = g.flags | s.flags
    # release: the next Poincaré point
    st, th1, thd1, tau1 = release(s.status, s.t_release, s.theta, s.theta_dot, flags, q)
    r = Leap(theta=th1, theta_dot=thd1, tau=tau1, climb=g.tip_y, flight_time=tf,
             stance_time=s.t_release - t_land, max_lambda_n=s.max_lambda_n,
             friction_demand=s.friction_demand, status=st, flags=flags, t_land=t_land,
             theta_land=th_l, theta_dot_land=thd_l, n_rec=s.n_rec)
    return Phases(r, g.t, s.t_release, s.p00, s.p01, s.p10, s.p11)


@njit(cache=True, error_model="numpy")
def release(status, t_rel, theta, theta_dot, flags, q):
    """The release that ends a stance at t_rel (docs/MODEL.md §6-§7): the tip leaves the right
    wall at rest, so the stance's end state is the next Poincaré point, at frame phase t_rel mod
    2 pi. A non-finite state ends the leap ``nonfinite``, a strict flag ``flagged``; the state
    after a failed stance means nothing (NaN). Returns (status, theta, theta', tau)."""
    nan = math.nan
    if status == OK and not (math.isfinite(theta) and math.isfinite(theta_dot)):
        status = NONFINITE
    if status == OK and (flags & int(q[Q_STRICT])) != 0:
        status = FLAGGED
    if status != OK and status != FLAGGED:
        return status, nan, nan, nan
    return status, theta, theta_dot, wrap_2pi(t_rel)


@njit(cache=True, error_model="numpy")
def _no_stance(status, flight_time, flags):
    """The :data:`Leap` of a leap that ended before its stance."""
    nan = math.nan
    return Leap(theta=nan, theta_dot=nan, tau=nan, climb=nan, flight_time=flight_time,
                stance_time=nan, max_lambda_n=nan, friction_demand=nan, status=status,
                flags=flags, t_land=nan, theta_land=nan, theta_dot_land=nan, n_rec=0)


# ----------------------------------------------------------------------------- N leaps
@njit(cache=True, error_model="numpy")
def leap_kernel(theta, theta_dot, tau, q):
    """One leap, for a caller in Python: the :data:`LEAP_KERNEL_FIELDS` of its :data:`Leap` as
    a plain tuple (numba returns a namedtuple through its Python constructor, ~0.5 us a call,
    10% of a leap; inside the kernels a namedtuple costs nothing)."""
    r = _leap(theta, theta_dot, tau, q, np.empty((1, 4)))
    return (r.theta, r.theta_dot, r.tau, r.climb, r.flight_time, r.stance_time, r.max_lambda_n,
            r.friction_demand, r.status, r.flags)


@njit(cache=True, error_model="numpy")
def map_kernel(theta, theta_dot, tau, q):
    """The Poincaré map alone: (theta, theta', tau, climb, status)."""
    r = _leap(theta, theta_dot, tau, q, np.empty((1, 4)))
    return r.theta, r.theta_dot, r.tau, r.climb, r.status


@njit(cache=True, error_model="numpy")
def _store(vals, i, r):
    """Row i of vals <- the first 8 LEAP_FIELDS of the :data:`Leap` r."""
    vals[i, 0] = r.theta
    vals[i, 1] = r.theta_dot
    vals[i, 2] = r.tau
    vals[i, 3] = r.climb
    vals[i, 4] = r.flight_time
    vals[i, 5] = r.stance_time
    vals[i, 6] = r.max_lambda_n
    vals[i, 7] = r.friction_demand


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
        _store(vals, i, r)
        status[i] = r.status
        flags[i] = r.flags
    return vals, status, flags


@njit(cache=True, error_model="numpy")
def iterate_kernel(theta, theta_dot, tau, q, n):
    """N leaps without Python in the loop.

    Returns (vals (n x N_LEAP_FIELDS float, columns LEAP_FIELDS), status (n int8), flags (n int8),
    n_ok). Entries after a leap that is not ``ok`` are NaN with status ``not_run``.
    ``t_release`` is the real time (in tau units) of the release ending each leap, counted from
    the first release; ``phase_release`` the real-frame phase omega t mod 2 pi at that release
    (the frame phase minus pi per flip).
    """
    vals, status, flags = _orbit_arrays(n)
    rec = np.empty((1, 4))
    tau0 = tau % TWO_PI
    th, thd, ta = theta, theta_dot, tau0
    t_real = 0.0
    n_ok = 0
    for i in range(n):
        r = _leap(th, thd, ta, q, rec)
        t_real = _record(vals, status, flags, i, r, tau0, t_real)
        if r.status != OK:
            break
        th, thd, ta = r.theta, r.theta_dot, r.tau
        n_ok += 1
    return vals, status, flags, n_ok


@njit(cache=True, error_model="numpy")
def _orbit_arrays(n):
    """The outputs of an orbit of n leaps before it runs: (vals (n x N_LEAP_FIELDS, NaN), status (n,
    not_run), flags (n, 0))."""
    return (np.full((n, N_LEAP_FIELDS), np.nan), np.full(n, NOT_RUN, dtype=np.int8),
            np.zeros(n, dtype=np.int8))


@njit(cache=True, error_model="numpy")
def _record(vals, status, flags, i, r, tau0, t_real):
    """Row i of an orbit's outputs from its leap r (a failed leap's row: its flight time only);
    returns the real time at the leap's release (counted from the orbit's first one)."""
    status[i] = r.status
    flags[i] = r.flags
    vals[i, _FLIGHT_TIME] = r.flight_time
    if r.status != OK:
        return t_real
    t_real += r.flight_time + r.stance_time
    _store(vals, i, r)
    vals[i, _T_RELEASE] = t_real
    vals[i, _PHASE_RELEASE] = wrap_2pi(tau0 + t_real)
    return t_real


# ----------------------------------------------------------------------------- stance record
REC_ROWS = 4096  # stance points a record holds (a stance takes ~20 steps at the defaults)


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
def stance_at(tau, rec, n_rec, j):
    """(theta, theta') at frame phase tau of a recorded stance, ``rec[:n_rec]`` with rows
    (tau, theta, theta', theta'') of :func:`dsac.kernels.stance.stance`: quintic Hermite between
    the recorded points around tau (the one point of a zero-length stance as it is).

    The search for the interval starts at j, the caller's previous one (its taus ascend).
    Returns (j, theta, theta')."""
    while j < n_rec - 2 and rec[j + 1, 0] < tau:
        j += 1
    if n_rec >= 2:
        y, yd = _hermite5(tau, rec[j, 0], rec[j + 1, 0], rec[j, 1], rec[j, 2], rec[j, 3],
                          rec[j + 1, 1], rec[j + 1, 2], rec[j + 1, 3])
    else:
        y, yd = rec[0, 1], rec[0, 2]
    return j, y, yd


@njit(cache=True, error_model="numpy")
def record_forces(taus, rec, n_rec, q):
    """Wall force (lambda_n, lambda_t) along a recorded stance at ascending frame phases taus
    (:func:`stance_at`, then the stance equation and the wall force at each)."""
    lam = np.empty(taus.shape[0])
    lt = np.empty(taus.shape[0])
    j = 0
    for i in range(taus.shape[0]):
        j, y, yd = stance_at(taus[i], rec, n_rec, j)
        lam[i], lt[i] = stance_force(taus[i], y, yd, q)
    return lam, lt


@njit(cache=True, error_model="numpy")
def _put_sample(out, k, t, theta, theta_dot, phi, tip_x, tip_y, joint_x, joint_y, body_x, body_y,
                lambda_n, leap, stance, theta_frame):
    """Row k of a trajectory sample: the columns of :data:`TRAJ_FIELDS`, in that order."""
    out[k, 0] = t
    out[k, 1] = theta
    out[k, 2] = theta_dot
    out[k, 3] = phi
    out[k, 4] = tip_x
    out[k, 5] = tip_y
    out[k, 6] = joint_x
    out[k, 7] = joint_y
    out[k, 8] = body_x
    out[k, 9] = body_y
    out[k, 10] = lambda_n
    out[k, 11] = leap
    out[k, 12] = stance
    out[k, 13] = theta_frame


@njit(cache=True, error_model="numpy")
def sample_kernel(theta, theta_dot, tau, q, n_leaps, dt, out):
    """Sample the motion on the uniform real-time grid t = k dt into ``out`` (m x N_TRAJ_FIELDS).

    Columns TRAJ_FIELDS; positions and angles in the real (unflipped) frame, ``theta_frame`` in
    the flipped one. Returns the number of rows filled (stops at a non-ok leap or when full).
    """
    m = out.shape[0]
    rec = np.empty((REC_ROWS, 4))
    half = 0.5 * q[Q_WALL_GAP]
    th = theta
    thd = theta_dot
    ta = tau % TWO_PI
    t_real = 0.0  # real time at the current release
    y_base = 0.0  # tip height at the current release
    sign = 1.0
    k = 0  # next sample index
    for i in range(n_leaps):
        r = _leap(th, thd, ta, q, rec)
        tf = r.flight_time
        if r.status != OK:
            break
        # flight samples: t in [t_real, t_real + tf)
        hc, cx0, cy0, vx0, vy0 = flight_state(ta, th, thd, q)
        while k < m and k * dt < t_real + tf:
            tt = ta + (k * dt - t_real)
            p = flight_points(tt, ta, th, hc, cx0, cy0, vx0, vy0, q)
            phi, _phid, _phidd = joint_angle(tt, q)
            _put_sample(out, k, k * dt, sign * p.theta, sign * p.theta_dot, sign * phi,
                        sign * p.tip_x, y_base + p.tip_y, sign * p.joint_x, y_base + p.joint_y,
                        sign * p.body_x, y_base + p.body_y, math.nan, i, 0.0, p.theta)
            k += 1
        y_base += r.climb
        sign = -sign
        t_land_real = t_real + tf
        ts = r.stance_time
        j = 0
        # stance samples: t in [t_land_real, t_land_real + ts), from the stance record
        while k < m and k * dt < t_land_real + ts:
            tt = r.t_land + (k * dt - t_land_real)
            j, y, yd = stance_at(tt, rec, r.n_rec, j)
            lam, _lt = stance_force(tt, y, yd, q)
            jx, jy, bx, by = stance_points(tt, y, q)
            phi, _phid, _phidd = joint_angle(tt, q)
            _put_sample(out, k, k * dt, sign * y, sign * yd, sign * phi, sign * half, y_base,
                        sign * (half + jx), y_base + jy, sign * (half + bx), y_base + by, lam, i,
                        1.0, y)
            k += 1
        t_real = t_land_real + ts
        th = r.theta
        thd = r.theta_dot
        ta = r.tau
        if k >= m:
            break
    return k
