"""Flight of the SciPy reference (docs/MODEL.md §4-§5): released with the tip at rest, the
flight integrated as an ODE to the wall event, the tip's depth in the wall it leaves, the
impact and the flip."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from .geometry import _I_P, _angles, _c, _cross, _e, _integrate, _Model, _n, _phi


def _release_state(p: _Model, theta: float, theta_dot: float, tau: float) -> np.ndarray:
    """Flight state (Cx, Cy, Vx, Vy, theta, theta') with the tip at rest at (D/2, 0)."""
    _, dphi, _ = _phi(p, tau)
    aL, aB = _angles(p, theta, tau)
    dbeta = theta_dot + p.s * dphi
    P = np.array([0.5 * p.D, 0.0])
    J = P + p.L * _e(aL)
    C = J + p.m * p.l * _e(aB)  # C = M'J + m'B with M' + m' = 1
    VJ = p.L * _n(aL) * theta_dot
    VC = VJ + p.m * p.l * _n(aB) * dbeta
    return np.array([C[0], C[1], VC[0], VC[1], theta, theta_dot])


def _flight_theta_ddot(p: _Model, tau: float) -> float:
    """theta'' in flight from dH_c/dtau = 0, H_c = J' theta' + mu l'^2 (theta' + s phi')."""
    _, _, ddphi = _phi(p, tau)
    return -p.mu * p.l**2 * p.s * ddphi / (p.J + p.mu * p.l**2)


def _flight_rhs(tau: float, y: np.ndarray, p: _Model) -> list[float]:
    return [y[2], y[3], 0.0, -p.g, y[5], _flight_theta_ddot(p, tau)]


def _flight_tip(p: _Model, tau: float, y: np.ndarray) -> np.ndarray:
    """Tip position from a flight state."""
    aL, aB = _angles(p, y[4], tau)
    return y[0:2] - p.m * p.l * _e(aB) - p.L * _e(aL)


def _flight_tip_velocity(p: _Model, tau: float, y: np.ndarray) -> np.ndarray:
    _, dphi, _ = _phi(p, tau)
    aL, aB = _angles(p, y[4], tau)
    dbeta = y[5] + p.s * dphi
    return y[2:4] - p.m * p.l * _n(aB) * dbeta - p.L * _n(aL) * y[5]


def _flight_tip_acceleration(p: _Model, tau: float, y: np.ndarray) -> np.ndarray:
    """P'' = C'' - m_s l'(n(aB) beta'' - e(aB) beta'^2) - L'(n(aL) theta'' - e(aL) theta'^2)."""
    _, dphi, ddphi = _phi(p, tau)
    aL, aB = _angles(p, y[4], tau)
    ddtheta = _flight_theta_ddot(p, tau)
    dbeta = y[5] + p.s * dphi
    ddbeta = ddtheta + p.s * ddphi
    ddC = np.array([0.0, -p.g])
    return (
        ddC
        - p.m * p.l * (_n(aB) * ddbeta - _e(aB) * dbeta**2)
        - p.L * (_n(aL) * ddtheta - _e(aL) * y[5] ** 2)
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
    """theta' just after the tip sticks: H_P before = I_P theta'+ + m'(l'^2 + L'l'c) s phi'."""
    phi, dphi, _ = _phi(p, tau)
    theta_dot = y[5]
    H_c = p.J * theta_dot + p.mu * p.l**2 * (theta_dot + p.s * dphi)
    P = _flight_tip(p, tau, y)
    H_P = H_c + _cross(y[0:2] - P, y[2:4])
    c, _ = _c(p, phi)
    return (H_P - p.m * (p.l**2 + p.L * p.l * c) * p.s * dphi) / _I_P(p, c)


def _flip(theta: float, theta_dot: float, tau: float) -> tuple[float, float, float]:
    """Mirror about the centre line so the robot stands on the right wall again."""
    return -theta, -theta_dot, tau + math.pi

