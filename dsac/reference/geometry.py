"""Constants of one reading, the robot's geometry (docs/MODEL.md §1-§2) and the one ODE
integration (to an event) of the SciPy reference."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

TWO_PI = 2.0 * math.pi
_WALL_EPS = 1e-12  # the tip is "inside" the wall it leaves when deeper than this
#: Largest step of an integration that looks for an event (the wall hit, lambda_n = 0).
#: solve_ivp only sees a sign change between two steps, and the flight ODE is so smooth that
#: DOP853 would otherwise take steps of order 1 and step over a shallow wall hit.
EVENT_STEP = 0.02


def _integrate(rhs, span, y0, p, rtol: float, atol: float, event=None, direction: float = 0.0):
    """``solve_ivp`` (DOP853, dense output) of ``rhs(tau, y, p)`` over ``span``, to the first
    ``event(tau, y, p) = 0`` crossed in ``direction`` when an event is given (steps then at most
    :data:`EVENT_STEP`).

    Returns ``(sol, hit)``: ``hit`` is ``(tau, y)`` at the event, or None (no event, none found
    or the integration failed: ``sol.status`` says which).
    """
    kw = {}
    if event is not None:
        event.terminal = True
        event.direction = direction
        kw = {"events": event, "max_step": EVENT_STEP}
    sol = solve_ivp(rhs, span, y0, method="DOP853", rtol=rtol, atol=atol, dense_output=True,
                    args=(p,), **kw)
    if event is not None and sol.status == 1 and len(sol.t_events[0]) > 0:
        return sol, (float(sol.t_events[0][0]), np.asarray(sol.y_events[0][0], dtype=float))
    return sol, None


@dataclass(frozen=True)
class _Model:
    """Nondimensional model constants of one reading (docs/MODEL.md §1-2)."""

    A: float
    M: float  # M' = 1 - m_s, leg mass at the joint
    m: float  # m' = m_s, body point mass
    L: float  # L' = L_s
    l: float  # l' = l_s L_s
    J: float  # J' = J_Ls L_s^2, leg inertia about the joint
    g: float  # g' = gamma
    a0: float  # leg offset: pi (below its tip) or 0 (above)
    b0: float  # body offset from the leg: pi (folded) or 0 (straight)
    s: float  # phase sign
    D: float  # wall gap

    @property
    def mu(self) -> float:
        """Reduced mass of the joint/body pair (total mass 1)."""
        return self.M * self.m


def _make_model(A, gamma, l_s, m_s, L_s, J_Ls, leg, body, phase_sign, wall_gap) -> _Model:
    if leg not in ("below", "above"):
        raise ValueError(f"leg must be 'below' or 'above', not {leg!r}")
    if body not in ("folded", "straight"):
        raise ValueError(f"body must be 'folded' or 'straight', not {body!r}")
    if phase_sign not in (1, -1):
        raise ValueError(f"phase_sign must be +1 or -1, not {phase_sign!r}")
    return _Model(
        A=float(A),
        M=1.0 - m_s,
        m=float(m_s),
        L=float(L_s),
        l=l_s * L_s,
        J=J_Ls * L_s**2,
        g=float(gamma),
        a0=math.pi if leg == "below" else 0.0,
        b0=math.pi if body == "folded" else 0.0,
        s=float(phase_sign),
        D=float(wall_gap),
    )


def _e(a: float) -> np.ndarray:
    return np.array([-math.sin(a), math.cos(a)])


def _n(a: float) -> np.ndarray:
    return np.array([-math.cos(a), -math.sin(a)])


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def _phi(p: _Model, tau: float) -> tuple[float, float, float]:
    """Motor angle and its first two tau-derivatives, phi = A sin tau."""
    return p.A * math.sin(tau), p.A * math.cos(tau), -p.A * math.sin(tau)


def _angles(p: _Model, theta: float, tau: float) -> tuple[float, float]:
    """Absolute leg (tip -> joint) and body (joint -> body) angles."""
    phi = p.A * math.sin(tau)
    aL = theta + p.a0
    return aL, aL + p.b0 + p.s * phi


def _c(p: _Model, phi: float) -> tuple[float, float]:
    """c = cos(aB - aL) and dc/dphi."""
    return math.cos(p.b0 + p.s * phi), -p.s * math.sin(p.b0 + p.s * phi)


def _I_P(p: _Model, c: float) -> float:
    """Moment of inertia about the tip."""
    return (p.M + p.m) * p.L**2 + p.J + p.m * p.l**2 + 2.0 * p.m * p.L * p.l * c

