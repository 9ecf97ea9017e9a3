"""Continuation: follow one fixed point along a parameter and locate, by bisection, where a
multiplier leaves the unit circle (period doubling, fold, Neimark-Sacker) or the branch is lost.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.newton import NEWTON
from ..params import INF, Spec, setting
from .fixed_points import (
    TABLE_I_GAIT,
    FixedPoint,
    failed_fixed_point,
    find_fixed_points,
    fixed_point,
)
from .maps import diff

BOUNDARY_KINDS = ("period_doubling", "fold", "neimark_sacker", "lost", "nonsmooth")
#: a stability change whose largest modulus jumps by more than this across the refined
#: bracket is reported as "nonsmooth" (smooth crossings change it by ~ tol * d|lambda|/dp)
NONSMOOTH_JUMP = 0.02
#: the smallest bisection tolerance, relative to the parameter's scale (:func:`tol_floor`):
#: 1e-12 is ~4500 float spacings (2.2e-16 relative) at any scale, so the midpoint of a bracket
#: wider than it always lies strictly inside; and it is far below what a boundary can mean
#: (Newton converges to 1e-11, the multipliers come from differences with step 1e-6). A step
#: of the continuation is then bisected at most log2(step / floor) times (~40 for a unit step).
TOL_FLOOR = 1e-12


def tol_floor(start: float, stop: float) -> float:
    """The smallest bisection tolerance of a continuation from ``start`` to ``stop``:
    :data:`TOL_FLOOR` x max(1, |start|, |stop|) (absolute 1e-12 for parameters below 1)."""
    return TOL_FLOOR * max(1.0, abs(float(start)), abs(float(stop)))


def _midpoint(a: float, b: float) -> float | None:
    """The midpoint of [a, b], or None when it equals an end (the bracket is as narrow as the
    floats allow: bisection cannot shrink it any further)."""
    c = 0.5 * (a + b)
    return None if c == a or c == b else c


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
                 jacobian: str = "exact", step: float = NEWTON.step,
                 progress: Callable[[int, int], None] | None = None) -> Continuation:
    """Follow a fixed point of ``P^period`` from ``param = start`` to ``stop``.

    Each step starts Newton from the previous solution (linearly extrapolated from the two
    previous ones). Between two steps where stability changes, or where the branch is lost,
    the parameter is bisected until the bracket is narrower than ``tol`` (at least
    :func:`tol_floor`, else ValueError; bisection also stops when the midpoint of the bracket
    equals one of its ends, so it always ends); the crossing's kind
    comes from the critical multiplier just past it: real and < 0 -> period doubling, real and
    > 0 -> fold, complex -> Neimark-Sacker. A branch that cannot be followed further ends with
    kind "fold" when its largest multiplier had approached +1, "lost" otherwise.
    ``param`` is any :meth:`Model.replace` field, e.g. "A", "gamma", "l_s", "omega" (rad/s).
    ``jacobian`` (default "exact") is Newton's and the multipliers': the boundaries are located
    on the exact multipliers unless "forward" or "central" differences are asked for.
    """
    n_steps = setting("continuation", "n_steps", n_steps)
    k = setting("continuation", "period", period)
    start, stop = (Spec(name, "an end of the continuation", "1", None, -INF, INF).check(v)
                   for name, v in (("start", start), ("stop", stop)))
    values = np.linspace(start, stop, n_steps + 1)
    kw = dict(jacobian=jacobian, step=step)

    def solve(v, g):
        return fixed_point(_set(model, param, v), g, k, **kw)

    m0 = _set(model, param, values[0])
    _set(model, param, values[-1])  # both ends valid, or ParameterError before any work
    floor = tol_floor(start, stop)
    if not (tol >= floor):
        raise ValueError(f"tol = {tol:g} is below the bisection floor; allowed: >= {floor:.3g} "
                         f"({TOL_FLOOR:g} x max(1, |start|, |stop|))")
    tol = setting("continuation", "tol", tol)  # finite
    if guess is None:
        cands = find_fixed_points(m0, k, None, **kw)
        cands = [c for c in cands if c.period == k] or cands
        first = cands[0] if cands else failed_fixed_point(
            np.asarray(TABLE_I_GAIT[: m0.state_dim]), k, "no_convergence")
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
            points.append(failed_fixed_point(points[-1].z, k, "no_convergence"))
            continue
        prev_v, prev = good[-1]
        g = prev.z
        if len(good) >= 2:
            v2, p2 = good[-2]
            if v2 != prev_v:
                g = prev.z + (v - prev_v) / (prev_v - v2) * diff(prev.z, p2.z)
        fp = solve(v, g)
        if not fp.ok or fp.period != prev.period:
            fp2 = solve(v, prev.z)
            if fp2.ok and fp2.period == prev.period:
                fp = fp2
        if not fp.ok or fp.period != prev.period:
            # the branch is lost between prev_v and v: bisect for the last value it exists
            a, fa, b, fb = prev_v, prev, v, fp
            while abs(b - a) > tol:
                c = _midpoint(a, b)
                if c is None:
                    break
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
        c = _midpoint(a, b)
        if c is None:
            break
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


class _Family:
    """A one-parameter family for :func:`continuation`: ``replace(v=x)`` returns ``make(x)``, a
    real :class:`dsac.Model` (continuation only ever calls ``replace``)."""

    def __init__(self, make: Callable[[float], Any]) -> None:
        self.make = make

    def replace(self, **kw: float):
        (v,) = kw.values()
        return self.make(float(v))


def follow(make: Callable[[float], Any], start: float, stop: float, guess, n_steps: int = 30,
           tol: float = 1e-3, period: int = 1, *, jacobian: str = "exact") -> Continuation:
    """Continuation of a fixed point of P^period along ``v`` in ``make(v)`` (any family)."""
    return continuation(_Family(make), "v", start, stop, n_steps, guess=guess, tol=tol,
                        period=period, jacobian=jacobian)


__all__ = ["Continuation", "BOUNDARY_KINDS", "NONSMOOTH_JUMP", "TOL_FLOOR", "tol_floor",
           "continuation", "follow"]
