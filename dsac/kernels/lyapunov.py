"""The largest Lyapunov exponent of the Poincaré map in one numba call (docs/MODEL.md §8): the
product of one-leap Jacobians along an orbit, one tangent vector renormalised every leap (for
the largest exponent alone, QR re-orthonormalisation with one column). The Jacobian: exact
(:func:`dsac.kernels.jacobian.leap_jacobian`), or forward / central differences of one leap
(method codes of :mod:`dsac.kernels.newton`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .jacobian import _leap_jacobian
from .newton import J_EXACT, OK, _jacobian, _power, map_dim


@njit(cache=True, error_model="numpy")
def _leap_state(z, dim, q, rec, out):
    """out <- P(z); returns the leap status."""
    return _power(z, 1, dim, q, rec, out)


@njit(cache=True, error_model="numpy")
def _tangent_step(z, pz, dim, q, method, step, rec, jac, v, w):
    """v <- J(z) v / |J(z) v| for the one-leap Jacobian at z; returns the log of the growth
    |J v|, NaN when the Jacobian cannot be formed.

    ``forward``: forward differences against pz = P(z) (given), backward where the forward leap
    fails (as dsac.analysis.jacobians.leap_jacobian); ``central``: central differences, one-sided
    where a side fails; ``exact``: the exact one-leap Jacobian, whose leap also sets pz."""
    if method == J_EXACT:
        jl = np.empty((3, 3))
        r = _leap_jacobian(z[0], z[1], z[2] if dim == 3 else 0.0, q, jl)
        if r.status != OK:
            return math.nan
        pz[0] = r.theta
        pz[1] = r.theta_dot
        if dim == 3:
            pz[2] = r.tau
        for i in range(dim):
            for j in range(dim):
                jac[i, j] = jl[i, j]
    else:
        _jacobian(z, pz, 1, dim, q, method, step, rec, jac, True)
        for j in range(dim):
            if math.isnan(jac[0, j]):  # the perturbed leaps failed on both sides
                return math.nan
    g2 = 0.0
    for i in range(dim):
        s = 0.0
        for j in range(dim):
            s += jac[i, j] * v[j]
        w[i] = s
        g2 += s * s
    g = math.sqrt(g2)
    if not (g > 0.0 and math.isfinite(g)):
        return math.nan
    for i in range(dim):
        v[i] = w[i] / g
    return math.log(g)


@njit(cache=True, error_model="numpy")
def lyapunov_along_kernel(pts, q, method, step):
    """Largest Lyapunov exponent (per leap) along consecutive map points ``pts`` (n x dim,
    pts[i + 1] = P(pts[i])): one tangent vector, started at (1, ..., 1)/sqrt(dim), pushed through
    the one-leap Jacobians at pts[0 .. n-2] and renormalised each leap. NaN when a Jacobian
    cannot be formed or a growth is not positive and finite; NaN for fewer than 2 points."""
    n = pts.shape[0]
    dim = pts.shape[1]
    rec = np.empty((1, 4))
    jac = np.empty((dim, dim))
    v = np.full(dim, 1.0 / math.sqrt(dim))
    w = np.empty(dim)
    z = np.empty(dim)
    pz = np.empty(dim)
    total = 0.0
    for i in range(n - 1):
        z[:] = pts[i]
        pz[:] = pts[i + 1]
        lg = _tangent_step(z, pz, dim, q, method, step, rec, jac, v, w)
        if not math.isfinite(lg):
            return math.nan
        total += lg
    return total / (n - 1) if n > 1 else math.nan


@njit(cache=True, error_model="numpy")
def lyapunov_kernel(z0, q, n, n_transient, method, step):
    """Largest Lyapunov exponent (per leap) on the orbit from z0: ``n_transient + 1`` leaps,
    then the tangent vector through the one-leap Jacobians at the next ``n`` points (as
    :func:`lyapunov_along_kernel` on the orbit's states after leap n_transient + 1 ... +
    n + 1). Returns (exponent, status of the first leap that is not ok (OK if none)); NaN when
    the orbit ends first or a Jacobian cannot be formed."""
    dim = map_dim(q)
    rec = np.empty((1, 4))
    z = np.empty(dim)
    pz = np.empty(dim)
    for i in range(dim):
        z[i] = z0[i]
    for _ in range(n_transient + 1):
        st = _leap_state(z, dim, q, rec, pz)
        if st != OK:
            return math.nan, st
        z[:] = pz
    jac = np.empty((dim, dim))
    v = np.full(dim, 1.0 / math.sqrt(dim))
    w = np.empty(dim)
    total = 0.0
    for _ in range(n):
        if method != J_EXACT:  # the exact Jacobian's leap gives P(z)
            st = _leap_state(z, dim, q, rec, pz)
            if st != OK:
                return math.nan, st
        lg = _tangent_step(z, pz, dim, q, method, step, rec, jac, v, w)
        if not math.isfinite(lg):
            return math.nan, OK
        total += lg
        z[:] = pz
    return (total / n if n > 0 else math.nan), OK
