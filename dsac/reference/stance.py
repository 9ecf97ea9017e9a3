"""Stance of the SciPy reference (docs/MODEL.md §3, §6): the Euler-Lagrange equation with the
tip pinned, the wall force, and the integration to the release.

Stance equation (derived here from the Lagrangian, tip pinned at the origin)::

    K = r L' e(aL),  J = L' e(aL),  B = J + l' e(aB),  aL = theta + a0,  aB = aL + b0 + s phi
    T = 1/2 M'|K'|^2 + 1/2 J' theta'^2 + 1/2 m'|B'|^2 + 1/2 J_B' beta'^2,   beta' = theta' + s phi'
      = 1/2 I_P theta'^2 + (m'(l'^2 + L'l' c) + J_B') s phi' theta' + (terms free of theta, theta')
    V = g'(M' K_y + m' B_y)
    I_P = (M' r^2 + m') L'^2 + J' + m' l'^2 + 2 m' L' l' c + J_B'
    c = cos(aB - aL) = cos(b0 + s phi)

(the leg's mass M' at K, the fraction r of the leg from the tip, with its inertia J' about K;
the body's mass m' at B with its own inertia J_B' about B) with ``e(a) = (-sin a, cos a)``,
``n(a) = de/da = (-cos a, -sin a)``, ``e x n = 1`` and ``n(a).n(b) = e(a) x n(b) = cos(a -
b)``. Since ``T`` does not depend on ``theta``, ``d/dtau dT/dtheta' = -dV/dtheta`` gives::

    I_P theta'' = -2 m'L'l' c_phi phi' theta' - m'L'l' s c_phi phi'^2
                  - (m'(l'^2 + L'l' c) + J_B') s phi'' + g'[(M' r + m') L' sin aL + m' l' sin aB]

(``c_phi = dc/dphi``); at r = 1, J_B' = 0 it is docs/MODEL.md §3's equation. The wall force is
Newton's law for the whole robot, F = M' K'' + m' B'' + (M' + m') g' y_hat: the inertias do
not enter it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from .geometry import _I_P, TWO_PI, _angles, _c, _coupling_P, _e, _integrate, _Model, _n, _phi


def _stance_theta_ddot(p: _Model, tau: float, theta: float, theta_dot: float) -> float:
    phi, dphi, ddphi = _phi(p, tau)
    aL, aB = _angles(p, theta, tau)
    c, c_phi = _c(p, phi)
    mLl = p.m * p.L * p.l
    rhs = (
        -2.0 * mLl * c_phi * dphi * theta_dot
        - mLl * p.s * c_phi * dphi**2
        - _coupling_P(p, c) * p.s * ddphi
        + p.g * (p.M1 * p.L * math.sin(aL) + p.m * p.l * math.sin(aB))
    )
    return rhs / _I_P(p, c)


def _stance_rhs(tau: float, y: np.ndarray, p: _Model) -> list[float]:
    return [y[1], _stance_theta_ddot(p, tau, y[0], y[1])]


def _wall_force(p: _Model, tau: float, theta: float, theta_dot: float) -> np.ndarray:
    """F = M' K'' + m' B'' + (M'+m') g' y_hat, the force the wall exerts on the robot."""
    _, dphi, ddphi = _phi(p, tau)
    aL, aB = _angles(p, theta, tau)
    ddtheta = _stance_theta_ddot(p, tau, theta, theta_dot)
    dbeta = theta_dot + p.s * dphi
    ddbeta = ddtheta + p.s * ddphi
    ddJ = p.L * (_n(aL) * ddtheta - _e(aL) * theta_dot**2)
    ddK = p.r * ddJ  # K = P + r (J - P), P pinned
    ddB = ddJ + p.l * (_n(aB) * ddbeta - _e(aB) * dbeta**2)
    return p.M * ddK + p.m * ddB + np.array([0.0, (p.M + p.m) * p.g])


def _lambda_n(p: _Model, tau: float, theta: float, theta_dot: float) -> float:
    return float(_wall_force(p, tau, theta, theta_dot)[0])


def _max_lambda_n(p: _Model, sol, t0: float, t1: float) -> float:
    """Largest normal force on [t0, t1]: dense-output scan, then a bounded refinement."""
    if t1 <= t0:
        y = sol(t0)
        return _lambda_n(p, t0, y[0], y[1])

    def lam(t):
        y = sol(t)
        return _lambda_n(p, t, y[0], y[1])

    ts = np.linspace(t0, t1, 401)
    vals = np.array([lam(t) for t in ts])
    best = float(vals.max())
    # refine every local maximum of the scan, the two ends included (a peak between the last
    # two samples is missed, by up to 6.6e-4, by refining only the largest interior sample)
    up = np.r_[True, vals[1:] >= vals[:-1]]  # no smaller than the left neighbour
    down = np.r_[vals[:-1] >= vals[1:], True]  # no smaller than the right neighbour
    n = len(ts)
    for k in np.flatnonzero(up & down):
        res = minimize_scalar(
            lambda t: -lam(t),
            bounds=(ts[max(k - 1, 0)], ts[min(k + 1, n - 1)]),
            method="bounded",
            options={"xatol": 1e-12},
        )
        best = max(best, -float(res.fun))
    return best


def _stance(p, theta, theta_dot, tau, release, limit, rtol, atol):
    """Integrate the stance from landing. Returns (status, tau_end, theta, theta_dot, max_ln)."""
    lam0 = _lambda_n(p, tau, theta, theta_dot)
    if release == "contact" and lam0 >= 0.0:
        return "ok", tau, theta, theta_dot, lam0

    if release == "paper":
        # first tau = 0 (mod 2 pi) strictly after landing
        tau_end = TWO_PI * (math.floor(tau / TWO_PI) + 1.0)
        if tau_end - tau > limit:
            return "fall", tau + limit, theta, theta_dot, lam0
        sol, _ = _integrate(_stance_rhs, (tau, tau_end), [theta, theta_dot], p, rtol, atol)
        if sol.status != 0:
            return "nonfinite", tau_end, math.nan, math.nan, math.nan
        th, thd = (float(v) for v in sol.y[:, -1])
        return "ok", tau_end, th, thd, _max_lambda_n(p, sol.sol, tau, tau_end)

    def contact(t, y, p):
        return _lambda_n(p, t, y[0], y[1])

    sol, hit = _integrate(_stance_rhs, (tau, tau + limit), [theta, theta_dot], p, rtol, atol,
                          contact, 1.0)
    if hit is not None:
        tau_end = hit[0]
        th, thd = (float(v) for v in hit[1])
        return "ok", tau_end, th, thd, _max_lambda_n(p, sol.sol, tau, tau_end)
    if sol.status == 0:
        return "fall", tau + limit, math.nan, math.nan, _max_lambda_n(p, sol.sol, tau, tau + limit)
    return "nonfinite", math.nan, math.nan, math.nan, math.nan

