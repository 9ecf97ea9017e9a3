"""Plain SciPy reference of the DSAC one-leap Poincaré map (docs/MODEL.md).

This module is the oracle the fast numba kernels are tested against, so it is written to be
*independent* of them: it imports only ``math``, ``numpy`` and ``scipy`` and shares no code with
the rest of the package. Clarity wins over speed throughout (one leap takes a few tens of
milliseconds).

One leap, as composed in :func:`reference_leap`:

1. **release** -- the tip is at rest on the right wall ``x = +D/2``; the centre of mass ``C``
   and its velocity follow from ``(theta, theta_dot, tau)`` (docs/MODEL.md §2).
2. **flight** -- unlike the closed form of docs/MODEL.md §4, the flight is integrated as an ODE with
   ``solve_ivp(DOP853)``: ``C'' = -g' y``, and ``theta'' = -mu l'^2 s phi'' / (J' + mu l'^2)``,
   which is ``dH_c/dtau = 0`` written out. The wall guard is the terminal event
   ``P_x + D/2 = 0`` (direction -1). No event within ``flight_limit`` -> ``no_wall``.
   The leap is ``blocked`` when the tip moves into the wall it leaves, ``P_x > D/2``, deeper than
   ``blocked_depth`` at any time of the flight (the largest depth is measured on the dense
   output, sampled every 0.01 tau and refined); ``blocked_depth = 0`` is docs/MODEL.md §7 read
   literally: blocked as soon as the tip's acceleration at release points into that wall (or it
   enters the wall later). The default, 0.1 d_wall, is the package's: at the Table I gait the tip
   dips ~0.006 d_wall into the wall it leaves during the first ~0.45 tau, which the literal rule
   would call blocked although docs/MODEL.md §10 reports that leap as ``ok``.
3. **impact** -- angular momentum about the new contact point is conserved (docs/MODEL.md §5).
4. **flip** -- ``x -> -x``, ``theta -> -theta``, ``theta' -> -theta'``, ``tau -> tau + pi``.
5. **stance** -- the Euler-Lagrange equation of docs/MODEL.md §3, integrated with DOP853 until the
   release guard: ``tau = 0 (mod 2 pi)`` (``release="paper"``) or ``lambda_n`` crossing zero
   upwards (``release="contact"``). No release within ``stance_limit`` -> ``fall``.

Stance equation (derived here from the Lagrangian, tip pinned at the origin)::

    J = L' e(aL),  B = J + l' e(aB),  aL = theta + a0,  aB = aL + b0 + s phi
    T = 1/2 M'|J'|^2 + 1/2 J' theta'^2 + 1/2 m'|B'|^2
      = 1/2 I_P theta'^2 + m'(l'^2 + L'l' c) s phi' theta' + (terms free of theta, theta')
    V = g'(M' J_y + m' B_y)
    I_P = (M'+m') L'^2 + J' + m' l'^2 + 2 m' L' l' c,   c = cos(aB - aL) = cos(b0 + s phi)

with ``e(a) = (-sin a, cos a)``, ``n(a) = de/da = (-cos a, -sin a)``, ``e x n = 1`` and
``n(a).n(b) = e(a) x n(b) = cos(a - b)``. Since ``T`` does not depend on ``theta``,
``d/dtau dT/dtheta' = -dV/dtheta`` gives::

    I_P theta'' = -2 m'L'l' c_phi phi' theta' - m'L'l' s c_phi phi'^2 - m'(l'^2 + L'l' c) s phi''
                  + g'[(M'+m') L' sin aL + m' l' sin aB]

(``c_phi = dc/dphi``), which is docs/MODEL.md §3's equation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar, root

__all__ = ["reference_leap", "reference_map", "reference_fixed_point"]

TWO_PI = 2.0 * math.pi
STATUSES = ("ok", "no_wall", "blocked", "fall", "nonfinite")
_WALL_EPS = 1e-12  # the tip is "inside" the wall it leaves when deeper than this
#: Largest step of an integration that looks for an event (the wall hit, lambda_n = 0).
#: solve_ivp only sees a sign change between two steps, and the flight ODE is so smooth that
#: DOP853 would otherwise take steps of order 1 and step over a shallow wall hit.
EVENT_STEP = 0.02


# --------------------------------------------------------------------------------------------
# parameters and geometry
# --------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------
# flight
# --------------------------------------------------------------------------------------------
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

    wall.terminal = True
    wall.direction = -1.0
    sol = solve_ivp(
        _flight_rhs,
        (tau0, tau0 + limit),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        max_step=EVENT_STEP,
        events=wall,
        dense_output=True,
        args=(p,),
    )
    if sol.status == 1 and len(sol.t_events[0]) > 0:
        tau_hit = float(sol.t_events[0][0])
        return (tau_hit, np.asarray(sol.y_events[0][0], dtype=float)), sol.sol, tau_hit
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


# --------------------------------------------------------------------------------------------
# stance
# --------------------------------------------------------------------------------------------
def _stance_theta_ddot(p: _Model, tau: float, theta: float, theta_dot: float) -> float:
    phi, dphi, ddphi = _phi(p, tau)
    aL, aB = _angles(p, theta, tau)
    c, c_phi = _c(p, phi)
    mLl = p.m * p.L * p.l
    rhs = (
        -2.0 * mLl * c_phi * dphi * theta_dot
        - mLl * p.s * c_phi * dphi**2
        - p.m * (p.l**2 + p.L * p.l * c) * p.s * ddphi
        + p.g * ((p.M + p.m) * p.L * math.sin(aL) + p.m * p.l * math.sin(aB))
    )
    return rhs / _I_P(p, c)


def _stance_rhs(tau: float, y: np.ndarray, p: _Model) -> list[float]:
    return [y[1], _stance_theta_ddot(p, tau, y[0], y[1])]


def _wall_force(p: _Model, tau: float, theta: float, theta_dot: float) -> np.ndarray:
    """F = M' J'' + m' B'' + (M'+m') g' y_hat, the force the wall exerts on the robot."""
    _, dphi, ddphi = _phi(p, tau)
    aL, aB = _angles(p, theta, tau)
    ddtheta = _stance_theta_ddot(p, tau, theta, theta_dot)
    dbeta = theta_dot + p.s * dphi
    ddbeta = ddtheta + p.s * ddphi
    ddJ = p.L * (_n(aL) * ddtheta - _e(aL) * theta_dot**2)
    ddB = ddJ + p.l * (_n(aB) * ddbeta - _e(aB) * dbeta**2)
    return p.M * ddJ + p.m * ddB + np.array([0.0, (p.M + p.m) * p.g])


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
    # two samples was missed by 6.6e-4 when only an interior largest sample was refined)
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
        sol = solve_ivp(
            _stance_rhs,
            (tau, tau_end),
            [theta, theta_dot],
            method="DOP853",
            rtol=rtol,
            atol=atol,
            dense_output=True,
            args=(p,),
        )
        if sol.status != 0:
            return "nonfinite", tau_end, math.nan, math.nan, math.nan
        th, thd = (float(v) for v in sol.y[:, -1])
        return "ok", tau_end, th, thd, _max_lambda_n(p, sol.sol, tau, tau_end)

    def contact(t, y, p):
        return _lambda_n(p, t, y[0], y[1])

    contact.terminal = True
    contact.direction = 1.0
    sol = solve_ivp(
        _stance_rhs,
        (tau, tau + limit),
        [theta, theta_dot],
        method="DOP853",
        rtol=rtol,
        atol=atol,
        dense_output=True,
        max_step=EVENT_STEP,
        events=contact,
        args=(p,),
    )
    if sol.status == 1 and len(sol.t_events[0]) > 0:
        tau_end = float(sol.t_events[0][0])
        th, thd = (float(v) for v in sol.y_events[0][0])
        return "ok", tau_end, th, thd, _max_lambda_n(p, sol.sol, tau, tau_end)
    if sol.status == 0:
        return "fall", tau + limit, math.nan, math.nan, _max_lambda_n(p, sol.sol, tau, tau + limit)
    return "nonfinite", math.nan, math.nan, math.nan, math.nan


# --------------------------------------------------------------------------------------------
# the map
# --------------------------------------------------------------------------------------------
def _result(
    status,
    theta=math.nan,
    theta_dot=math.nan,
    tau=math.nan,
    climb=math.nan,
    flight_time=math.nan,
    stance_time=math.nan,
    max_lambda_n=math.nan,
    lambda_n_landing=math.nan,
    tip_depth=math.nan,
) -> dict:
    return {
        "theta": theta,
        "theta_dot": theta_dot,
        "tau": tau,
        "climb": climb,
        "flight_time": flight_time,
        "stance_time": stance_time,
        "max_lambda_n": max_lambda_n,
        "lambda_n_landing": lambda_n_landing,
        "tip_depth": tip_depth,
        "status": status,
    }


def reference_leap(
    theta: float,
    theta_dot: float,
    tau: float = 0.0,
    *,
    A: float = 0.8,
    gamma: float = 0.03486,
    l_s: float = 0.8,
    m_s: float = 0.7,
    L_s: float = 5.0 / 3.0,
    J_Ls: float = 0.00355,
    leg: str = "below",
    body: str = "folded",
    phase_sign: int = 1,
    wall_gap: float = 1.0,
    release: str = "paper",
    blocked_depth: float = 0.1,
    rtol: float = 1e-12,
    atol: float = 1e-12,
    flight_limit: float = 4.0 * math.pi,
    stance_limit: float = 4.0 * math.pi,
) -> dict:
    """One leap of the DSAC Poincaré map, by plain SciPy integration (docs/MODEL.md).

    Parameters
    ----------
    theta, theta_dot, tau
        State at release: the tip at rest on the right wall ``x = +wall_gap/2``; ``tau`` is the
        frame phase (``phi = A sin tau``).
    A, gamma, l_s, m_s, L_s, J_Ls
        Nondimensional parameters (docs/MODEL.md §1).
    leg, body, phase_sign, wall_gap
        The reading (docs/MODEL.md §2): ``leg="below"`` (a0 = pi) or ``"above"`` (a0 = 0);
        ``body="folded"`` (aB = aL + pi + s phi) or ``"straight"`` (aB = aL + s phi).
    release
        ``"paper"``: stance ends at the first ``tau = 0 (mod 2 pi)`` after landing;
        ``"contact"``: when the normal force crosses zero from - to +.
    blocked_depth
        The leap is ``blocked`` when the tip moves deeper than this (in d_wall) into the wall it
        leaves at any time of the flight. ``0``: docs/MODEL.md §7 read literally -- blocked when the
        tip's free-flight acceleration in x at release is > 0 (it would move into that wall), or
        when it enters that wall later in the flight. With ``release="paper"`` the Table I gait
        releases while the wall still pushes (lambda_n ~ -0.39 at tau = 2 pi), so its tip
        accelerates into the wall (P_x'' ~ +0.40) and dips ~0.006 d_wall into it: ``0`` calls
        that gait blocked, the default 0.1 does not (as docs/MODEL.md §10 and ``leaps.csv``).
    rtol, atol
        ``solve_ivp`` tolerances (DOP853) for flight and stance.
    flight_limit, stance_limit
        Longest flight / stance (in tau) before ``no_wall`` / ``fall``.

    Returns
    -------
    dict
        ``theta, theta_dot, tau`` at the next release (after impact and flip, ``tau`` reduced
        into ``[0, 2 pi)``), ``climb`` (tip height at impact minus at release), ``flight_time``,
        ``stance_time``, ``max_lambda_n`` (largest normal force over the stance),
        ``lambda_n_landing`` (normal force just after impact, the ``tension_landing`` test),
        ``tip_depth`` (largest depth of the tip inside the wall it leaves during the flight,
        negative if it never enters it; the ``tip_into_wall`` test) and ``status`` (``ok``, ``no_wall``, ``blocked``, ``fall``, ``nonfinite``). Quantities a
        leap did not reach are NaN.
    """
    if release not in ("paper", "contact"):
        raise ValueError(f"release must be 'paper' or 'contact', not {release!r}")
    blocked_depth = float(blocked_depth)
    if not (blocked_depth >= 0.0 and math.isfinite(blocked_depth)):
        raise ValueError(f"blocked_depth must be a finite number >= 0, not {blocked_depth!r}")
    p = _make_model(A, gamma, l_s, m_s, L_s, J_Ls, leg, body, phase_sign, wall_gap)
    if not all(math.isfinite(v) for v in (theta, theta_dot, tau)):
        return _result("nonfinite")
    theta, theta_dot, tau = float(theta), float(theta_dot), float(tau)

    # release: tip at rest on the right wall; literal test: would it press into that wall?
    y0 = _release_state(p, theta, theta_dot, tau)
    if blocked_depth == 0.0 and _flight_tip_acceleration(p, tau, y0)[0] > 0.0:
        return _result("blocked")

    # flight to the left wall; how deep does the tip go into the wall it leaves on the way?
    hit, sol, tau_end = _fly(p, y0, tau, flight_limit, rtol, atol)
    if sol is None:
        return _result("nonfinite")
    depth = _tip_depth(p, sol, tau, tau_end)
    if depth > max(blocked_depth, _WALL_EPS):
        return _result("blocked", tip_depth=depth)
    if hit is None:
        return _result("no_wall", flight_time=tau_end - tau, tip_depth=depth)
    tau_hit, y_hit = hit
    climb = float(_flight_tip(p, tau_hit, y_hit)[1])

    # impact, flip
    theta_dot_plus = _impact(p, tau_hit, y_hit)
    th, thd, tau_land = _flip(float(y_hit[4]), theta_dot_plus, tau_hit)
    lam_land = _lambda_n(p, tau_land, th, thd)

    # stance to the next release
    status, tau_end, th1, thd1, max_ln = _stance(
        p, th, thd, tau_land, release, stance_limit, rtol, atol
    )
    out = _result(
        status,
        climb=climb,
        flight_time=tau_hit - tau,
        stance_time=tau_end - tau_land,
        max_lambda_n=max_ln,
        lambda_n_landing=lam_land,
        tip_depth=depth,
    )
    if status != "ok":
        return out
    if release == "paper":
        tau_next = 0.0  # tau_end is a multiple of 2 pi by construction
    else:
        tau_next = math.fmod(tau_end, TWO_PI)
        if tau_next < 0.0:
            tau_next += TWO_PI
        if tau_next >= TWO_PI:
            tau_next = 0.0
    out.update(theta=th1, theta_dot=thd1, tau=tau_next)
    finite = (th1, thd1, climb, out["flight_time"], out["stance_time"], max_ln)
    if not all(math.isfinite(v) for v in finite):
        out["status"] = "nonfinite"
    return out


def reference_map(z, **kw) -> np.ndarray:
    """The 2-D map ``(theta, theta_dot) -> (theta, theta_dot)`` of ``release="paper"``.

    Released at ``tau = 0``; keyword arguments go to :func:`reference_leap`. A leap that does
    not end ``ok`` maps to ``(nan, nan)``.
    """
    if kw.get("release", "paper") != "paper":
        raise ValueError("reference_map is the release='paper' map")
    kw = {k: v for k, v in kw.items() if k not in ("release", "tau")}
    r = reference_leap(float(z[0]), float(z[1]), 0.0, release="paper", **kw)
    if r["status"] != "ok":
        return np.array([math.nan, math.nan])
    return np.array([r["theta"], r["theta_dot"]])


def reference_fixed_point(guess, *, step: float = 1e-6, xtol: float = 1e-13, **kw):
    """Period-1 fixed point of :func:`reference_map` and its multipliers.

    Solves ``z - P(z) = 0`` with ``scipy.optimize.root(method="hybr")``; the Jacobian of ``P``
    at the root is taken by central differences with ``step``.

    Returns
    -------
    (z_star, jacobian, eigenvalues)
        ``z_star`` (2,), ``jacobian`` = dP/dz (2, 2), its eigenvalues (complex, (2,)).

    Raises
    ------
    RuntimeError
        If the root finder does not converge or the map is undefined at the root.
    """

    def residual(z):
        pz = reference_map(z, **kw)
        if not np.all(np.isfinite(pz)):
            return np.full(2, 1e3)  # push hybr away from undefined leaps
        return np.asarray(z, dtype=float) - pz

    sol = root(residual, np.asarray(guess, dtype=float), method="hybr", options={"xtol": xtol})
    z = np.asarray(sol.x, dtype=float)
    if not sol.success or not np.all(np.isfinite(reference_map(z, **kw))):
        raise RuntimeError(f"reference_fixed_point did not converge: {sol.message}")
    jac = np.empty((2, 2))
    for j in range(2):
        dz = np.zeros(2)
        dz[j] = step
        jac[:, j] = (reference_map(z + dz, **kw) - reference_map(z - dz, **kw)) / (2.0 * step)
    return z, jac, np.linalg.eigvals(jac)
