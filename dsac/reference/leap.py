"""The SciPy reference's leap (release, flight, impact, flip, stance), its 2-D map and the
period-1 fixed point of that map."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import root

from .flight import (
    _flight_tip,
    _flight_tip_acceleration,
    _flip,
    _fly,
    _impact,
    _release_state,
    _tip_depth,
)
from .geometry import _WALL_EPS, TWO_PI, _make_model
from .stance import _lambda_n, _stance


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
    leg_com: float = 1.0,
    J_Bs: float = 0.0,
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
        Nondimensional parameters (docs/MODEL.md §1); ``J_Ls`` is the leg's inertia about its
        centre of mass.
    leg_com, J_Bs
        The mass layout: the leg's centre of mass at the fraction ``leg_com`` of the leg from
        the tip (1: at the joint, the default model), and the body's own inertia about the
        body mass, ``J_Bs`` in units of ``L^2 (m + M)`` (0: a point mass).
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
        negative if it never enters it; the ``tip_into_wall`` test) and ``status`` (``ok``,
        ``no_wall``, ``blocked``, ``fall``, ``nonfinite``). Quantities a leap did not reach are
        NaN.
    """
    if release not in ("paper", "contact"):
        raise ValueError(f"release must be 'paper' or 'contact', not {release!r}")
    blocked_depth = float(blocked_depth)
    if not (blocked_depth >= 0.0 and math.isfinite(blocked_depth)):
        raise ValueError(f"blocked_depth must be a finite number >= 0, not {blocked_depth!r}")
    p = _make_model(A, gamma, l_s, m_s, L_s, J_Ls, leg, body, phase_sign, wall_gap, leg_com, J_Bs)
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
