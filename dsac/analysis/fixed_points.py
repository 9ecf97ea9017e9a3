"""Fixed points of the Poincaré map and its powers (periodic orbits), their multipliers, and
where to start looking for them.

* :func:`fixed_point` -- damped Newton-Raphson on ``F(z) = z - P^k(z)`` (docs/MODEL.md §8) with
  a backtracking line search, in one numba call (:meth:`dsac.Model.newton`); the Jacobian
  exact (default: the product of the exact one-leap Jacobians) or by forward (the paper's) or
  central differences. Physical failures (a leap that ends ``no_wall``, ``fall``, ...) never raise:
  they come back as a :class:`FixedPoint` with a ``status``.
* :func:`find_fixed_points` -- many starts, deduplicated, each orbit with its *minimal* period.
* starts: :func:`default_guesses`, :func:`grid_candidates`, :func:`nudge`.
* the searches over many starts, each for its own purpose:

  - :func:`first_orbit` -- the first start, in order, from which Newton reaches an orbit of
    the period asked for (one numba call for all the starts; the index, to resume after it);
  - :func:`preferred_p1` -- the period-1 point a caller wants when there are several: every
    start solved in turn, stable and climbing first, widening to a grid scan;
  - :func:`attractor_start` -- where forward iteration starts: the first P1 of the default
    starts, nudged off it when it is unstable, else :func:`first_leaping_guess`;
  - :func:`first_leaping_guess` -- the first start whose leap succeeds (no Newton);
  - :func:`p2_near` -- the period-2 orbit born at a period doubling of a P1.

>>> from dsac import Model
>>> fp = fixed_point(Model(), (-0.387, 0.371))
>>> fp.status, fp.period, fp.stable, round(float(fp.z[0]), 6)
('ok', 1, True, -0.387448)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import _plumbing
from ..model.newton import NEWTON, SAME_POINT, NewtonOptions
from ..params import STATUS, check_state, setting
from .jacobians import least_stable_direction, multipliers
from .maps import canon, diff, iterate_map, norm, pad, status_name

FIXED_POINT_STATUSES = ("ok", "no_convergence", "leap_failed", "singular")
#: the period-1 gait of Table I (docs/MODEL.md §10)
TABLE_I_GAIT = (-0.387448, 0.371349)
#: the coarse (theta, theta') grid of :func:`default_guesses`
GRID_THETA = np.linspace(-1.2, 0.4, 17)
GRID_THETA_DOT = np.linspace(-0.4, 1.4, 19)
#: the wide grid of :func:`preferred_p1` (``wide=True``)
SCAN_THETA = np.linspace(-1.5, 1.5, 25)
SCAN_THETA_DOT = np.linspace(-1.5, 1.5, 25)
#: Newton iterations of a period-1 search by :func:`first_orbit` from many starts: a start
#: that has not converged by then is crawling, the next one is tried
P1_MAX_ITER = 25
#: offsets along the critical eigenvector where :func:`p2_near` starts Newton on P^2
P2_OFFSETS = (0.02, -0.02, 0.06, -0.06)
#: a period-2 search whose iterate comes this close to the unstable P1 it started beside stops
#: (:func:`p2_near`): from there Newton converges to P1 (a simple root of z - P^2(z): its
#: multiplier is below -1), and an orbit within SAME_POINT of P1 would be reported as period 1
#: anyway, so the search could not have found a period-2 orbit; 10x below SAME_POINT
AVOID_TOL = SAME_POINT / 10


# --------------------------------------------------------------------------------------------
# fixed points
# --------------------------------------------------------------------------------------------
@dataclass
class FixedPoint:
    """A fixed point of ``P^k`` (a period-k orbit of the map), or a failed search for one.

    ``period`` is the *minimal* period; ``orbit`` its points in map order (period x dim);
    ``multipliers`` the eigenvalues of ``dP^period/dz`` at ``z``; ``climb_per_leap`` the mean
    climb over the orbit's leaps (d_wall); ``flags`` the flags its leaps raise (docs/MODEL.md
    §7, from the solve's own leaps). ``status``: "ok", "no_convergence", "leap_failed" (the map
    is undefined at the guess or along the way: ``leap_status`` names the leap status),
    "singular".
    """

    z: np.ndarray
    period: int
    orbit: np.ndarray
    multipliers: np.ndarray
    moduli: np.ndarray
    stable: bool
    climb_per_leap: float
    status: str
    iterations: int = 0
    residual: float = math.nan
    jacobian: np.ndarray | None = field(default=None, repr=False)
    requested_period: int = 1
    leap_status: str = "ok"
    flags: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def max_modulus(self) -> float:
        return float(np.max(self.moduli)) if self.moduli.size else math.nan

    def as_dict(self) -> dict[str, Any]:
        """The point as plain data; a failed search has no point: theta, theta_dot and tau
        are None (JSON null) and the orbit is empty (``leap_status`` says why a leap failed)."""
        z, ok = self.z, self.ok
        return {
            "theta": float(z[0]) if ok else None,
            "theta_dot": float(z[1]) if ok else None,
            "tau": (float(z[2]) if z.size > 2 else 0.0) if ok else None,
            "period": int(self.period),
            "multipliers": [[float(v.real), float(v.imag)] for v in self.multipliers],
            "moduli": [float(v) for v in self.moduli],
            "stable": bool(self.stable),
            "climb_per_leap": float(self.climb_per_leap),
            "status": self.status,
            "iterations": int(self.iterations),
            "residual": float(self.residual),
            "leap_status": self.leap_status,
            "flags": list(self.flags),
            "orbit": [[float(x) for x in p] for p in self.orbit] if self.ok else [],
        }


def failed_fixed_point(z, k: int, status: str, it: int = 0, res: float = math.nan,
                       leap_status: str = "ok") -> FixedPoint:
    """A :class:`FixedPoint` for a search that ended with ``status`` at ``z``."""
    z = np.array(z, dtype=float)
    return FixedPoint(z=z, period=k, orbit=z[None, :].copy(), multipliers=np.array([], complex),
                      moduli=np.array([]), stable=False, climb_per_leap=math.nan, status=status,
                      iterations=it, residual=res, requested_period=k, leap_status=leap_status)


def fixed_point(model, guess, period: int = 1, *, jacobian: str = NEWTON.jacobian,
                step: float = NEWTON.step, tol: float = NEWTON.tol,
                max_iter: int = NEWTON.max_iter, avoid=None) -> FixedPoint:
    """A fixed point of ``P^period`` near ``guess`` (damped Newton-Raphson, docs/MODEL.md §8).

    ``guess`` is ``(theta, theta')`` (release "paper") or ``(theta, theta', tau)`` ("contact";
    a 2-element guess gets tau = 0). The result carries the *minimal* period: a period-1 point
    found while solving for period 2 is reported with ``period = 1``. Never raises on a physical
    failure; ``status`` tells.

    ``jacobian``: "exact" (the product of the exact one-leap Jacobians along the orbit, the
    default), "forward" (differences with ``step``: the paper's method) or "central"; the
    multipliers are the eigenvalues of that Jacobian of ``P^period`` at the point.

    ``avoid``: a fixed point of ``P^period`` already known; a search whose iterate comes within
    :data:`AVOID_TOL` of it ends at once with status "reached_avoid" (the one status beyond
    :data:`FIXED_POINT_STATUSES`, only with ``avoid``; :func:`p2_near` uses it).
    """
    k = setting("newton", "period", period)
    g = check_guess(model, guess)
    # Newton (tau wrapped), the minimal period and the polish on P^d in one numba call
    res = model.newton(g, k, jacobian, step, tol, max_iter, SAME_POINT,
                       None if avoid is None else pad(model, avoid),
                       AVOID_TOL if avoid is not None else 0.0)
    return _fixed_point_of(res, k)


def check_guess(model, guess, name: str = "guess") -> np.ndarray:
    """A start given by a caller as a state of ``model``'s map (a 2-element one on the 3-D map
    gets tau = 0), checked (:func:`dsac.params.check_state`): else a ParameterError naming
    ``name``."""
    try:
        g = np.asarray(guess, dtype=float).ravel()
    except (TypeError, ValueError):
        g = guess  # check_state's one line: not a state
    else:
        if g.size == 2 and model.state_dim == 3:
            g = np.array([g[0], g[1], 0.0])
    return check_state(g, model.state_dim, name)


def _fixed_point_of(res, k: int) -> FixedPoint:
    """The :class:`FixedPoint` of a :meth:`dsac.Model.newton` result (requested period k)."""
    if res.status != "ok":
        return failed_fixed_point(res.z, res.period, res.status, res.iterations, res.residual,
                                  res.leap_status)
    mult = multipliers(res.jacobian)
    mod = np.abs(mult)
    return FixedPoint(z=res.z, period=res.period, orbit=res.orbit, multipliers=mult, moduli=mod,
                      stable=bool((mod < 1.0).all()),
                      climb_per_leap=float(res.climbs.sum() / res.climbs.size),  # np.mean's
                      status="ok", iterations=res.iterations, residual=res.residual,
                      jacobian=res.jacobian, requested_period=k, flags=list(res.flags))


def _same_orbit(a: FixedPoint, b: FixedPoint) -> bool:
    if a.period != b.period:
        return False
    return any(norm(diff(p, a.z)) <= 10 * SAME_POINT for p in b.orbit)


def find_fixed_points(model, period: int = 1, guesses: Iterable | None = None, *,
                      jacobian: str = NEWTON.jacobian, step: float = NEWTON.step,
                      tol: float = NEWTON.tol, max_iter: int = NEWTON.max_iter,
                      stop_at_stable: bool = False) -> list[FixedPoint]:
    """All distinct fixed points of ``P^period`` reached from ``guesses``.

    Orbits are reported once each, with their minimal period (which divides ``period``),
    sorted: stable first, then by period, then by largest multiplier modulus.
    ``stop_at_stable`` ends the search at the first stable orbit of the requested period.
    """
    period = setting("newton", "period", period)
    NewtonOptions(tol, max_iter, jacobian=jacobian, step=step)  # checked before the search
    if guesses is None:
        guesses = default_guesses(model, period, jacobian=jacobian)
    found: list[FixedPoint] = []
    for g in guesses:
        g = np.asarray(g, dtype=float)
        if any(norm(diff(g[: f.z.size], p)) <= 10 * SAME_POINT
               for f in found for p in f.orbit):
            continue
        fp = fixed_point(model, g, period, jacobian=jacobian, step=step, tol=tol,
                         max_iter=max_iter)
        if not fp.ok:
            continue
        if any(_same_orbit(fp, f) for f in found):
            continue
        found.append(fp)
        if stop_at_stable and fp.stable and fp.period == int(period):
            break
    found.sort(key=lambda f: (not f.stable, f.period, f.max_modulus))
    return found


# --------------------------------------------------------------------------------------------
# starting guesses
# --------------------------------------------------------------------------------------------
def grid_candidates(model, n_best: int, theta: Sequence[float] = GRID_THETA,
                    theta_dot: Sequence[float] = GRID_THETA_DOT,
                    phase: bool = True) -> list[np.ndarray]:
    """The points of a (theta, theta') grid (tau = 0) with the smallest one-leap residual
    ``|z - P(z)|`` (max norm; over theta and theta' only when ``phase`` is False), best first."""
    th, thd = (g.ravel() for g in np.meshgrid(np.asarray(theta, dtype=float),
                                             np.asarray(theta_dot, dtype=float), indexing="ij"))
    zs = np.column_stack([th, thd, np.zeros_like(th)])[:, : model.state_dim]
    r = model.leap_many(th, thd, 0.0)  # one numba call for the grid, bit for bit model.map's
    pz = np.column_stack([r["theta"], r["theta_dot"], r["tau"]])[:, : model.state_dim]
    ok = np.flatnonzero(r["status"] == 0)
    d = diff(zs[ok], pz[ok])
    res = np.max(np.abs(d if phase else d[:, :2]), axis=1)
    best = ok[np.argsort(res, kind="stable")[:n_best]]  # grid order among equal residuals
    return [zs[i].copy() for i in best]


def first_orbit(model, guesses: Iterable, period: int, first: int = 0, *,
                max_iter: int = NEWTON.max_iter, jacobian: str = NEWTON.jacobian,
                avoid=None) -> tuple[int, FixedPoint | None]:
    """(i, the orbit) of the first of ``guesses[first:]`` from which :func:`fixed_point` on
    P^period ends ok with minimal period ``period``; (-1, None) if none. One numba call for all
    the guesses (:func:`dsac.model._plumbing.newton_first`), each solved exactly as by
    :func:`fixed_point` (``avoid`` as there). The first in the guesses' order, not the best:
    :func:`preferred_p1` ranks the period-1 points; ``first=i + 1`` resumes after guess i."""
    starts = [pad(model, g) for g in guesses]
    if first >= len(starts):
        return -1, None
    i, res = _plumbing.newton_first(model, starts, first, period, period,
                                    NewtonOptions(max_iter=max_iter, jacobian=jacobian),
                                    None if avoid is None else pad(model, avoid),
                                    AVOID_TOL if avoid is not None else 0.0)
    return (i, _fixed_point_of(res, period)) if i >= 0 else (-1, None)


#: the period-1 starts of :func:`default_guesses` (tau = 0 on the 3-D map)
_BASE_GUESSES = tuple(np.array([*b, 0.0]) for b in (
    TABLE_I_GAIT, (-0.30, 0.30), (-0.50, 0.45), (-0.20, 0.20), (-0.60, 0.60), (-0.40, 0.15),
    (-0.70, 0.43)))


def default_guesses(model, period: int = 1, n_grid: int = 8, *,
                    jacobian: str = "exact") -> list[np.ndarray]:
    """Starting guesses for :func:`fixed_point`.

    Period 1: the Table I gait, then a few points of the Poincaré plane nearby, then the
    ``n_grid`` points of a coarse (theta, theta') grid with the smallest one-leap residual.
    Period k > 1: points of a forward orbit (after a short transient, started at the period-1
    fixed point if one is found, perturbed along its least stable direction) plus small
    perturbations of the period-1 point, so that a period-doubled orbit born there is reached.
    """
    g1 = [b[: model.state_dim].copy() for b in _BASE_GUESSES]
    if int(period) == 1:
        return g1 + (grid_candidates(model, n_grid) if n_grid > 0 else [])
    k = int(period)
    out: list[np.ndarray] = []
    _i, p1 = first_orbit(model, g1, 1, max_iter=20, jacobian=jacobian)
    starts: list[np.ndarray] = []
    if p1 is not None:
        vmax = least_stable_direction(p1.jacobian)
        for eps in (1e-2, -1e-2, 5e-2, -5e-2, 1e-1, -1e-1):
            out.append(canon(p1.z + eps * vmax))
        starts.append(p1.z + 1e-3 * vmax)
    starts += g1[:3]
    for s in starts:
        states, _c, _st, n_ok = iterate_map(model, s, 200 + 4 * k)
        if n_ok >= 100:
            tail = states[n_ok - 2 * k: n_ok]
            out.extend(canon(t) for t in tail[:k])
            break
    return out + g1[:2]


def nudge(fp: FixedPoint, eps: float = 1e-4) -> np.ndarray:
    """``fp.z`` if it is stable, else ``fp.z`` moved by ``eps`` along its least stable
    eigenvector (so that forward iteration leaves an unstable point at once)."""
    if fp.stable or fp.jacobian is None:
        return fp.z.copy()
    return canon(fp.z + eps * least_stable_direction(fp.jacobian))


def attractor_start(model, z0=None, guesses=None, max_iter: int = P1_MAX_ITER, *,
                    jacobian: str = "exact"):
    """A point to start forward iteration from: ``z0`` if given; else the period-1 point of
    the first of ``guesses`` Newton converges from (:func:`first_orbit`; default guesses:
    :func:`default_guesses` without the grid scan), nudged 1e-4 off it along its least stable
    direction when it is unstable; else the first guess whose leap succeeds
    (:func:`first_leaping_guess`). Returns ``(z, p1)`` with ``p1`` the period-1
    :class:`FixedPoint` or None.
    """
    if z0 is not None:
        return check_guess(model, z0, "z0"), None
    g1 = [pad(model, g) for g in (guesses if guesses is not None else default_guesses(model, 1, 0))]
    _i, p1 = first_orbit(model, g1, 1, max_iter=max_iter, jacobian=jacobian)
    if p1 is not None:
        return nudge(p1), p1
    z, _ends = first_leaping_guess(model, g1)
    return (z if z is not None else g1[0]), None


def first_leaping_guess(model, guesses: Iterable) -> tuple[np.ndarray | None, set[str]]:
    """The first of ``guesses`` (padded to the map's dimension) whose leap succeeds (None if
    none does), and the statuses of the leaps that failed before it: one leap each, no
    Newton (where forward iteration can start when no search found a fixed point)."""
    ends = set()
    for g in guesses:
        g = pad(model, g)
        st = model.map(g).status
        if st == STATUS["ok"]:
            return g, ends
        ends.add(status_name(st))
    return None, ends


# --------------------------------------------------------------------------------------------
# the preferred period-1 point, and the period-2 orbit born from it
# --------------------------------------------------------------------------------------------
def _rank(fp: FixedPoint) -> tuple:
    """Preference among period-1 points: stable and climbing first."""
    return (not fp.stable, not fp.climb_per_leap > 0, fp.max_modulus)


def preferred_p1(model, warm: Iterable = (), wide: bool = False,
                 max_iter: int = 15, *, jacobian: str = "exact") -> FixedPoint | None:
    """The preferred period-1 point (stable and climbing first) reached from ``warm`` guesses,
    then the default guesses, then (``wide``) a 25 x 25 grid over [-1.5, 1.5]^2. None if none.

    Unlike :func:`first_orbit`, which stops at the first start that converges, every start of
    a stage is solved (:func:`fixed_point`, one call each) until a stable climbing point is
    found, the distinct points are ranked, and the next stage runs only when this one found
    nothing (the defaults) or nothing stable and climbing (the wide grid)."""
    found: list[FixedPoint] = []

    def tryg(gs):
        for g in gs:
            g = np.asarray(g, dtype=float).ravel()
            if any(np.max(np.abs(diff(g[: f.z.size], f.z[: g.size])[:2])) < SAME_POINT
                   for f in found):
                continue
            fp = fixed_point(model, pad(model, g), 1, max_iter=max_iter, jacobian=jacobian)
            if fp.ok and fp.period == 1 and not any(
                    np.max(np.abs(diff(fp.z, f.z))) < SAME_POINT for f in found):
                found.append(fp)
                if fp.stable and fp.climb_per_leap > 0:
                    return True
        return False

    warm = [w for w in warm if w is not None]
    if tryg(warm):
        return min(found, key=_rank)
    if not found and tryg(default_guesses(model, 1, n_grid=0)):
        return min(found, key=_rank)
    if wide and not any(f.stable and f.climb_per_leap > 0 for f in found):
        tryg(grid_candidates(model, 10, SCAN_THETA, SCAN_THETA_DOT, phase=False))
    return min(found, key=_rank) if found else None


def p2_near(model, p1: FixedPoint | None, offsets: Sequence[float] = P2_OFFSETS,
            max_iter: int = 12, *, jacobian: str = "exact") -> FixedPoint | None:
    """A stable period-2 orbit born at a period doubling of ``p1`` (real multiplier < -1):
    Newton on P^2 from ``p1`` moved by each of ``offsets`` along the critical eigenvector
    (forward iteration leaves a weakly unstable point only slowly); None if none."""
    if p1 is None or p1.jacobian is None or p1.stable:
        return None
    lam = p1.multipliers[0]
    if not (abs(lam.imag) < 1e-9 and lam.real < -1.0):
        return None
    vec = least_stable_direction(p1.jacobian, lam)
    starts = [p1.z + c * vec for c in offsets]
    i = 0
    while i < len(starts):  # the first stable one of the period-2 orbits the offsets reach
        i, f2 = first_orbit(model, starts, 2, i, max_iter=max_iter, jacobian=jacobian,
                            avoid=p1.z)
        if f2 is None:
            return None
        if f2.stable:
            return f2
        i += 1
    return None


__all__ = ["FixedPoint", "FIXED_POINT_STATUSES", "SAME_POINT", "TABLE_I_GAIT", "P2_OFFSETS",
           "SCAN_THETA", "SCAN_THETA_DOT", "check_guess",
           "fixed_point", "failed_fixed_point", "find_fixed_points", "grid_candidates",
           "first_orbit", "first_leaping_guess", "default_guesses", "nudge",
           "attractor_start", "preferred_p1", "p2_near", "P1_MAX_ITER"]
