"""Fixed points of the Poincaré map and its powers, their multipliers, and continuation.

The map is :meth:`dsac.Model.map` (MODEL.md §6): 2-D ``(theta, theta')`` for release "paper",
3-D ``(theta, theta', tau)`` for release "contact" (tau taken mod 2 pi everywhere here).

* :func:`fixed_point` -- damped Newton-Raphson on ``F(z) = z - P^k(z)`` (MODEL.md §8) with a
  backtracking line search; the Jacobian by central (default) or forward (the paper's)
  differences. Physical failures (a leap that ends ``no_wall``, ``fall``, ...) never raise:
  they come back as a :class:`FixedPoint` with a ``status``.
* :func:`find_fixed_points` -- many starts, deduplicated, each orbit with its *minimal* period.
* :func:`continuation` -- follow one fixed point along a parameter and locate, by bisection,
  where a multiplier leaves the unit circle (period doubling, fold, Neimark-Sacker) or the
  branch is lost.

>>> from dsac import Model
>>> fp = fixed_point(Model(), (-0.387, 0.371))
>>> fp.status, fp.period, fp.stable, round(float(fp.z[0]), 6)
('ok', 1, True, -0.387448)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import kernels as K

TWO_PI = 2.0 * math.pi
FIXED_POINT_STATUSES = ("ok", "no_convergence", "leap_failed", "singular")
BOUNDARY_KINDS = ("period_doubling", "fold", "neimark_sacker", "lost", "nonsmooth")
#: a stability change whose largest modulus jumps by more than this across the refined
#: bracket is reported as "nonsmooth" (smooth crossings change it by ~ tol * d|lambda|/dp)
NONSMOOTH_JUMP = 0.02

#: two points of the map closer than this (max norm, tau wrapped) are the same point
SAME_POINT = 1e-6


# --------------------------------------------------------------------------------------------
# the map and its powers
# --------------------------------------------------------------------------------------------
def _dim(model) -> int:
    return model.state_dim


def _diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a - b with the phase component (3-D map) wrapped into [-pi, pi)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if d.shape[-1] == 3:
        d[..., 2] = (d[..., 2] + math.pi) % TWO_PI - math.pi
    return d


def _norm(v: np.ndarray) -> float:
    return float(np.max(np.abs(v))) if v.size else 0.0


def _canon(z: np.ndarray) -> np.ndarray:
    z = np.array(z, dtype=float)
    if z.shape[-1] == 3:
        z[..., 2] = z[..., 2] % TWO_PI
    return z


def iterate_map(model, z, k: int = 1) -> tuple[np.ndarray, np.ndarray, int, int]:
    """``k`` leaps from ``z`` in one numba call.

    Returns ``(states, climbs, status, n_ok)``: ``states`` (k x dim, NaN after a failed leap),
    the climb of each leap, the status code of the first non-ok leap (0 if all ok) and the
    number of ok leaps.
    """
    z = np.asarray(z, dtype=float)
    dim = _dim(model)
    tau = float(z[2]) if dim == 3 else 0.0
    vals, status, _flags, n_ok = K.iterate_kernel(float(z[0]), float(z[1]), tau,
                                                  model._q, int(k))  # type: ignore[attr-defined]
    states = vals[:, :dim].copy()
    st = 0 if n_ok == k else int(status[n_ok])
    return states, vals[:, 3].copy(), st, int(n_ok)


def power_map(model, z, k: int = 1) -> tuple[np.ndarray, float, int]:
    """``P^k(z)``: returns ``(P^k(z), total climb, status code)``; NaNs on a failed leap."""
    if k == 1:
        pz, climb, st = model.map(z)
        return pz, climb, int(st)
    states, climbs, st, n_ok = iterate_map(model, z, k)
    if n_ok < k:
        return np.full(_dim(model), math.nan), math.nan, st
    return states[-1], float(np.sum(climbs)), 0


def jacobian(model, z, period: int = 1, method: str = "central", step: float = 1e-6,
             chain: bool = False) -> np.ndarray:
    """Jacobian ``dP^k/dz`` at ``z`` by finite differences.

    ``method`` "central" (default, error O(step^2)) or "forward" (the paper's, O(step)).
    ``chain=True`` builds it as the product of the one-leap Jacobians along the orbit
    (``J(z_{k-1}) ... J(z_0)``), which stays accurate for long unstable orbits. A perturbed
    leap that fails falls back to the one-sided difference on the other side; NaNs when both do.
    """
    if method not in ("central", "forward"):
        raise ValueError(f"method = {method!r}: choose 'central' or 'forward'")
    if not (step > 0 and math.isfinite(step)):
        raise ValueError(f"step = {step!r} must be a positive finite number")
    z = np.asarray(z, dtype=float)
    if chain and period > 1:
        states, _c, _st, n_ok = iterate_map(model, z, period - 1)
        pts = [z] + [states[i] for i in range(period - 1)]
        if n_ok < period - 1:
            return np.full((z.size, z.size), math.nan)
        out = np.eye(z.size)
        for p in pts:
            out = jacobian(model, p, 1, method, step) @ out
        return out
    dim = z.size
    jac = np.empty((dim, dim))
    base = None
    if method == "forward":
        base, _c, st = power_map(model, z, period)
        if st != 0:
            return np.full((dim, dim), math.nan)
    for j in range(dim):
        dz = np.zeros(dim)
        dz[j] = step
        fp, _c, sp = power_map(model, z + dz, period)
        if method == "central":
            fm, _c, sm = power_map(model, z - dz, period)
            if sp == 0 and sm == 0:
                jac[:, j] = _diff(fp, fm) / (2.0 * step)
                continue
            if base is None:
                base, _c, st = power_map(model, z, period)
                if st != 0:
                    return np.full((dim, dim), math.nan)
            if sp == 0:
                jac[:, j] = _diff(fp, base) / step
            elif sm == 0:
                jac[:, j] = _diff(base, fm) / step
            else:
                jac[:, j] = math.nan
        else:
            jac[:, j] = _diff(fp, base) / step if sp == 0 else math.nan
    return jac


_jacobian = jacobian  # fixed_point's keyword ``jacobian`` shadows the function


def orbit_jacobians(model, orbit: np.ndarray, method: str = "central",
                    step: float = 1e-6) -> list[np.ndarray]:
    """One-leap Jacobians at each point of an orbit (for multipliers as their product)."""
    return [jacobian(model, p, 1, method, step) for p in np.atleast_2d(orbit)]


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
        z = self.z
        return {
            "theta": float(z[0]),
            "theta_dot": float(z[1]),
            "tau": float(z[2]) if z.size > 2 else 0.0,
            "period": int(self.period),
            "multipliers": [[float(v.real), float(v.imag)] for v in self.multipliers],
            "moduli": [float(v) for v in self.moduli],
            "stable": bool(self.stable),
            "climb_per_leap": float(self.climb_per_leap),
            "status": self.status,
            "iterations": int(self.iterations),
            "residual": float(self.residual),
            "orbit": [[float(x) for x in p] for p in self.orbit],
        }


def _failed(z, k: int, status: str, it: int = 0, res: float = math.nan,
            leap_status: str = "ok") -> FixedPoint:
    z = np.array(z, dtype=float)
    return FixedPoint(z=z, period=k, orbit=z[None, :].copy(), multipliers=np.array([], complex),
                      moduli=np.array([]), stable=False, climb_per_leap=math.nan, status=status,
                      iterations=it, residual=res, requested_period=k, leap_status=leap_status)


def _status_name(code: int) -> str:
    from .params import STATUSES

    return STATUSES[code] if 0 <= code < len(STATUSES) else str(code)


def _divisors(k: int) -> list[int]:
    return [d for d in range(1, k + 1) if k % d == 0]


def _newton(model, z, k, jac_method, step, tol, max_iter):
    """Damped Newton on z - P^k(z). Returns (z, residual, iterations, status, leap status)."""
    dim = _dim(model)
    z = _canon(z)
    pz, _c, st = power_map(model, z, k)
    if st != 0:
        return z, math.nan, 0, "leap_failed", _status_name(st)
    f = _diff(z, pz)
    r = _norm(f)
    it = 0
    stall = 0
    while it < max_iter:
        if r <= tol:
            return z, r, it, "ok", "ok"
        it += 1
        jac = jacobian(model, z, k, jac_method, step)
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
        big = _norm(dz)
        if big > 0.5:
            dz *= 0.5 / big
        alpha = 1.0
        accepted = False
        for _ in range(12):
            zt = _canon(z + alpha * dz)
            pt, _c, st = power_map(model, zt, k)
            if st == 0:
                ft = _diff(zt, pt)
                rt = _norm(ft)
                if rt < (1.0 - 1e-4 * alpha) * r or rt <= tol:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            # at the noise floor of the map Newton cannot decrease r further: accept if tiny
            if r <= max(1e3 * tol, 1e-9):
                return z, r, it, "ok", "ok"
            return z, r, it, "no_convergence", "ok"
        step_size = _norm(zt - z)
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
    """A fixed point of ``P^period`` near ``guess`` (damped Newton-Raphson, MODEL.md §8).

    ``guess`` is ``(theta, theta')`` (release "paper") or ``(theta, theta', tau)`` ("contact";
    a 2-element guess gets tau = 0). The result carries the *minimal* period: a period-1 point
    found while solving for period 2 is reported with ``period = 1``. Never raises on a physical
    failure; ``status`` tells.
    """
    k = int(period)
    if k < 1:
        raise ValueError(f"period = {period} must be >= 1")
    dim = _dim(model)
    g = np.asarray(guess, dtype=float).ravel()
    if g.size == 2 and dim == 3:
        g = np.array([g[0], g[1], 0.0])
    if g.size != dim:
        raise ValueError(f"guess has {g.size} components; the map of release "
                         f"{model.reading.release!r} has {dim}")
    z, r, it, status, lst = _newton(model, g, k, jacobian, step, tol, max_iter)
    if status != "ok":
        return _failed(z, k, status, it, r, lst)
    # minimal period: the smallest divisor d of k with P^d(z) = z
    states, climbs, st, n_ok = iterate_map(model, z, k)
    if n_ok < k:  # cannot happen after a converged Newton, but never raise
        return _failed(z, k, "leap_failed", it, r, _status_name(st))
    d = k
    for dd in _divisors(k)[:-1]:
        if _norm(_diff(states[dd - 1], z)) <= SAME_POINT:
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
        return _failed(z, d, "leap_failed", it, r)
    mult = np.linalg.eigvals(jac).astype(complex)
    order = np.argsort(-np.abs(mult), kind="stable")
    mult = mult[order]
    mod = np.abs(mult)
    orbit = np.vstack([z[None, :], states[: d - 1]]) if d > 1 else z[None, :].copy()
    return FixedPoint(z=z, period=d, orbit=_canon(orbit), multipliers=mult, moduli=mod,
                      stable=bool(np.all(mod < 1.0)), climb_per_leap=float(np.mean(climbs[:d])),
                      status="ok", iterations=it, residual=r, jacobian=jac, requested_period=k)


# --------------------------------------------------------------------------------------------
# starting guesses, many starts
# --------------------------------------------------------------------------------------------
#: the period-1 gait of Table I (MODEL.md §10)
TABLE_I_GAIT = (-0.387448, 0.371349)
_GRID_THETA = np.linspace(-1.2, 0.4, 17)
_GRID_THETA_DOT = np.linspace(-0.4, 1.4, 19)


def _grid_candidates(model, n_best: int) -> list[np.ndarray]:
    """The grid points with the smallest one-leap residual |z - P(z)| (a cheap scan)."""
    dim = _dim(model)
    cand = []
    for th in _GRID_THETA:
        for thd in _GRID_THETA_DOT:
            z = np.array([th, thd, 0.0][:dim])
            if dim == 3:
                z[2] = 0.0
            pz, _c, st = model.map(z)
            if st == 0:
                cand.append((_norm(_diff(z, pz)), z))
    cand.sort(key=lambda c: c[0])
    return [c[1] for c in cand[:n_best]]


def default_guesses(model, period: int = 1, n_grid: int = 8) -> list[np.ndarray]:
    """Starting guesses for :func:`fixed_point`.

    Period 1: the Table I gait, then a few points of the Poincaré plane nearby, then the
    ``n_grid`` points of a coarse (theta, theta') grid with the smallest one-leap residual.
    Period k > 1: points of a forward orbit (after a short transient, started at the period-1
    fixed point if one is found, perturbed along its least stable direction) plus small
    perturbations of the period-1 point, so that a period-doubled orbit born there is reached.
    """
    dim = _dim(model)

    def pad(z):
        z = np.asarray(z, dtype=float)
        return np.concatenate([z, [0.0]])[:dim] if dim == 3 else z[:2]

    base = [TABLE_I_GAIT, (-0.30, 0.30), (-0.50, 0.45), (-0.20, 0.20), (-0.60, 0.60),
            (-0.40, 0.15), (-0.70, 0.43)]
    g1 = [pad(b) for b in base]
    if int(period) == 1:
        return g1 + (_grid_candidates(model, n_grid) if n_grid > 0 else [])
    k = int(period)
    out: list[np.ndarray] = []
    p1 = None
    for g in g1:
        fp = fixed_point(model, g, 1, max_iter=20)
        if fp.ok:
            p1 = fp
            break
    starts: list[np.ndarray] = []
    if p1 is not None:
        w, v = np.linalg.eig(p1.jacobian)
        vmax = np.real(v[:, int(np.argmax(np.abs(w)))])
        vmax = vmax / max(np.linalg.norm(vmax), 1e-300)
        for eps in (1e-2, -1e-2, 5e-2, -5e-2, 1e-1, -1e-1):
            out.append(_canon(p1.z + eps * vmax))
        starts.append(p1.z + 1e-3 * vmax)
    starts += g1[:3]
    for s in starts:
        states, _c, _st, n_ok = iterate_map(model, s, 200 + 4 * k)
        if n_ok >= 100:
            tail = states[n_ok - 2 * k: n_ok]
            out.extend(_canon(t) for t in tail[:k])
            break
    return out + g1[:2]


def attractor_start(model, z0=None, guesses=None, max_iter: int = 25):
    """A point to start forward iteration from: ``z0`` if given; else the period-1 point found
    from ``guesses`` (default: :func:`default_guesses` without the grid scan), nudged 1e-4 off
    it along its least stable direction when it is unstable; else the first guess whose leap
    succeeds. Returns ``(z, p1)`` with ``p1`` the period-1 :class:`FixedPoint` or None.
    """
    dim = _dim(model)

    def pad(z):
        z = np.asarray(z, dtype=float).ravel()
        if dim == 3 and z.size == 2:
            z = np.array([z[0], z[1], 0.0])
        return z[:dim]

    if z0 is not None:
        return pad(z0), None
    g1 = [pad(g) for g in (guesses if guesses is not None else default_guesses(model, 1, 0))]
    p1 = None
    for g in g1:
        fp = fixed_point(model, g, 1, max_iter=max_iter)
        if fp.ok and fp.period == 1:
            p1 = fp
            break
    if p1 is not None:
        return nudge(p1), p1
    for g in g1:
        if model.map(g)[2] == 0:
            return g, None
    return g1[0], None


def nudge(fp: FixedPoint, eps: float = 1e-4) -> np.ndarray:
    """``fp.z`` if it is stable, else ``fp.z`` moved by ``eps`` along its least stable
    eigenvector (so that forward iteration leaves an unstable point at once)."""
    if fp.stable or fp.jacobian is None:
        return fp.z.copy()
    w, v = np.linalg.eig(fp.jacobian)
    vec = np.real(v[:, int(np.argmax(np.abs(w)))])
    vec /= max(float(np.linalg.norm(vec)), 1e-300)
    return _canon(fp.z + eps * vec)


def _same_orbit(a: FixedPoint, b: FixedPoint) -> bool:
    if a.period != b.period:
        return False
    return any(_norm(_diff(p, a.z)) <= 10 * SAME_POINT for p in b.orbit)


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
        if any(_norm(_diff(g[: f.z.size], p)) <= 10 * SAME_POINT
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
# continuation
# --------------------------------------------------------------------------------------------
@dataclass
class Continuation:
    """A fixed point followed along one parameter.

    ``values`` (n), ``points`` (a :class:`FixedPoint` per value, failed ones included),
    ``boundaries``: where the orbit changes stability or is lost, each a dict with keys
    ``param``, ``value``, ``kind`` ("period_doubling", "fold", "neimark_sacker", "lost", or
    "nonsmooth" when the multipliers jump across the unit circle because the leap's event
    sequence changes), ``direction`` ("loses_stability", "gains_stability", "ends"),
    ``multipliers`` (``[[re, im], ...]`` at the refined value, on the unstable side, or the
    last solution for "ends") and ``bracket``; "ends" also gives the Newton ``status`` and the
    ``leap_status`` just beyond, and ``period_beyond`` when Newton found a point of another
    minimal period there.
    """

    param: str
    values: np.ndarray
    points: list[FixedPoint]
    boundaries: list[dict[str, Any]]
    period: int = 1

    def as_dict(self) -> dict[str, Any]:
        return {
            "param": self.param,
            "period": self.period,
            "values": [float(v) for v in self.values],
            "points": [p.as_dict() for p in self.points],
            "boundaries": self.boundaries,
        }


def _set(model, param: str, value: float):
    return model.replace(**{param: float(value)})


def _kind(fp: FixedPoint) -> str:
    """How the multiplier with the largest modulus sits near the unit circle."""
    lam = fp.multipliers[0]
    if abs(lam.imag) > 1e-6 * max(1.0, abs(lam)):
        return "neimark_sacker"
    return "period_doubling" if lam.real < 0 else "fold"


def _mults(fp: FixedPoint) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in fp.multipliers]


def continuation(model, param: str, start: float, stop: float, n_steps: int = 50,
                 guess=None, tol: float = 1e-4, period: int = 1, *,
                 jacobian: str = "central", step: float = 1e-6,
                 progress: Callable[[int, int], None] | None = None) -> Continuation:
    """Follow a fixed point of ``P^period`` from ``param = start`` to ``stop``.

    Each step starts Newton from the previous solution (linearly extrapolated from the two
    previous ones). Between two steps where stability changes, or where the branch is lost,
    the parameter is bisected until the bracket is narrower than ``tol``; the crossing's kind
    comes from the critical multiplier just past it: real and < 0 -> period doubling, real and
    > 0 -> fold, complex -> Neimark-Sacker. A branch that cannot be followed further ends with
    kind "fold" when its largest multiplier had approached +1, "lost" otherwise.
    ``param`` is any :meth:`Model.replace` field, e.g. "A", "gamma", "l_s", "omega" (rad/s).
    """
    n_steps = int(n_steps)
    if n_steps < 1:
        raise ValueError(f"n_steps = {n_steps} must be >= 1")
    if not (tol > 0):
        raise ValueError(f"tol = {tol} must be > 0")
    values = np.linspace(float(start), float(stop), n_steps + 1)
    k = int(period)
    kw = dict(jacobian=jacobian, step=step)

    def solve(v, g):
        return fixed_point(_set(model, param, v), g, k, **kw)

    m0 = _set(model, param, values[0])
    _set(model, param, values[-1])  # both ends valid, or ParameterError before any work
    if guess is None:
        cands = find_fixed_points(m0, k, None, **kw)
        cands = [c for c in cands if c.period == k] or cands
        first = cands[0] if cands else _failed(np.asarray(TABLE_I_GAIT[: m0.state_dim]), k,
                                               "no_convergence")
    else:
        first = solve(values[0], guess)
    points = [first]
    boundaries: list[dict[str, Any]] = []
    good: list[tuple[float, FixedPoint]] = [(values[0], first)] if first.ok else []
    lost = not first.ok
    for i in range(1, len(values)):
        if progress is not None:
            progress(i, len(values) - 1)
        v = values[i]
        if lost:
            points.append(_failed(points[-1].z, k, "no_convergence"))
            continue
        prev_v, prev = good[-1]
        g = prev.z
        if len(good) >= 2:
            v2, p2 = good[-2]
            if v2 != prev_v:
                g = prev.z + (v - prev_v) / (prev_v - v2) * _diff(prev.z, p2.z)
        fp = solve(v, g)
        if not fp.ok or fp.period != prev.period:
            fp2 = solve(v, prev.z)
            if fp2.ok and fp2.period == prev.period:
                fp = fp2
        if not fp.ok or fp.period != prev.period:
            # the branch is lost between prev_v and v: bisect for the last value it exists
            a, fa, b, fb = prev_v, prev, v, fp
            while abs(b - a) > tol:
                c = 0.5 * (a + b)
                fc = solve(c, fa.z)
                if fc.ok and fc.period == prev.period:
                    a, fa = c, fc
                else:
                    b, fb = c, fc
            if fa.stable != prev.stable:  # it changed stability on the way
                boundaries.append(_refine(solve, param, prev_v, prev, a, fa, tol))
            lam = fa.multipliers[0] if fa.multipliers.size else complex(math.nan)
            kind = "fold" if (abs(lam.imag) < 1e-6 and lam.real > 0 and abs(lam - 1) < 0.2) \
                else "lost"
            boundaries.append({"param": param, "value": float(0.5 * (a + b)), "kind": kind,
                               "direction": "ends", "multipliers": _mults(fa),
                               "bracket": [float(min(a, b)), float(max(a, b))],
                               "status": fb.status, "leap_status": fb.leap_status,
                               "period_beyond": int(fb.period) if fb.ok else 0})
            points.append(fp)
            lost = True
            continue
        if fp.stable != prev.stable:
            boundaries.append(_refine(solve, param, prev_v, prev, v, fp, tol))
        points.append(fp)
        good.append((v, fp))
    return Continuation(param=param, values=values, points=points, boundaries=boundaries,
                        period=k)


def _refine(solve, param, a, fa, b, fb, tol) -> dict[str, Any]:
    """Bisect a stability change between (a, fa) and (b, fb) to a bracket below tol."""
    sa = fa.stable
    while abs(b - a) > tol:
        c = 0.5 * (a + b)
        fc = solve(c, fa.z if abs(c - a) <= abs(c - b) else fb.z)
        if not fc.ok or fc.period != fa.period:
            fc = solve(c, fb.z)
        if not fc.ok or fc.period != fa.period:
            break
        if fc.stable == sa:
            a, fa = c, fc
        else:
            b, fb = c, fc
    unstable, stable = (fb, fa) if sa else (fa, fb)
    kind = _kind(unstable)
    jump = unstable.max_modulus - stable.max_modulus
    out = {"param": param, "value": float(0.5 * (a + b)), "kind": kind,
           "direction": "loses_stability" if sa else "gains_stability",
           "multipliers": _mults(unstable), "bracket": [float(min(a, b)), float(max(a, b))],
           "jump": float(jump)}
    if not (jump <= NONSMOOTH_JUMP):
        # the multipliers jump across the bracket instead of crossing the unit circle: the
        # leap's event sequence changes there (grazing / border collision), not a smooth
        # bifurcation; "multiplier_kind" keeps where the critical multiplier lands
        out["kind"] = "nonsmooth"
        out["multiplier_kind"] = kind
    return out


__all__ = ["FixedPoint", "Continuation", "fixed_point", "find_fixed_points", "default_guesses",
           "jacobian", "orbit_jacobians", "continuation", "power_map", "iterate_map",
           "attractor_start", "nudge",
           "TABLE_I_GAIT"]
