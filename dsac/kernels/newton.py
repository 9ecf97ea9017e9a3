"""Fixed points of P^k and the Jacobian of P^k, each in one numba call (docs/MODEL.md §8).

* :func:`newton_kernel` -- the safeguarded Newton of ``dsac.analysis.fixed_points`` on
  ``F(z) = z - P^k(z)`` (:func:`_newton`): the step damped to ``|dz| <= 0.5`` (max norm), a
  backtracking line search (12 halvings, sufficient decrease ``1 - 1e-4 alpha``), ``singular``
  when ``cond_2(I - J) > 1e14``, the noise-floor acceptance (``r <= max(1e3 tol, 1e-9)`` when
  the line search cannot decrease ``r``), a stall test (two steps below 1e-14) and a stagnation
  test (:data:`CREEP_STEPS` steps in a row damped below :data:`CREEP_ALPHA`); then the
  orbit's minimal period d, the point polished on P^d. Returns the point, d, the orbit and its
  climbs, the Jacobian of ``P^d`` at the point (its eigenvalues are the multipliers), the
  status (:data:`NEWTON_STATUSES`), the leap status of a failed leap, the iterations and the
  residual.
* :func:`newton_first_kernel` -- that search from several starts in turn, up to the first that
  converges to an orbit of the period asked for.
* :func:`map_jacobian_kernel` -- ``P^k(z)`` and its Jacobian.

The largest Lyapunov exponent is in :mod:`.lyapunov`, the 2 x 2 / 3 x 3 solve and condition
number in :mod:`.linalg`.

The Jacobian is chosen by a method code (the index in :data:`dsac.params.JACOBIANS`): ``exact``
-- the product of the exact one-leap Jacobians (:func:`dsac.kernels.jacobian.leap_jacobian`)
along the k leaps; ``forward`` -- forward differences of ``P^k`` with step ``step`` (the paper's
method); ``central`` -- central differences, a perturbed leap that fails falling back to the
one-sided difference on the other side. The finite differences are those of
``dsac.analysis.jacobians``, operation for operation.

The map is 2-D ``(theta, theta')`` for release "paper" (tau = 0 at every release) and 3-D
``(theta, theta', tau)`` for "contact"; the phase is wrapped as in ``dsac.analysis.maps``.
Nothing here raises: a failed leap is a status.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..params import JACOBIANS, Q_REL
from .equations import OK, TWO_PI
from .jacobian import _leap_jacobian
from .leap import _leap
from .linalg import _solve, cond2

# Jacobian methods by code: their index in dsac.params.JACOBIANS
J_EXACT, J_FORWARD, J_CENTRAL = (JACOBIANS.index(m) for m in ("exact", "forward", "central"))
#: Newton outcomes, by code (the analysis layer's FIXED_POINT_STATUSES)
#: "reached_avoid": an iterate came within avoid_tol of the point the caller said to avoid (a
#: fixed point it already knows, e.g. the period-1 point a period-2 search starts beside)
NEWTON_STATUSES = ("ok", "no_convergence", "leap_failed", "singular", "reached_avoid")
N_OK, N_NO_CONVERGENCE, N_LEAP_FAILED, N_SINGULAR, N_REACHED_AVOID = 0, 1, 2, 3, 4
#: I - J is singular for Newton above this 2-norm condition number
SINGULAR_COND = 1e14
#: stagnation, in a search over several starts (newton_first_kernel): CREEP_STEPS accepted steps
#: in a row with a line-search factor below CREEP_ALPHA (>= 5 halvings each) end that start's
#: solve as no_convergence -- Newton is crawling far from a root, the next start is tried
#: (cf. MINPACK's "iteration is not making good progress"). Over 1,586 solves of a 20 x 20
#: plane of Fig. 3 no converging solve had two such steps in a row and the failing ones spent
#: 51 % of Newton's leaps, a third of it after their third; a classification cell is ~10 %
#: cheaper. On the 200 x 200 Fig. 3 map 2 cells of 40,000 change regime (omega 8.4 rad/s, A
#: ~0.1: a crawl that reached an unstable P1 with |lambda| 13 or 57 stops; one cell finds the
#: stable descending gait instead, one no fixed point) and one P2 orbit is listed from its
#: other point
CREEP_ALPHA = 1.0 / 16.0
CREEP_STEPS = 3

#: What one Newton solve gives (:func:`_newton`): the last iterate z, P^k(z), dP^k/dz there,
#: the status (:data:`NEWTON_STATUSES`), the leap status, iterations, residual, and the states,
#: climbs and flag bits of z's k leaps.
Solve = namedtuple("Solve", ("z", "pz", "jacobian", "status", "leap_status", "iterations",
                             "residual", "states", "climbs", "flags"))
#: What :func:`newton_kernel` gives (:func:`_orbit`): the point z, the minimal period d, the
#: orbit (d x dim), its d climbs, dP^d/dz at z, the status, the leap status, iterations,
#: residual and the OR of the orbit's flag bits.
Orbit = namedtuple("Orbit", ("z", "period", "orbit", "climbs", "jacobian", "status",
                             "leap_status", "iterations", "residual", "flags"))


@njit(cache=True, error_model="numpy")
def map_dim(q):
    """2 for release "paper", 3 for "contact"."""
    return 3 if q[Q_REL] == 1.0 else 2


@njit(cache=True, error_model="numpy")
def _wrap(d):
    """A phase difference wrapped into [-pi, pi)."""
    return (d + math.pi) % TWO_PI - math.pi


# ----------------------------------------------------------------------------- P^k
@njit(cache=True, error_model="numpy")
def _put(out, th, thd, ta, dim):
    """out <- the map's state (theta, theta', and tau for the 3-D map)."""
    out[0] = th
    out[1] = thd
    if dim == 3:
        out[2] = ta


@njit(cache=True, error_model="numpy")
def _power(z, k, dim, q, rec, out):
    """out <- P^k(z) (NaN after a failed leap). Returns the status of the first leap that is not
    ok (OK if none). The leaps run as in iterate_kernel: tau wrapped, then each release's."""
    th = z[0]
    thd = z[1]
    ta = z[2] % TWO_PI if dim == 3 else 0.0
    for _ in range(k):
        r = _leap(th, thd, ta, q, rec)
        if r.status != OK:
            out[:] = math.nan
            return r.status
        th = r.theta
        thd = r.theta_dot
        ta = r.tau
    _put(out, th, thd, ta, dim)
    return OK


@njit(cache=True, error_model="numpy")
def _residual(z, pz, dim, f):
    """f <- z - P^k(z) (phase wrapped); returns its max norm."""
    r = 0.0
    for i in range(dim):
        d = z[i] - pz[i]
        if i == 2:
            d = _wrap(d)
        f[i] = d
        if abs(d) > r:
            r = abs(d)
    return r


@njit(cache=True, error_model="numpy")
def _column(jac, j, a, b, dim, den):
    """jac[:, j] <- (a - b) / den, the phase component wrapped."""
    for i in range(dim):
        d = a[i] - b[i]
        if i == 2:
            d = _wrap(d)
        jac[i, j] = d / den


@njit(cache=True, error_model="numpy")
def _walk(z, k, dim, q, rec, with_jac, out, jac, states, climbs, flags):
    """out <- P^k(z), states[i] <- P^(i+1)(z), climbs[i] and flags[i] <- leap i's; with_jac: also
    jac <- dP^k/dz, the product of the exact one-leap Jacobians along the k leaps (J_{k-1} ...
    J_0; their 2 x 2 blocks for the 2-D map). The leaps are :func:`_power`'s bit for bit
    (``_leap_jacobian`` runs ``_leap``'s operations). Returns the status of the first leap
    that is not ok (OK if none; out and jac NaN then)."""
    th = z[0]
    thd = z[1]
    ta = z[2] % TWO_PI if dim == 3 else 0.0
    tmp = np.empty((dim, dim))
    jl = np.empty((3, 3))
    if with_jac:
        for i in range(dim):
            for j in range(dim):
                jac[i, j] = 1.0 if i == j else 0.0
    for n in range(k):
        if with_jac:
            r = _leap_jacobian(th, thd, ta, q, jl)
        else:
            r = _leap(th, thd, ta, q, rec)
        if r.status != OK:
            if with_jac:
                jac[:, :] = math.nan
            out[:] = math.nan
            return r.status
        if with_jac:
            for i in range(dim):
                for j in range(dim):
                    s = 0.0
                    for m in range(dim):
                        s += jl[i, m] * jac[m, j]
                    tmp[i, j] = s
            jac[:, :] = tmp
        th = r.theta
        thd = r.theta_dot
        ta = r.tau
        states[n, 0] = th
        states[n, 1] = thd
        if dim == 3:
            states[n, 2] = ta
        climbs[n] = r.climb
        flags[n] = r.flags
    _put(out, th, thd, ta, dim)
    return OK


@njit(cache=True, error_model="numpy")
def _jacobian(z, pz, k, dim, q, method, step, rec, jac, backward=False):
    """jac <- dP^k/dz at z, where pz = P^k(z) (its leaps ok). Finite differences as
    dsac.analysis.jacobians.jacobian (non-chained): NaN columns where the perturbed leaps fail;
    with ``backward``, a forward column whose leap fails is a backward one instead (as
    dsac.analysis.jacobians.leap_jacobian, the Lyapunov exponent's)."""
    if method == J_EXACT:
        _walk(z, k, dim, q, rec, True, np.empty(dim), jac, np.empty((k, dim)), np.empty(k),
              np.empty(k, np.int64))
        return
    zp = np.empty(dim)
    fp = np.empty(dim)
    fm = np.empty(dim)
    for j in range(dim):
        zp[:] = z
        zp[j] = z[j] + step
        sp = _power(zp, k, dim, q, rec, fp)
        if method == J_CENTRAL:
            zp[j] = z[j] - step
            sm = _power(zp, k, dim, q, rec, fm)
            if sp == OK and sm == OK:
                _column(jac, j, fp, fm, dim, 2.0 * step)
            elif sp == OK:
                _column(jac, j, fp, pz, dim, step)
            elif sm == OK:
                _column(jac, j, pz, fm, dim, step)
            else:
                jac[:, j] = math.nan
        elif sp == OK:
            _column(jac, j, fp, pz, dim, step)
        elif backward:
            zp[j] = z[j] - step
            if _power(zp, k, dim, q, rec, fp) == OK:
                _column(jac, j, pz, fp, dim, step)
            else:
                jac[:, j] = math.nan
        else:
            jac[:, j] = math.nan


# ----------------------------------------------------------------------------- Newton
@njit(cache=True, error_model="numpy")
def _converged(r, tol):
    """Converged, or at the noise floor of the map (Newton cannot decrease r further)."""
    return r <= tol or r <= max(1e3 * tol, 1e-9)


@njit(cache=True, error_model="numpy")
def _gap(a, b, dim):
    """max |a - b| over the map's components (phase wrapped)."""
    g = 0.0
    for i in range(dim):
        e = a[i] - b[i]
        if i == 2:
            e = _wrap(e)
        g = max(g, abs(e))
    return g


@njit(cache=True, error_model="numpy")
def _newton(z0, k, q, method, step, tol, max_iter, avoid, avoid_tol, creep_steps):
    """Safeguarded Newton for a fixed point of P^k from z0 (the map's dimension).

    ``creep_steps > 0``: the stagnation test (:data:`CREEP_STEPS`), for a search that has other
    starts to try; 0: none (a single solve from the caller's guess may crawl to its root).
    ``avoid_tol > 0``: stop with N_REACHED_AVOID as soon as an accepted iterate is within
    ``avoid_tol`` of ``avoid``, a fixed point of P^k the caller knows (Newton converges to a
    simple root from that close, so nothing new would be found; the period-2 search from beside
    an unstable P1 mostly returns to it, and stopping saves its last iterations and polish).

    Returns a :data:`Solve`: its jacobian dP^k/dz at the returned z when status is N_OK (NaN
    otherwise); leap_status the status of the leap that failed when status is N_LEAP_FAILED at
    the start (else OK); states[i] = P^(i+1)(z) and climbs[i], flags[i] the climb and flags of
    leap i from z (when z's leaps are ok).
    """
    dim = map_dim(q)
    rec = np.empty((1, 4))
    z = np.empty(dim)
    for i in range(dim):
        z[i] = z0[i]
    if dim == 3:
        z[2] = z[2] % TWO_PI
    pz = np.empty(dim)
    f = np.empty(dim)
    jac = np.full((dim, dim), math.nan)
    jt = np.empty((dim, dim))
    sz = np.empty((k, dim))  # z's orbit and climbs
    cz = np.empty(k)
    fz = np.zeros(k, np.int64)
    s_t = np.empty((k, dim))  # the trial point's
    c_t = np.empty(k)
    f_t = np.zeros(k, np.int64)
    exact = method == J_EXACT
    # exact: every full step's trial point gets its Jacobian with its leaps (1.45 leaps each
    # instead of 1), so an accepted step needs no second pass, nor the solution a last one
    st = _walk(z, k, dim, q, rec, exact, pz, jac, sz, cz, fz)
    if st != OK:
        return Solve(z, pz, jac, N_LEAP_FAILED, st, 0, math.nan, sz, cz, fz)
    have_jac = exact
    r = _residual(z, pz, dim, f)
    a = np.empty((dim, dim))
    dz = np.empty(dim)
    zt = np.empty(dim)
    pt = np.empty(dim)
    ft = np.empty(dim)
    rhs = np.empty(dim)
    it = 0
    stall = 0
    creep = 0
    status = -1
    while it < max_iter:
        if r <= tol:
            status = N_OK
            break
        it += 1
        if not have_jac:
            _jacobian(z, pz, k, dim, q, method, step, rec, jac)
        for i in range(dim):
            for j in range(dim):
                if not math.isfinite(jac[i, j]):
                    jac[:, :] = math.nan
                    return Solve(z, pz, jac, N_LEAP_FAILED, OK, it, r, sz, cz, fz)
                a[i, j] = (1.0 if i == j else 0.0) - jac[i, j]
            rhs[i] = -f[i]
        c = cond2(a, dim)
        if not (c <= SINGULAR_COND) or not _solve(a, rhs, dim, dz):
            jac[:, :] = math.nan
            return Solve(z, pz, jac, N_SINGULAR, OK, it, r, sz, cz, fz)
        # keep steps moderate: the map is strongly nonlinear far from a fixed point
        big = 0.0
        for i in range(dim):
            big = max(big, abs(dz[i]))
        if big > 0.5:
            s = 0.5 / big
            for i in range(dim):
                dz[i] *= s
        alpha = 1.0
        accepted = False
        rt = math.nan
        for _ in range(12):
            for i in range(dim):
                zt[i] = z[i] + alpha * dz[i]
            if dim == 3:
                zt[2] = zt[2] % TWO_PI
            with_jac = exact and alpha == 1.0
            if _walk(zt, k, dim, q, rec, with_jac, pt, jt, s_t, c_t, f_t) == OK:
                rt = _residual(zt, pt, dim, ft)
                if rt < (1.0 - 1e-4 * alpha) * r or rt <= tol:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            status = N_OK if r <= max(1e3 * tol, 1e-9) else N_NO_CONVERGENCE
            break
        step_size = 0.0
        for i in range(dim):
            step_size = max(step_size, abs(zt[i] - z[i]))
        z[:] = zt
        pz[:] = pt
        f[:] = ft
        r = rt
        sz[:, :] = s_t
        cz[:] = c_t
        fz[:] = f_t
        have_jac = with_jac
        if with_jac:
            jac[:, :] = jt
        if avoid_tol > 0.0 and _gap(z, avoid, dim) < avoid_tol:
            jac[:, :] = math.nan
            return Solve(z, pz, jac, N_REACHED_AVOID, OK, it, r, sz, cz, fz)
        creep = creep + 1 if alpha < CREEP_ALPHA else 0
        if creep_steps > 0 and creep >= creep_steps and not _converged(r, tol):
            status = N_NO_CONVERGENCE
            break
        if step_size < 1e-14:
            stall += 1
            if stall >= 2:
                break
    if status == -1:
        status = N_OK if _converged(r, tol) else N_NO_CONVERGENCE
    if status == N_OK:
        if not have_jac:
            _jacobian(z, pz, k, dim, q, method, step, rec, jac)
    else:
        jac[:, :] = math.nan
    return Solve(z, pz, jac, status, OK, it, r, sz, cz, fz)


@njit(cache=True, error_model="numpy")
def _fails(z, k, dim, status, leap_status, it, r):
    """The outputs of :func:`newton_kernel` for a search that ended with ``status``."""
    orbit = np.empty((1, dim))
    orbit[0, :] = z
    return Orbit(z, k, orbit, np.empty(0), np.full((dim, dim), math.nan), status, leap_status,
                 it, r, 0)


@njit(cache=True, error_model="numpy")
def newton_kernel(z0, k, q, method, step, tol, max_iter, same_point, avoid, avoid_tol):
    """A periodic orbit through a fixed point of P^k near z0, in one call (``avoid``,
    ``avoid_tol``: :func:`_newton`'s; ``avoid_tol <= 0`` for none); no stagnation test. The
    fields of its :data:`Orbit` as a plain tuple."""
    return _plain(_orbit(z0, k, q, method, step, tol, max_iter, same_point, avoid, avoid_tol, 0))


@njit(cache=True, error_model="numpy")
def _plain(o):
    """An :data:`Orbit` as a plain tuple, for a caller in Python (numba returns a namedtuple
    through its Python constructor, ~1 us, 5 % of a Newton solve at Table I)."""
    return (o.z, o.period, o.orbit, o.climbs, o.jacobian, o.status, o.leap_status, o.iterations,
            o.residual, o.flags)


@njit(cache=True, error_model="numpy")
def _orbit(z0, k, q, method, step, tol, max_iter, same_point, avoid, avoid_tol, creep_steps):
    """:func:`newton_kernel` (``creep_steps``: :func:`_newton`'s).

    Newton on P^k (:func:`_newton`); then the minimal period d: the smallest divisor of k with
    ``|P^d(z) - z| <= same_point`` (no reduction when same_point <= 0), z polished by Newton on
    P^d when d < k (kept when that fails). Returns an :data:`Orbit` (orbit: z, P(z), ...,
    P^(d-1)(z); iterations: both solves'). A
    Jacobian that cannot be formed at the solution (NaN) is status N_LEAP_FAILED; any failure
    returns the last iterate, period k, a one-point orbit, no climbs and a NaN Jacobian.
    """
    dim = map_dim(q)
    sol = _newton(z0, k, q, method, step, tol, max_iter, avoid, avoid_tol, creep_steps)
    z, pz, jac, it, r = sol.z, sol.pz, sol.jacobian, sol.iterations, sol.residual
    states, climbs, fl = sol.states, sol.climbs, sol.flags
    if sol.status != N_OK:
        return _fails(z, k, dim, sol.status, sol.leap_status, it, r)
    rec = np.empty((1, 4))
    d = k
    if same_point > 0.0:
        for dd in range(1, k):
            if k % dd != 0:
                continue
            gap = 0.0
            for i in range(dim):
                e = states[dd - 1, i] - z[i]
                if i == 2:
                    e = _wrap(e)
                gap = max(gap, abs(e))
            if gap <= same_point:
                d = dd
                break
    if d < k:  # polish as a fixed point of the lower power
        sol2 = _newton(z, d, q, method, step, tol, max_iter, avoid, 0.0, 0)
        if sol2.status == N_OK:
            z, r, jac = sol2.z, sol2.residual, sol2.jacobian
            states, climbs, fl = sol2.states, sol2.climbs, sol2.flags
        else:  # z stays; states, climbs and flags of its first d leaps are those of P^k's
            _power(z, d, dim, q, rec, pz)
            _jacobian(z, pz, d, dim, q, method, step, rec, jac)
        it += sol2.iterations
    for i in range(dim):
        for j in range(dim):
            if not math.isfinite(jac[i, j]):
                return _fails(z, d, dim, N_LEAP_FAILED, OK, it, r)
    orbit = np.empty((d, dim))
    orbit[0, :] = z
    for i in range(1, d):
        orbit[i, :] = states[i - 1]
    if dim == 3:
        for i in range(d):
            orbit[i, 2] = orbit[i, 2] % TWO_PI
    bits = 0
    for i in range(d):
        bits |= fl[i]
    return Orbit(z, d, orbit, climbs[:d].copy(), jac, N_OK, OK, it, r, bits)


@njit(cache=True, error_model="numpy")
def newton_first_kernel(starts, first, k, q, method, step, tol, max_iter, same_point, avoid,
                        avoid_tol, want_period):
    """:func:`newton_kernel` from ``starts[first]``, ``starts[first + 1]``, ... until a solve ends
    ok with minimal period ``want_period`` (any period when ``want_period <= 0``), in one call
    (a search over several guesses pays Python once, not per guess), each with the stagnation
    test (:data:`CREEP_STEPS`: a crawling start gives way to the next). Returns (the index of
    that start or -1, that solve's outputs as :func:`newton_kernel`'s -- the last start's when
    none)."""
    res = _orbit(starts[first], k, q, method, step, tol, max_iter, same_point, avoid,
                 avoid_tol, CREEP_STEPS)
    if res.status == N_OK and (want_period <= 0 or res.period == want_period):
        return first, _plain(res)
    for i in range(first + 1, starts.shape[0]):
        res = _orbit(starts[i], k, q, method, step, tol, max_iter, same_point, avoid,
                     avoid_tol, CREEP_STEPS)
        if res.status == N_OK and (want_period <= 0 or res.period == want_period):
            return i, _plain(res)
    return -1, _plain(res)


@njit(cache=True, error_model="numpy")
def map_jacobian_kernel(z0, k, q, method, step):
    """(P^k(z), dP^k/dz, status of the first leap that is not ok): NaNs on a failed leap."""
    dim = map_dim(q)
    rec = np.empty((1, 4))
    z = np.empty(dim)
    for i in range(dim):
        z[i] = z0[i]
    pz = np.empty(dim)
    jac = np.full((dim, dim), math.nan)
    st = _power(z, k, dim, q, rec, pz)
    if st == OK:
        _jacobian(z, pz, k, dim, q, method, step, rec, jac)
    return pz, jac, st
