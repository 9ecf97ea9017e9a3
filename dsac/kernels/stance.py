"""Stance (docs/MODEL.md §3, §6): DOP853 steps with Hairer's step-size control from landing to
the release guard, with the lambda_n samples, peaks and flags along the way.

The release guard: under "paper" the last step ends at tau = 2 pi; under "contact" the stance
ends in the first step where lambda_n reaches 0 from below (at a step end or at a checked peak
between samples), located inside the step by :func:`_locate_release`.
"""

from __future__ import annotations

import math
from collections import namedtuple

from numba import njit

from ..params import Q_ATOL, Q_HMAX, Q_REL, Q_RTOL, Q_SLIM
from .dop853 import _rk_step, _rk_step_var
from .equations import (
    F_TENSION_LANDING,
    F_TENSION_STANCE,
    FALL,
    NONFINITE,
    OK,
    STEP_LIMIT,
    TWO_PI,
    _stance_observe,
    stance_accel,
)

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 6.0  # step growth capped at 6 as in Hairer's DOP853
_KEEP_HMAX = 0.43  # < _SAFETY ** 8 = 0.4305: below it the step factor exceeds 1
#: the step budget of one stance (accepted and rejected steps): at least _MAX_STEPS, and at
#: least twice the steps of max_step that span the stance, so every max_step of the declared
#: range (down to 1e-6) reaches the release within any stance_limit: 2 pi / 1e-6 = 6.3e6 steps
#: under "paper" (budget 1.26e7), stance_limit / max_step under "contact". With the defaults
#: (4 pi / 0.1 = 126 steps) the budget is _MAX_STEPS. A stance that uses it up ends with
#: status step_limit (its steps were cut far below max_step by the error control).
_MAX_STEPS = 100000

#: What a stance gives (:func:`_stance`): its status, the frame phase of its release (or of its
#: end), the state there, the largest lambda_n and friction demand |lambda_t / lambda_n| along
#: it, its flags, how many points it recorded, and Phi = d(theta, theta')(t_release) /
#: d(theta, theta')(t0) row by row (p00, p01, p10, p11; the identity unless asked for).
Stance = namedtuple("Stance", ("status", "t_release", "theta", "theta_dot", "max_lambda_n",
                               "friction_demand", "flags", "n_rec", "p00", "p01", "p10", "p11"))


@njit(cache=True, error_model="numpy")
def _err_factor(err):
    """err ** (-1/8), the step factor of DOP853's 7th-order error estimator, as three square
    roots (a pow call costs as much as a quarter of an RK step)."""
    return 1.0 / math.sqrt(math.sqrt(math.sqrt(err)))


@njit(cache=True, error_model="numpy")
def _err_norm(he5, den):
    """DOP853's scaled error norm from the step's pair (|h| e5, 2 (e5 + 0.01 e3)): |h| e5 /
    sqrt(2 (e5 + 0.01 e3)), 0 where |h| e5 is 0 (Hairer's formula, as SciPy's)."""
    return 0.0 if he5 == 0.0 else he5 / math.sqrt(den)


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


#: A checked peak of lambda_n between samples (:func:`_peak_check`): its frame phase and
#: value, and the start of the accepted step that holds it (frame phase, theta, theta',
#: theta'', sin theta, cos theta and lambda_n there).
Peak = namedtuple("Peak", ("t", "lambda_n", "t0", "theta0", "theta_dot0", "theta_ddot0",
                           "sin_theta0", "cos_theta0", "lambda_n0"))


@njit(cache=True, error_model="numpy")
def _peak_check(tv, tp, lamp, ps0, ps1, psf, pss, psc, t, lam, y0, y1, f1, sn0, cn0, tn,
                lam_n, q):
    """The peak at tv of the parabola through the samples at tp, t and tn (the accepted steps
    from tp and from t, with their start states), checked by re-stepping to it: one step from
    the start of the step that holds it gives lambda_n there, and one more parabola through
    that point and the step's ends a second try (the larger is kept). A :data:`Peak`."""
    # check it: re-step from the start of the step that holds the peak
    if tv > t:
        s_t, s0, s1, sf, ss, sc, s_lam = t, y0, y1, f1, sn0, cn0, lam
    else:
        s_t, s0, s1, sf, ss, sc, s_lam = tp, ps0, ps1, psf, pss, psc, lamp
    gvv = _rk_step(s_t, s0, s1, sf, ss, sc, tv - s_t, q)[3]
    # one more parabola through the checked point and the step's two ends
    e_t = tn if tv > t else t
    e_lam = lam_n if tv > t else lam
    tv2, gv2 = _parabola_peak(s_t, s_lam, tv, gvv, e_t, e_lam)
    if s_t < tv2 < e_t:
        gw = _rk_step(s_t, s0, s1, sf, ss, sc, tv2 - s_t, q)[3]
        if gw > gvv:
            tv = tv2
            gvv = gw
    return Peak(tv, gvv, s_t, s0, s1, sf, ss, sc, s_lam)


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
    r = _stance(t0, theta, theta_dot, q, rec, False)
    return (r.status, r.t_release, r.theta, r.theta_dot, r.max_lambda_n, r.friction_demand,
            r.flags, r.n_rec)


@njit(cache=True, error_model="numpy")
def _mul2(m00, m01, m10, m11, p00, p01, p10, p11):
    """The 2x2 product M P, entries row by row."""
    return (m00 * p00 + m01 * p10, m00 * p01 + m01 * p11,
            m10 * p00 + m11 * p10, m10 * p01 + m11 * p11)


@njit(cache=True, error_model="numpy")
def _stance(t0, theta, theta_dot, q, rec, var):
    """:func:`stance`, and with ``var`` also the derivative of its end state with respect to the
    landing state at fixed times, Phi = d(theta, theta')(t_release) / d(theta, theta')(t0):
    the product of the accepted steps' derivatives (:func:`_rk_step_var`, the same steps and
    bits as :func:`_rk_step`; the step control reads the plain state's error only) and, under
    "contact", of the last re-step to the release. Returns a :data:`Stance` (Phi the identity
    without ``var``)."""
    contact = q[Q_REL] == 1.0
    nrec_max = rec.shape[0]
    y0 = theta
    y1 = theta_dot
    t = t0
    f1, lam, lt, flags, sn0, cn0 = _stance_observe(t, y0, y1, q)
    p00, p01, p10, p11 = 1.0, 0.0, 0.0, 1.0  # Phi at t; pp.. at the previous step's start
    pp00, pp01, pp10, pp11 = 1.0, 0.0, 0.0, 1.0
    m00, m01, m10, m11 = 1.0, 0.0, 0.0, 1.0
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
            return Stance(OK, t, y0, y1, max_lam, fric, flags, nrec, p00, p01, p10, p11)
        t_end = t0 + q[Q_SLIM]
    else:
        t_end = TWO_PI  # t0 is reduced into [0, 2 pi)
        if t_end - t0 > q[Q_SLIM]:
            return Stance(FALL, t0 + q[Q_SLIM], y0, y1, max_lam, fric, flags, nrec,
                          p00, p01, p10, p11)
    hmax = q[Q_HMAX]
    n_max = max(_MAX_STEPS, 2 * int(math.ceil((t_end - t0) / hmax)))
    h = min(_initial_step(t, y0, y1, f1, q), hmax)
    if not (h > 0.0):
        return Stance(NONFINITE, t, y0, y1, max_lam, fric, flags, nrec, p00, p01, p10, p11)
    rejected = False
    # the previous sample and the start of the previous step (for the peak check)
    tp = math.nan
    lamp = math.nan
    ps0 = y0
    ps1 = y1
    psf = f1
    pss = sn0
    psc = cn0
    for _ in range(n_max):
        last = False
        if t + h >= t_end - 1e-14 * max(1.0, abs(t_end)):
            h = t_end - t
            last = True
        if h <= 1e-14:
            return Stance(NONFINITE, t, y0, y1, max_lam, fric, flags, nrec, p00, p01, p10, p11)
        if var:
            (yn0, yn1, fn, lam_n, lt_n, fl_n, snn, cnn, en, m00, m01, m10,
             m11) = _rk_step_var(t, y0, y1, f1, sn0, cn0, h, q)
        else:
            yn0, yn1, fn, lam_n, lt_n, fl_n, snn, cnn, en = _rk_step(t, y0, y1, f1, sn0, cn0, h, q)
        he5, den = en
        err = -1.0  # not yet taken: the error's square root and division only where they decide
        if not (he5 * he5 < 0.81 * den):  # else err < 0.9: accepted
            err = _err_norm(he5, den)
            if not math.isfinite(err):
                if h < 1e-12:
                    return Stance(NONFINITE, t, y0, y1, max_lam, fric, flags, nrec,
                                  p00, p01, p10, p11)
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
            if var:  # the located re-step again, with its derivative
                m00, m01, m10, m11 = _rk_step_var(t, y0, y1, f1, sn0, cn0, d, q)[9:]
                p00, p01, p10, p11 = _mul2(m00, m01, m10, m11, p00, p01, p10, p11)
            return Stance(OK, t + d, z0, z1, max_lam, fric, flags | zfl, nrec, p00, p01, p10, p11)
        # a peak of lambda_n between samples? (none before the second: tp is NaN)
        tv, gv = _parabola_peak(tp, lamp, t, lam, tn, lam_n)
        if tp < tv < tn and gv > max(max_lam, lam_n):
            pk = _peak_check(tv, tp, lamp, ps0, ps1, psf, pss, psc, t, lam, y0, y1, f1, sn0,
                             cn0, tn, lam_n, q)
            if pk.lambda_n >= 0.0 and lam_n < 0.0:
                if contact:
                    d, z0, z1, zf, zfl = _locate_release(
                        pk.t0, pk.theta0, pk.theta_dot0, pk.theta_ddot0, pk.sin_theta0,
                        pk.cos_theta0, 0.0, pk.lambda_n0, pk.t - pk.t0, pk.lambda_n, q)
                    if max_lam < 0.0:
                        max_lam = 0.0
                    if var:  # from the start of the step that holds the peak
                        m00, m01, m10, m11 = _rk_step_var(
                            pk.t0, pk.theta0, pk.theta_dot0, pk.theta_ddot0, pk.sin_theta0,
                            pk.cos_theta0, d, q)[9:]
                        if pk.t0 == t:
                            p00, p01, p10, p11 = _mul2(m00, m01, m10, m11,
                                                       p00, p01, p10, p11)
                        else:
                            p00, p01, p10, p11 = _mul2(m00, m01, m10, m11,
                                                       pp00, pp01, pp10, pp11)
                    return Stance(OK, pk.t0 + d, z0, z1, max_lam, fric, flags | zfl, nrec,
                                  p00, p01, p10, p11)
                flags |= F_TENSION_STANCE
            if pk.lambda_n > max_lam:
                max_lam = pk.lambda_n
        tp = t
        lamp = lam
        ps0 = y0
        ps1 = y1
        psf = f1
        pss = sn0
        psc = cn0
        if var:
            pp00, pp01, pp10, pp11 = p00, p01, p10, p11
            p00, p01, p10, p11 = _mul2(m00, m01, m10, m11, p00, p01, p10, p11)
        t = tn
        y0 = yn0
        y1 = yn1
        f1 = fn
        sn0 = snn
        cn0 = cnn
        if not (math.isfinite(y0) and math.isfinite(y1)):
            return Stance(NONFINITE, t, y0, y1, max_lam, fric, flags, nrec, p00, p01, p10, p11)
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
                return Stance(FALL, t, y0, y1, max_lam, fric, flags, nrec, p00, p01, p10, p11)
            return Stance(OK, t, y0, y1, max_lam, fric, flags, nrec, p00, p01, p10, p11)
        if h == hmax and he5 * he5 <= 0.18 * den:  # err <= 0.4243 < _KEEP_HMAX, no root
            rejected = False
            continue
        if err < 0.0:
            err = _err_norm(he5, den)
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
    return Stance(STEP_LIMIT, t, y0, y1, max_lam, fric, flags, nrec, p00, p01, p10, p11)


