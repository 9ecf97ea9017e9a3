"""Codimension-1 bifurcation curves of a fixed point of ``P^k`` in two parameters, continued by
pseudo-arclength on the augmented system, with their codimension-2 points (docs/CURVES.md).

The core is generic over a smooth map family ``x' = f(x, p)``, ``p`` in R^2 (:class:`SmoothMap`;
:mod:`.dsac_curves` adapts :class:`dsac.Model`). Unknowns ``u = (x, p)`` (n + 2), equations

    H(u) = ( f^k(x, p) - x ,  g(J) ) = 0,     J = d f^k / dx (exact),

with ``g`` the bifurcation condition (:func:`.curve_tests.condition`). Its zero set is a curve,
followed by a tangent predictor and a corrector on ``H = 0`` plus the arclength condition
``t . (v - v_i) = s`` in scaled variables ``v = u / scale``.

Derivatives: ``dF/dx = J - I`` is exact; ``dF/dp`` and the gradient of ``g`` are central
differences, with step ``h`` in the scaled variables, of the map and of the exact Jacobian. Their
error is ``~ h^2 |D^3| / 6 + eps / h`` (``eps``: the noise of the map and Jacobian, ~1e-16
for a polynomial, at most the stance integrator's rtol 1e-10 for DSAC: with h = 1e-4 below
1e-6 of the derivative's size, :data:`dsac.analysis.dsac_curves.DSAC_H`). They enter only the
Newton matrix and the tangent, never the residual ``H``: an error ``e`` in them makes the
corrector converge linearly at rate ``~ e`` instead of quadratically, and does not move the
point it converges to -- which satisfies ``H = 0``, with the exact Jacobian in ``g``, to the
corrector's tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .curve_results import END_STATUSES, Curve, SpecialPoint
from .curve_tests import (
    CURVE_KINDS,
    codim2_tests,
    condition,
    name_special,
    ns_angle,
    ns_kappa,
)
from .jacobians import multipliers

#: the corrector's iterations at most (chord Newton: the matrix of the predictor's point)
MAX_CORRECT = 12
#: the step grows by STEP_GROW after a corrector of at most GROW_ITER iterations, shrinks by
#: STEP_SHRINK after one of at least SHRINK_ITER (the chord iteration gains ~ one power of the
#: step each), is cut by STEP_CUT where the corrector fails or the tangent turns by more than
#: arccos(TURN_COS), and stays within STEP_RANGE times the first step
GROW_ITER, SHRINK_ITER = 5, 9
STEP_GROW, STEP_SHRINK, STEP_CUT = 1.5, 0.7, 0.5
STEP_RANGE = (1e-4, 4.0)
TURN_COS = 0.9


class SmoothMap:
    """A smooth two-parameter family of maps, ``x' = f(x, p)``, for :func:`continue_map`.

    Parameters
    ----------
    f : callable
        ``f(x, p) -> x'`` (arrays of n and 2 floats -> n floats).
    fx : callable
        ``fx(x, p) -> df/dx`` (n x n), the exact Jacobian.
    names, units : tuple of 2 str
        The parameters' names and units (for the :class:`Curve`).
    """

    def __init__(self, f: Callable, fx: Callable, names=("p0", "p1"), units=("1", "1")):
        self.f, self.fx, self.names, self.units = f, fx, tuple(names), tuple(units)

    def power(self, x: np.ndarray, p: np.ndarray, k: int):
        """``(f^k(x, p), d f^k / dx, ok)``: the chain rule along the orbit; ok False when not
        finite."""
        y = np.asarray(x, dtype=float)
        jac = np.eye(y.size)
        for _ in range(k):
            jac = np.asarray(self.fx(y, p), dtype=float) @ jac
            y = np.asarray(self.f(y, p), dtype=float)
        ok = bool(np.all(np.isfinite(y)) and np.all(np.isfinite(jac)))
        return y, jac, ok

    def delta(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``a - b`` (a map with a phase wraps it)."""
        return a - b

    def info(self, x: np.ndarray, p: np.ndarray, k: int) -> tuple:
        """``(climb, flags, admissible, lost, judged)`` at a curve point (``judged``: what a
        change of ends the curve, status "flag_changed"): none for a plain map."""
        return math.nan, (), True, False, ()


@dataclass
class _Pt:
    v: np.ndarray          # scaled (x, p)
    H: np.ndarray          # the augmented residual
    jac: np.ndarray        # J of f^k
    D: np.ndarray | None = None   # dH/dv, (n+1) x (n+2)
    t: np.ndarray | None = None   # unit tangent (scaled)
    info: tuple = (math.nan, (), True, False, ())


class _Aug:
    """The augmented system of one curve in scaled variables."""

    def __init__(self, fam, kind: str, k: int, n: int, scale: np.ndarray, h: float):
        self.fam, self.kind, self.k, self.n, self.scale, self.h = fam, kind, k, n, scale, h
        self.tol = 1e-10  # the corrector's (continue_map sets it)

    def eval(self, v: np.ndarray):
        """(H, J, f^k) at v, or None where the map is undefined."""
        u = v * self.scale
        x, p = u[: self.n], u[self.n:]
        xk, jac, ok = self.fam.power(x, p, self.k)
        if not ok:
            return None
        g = condition(self.kind, jac)
        return np.append(self.fam.delta(xk, x), g), jac, xk

    def derivative(self, v: np.ndarray, jac: np.ndarray, g0: float, xk0: np.ndarray):
        """dH/dv: dF/dx exact (J - I); dF/dp and dg central differences (one-sided where one
        side is undefined); None when neither side is."""
        n, h = self.n, self.h
        D = np.empty((n + 1, n + 2))
        for j in range(n + 2):
            e = np.zeros(n + 2)
            e[j] = h
            plus, minus = self.eval(v + e), self.eval(v - e)
            if plus is not None and minus is not None:
                dg, dx = (plus[0][n] - minus[0][n]) / (2 * h), self.fam.delta(plus[2], minus[2])
                dx = dx / (2 * h)
            elif plus is not None or minus is not None:
                side, sgn = (plus, 1.0) if plus is not None else (minus, -1.0)
                dg = sgn * (side[0][n] - g0) / h
                dx = sgn * self.fam.delta(side[2], xk0) / h
            else:
                return None
            if j < n:
                col = jac[:, j].copy()
                col[j] -= 1.0
                D[:n, j] = col * self.scale[j]
            else:
                D[:n, j] = dx
            D[n, j] = dg
        return D

    def point(self, v: np.ndarray, with_d: bool = True) -> _Pt | None:
        ev = self.eval(v)
        if ev is None:
            return None
        H, jac, xk = ev
        pt = _Pt(v.copy(), H, jac)
        if with_d:
            pt.D = self.derivative(v, jac, H[self.n], xk)
            if pt.D is None:
                return None
        return pt


def _tangent(D: np.ndarray, prev: np.ndarray) -> np.ndarray | None:
    """The unit null vector of D oriented along ``prev`` (bordered solve)."""
    M = np.vstack([D, prev])
    rhs = np.zeros(D.shape[1])
    rhs[-1] = 1.0
    try:
        t = np.linalg.solve(M, rhs)
    except np.linalg.LinAlgError:
        return None
    nt = float(np.linalg.norm(t))
    if not (nt > 0 and math.isfinite(nt)):
        return None
    t /= nt
    return t if t @ prev >= 0 else -t


def _correct(aug: _Aug, v: np.ndarray, D: np.ndarray, t: np.ndarray, v0: np.ndarray, s: float,
             tol: float) -> tuple[_Pt | None, int]:
    """Chord Newton on ``H = 0, t . (v - v0) = s`` from ``v`` with the matrix ``[D; t]``;
    (the point with its derivative, iterations) or (None, iterations)."""
    M = np.vstack([D, t])
    try:
        lu = np.linalg.inv(M)
    except np.linalg.LinAlgError:
        return None, 0
    v = v.copy()
    for it in range(1, MAX_CORRECT + 1):
        ev = aug.eval(v)
        if ev is None:
            return None, it
        r = np.append(ev[0], t @ (v - v0) - s)
        dv = -lu @ r
        v = v + dv
        if not np.all(np.isfinite(v)):
            return None, it
        if float(np.max(np.abs(dv))) <= tol:
            pt = aug.point(v)
            if pt is None or float(np.max(np.abs(pt.H))) > 100 * tol * max(1.0, _hscale(pt)):
                return None, it
            return pt, it
    return None, MAX_CORRECT


def _hscale(pt: _Pt) -> float:
    return float(np.max(np.abs(pt.D))) if pt.D is not None else 1.0


def _locate_start(aug: _Aug, v: np.ndarray, free: int, tol: float, max_iter: int = 40):
    """Newton on H = 0 in (x, p[free]) with the other parameter fixed; the point or None."""
    n = aug.n
    cols = list(range(n)) + [n + free]
    for _ in range(max_iter):
        pt = aug.point(v)
        if pt is None:
            return None
        try:
            dv = np.linalg.solve(pt.D[:, cols], -pt.H)
        except np.linalg.LinAlgError:
            return None
        big = float(np.max(np.abs(dv)))
        if big > 0.2:  # damped: a step of at most 0.2 in the scaled variables
            dv *= 0.2 / big
        v = v.copy()
        v[cols] += dv
        if big <= tol:
            return aug.point(v)
    return None


def _bisect(aug: _Aug, a: _Pt, s: float, side0: Callable[[_Pt], bool], tol: float):
    """Bisection in the arclength ``sigma`` in (0, s) from ``a`` along ``a.t`` for where
    ``side0`` (True at ``a``) turns False, to ``tol``: (the corrected point on the False side
    nearest it, None if none could be corrected; the last one on the True side, ``a`` if
    none). A point where the corrector fails counts as the False side."""
    lo, hi, best, last = 0.0, s, None, a
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        pt, _it = _correct(aug, a.v + mid * a.t, a.D, a.t, a.v, mid, aug.tol)
        if pt is not None and side0(pt):
            lo, last = mid, pt
        else:
            hi, best = mid, pt
    return best, last


@dataclass
class _Branch:
    points: list
    special: list
    status: str


def _trace(aug: _Aug, start: _Pt, n_max: int, step: float, tol: float, locate_tol: float,
           lo: np.ndarray, hi: np.ndarray, stop_on_flags: bool, progress) -> _Branch:
    """Follow the curve from ``start`` (its tangent set) for at most ``n_max`` more points."""
    n, kind = aug.n, aug.kind
    pts, special = [start], []
    s, s_min, s_max = step, step * STEP_RANGE[0], step * STEP_RANGE[1]
    status = "max_points"
    while len(pts) <= n_max:
        a = pts[-1]
        pt, it = _correct(aug, a.v + s * a.t, a.D, a.t, a.v, s, tol)
        t = _tangent(pt.D, a.t) if pt is not None else None
        if pt is None or t is None or t @ a.t < TURN_COS:
            s *= STEP_CUT
            if s < s_min:  # the last predictor tried: past a bound, or where the map fails
                trial = a.v + 2 * s * a.t
                tu = trial[n:] * aug.scale[n:]
                status = ("bound" if np.any(tu < lo) or np.any(tu > hi) else
                          "not_converged" if pt is not None or aug.eval(trial) is not None
                          else "gait_lost")
                break
            continue
        pt.t = t
        u = pt.v * aug.scale
        pt.info = aug.fam.info(u[:n], u[n:], aug.k)
        # a parameter bound, a lost gait, changed flags: located on this step's arc
        ends: list[tuple[str, Callable[[_Pt], bool]]] = []
        if np.any(u[n:] < lo) or np.any(u[n:] > hi):
            ends.append(("bound", lambda q: bool(np.all(q.v[n:] * aug.scale[n:] >= lo)
                                                 and np.all(q.v[n:] * aug.scale[n:] <= hi))))
        if pt.info[3]:
            ends.append(("gait_lost", lambda q: not _info(aug, q)[3]))
        elif stop_on_flags and pt.info[4] != a.info[4]:
            ends.append(("flag_changed", lambda q, want=a.info[4]: _info(aug, q)[4] == want))
        _specials(aug, kind, a, pt, s, locate_tol, special, len(pts) - 1)
        if ends:
            status, side0 = ends[0]
            last = _bisect(aug, a, s, side0, locate_tol)[1]
            if last is not a:  # the last point on the start's side
                last.t, last.info = a.t, _info(aug, last)
                pts.append(last)
            break
        pts.append(pt)
        if progress is not None:
            progress(len(pts), n_max + 1)
        if len(pts) > 4 and float(np.max(np.abs(pt.v - pts[0].v))) < 0.5 * s:
            status = "closed"
            break
        if it <= GROW_ITER:
            s = min(STEP_GROW * s, s_max)
        elif it >= SHRINK_ITER:
            s *= STEP_SHRINK
    return _Branch(pts, special, status)


def _info(aug: _Aug, q: _Pt) -> tuple:
    u = q.v * aug.scale
    return aug.fam.info(u[: aug.n], u[aug.n:], aug.k)


def _specials(aug, kind, a: _Pt, b: _Pt, s: float, tol: float, out: list, index: int) -> None:
    """Locate the codimension-2 zeros between consecutive points a and b (one each)."""
    ta, tb = codim2_tests(kind, a.jac), codim2_tests(kind, b.jac)
    for name, va in ta.items():
        vb = tb[name]
        if not (va * vb < 0):
            continue
        q = _bisect(aug, a, s, lambda q, name=name, va=va:
                    codim2_tests(kind, q.jac)[name] * va > 0, tol)[0]
        if q is None:
            continue
        mult = multipliers(q.jac)
        label = name_special(kind, name, mult)
        if label is None:
            continue
        u = q.v * aug.scale
        # at 1:1 and 1:2 the pair is on the edge of real: its angle 0 or pi, not NaN
        angle = math.acos(min(1.0, max(-1.0, ns_kappa(q.jac)))) if kind == "ns" else math.nan
        out.append(SpecialPoint(label, u[aug.n:].copy(), u[: aug.n].copy(), mult, angle, index))


def continue_map(fam, kind: str, period: int, x0, p0, *, free: int = 0, scale=None,
                 bounds=None, max_points: int = 200, step: float = 0.02, tol: float = 1e-10,
                 locate_tol: float = 1e-9, h: float = 1e-5, direction: Any = 1,
                 stop_on_flags: bool = True, progress=None) -> Curve:
    """A codimension-1 curve of a fixed point of ``f^period`` of a two-parameter family.

    Parameters
    ----------
    fam : SmoothMap or an object with the same methods
        The map family (``power``, ``delta``, ``info``, ``names``, ``units``).
    kind : {"pd", "fold", "ns"}
        Period doubling (a multiplier -1), fold (+1), Neimark-Sacker (a pair on the unit circle).
    period : int
        k of ``f^k``.
    x0, p0 : array_like
        A start: a point near a fixed point (n) and the two parameters (units of each).
    free : {0, 1}
        The parameter along which the bifurcation is first located from ``(x0, p0)``.
    scale : array_like, optional
        The scales of (x, p) (n + 2; default all 1): steps, tolerances and the arclength are
        measured in ``u / scale``.
    bounds : ((lo0, hi0), (lo1, hi1)), optional
        Parameter bounds (units of each); the curve ends at one with status "bound".
    max_points : int
        Points at most (``direction="both"``: in all).
    step : float
        The first arclength step (scaled; adapted between ``step / 1e4`` and ``4 step``).
    tol : float
        The corrector's tolerance on the scaled Newton step.
    locate_tol : float
        The bisection tolerance (scaled arclength) of codimension-2 points and of the ends.
    h : float
        The central-difference step (scaled) of dF/dp and of the condition's gradient.
    direction : {1, -1, "both"}
        1: the second parameter increases from the start (where the curve is tangent to its
        axis, the first); -1 the other way; "both": both ways, joined.
    stop_on_flags : bool
        End the curve where the gait's flags change (status "flag_changed").
    progress : callable, optional
        ``progress(i, max_points)`` after each point (i: the points so far, both ways).

    Returns
    -------
    Curve
        Status "no_start" (no points) when the bifurcation is not found from the start.
    """
    if kind not in CURVE_KINDS:
        raise ValueError(f"kind = {kind!r} is not allowed; choose one of {', '.join(CURVE_KINDS)}")
    if direction not in (1, -1, "both"):
        raise ValueError(f"direction = {direction!r} is not allowed; choose 1, -1 or 'both'")
    x0, p0 = np.asarray(x0, dtype=float).ravel(), np.asarray(p0, dtype=float).ravel()
    n = x0.size
    scale = np.ones(n + 2) if scale is None else np.asarray(scale, dtype=float)
    lo = np.array([-math.inf, -math.inf]) if bounds is None else np.array([b[0] for b in bounds])
    hi = np.array([math.inf, math.inf]) if bounds is None else np.array([b[1] for b in bounds])
    aug = _Aug(fam, kind, int(period), n, scale, h)
    aug.tol = tol
    start = _locate_start(aug, np.concatenate([x0, p0]) / scale, free, tol)
    if start is None:
        return Curve.empty(kind, period, fam.names, fam.units, n, "no_start",
                           tuple(getattr(fam, "state", ())))
    null = np.linalg.svd(start.D)[2][-1]
    lead = n + 1 if abs(null[n + 1]) > 1e-8 else n
    start.t = null if null[lead] > 0 else -null
    u = start.v * scale
    start.info = fam.info(u[:n], u[n:], int(period))
    ways = [1, -1] if direction == "both" else [direction]
    per = max_points - 1 if len(ways) == 1 else (max_points - 1) // 2
    branches = []
    for w in ways:
        first = _Pt(start.v, start.H, start.jac, start.D, w * start.t, start.info)
        done = sum(len(b.points) for b in branches)  # the points so far, both ways counted
        tick = None if progress is None else (
            lambda i, _n, done=done: progress(min(done + i, max_points), max_points))
        branches.append(_trace(aug, first, per, step, tol, locate_tol, lo, hi, stop_on_flags,
                               tick))
    if len(branches) == 1:
        pts, special, first_status = branches[0].points, branches[0].special, "start"
    else:
        fwd, back = branches
        m = len(back.points)
        pts = back.points[:0:-1] + fwd.points
        special = [sp.moved(m - 2 - sp.index) for sp in back.special] + \
            [sp.moved(sp.index + m - 1) for sp in fwd.special]
        special.sort(key=lambda sp: sp.index)
        first_status = back.status
    return _curve(aug, pts, special, branches[0].status, first_status)


def _curve(aug: _Aug, pts: list, special: list, status: str, first_status: str) -> Curve:
    n, k = aug.n, aug.k
    u = np.array([p.v * aug.scale for p in pts])
    mult = np.array([multipliers(p.jac) for p in pts])
    return Curve(kind=aug.kind, period=k, params=tuple(aug.fam.names),
                 units=tuple(aug.fam.units), values=u[:, n:], z=u[:, :n], multipliers=mult,
                 ns_angle=np.array([ns_angle(aug.kind, p.jac) for p in pts]),
                 climb=np.array([p.info[0] for p in pts], dtype=float),
                 point_flags=tuple(tuple(p.info[1]) for p in pts),
                 admissible=np.array([bool(p.info[2]) for p in pts]),
                 residual=np.array([float(np.max(np.abs(p.H))) for p in pts]),
                 status=status, status_first=first_status, special=tuple(special),
                 state=tuple(getattr(aug.fam, "state", ())))


__all__ = ["END_STATUSES", "SmoothMap", "continue_map"]
