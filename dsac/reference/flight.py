"""Flight of the SciPy reference (docs/MODEL.md §4-§5): released with the tip at rest, the
flight integrated as an ODE to the wall event, the tip's depth in the wall it leaves, the
impact and the flip.

Free flight, derived here (the leg's mass M' at K = J - d e(aL), d = (1 - r) L', inertia J'
about K; the body's mass m' at B = J + l' e(aB), inertia J_B' about B, turning with aB; total
mass 1). C = M'K + m'B falls freely, C'' = -g' y. With R = B - K = d e(aL) + l' e(aB), K - C =
-m'R and B - C = M'R, so the angular momentum about C is::

    H_c = mu R x R' + J' theta' + J_B' beta' = I_C theta' + K_C s phi',  beta' = theta' + s phi'
    I_C = J' + J_B' + mu (d^2 + l'^2 + 2 d l' c),   K_C = J_B' + mu (l'^2 + d l' c)

(e(a) x n(b) = cos(a - b), c = cos(aB - aL)). Gravity exerts no torque about C, so dH_c/dtau
= 0 gives::

    I_C theta'' = -2 mu d l' c_phi phi' theta' - mu d l' c_phi s phi'^2 - K_C s phi''

With the leg's mass at the joint (r = 1, d = 0) I_C is constant and theta has docs/MODEL.md
§4's closed form; in general it does not, and the reference integrates the ODE either way.
The impact conserves the angular momentum about the new contact point P,
``H_P = H_c + (C - P) x V_C``, and afterwards the pinned robot has ``H_P = I_P theta'+ +
(m'(l'^2 + L'l'c) + J_B') s phi'`` (see :mod:`.stance`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from .geometry import (
    _I_C,
    _I_P,
    _angles,
    _c,
    _coupling_C,
    _coupling_P,
    _cross,
    _e,
    _integrate,
    _Model,
    _n,
    _phi,
)


def _release_state(p: _Model, theta: float, theta_dot: float, tau: float) -> np.ndarray:
    """Flight state (Cx, Cy, Vx, Vy, theta, theta') with the tip at rest at (D/2, 0)."""
    _, dphi, _ = _phi(p, tau)
    aL, aB = _angles(p, theta, tau)
    dbeta = theta_dot + p.s * dphi
    P = np.array([0.5 * p.D, 0.0])
    K = P + p.r * p.L * _e(aL)  # the leg's mass
    J = P + p.L * _e(aL)
    B = J + p.l * _e(aB)  # the body's mass
    VK = p.r * p.L * _n(aL) * theta_dot
    VB = p.L * _n(aL) * theta_dot + p.l * _n(aB) * dbeta
    C = p.M * K + p.m * B  # total mass 1
    VC = p.M * VK + p.m * VB
    return np.array([C[0], C[1], VC[0], VC[1], theta, theta_dot])


def _flight_theta_ddot(p: _Model, tau: float, theta_dot: float) -> float:
    """theta'' in flight from dH_c/dtau = 0, H_c = I_C(phi) theta' + K_C(phi) s phi'.

    I_C = J' + J_B' + mu |B - K|^2 depends on phi unless the leg's mass is at the joint
    (d = 0), hence the theta' term.
    """
    phi, dphi, ddphi = _phi(p, tau)
    c, c_phi = _c(p, phi)
    mdl = p.mu * p.d * p.l
    rhs = (-2.0 * mdl * c_phi * dphi * theta_dot - mdl * c_phi * p.s * dphi**2
           - _coupling_C(p, c) * p.s * ddphi)
    return rhs / _I_C(p, c)


def _flight_H_c(p: _Model, tau: float, y: np.ndarray) -> float:
    """Angular momentum about the centre of mass from the two masses and the two inertias:
    K - C = -m' R, B - C = M' R with R = B - K, so H_c = mu R x R' + J' theta' + J_B' beta'."""
    _, dphi, _ = _phi(p, tau)
    aL, aB = _angles(p, y[4], tau)
    dbeta = y[5] + p.s * dphi
    R = p.d * _e(aL) + p.l * _e(aB)
    dR = p.d * _n(aL) * y[5] + p.l * _n(aB) * dbeta
    return p.mu * _cross(R, dR) + p.J * y[5] + p.JB * dbeta


def _flight_rhs(tau: float, y: np.ndarray, p: _Model) -> list[float]:
    return [y[2], y[3], 0.0, -p.g, y[5], _flight_theta_ddot(p, tau, y[5])]


def _flight_tip(p: _Model, tau: float, y: np.ndarray) -> np.ndarray:
    """Tip position from a flight state: C - P = M'(K - P) + m'(B - P)."""
    aL, aB = _angles(p, y[4], tau)
    return y[0:2] - p.M1 * p.L * _e(aL) - p.m * p.l * _e(aB)


def _flight_tip_velocity(p: _Model, tau: float, y: np.ndarray) -> np.ndarray:
    _, dphi, _ = _phi(p, tau)
    aL, aB = _angles(p, y[4], tau)
    dbeta = y[5] + p.s * dphi
    return y[2:4] - p.M1 * p.L * _n(aL) * y[5] - p.m * p.l * _n(aB) * dbeta


def _flight_tip_acceleration(p: _Model, tau: float, y: np.ndarray) -> np.ndarray:
    """P'' = C'' - (M'r + m') L'(n(aL) theta'' - e(aL) theta'^2)
    - m' l'(n(aB) beta'' - e(aB) beta'^2)."""
    _, dphi, ddphi = _phi(p, tau)
    aL, aB = _angles(p, y[4], tau)
    ddtheta = _flight_theta_ddot(p, tau, y[5])
    dbeta = y[5] + p.s * dphi
    ddbeta = ddtheta + p.s * ddphi
    ddC = np.array([0.0, -p.g])
    return (
        ddC
        - p.m * p.l * (_n(aB) * ddbeta - _e(aB) * dbeta**2)
        - p.M1 * p.L * (_n(aL) * ddtheta - _e(aL) * y[5] ** 2)
    )


def _fly(p: _Model, y0: np.ndarray, tau0: float, limit: float, rtol: float, atol: float):
    """Integrate the flight to the wall guard P_x = -D/2.

    Returns ``(hit, sol, tau_end)``: ``hit`` is ``(tau_hit, y_hit)`` or None when the tip does
    not reach the wall within ``limit``; ``sol`` is the dense output on ``[tau0, tau_end]``.
    """

    def wall(tau, y, p):
        return _flight_tip(p, tau, y)[0] + 0.5 * p.D

    sol, hit = _integrate(_flight_rhs, (tau0, tau0 + limit), y0, p, rtol, atol, wall, -1.0)
    if hit is not None:
        return hit, sol.sol, hit[0]
    if sol.status != 0:
        return None, None, tau0
    return None, sol.sol, float(sol.t[-1])


def _tip_depth(p: _Model, sol, tau0: float, tau1: float, step: float = 0.01) -> float:
    """Largest depth ``P_x - D/2`` of the tip inside the wall it leaves, over [tau0, tau1].

    The flight's dense output is sampled every ``step`` and the largest sample refined by a
    bounded scalar search between its neighbours. About 0 (the release point, up to rounding)
    or less when the tip never enters that wall.
    """
    if sol is None or tau1 <= tau0:
        return -math.inf

    def depth(t):
        return float(_flight_tip(p, t, sol(t))[0]) - 0.5 * p.D

    n = max(2, int(math.ceil((tau1 - tau0) / step)) + 1)
    ts = np.linspace(tau0, tau1, n)
    vals = np.array([depth(t) for t in ts])
    k = int(np.argmax(vals))
    best = float(vals[k])
    lo, hi = ts[max(k - 1, 0)], ts[min(k + 1, n - 1)]
    if hi > lo:
        res = minimize_scalar(lambda t: -depth(t), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-12})
        best = max(best, -float(res.fun))
    return best


# --------------------------------------------------------------------------------------------
# impact and flip
# --------------------------------------------------------------------------------------------
def _impact(p: _Model, tau: float, y: np.ndarray) -> float:
    """theta' just after the tip sticks: H_P before = I_P theta'+ + (m'(l'^2 + L'l'c) + J_B')
    s phi'."""
    phi, dphi, _ = _phi(p, tau)
    P = _flight_tip(p, tau, y)
    H_P = _flight_H_c(p, tau, y) + _cross(y[0:2] - P, y[2:4])
    c, _ = _c(p, phi)
    return (H_P - _coupling_P(p, c) * p.s * dphi) / _I_P(p, c)


def _flip(theta: float, theta_dot: float, tau: float) -> tuple[float, float, float]:
    """Mirror about the centre line so the robot stands on the right wall again."""
    return -theta, -theta_dot, tau + math.pi

