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
    M: float  # M' = 1 - m_s, leg mass, at K = P + r L' e(aL)
    m: float  # m' = m_s, body mass, at B
    L: float  # L' = L_s
    l: float  # l' = l_s L_s
    J: float  # J' = J_Ls L_s^2, leg inertia about K
    g: float  # g' = gamma
    a0: float  # leg offset: pi (below its tip) or 0 (above)
    b0: float  # body offset from the leg: pi (folded) or 0 (straight)
    s: float  # phase sign
    D: float  # wall gap
    r: float = 1.0  # leg_com: K is the fraction r of the leg from the tip (1: at the joint)
    JB: float = 0.0  # J_B' = J_Bs L_s^2, the body's inertia about B (it turns with aB)

    @property
    def mu(self) -> float:
        """Reduced mass of the leg-mass/body-mass pair (total mass 1)."""
        return self.M * self.m

    @property
    def d(self) -> float:
        """Distance from the leg's centre of mass K back to the joint, (1 - r) L'."""
        return (1.0 - self.r) * self.L

    @property
    def M1(self) -> float:
        """First mass moment about the tip along the leg, over L': M' r + m'."""
        return self.M * self.r + self.m

    @property
    def M2(self) -> float:
        """Second mass moment about the tip along the leg, over L'^2: M' r^2 + m'."""
        return self.M * self.r * self.r + self.m


def _make_model(A, gamma, l_s, m_s, L_s, J_Ls, leg, body, phase_sign, wall_gap, leg_com=1.0,
                J_Bs=0.0) -> _Model:
    if leg not in ("below", "above"):
        raise ValueError(f"leg must be 'below' or 'above', not {leg!r}")
    if body not in ("folded", "straight"):
        raise ValueError(f"body must be 'folded' or 'straight', not {body!r}")
    if phase_sign not in (1, -1):
        raise ValueError(f"phase_sign must be +1 or -1, not {phase_sign!r}")
    if not 0.0 <= leg_com <= 1.0:
        raise ValueError(f"leg_com must be in [0, 1], not {leg_com!r}")
    if not J_Bs >= 0.0:
        raise ValueError(f"J_Bs must be >= 0, not {J_Bs!r}")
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
        r=float(leg_com),
        JB=J_Bs * L_s**2,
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
    """Moment of inertia about the tip: M' (r L')^2 + J' + m' |B - P|^2 + J_B'."""
    return p.M2 * p.L**2 + p.J + p.m * p.l**2 + 2.0 * p.m * p.L * p.l * c + p.JB


def _coupling_P(p: _Model, c: float) -> float:
    """Coefficient of s phi' in the angular momentum about the tip: m'(l'^2 + L'l'c) + J_B'."""
    return p.m * (p.l**2 + p.L * p.l * c) + p.JB


def _I_C(p: _Model, c: float) -> float:
    """Moment of inertia about the centre of mass: J' + J_B' + mu |B - K|^2."""
    return p.J + p.JB + p.mu * (p.d**2 + p.l**2 + 2.0 * p.d * p.l * c)


def _coupling_C(p: _Model, c: float) -> float:
    """Coefficient of s phi' in the angular momentum about the centre of mass."""
    return p.JB + p.mu * (p.l**2 + p.d * p.l * c)

