"""Forward orbits of the Poincaré map: bifurcation data, periods, Lyapunov exponents and climb
rates (docs/MODEL.md §8, the paper's Section V).

Every function here iterates with the numba loop behind :meth:`dsac.Model.iterate` (no Python
per leap); the Lyapunov estimate runs in one numba call too (:meth:`dsac.Model.lyapunov`), with
the exact one-leap Jacobians (default) or forward / central differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..model import _plumbing
from ..params import INF, STATUSES, Physical, Spec, setting
from ..results import Result
from .fixed_points import attractor_start
from .maps import leaps, pad

#: a forward orbit is "periodic" when it repeats to this (max norm) on its last points
PERIOD_TOL = 1e-6


@dataclass(frozen=True)
class ForwardOrbit(Result):
    """The kept maps of a forward orbit, :func:`orbit` (the map's flipped frame).

    Attributes
    ----------
    theta, theta_dot, tau : ndarray
        The kept map points: leg angle [rad], d theta / d tau [1], frame phase [rad] (fewer
        than asked when the orbit ends).
    climb : ndarray
        The climb of each kept leap [d_wall].
    status : str
        How the orbit ended [names]: the first failed leap's status, "ok" if none
        (:data:`dsac.params.STATUSES`).
    n_ok : int
        Ok leaps in all, the transient's included [1].
    z0 : ndarray
        The start [rad, 1(, rad)]: a map state.
    """

    theta: np.ndarray
    theta_dot: np.ndarray
    tau: np.ndarray
    climb: np.ndarray
    status: str
    n_ok: int
    z0: np.ndarray

    statuses: ClassVar[tuple[str, ...]] = STATUSES

    @property
    def points(self) -> np.ndarray:
        """The kept map points, n x state_dim (theta, theta'[, tau]) [rad, 1(, rad)]."""
        cols = (self.theta, self.theta_dot) + ((self.tau,) if self.z0.size == 3 else ())
        return np.column_stack(cols) if self.theta.size else np.empty((0, len(cols)))

    def to_xarray(self):
        """The kept maps as an ``xarray.Dataset`` over the dimension ``map``."""
        return self._xarray({k: ("map",) for k in ("theta", "theta_dot", "tau", "climb")})


@dataclass(frozen=True)
class ClimbRate(Result):
    """The mean climb on the attractor, :func:`climb_rate`.

    Attributes
    ----------
    climb_per_leap : float
        Mean climb per leap [d_wall] (NaN when the orbit ends first).
    climb_speed : float
        The same as a speed [m s-1].
    n : int
        Leaps averaged [1].
    leap_time : float
        Mean duration of a leap [1] (tau = omega t).
    units : str
        Which set converted the speed [names]: "physical" (the model's) or "footnote_1".
    status : str
        How the orbit ended [names] (:data:`dsac.params.STATUSES`).
    """

    climb_per_leap: float
    climb_speed: float
    n: int
    leap_time: float
    units: str
    status: str

    statuses: ClassVar[tuple[str, ...]] = STATUSES


def orbit(model, z0=None, n_maps: int = 2000, n_transient: int = 500, *,
          jacobian: str = "exact") -> ForwardOrbit:
    """Forward iteration for bifurcation diagrams (the paper's Figs. 4 and 8).

    ``n_transient`` maps are dropped, the next ``n_maps`` kept. ``z0=None`` starts at the stable
    period-1 point if one is found (nudged off it along the unstable direction if it is
    unstable), else at the first default guess with a valid leap (``jacobian``: Newton's, see
    :func:`dsac.analysis.fixed_points.fixed_point`).
    Returns a :class:`ForwardOrbit`: ``theta, theta_dot, tau, climb`` (kept maps, the map's
    flipped frame; fewer when the orbit ends), ``status`` (final leap status), ``n_ok`` (ok
    leaps in all) and ``z0``.
    """
    n_maps = setting("orbit", "n_maps", n_maps)
    n_transient = setting("orbit", "n_transient", n_transient)
    z, _p1 = attractor_start(model, z0, jacobian=jacobian)
    it = leaps(model, z, n_transient + n_maps)
    lo, hi = min(n_transient, it.n_ok), it.n_ok
    return ForwardOrbit(it.theta[lo:hi].copy(), it.theta_dot[lo:hi].copy(),
                        it.tau[lo:hi].copy(), it.climb[lo:hi].copy(), it.status, it.n_ok, z)


class NoGait(RuntimeError):
    """The forward orbit ends (a failed leap, its status ``status``) before it reaches the
    attractor."""

    def __init__(self, message: str, status: str) -> None:
        super().__init__(message)
        self.status = status


def state_on_attractor(model, n_transient: int = 300, *,
                       jacobian: str = "exact") -> tuple[float, float, float]:
    """A release state (theta, theta', tau) on the attractor: ``n_transient`` leaps from the
    default start (:func:`dsac.analysis.attractor_start`, the point forward iteration starts
    from; ``jacobian``: its Newton's); tau is 0 with release "paper". Raises :class:`NoGait`
    when the orbit ends first."""
    r = orbit(model, n_maps=1, n_transient=n_transient, jacobian=jacobian)
    if len(r.theta) < 1:
        raise NoGait(f"no gait: the orbit ends after {r.n_ok} leaps (status {r.status})",
                     r.status)
    tau = float(r.tau[-1]) if model.state_dim == 3 else 0.0
    return float(r.theta[-1]), float(r.theta_dot[-1]), tau


def sampled_start(model, n_transient: int = 300, n_leaps: int = 1, *,
                  jacobian: str = "exact") -> tuple[tuple[float, float, float], str, int]:
    """Where a sampled motion of ``n_leaps`` leaps starts: on the attractor, as
    :func:`state_on_attractor`; or, when the forward orbit from the default start fails
    first, ``n_leaps`` ok leaps before the failed leap (the end of the transient, so that a
    point without a gait still shows the motion that leads to the failure; fewer leaps when
    fewer were ok).

    Returns ``((theta, theta', tau), status, n_ok)``: the status of the failed leap ("ok" on
    the attractor) and the ok leaps before it (``n_transient`` on the attractor).
    """
    r = orbit(model, n_maps=1, n_transient=int(n_transient), jacobian=jacobian)
    if len(r.theta):
        tau = float(r.tau[-1]) if model.state_dim == 3 else 0.0
        return (float(r.theta[-1]), float(r.theta_dot[-1]), tau), "ok", int(n_transient)
    first = max(0, r.n_ok - int(n_leaps))
    z = pad(model, r.z0)
    if first:
        it = leaps(model, z, first)
        z = np.array([c[first - 1] for c in (it.theta, it.theta_dot, it.tau)])
    tau = float(z[2]) if model.state_dim == 3 else 0.0
    return (float(z[0]), float(z[1]), tau), r.status, r.n_ok


def detect_period(points, tol: float = PERIOD_TOL, max_period: int = 64) -> int:
    """Smallest p <= max_period with ``points[i + p] == points[i]`` (to ``tol``, max norm) on the
    last points of the sequence (at least two cycles and 32 points are compared when there are
    enough); 0 when none. ``points``: (n,) or (n, dim); the phase of 3-D points wraps."""
    max_period = setting("classify", "max_period", max_period)
    tol = Spec("tol", "distance of a repeated point", "1", None, 0.0, INF).check(tol)
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 1:
        pts = pts[:, None]
    n = len(pts)
    if n < 2 or not np.all(np.isfinite(pts[-min(n, 2 * max_period + 32):])):
        return 0
    for p in range(1, max_period + 1):
        q = min(n - p, max(2 * p, 32))
        if q < p:
            break
        d = pts[n - q:] - pts[n - q - p: n - p]
        if pts.shape[1] == 3:
            d[:, 2] = (d[:, 2] + math.pi) % (2 * math.pi) - math.pi
        if float(np.max(np.abs(d))) <= tol:
            return p
    return 0


def lyapunov_along(model, pts: np.ndarray, step: float = 1e-7, *,
                   jacobian: str = "exact") -> float:
    """Largest Lyapunov exponent from the one-leap Jacobians along ``pts`` (consecutive map
    points), one tangent vector renormalised every leap, in one numba call
    (:func:`dsac.model._plumbing.lyapunov_along`).
    ``jacobian`` "exact", or "forward" / "central" differences with ``step`` (forward: against
    the known next point, backward where the forward leap fails)."""
    return _plumbing.lyapunov_along(model, np.asarray(pts, dtype=float), jacobian, step)


def lyapunov(model, z0, n: int = 500, n_transient: int = 200, *, jacobian: str = "exact",
             step: float = 1e-7) -> float:
    """Largest Lyapunov exponent of the map (per leap) on the orbit from ``z0``.

    ``n_transient`` leaps are dropped, then the tangent vector is pushed through ``n`` one-leap
    Jacobians (exact by default; ``jacobian="forward"``: forward differences with ``step``, the
    paper's), renormalised each leap, in one numba call. At a stable fixed point this tends to
    log of the largest multiplier modulus; ~0 on a quasi-periodic orbit; > 0 on a chaotic one.
    NaN when the orbit ends before ``n`` leaps.
    """
    n, n_transient = setting("lyapunov", "n", n), setting("lyapunov", "n_transient", n_transient)
    return model.lyapunov(model._state(pad(model, z0), "z0"), n, n_transient, jacobian, step)


def _climb_speed(model, climb: float, leap_tau: float) -> tuple[float, str]:
    """Climb per leap (d_wall) and mean leap duration (tau) -> m/s, and the unit source."""
    phys = model.physical
    source = "physical" if phys is not None else "footnote_1"
    d_wall = (phys or Physical()).d_wall
    omega = model.omega  # rad/s: the physical set's, or footnote 1's g and d_wall with gamma
    return climb * d_wall * omega / leap_tau, source


def climb_rate(model, z0=None, n: int = 50, n_transient: int = 200, *,
               jacobian: str = "exact") -> ClimbRate:
    """Mean climb over ``n`` leaps after ``n_transient``: the paper's "average climb rate" (Fig. 7,
    N ~ 50), named as everywhere else (CLI, JSON, datasets) by its unit.

    ``climb_per_leap`` in d_wall; ``climb_speed`` in m/s, converted with the model's physical set
    when it has one, else with footnote 1's d_wall = 0.045 m and the omega implied by gamma with
    footnote 1's g (``units`` says which); ``leap_time`` mean duration of a leap in tau units.
    """
    n, lo = setting("climb", "n", n), setting("climb", "n_transient", n_transient)
    z, _p1 = attractor_start(model, z0, jacobian=jacobian)
    it = leaps(model, z, lo + n)
    n_ok = it.n_ok
    if n_ok < lo + n:
        return ClimbRate(math.nan, math.nan, max(0, n_ok - lo), math.nan,
                         "physical" if model.physical else "footnote_1", it.status)
    climb = float(np.mean(it.climb[lo:n_ok]))
    leap_tau = float(np.mean(it.flight_time[lo:n_ok] + it.stance_time[lo:n_ok]))
    ps, source = _climb_speed(model, climb, leap_tau)
    return ClimbRate(climb, ps, n_ok - lo, leap_tau, source, "ok")


__all__ = ["PERIOD_TOL", "ForwardOrbit", "ClimbRate", "NoGait", "orbit", "state_on_attractor",
           "sampled_start", "detect_period",
           "lyapunov", "lyapunov_along", "climb_rate"]
