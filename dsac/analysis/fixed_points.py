"""Fixed points of the Poincaré map and its powers (periodic orbits), their multipliers, and
where to start looking for them.

* :func:`fixed_point` -- damped Newton-Raphson on ``F(z) = z - P^k(z)`` (docs/MODEL.md §8) with
  a backtracking line search; the Jacobian by central (default) or forward (the paper's)
  differences. Physical failures (a leap that ends ``no_wall``, ``fall``, ...) never raise:
  they come back as a :class:`FixedPoint` with a ``status``.
* :func:`find_fixed_points` -- many starts, deduplicated, each orbit with its *minimal* period.
* starts: :func:`default_guesses`, :func:`grid_candidates`, :func:`attractor_start`,
  :func:`nudge`; the period-1 searches :func:`first_p1` and :func:`find_p1`; the period-2
  orbit born at a period doubling, :func:`p2_near`.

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

from ..params import STATUS
from .jacobians import jacobian as _jacobian
from .jacobians import least_stable_direction
from .maps import canon, diff, iterate_map, norm, pad, power_map, status_name

FIXED_POINT_STATUSES = ("ok", "no_convergence", "leap_failed", "singular")
#: two points of the map closer than this (max norm, tau wrapped) are the same point
SAME_POINT = 1e-6
#: the period-1 gait of Table I (docs/MODEL.md §10)
TABLE_I_GAIT = (-0.387448, 0.371349)
#: the coarse (theta, theta') grid of :func:`default_guesses`
GRID_THETA = np.linspace(-1.2, 0.4, 17)
GRID_THETA_DOT = np.linspace(-0.4, 1.4, 19)
#: the wide grid of :func:`find_p1` (``wide=True``)
SCAN_THETA = np.linspace(-1.5, 1.5, 25)
SCAN_THETA_DOT = np.linspace(-1.5, 1.5, 25)
#: offsets along the critical eigenvector where :func:`p2_near` starts Newton on P^2
P2_OFFSETS = (0.02, -0.02, 0.06, -0.06)


# --------------------------------------------------------------------------------------------
# fixed points
# --------------------------------------------------------------------------------------------
@dataclass
class FixedPoint:
    """A fixed point of ``P^k`` (a period-k orbit of the map), or a failed search for one.

    ``period`` is the *minimal* period; ``orbit`` its points in map order (period x dim);
    ``multipliers`` the eigenvalues of ``dP^period/dz`` at ``z``; ``climb_per_leap`` the mean
    climb over the orbit's leaps (d_wall). ``status``: "ok", "no_convergence",
    "leap_failed" (the map is undefined at the guess or along the way: ``leap_status`` names
    the leap status), "singular".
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
            "orbit": [[float(x) for x in p] for p in self.orbit] if self.ok else [],
        }


def failed_fixed_point(z, k: int, status: str, it: int = 0, res: float = math.nan,
                       leap_status: str = "ok") -> FixedPoint:
    """A :class:`FixedPoint` for a search that ended with ``status`` at ``z``."""
    z = np.array(z, dtype=float)
    return FixedPoint(z=z, period=k, orbit=z[None, :].copy(), multipliers=np.array([], complex),
                      moduli=np.array([]), stable=False, climb_per_leap=math.nan, status=status,
                      iterations=it, residual=res, requested_period=k, leap_status=leap_status)


def _divisors(k: int) -> list[int]:
    return [d for d in range(1, k + 1) if k % d == 0]


def _newton(model, z, k, jac_method, step, tol, max_iter):
    """Damped Newton on z - P^k(z). Returns (z, residual, iterations, status, leap status)."""
    dim = model.state_dim
    z = canon(z)
    pz, _c, st = power_map(model, z, k)
    if st != 0:
        return z, math.nan, 0, "leap_failed", status_name(st)
    f = diff(z, pz)
    r = norm(f)
    it = 0
    stall = 0
    while it < max_iter:
        if r <= tol:
            return z, r, it, "ok", "ok"
        it += 1
        jac = _jacobian(model, z, k, jac_method, step)
        if not np.all(np.isfinite(jac)):
            return z, r, it, "leap_failed", "ok"
        a = np.eye(dim) - jac
        try:
            if np.linalg.cond(a) > 1e14:
                return z, r, it, "singular", "ok"
            dz = np.linalg.solve(a, -f)
        except np.linalg.LinAlgError:
            return z, r, it, "singular", "ok"
        # keep steps moderate: the map is strongly nonlinear far from a fixed point
        big = norm(dz)
        if big > 0.5:
            dz *= 0.5 / big
        alpha = 1.0
        accepted = False
        for _ in range(12):
            zt = canon(z + alpha * dz)
            pt, _c, st = power_map(model, zt, k)
            if st == 0:
                ft = diff(zt, pt)
                rt = norm(ft)
                if rt < (1.0 - 1e-4 * alpha) * r or rt <= tol:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            # at the noise floor of the map Newton cannot decrease r further: accept if tiny
            if r <= max(1e3 * tol, 1e-9):
                return z, r, it, "ok", "ok"
            return z, r, it, "no_convergence", "ok"
        step_size = norm(zt - z)
        z, f, r = zt, ft, rt
        if step_size < 1e-14:
            stall += 1
            if stall >= 2:
                break
    if r <= tol or r <= max(1e3 * tol, 1e-9):
        return z, r, it, "ok", "ok"
    return z, r, it, "no_convergence", "ok"


def fixed_point(model, guess, period: int = 1, *, jacobian: str = "central", step: float = 1e-6,
                tol: float = 1e-11, max_iter: int = 40) -> FixedPoint:
    """A fixed point of ``P^period`` near ``guess`` (damped Newton-Raphson, docs/MODEL.md §8).

    ``guess`` is ``(theta, theta')`` (release "paper") or ``(theta, theta', tau)`` ("contact";
    a 2-element guess gets tau = 0). The result carries the *minimal* period: a period-1 point
    found while solving for period 2 is reported with ``period = 1``. Never raises on a physical
    failure; ``status`` tells.
    """
    k = int(period)
    if k < 1:
        raise ValueError(f"period = {period} must be >= 1")
    dim = model.state_dim
    g = np.asarray(guess, dtype=float).ravel()
    if g.size not in (2, dim):
        raise ValueError(f"guess has {g.size} components; the map of release "
                         f"{model.reading.release!r} has {dim}")
    z, r, it, status, lst = _newton(model, pad(model, g), k, jacobian, step, tol, max_iter)
    if status != "ok":
        return failed_fixed_point(z, k, status, it, r, lst)
    # minimal period: the smallest divisor d of k with P^d(z) = z
    states, climbs, st, n_ok = iterate_map(model, z, k)
    if n_ok < k:  # cannot happen after a converged Newton, but never raise
        return failed_fixed_point(z, k, "leap_failed", it, r, status_name(st))
    d = k
    for dd in _divisors(k)[:-1]:
        if norm(diff(states[dd - 1], z)) <= SAME_POINT:
            d = dd
            break
    if d < k:  # polish as a fixed point of the lower power
        z2, r2, it2, status2, _l = _newton(model, z, d, jacobian, step, tol, max_iter)
        if status2 == "ok":
            z, r = z2, r2
        it += it2
        states, climbs, st, n_ok = iterate_map(model, z, d)
    jac = _jacobian(model, z, d, jacobian, step)
    if not np.all(np.isfinite(jac)):
        return failed_fixed_point(z, d, "leap_failed", it, r)
    mult = np.linalg.eigvals(jac).astype(complex)
    order = np.argsort(-np.abs(mult), kind="stable")
    mult = mult[order]
    mod = np.abs(mult)
    orbit = np.vstack([z[None, :], states[: d - 1]]) if d > 1 else z[None, :].copy()
    return FixedPoint(z=z, period=d, orbit=canon(orbit), multipliers=mult, moduli=mod,
                      stable=bool(np.all(mod < 1.0)), climb_per_leap=float(np.mean(climbs[:d])),
                      status="ok", iterations=it, residual=r, jacobian=jac, requested_period=k)


def _same_orbit(a: FixedPoint, b: FixedPoint) -> bool:
    if a.period != b.period:
        return False
    return any(norm(diff(p, a.z)) <= 10 * SAME_POINT for p in b.orbit)


def find_fixed_points(model, period: int = 1, guesses: Iterable | None = None, *,
                      jacobian: str = "central", step: float = 1e-6, tol: float = 1e-11,
                      max_iter: int = 40, stop_at_stable: bool = False) -> list[FixedPoint]:
    """All distinct fixed points of ``P^period`` reached from ``guesses``.

    Orbits are reported once each, with their minimal period (which divides ``period``),
    sorted: stable first, then by period, then by largest multiplier modulus.
    ``stop_at_stable`` ends the search at the first stable orbit of the requested period.
    """
    if guesses is None:
        guesses = default_guesses(model, period)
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
    cand = []
    for th in theta:
        for thd in theta_dot:
            z = pad(model, (th, thd))
            pz, _c, st = model.map(z)
            if st == 0:
                d = diff(z, pz)
                cand.append((norm(d if phase else d[:2]), z))
    cand.sort(key=lambda c: c[0])
    return [c[1] for c in cand[:n_best]]


def first_p1(model, guesses: Iterable, max_iter: int = 25) -> FixedPoint | None:
    """The period-1 point Newton reaches from the first guess that converges, or None."""
    for g in guesses:
        fp = fixed_point(model, pad(model, g), 1, max_iter=max_iter)
        if fp.ok and fp.period == 1:
            return fp
    return None


def default_guesses(model, period: int = 1, n_grid: int = 8) -> list[np.ndarray]:
    """Starting guesses for :func:`fixed_point`.

    Period 1: the Table I gait, then a few points of the Poincaré plane nearby, then the
    ``n_grid`` points of a coarse (theta, theta') grid with the smallest one-leap residual.
    Period k > 1: points of a forward orbit (after a short transient, started at the period-1
    fixed point if one is found, perturbed along its least stable direction) plus small
    perturbations of the period-1 point, so that a period-doubled orbit born there is reached.
    """
    base = [TABLE_I_GAIT, (-0.30, 0.30), (-0.50, 0.45), (-0.20, 0.20), (-0.60, 0.60),
            (-0.40, 0.15), (-0.70, 0.43)]
    g1 = [pad(model, b) for b in base]
    if int(period) == 1:
        return g1 + (grid_candidates(model, n_grid) if n_grid > 0 else [])
    k = int(period)
    out: list[np.ndarray] = []
    p1 = first_p1(model, g1, max_iter=20)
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


def attractor_start(model, z0=None, guesses=None, max_iter: int = 25):
    """A point to start forward iteration from: ``z0`` if given; else the period-1 point found
    from ``guesses`` (default: :func:`default_guesses` without the grid scan), nudged 1e-4 off
    it along its least stable direction when it is unstable; else the first guess whose leap
    succeeds. Returns ``(z, p1)`` with ``p1`` the period-1 :class:`FixedPoint` or None.
    """
    if z0 is not None:
        return pad(model, z0), None
    g1 = [pad(model, g) for g in (guesses if guesses is not None else default_guesses(model, 1, 0))]
    p1 = first_p1(model, g1, max_iter)
    if p1 is not None:
        return nudge(p1), p1
    z, _ends = first_leap_ok(model, g1)
    return (z if z is not None else g1[0]), None


def first_leap_ok(model, guesses: Iterable) -> tuple[np.ndarray | None, set[str]]:
    """The first of ``guesses`` (padded to the map's dimension) whose leap succeeds (None if
    none does), and the statuses of the leaps that failed before it."""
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


def find_p1(model, warm: Iterable = (), wide: bool = False,
            max_iter: int = 15) -> FixedPoint | None:
    """The preferred period-1 point (stable and climbing first) reached from ``warm`` guesses,
    then the default guesses, then (``wide``) a 25 x 25 grid over [-1.5, 1.5]^2. None if none."""
    found: list[FixedPoint] = []

    def tryg(gs):
        for g in gs:
            g = np.asarray(g, dtype=float).ravel()
            if any(np.max(np.abs(diff(g[: f.z.size], f.z[: g.size])[:2])) < 1e-6
                   for f in found):
                continue
            fp = fixed_point(model, pad(model, g), 1, max_iter=max_iter)
            if fp.ok and fp.period == 1 and not any(
                    np.max(np.abs(diff(fp.z, f.z))) < 1e-6 for f in found):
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
            max_iter: int = 12) -> FixedPoint | None:
    """A stable period-2 orbit born at a period doubling of ``p1`` (real multiplier < -1):
    Newton on P^2 from ``p1`` moved by each of ``offsets`` along the critical eigenvector
    (forward iteration leaves a weakly unstable point only slowly); None if none."""
    if p1 is None or p1.jacobian is None or p1.stable:
        return None
    lam = p1.multipliers[0]
    if not (abs(lam.imag) < 1e-9 and lam.real < -1.0):
        return None
    vec = least_stable_direction(p1.jacobian, lam)
    for c in offsets:
        f2 = fixed_point(model, p1.z + c * vec, 2, max_iter=max_iter)
        if f2.ok and f2.period == 2 and f2.stable:
            return f2
    return None


__all__ = ["FixedPoint", "FIXED_POINT_STATUSES", "SAME_POINT", "TABLE_I_GAIT", "P2_OFFSETS",
           "fixed_point", "failed_fixed_point", "find_fixed_points", "grid_candidates",
           "first_p1", "first_leap_ok", "default_guesses", "nudge", "attractor_start", "find_p1",
           "p2_near"]
