"""Bifurcation curves of DSAC's gaits in two parameters: :func:`continue_curve`, the generic
continuation of :mod:`.curves` on :class:`dsac.Model`'s Poincaré map (docs/CURVES.md).

The map and its exact Jacobian come from one call, :func:`map_and_jacobian`; the derivatives in
the parameters and of the Jacobian are central differences of them (:mod:`.curves`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..params import (
    INADMISSIBLE_FLAGS,
    MODEL_PARAMS,
    PHYSICAL_PARAMS,
    Count,
    ParameterError,
    Spec,
    setting,
)
from .curve_results import Curve
from .curve_tests import CURVE_KINDS
from .curves import continue_map
from .fixed_points import find_fixed_points, fixed_point, preferred_p1
from .forces import admissibility
from .jacobians import map_jacobian
from .maps import diff, pad

#: the central-difference step in the scaled variables (the state in its own units, each
#: parameter over its start value): the truncation error ~h^2 = 1e-8 of the derivative's size
#: and the stance integrator's noise (rtol 1e-10) over h at most 1e-6; on the PD curve of Table
#: I, halving h changes dH/dv by 4e-9 of its size, doubling it by 1.6e-8
#: (tests/analysis/test_curves_dsac.py holds both below 1e-6)
DSAC_H = 1e-4
#: the parameters a curve may run in: the model table's and omega (rad/s; gamma follows)
CURVE_PARAMS: dict[str, Spec] = {**MODEL_PARAMS, "omega": PHYSICAL_PARAMS["omega"]}
_MAX_POINTS = Count("max_points", "points of the curve at most", 2, 100_000)
_STEP = Spec("step", "first arclength step (scaled)", "1", 0.02, 0.0, 1.0)
_TOL = Spec("tol", "corrector tolerance (scaled)", "1", 1e-9, 0.0, 1e-3)
_LOCATE_TOL = Spec("locate_tol", "bisection tolerance (scaled)", "1", 1e-8, 0.0, 1e-2)


def check_numbers(step: Any, tol: Any, locate_tol: Any) -> tuple[float, float, float]:
    """``step`` in (0, 1], ``tol`` in (0, 1e-3], ``locate_tol`` in (0, 1e-2] (scaled units),
    checked: a one-line ParameterError naming the first bad one."""
    return _STEP.check(step), _TOL.check(tol), _LOCATE_TOL.check(locate_tol)


def map_and_jacobian(model, z: np.ndarray, period: int) -> tuple[np.ndarray, np.ndarray, str]:
    """``(P^period(z), its exact Jacobian, leap status)``: the one call of the map (the Model's
    map-and-Jacobian, one numba call: :func:`dsac.analysis.map_jacobian`)."""
    r = map_jacobian(model, z, period, "exact")
    return r.z, r.jacobian, r.status


class DsacFamily:
    """DSAC's Poincaré map of ``model`` as a two-parameter family in ``params`` (for
    :func:`dsac.analysis.curves.continue_map`)."""

    def __init__(self, model, params: tuple[str, str]):
        self.model, self.names = model, tuple(params)
        self.units = tuple(CURVE_PARAMS[n].unit for n in params)
        self.state = ("theta", "theta_dot", "tau")[: model.state_dim]
        self._last: tuple[tuple[float, float], Any] | None = None

    def at(self, p) -> Any:
        """The model at the parameters ``p`` (the last one kept: a derivative's x columns
        share it); None outside the parameter table."""
        key = (float(p[0]), float(p[1]))
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        try:
            m = self.model.replace(**dict(zip(self.names, key, strict=True)))
        except ParameterError:
            m = None
        self._last = (key, m)
        return m

    def power(self, x, p, k: int):
        m = self.at(p)
        if m is None:
            return x, np.full((x.size, x.size), math.nan), False
        try:
            pz, jac, st = map_and_jacobian(m, x, k)
        except ParameterError:  # a state outside the domain
            return x, np.full((x.size, x.size), math.nan), False
        ok = st == "ok" and bool(np.all(np.isfinite(pz)) and np.all(np.isfinite(jac)))
        return x + diff(pz, x), jac, ok  # tau unwrapped next to x

    def delta(self, a, b):
        return diff(a, b)

    def info(self, x, p, k: int) -> tuple:
        """(climb per leap, flags, admissible, lost, the judged flags) of the orbit at a curve
        point: the minimal period other than k or a failed solve is a lost gait."""
        m = self.at(p)
        fp = fixed_point(m, x, k) if m is not None else None
        if fp is None or not fp.ok or fp.period != k:
            return math.nan, (), False, True, ()
        adm = admissibility(m, fp.orbit, fp.flags)
        flags = adm.flags + (("friction",) if "friction" in adm.why else ())
        judged = tuple(f for f in flags if f in INADMISSIBLE_FLAGS or f == "friction")
        return float(fp.climb_per_leap), flags, bool(adm.admissible), False, judged


def _check_params(params) -> tuple[str, str]:
    if isinstance(params, str):
        params = tuple(s.strip() for s in params.split(","))
    names = tuple(params) if isinstance(params, (tuple, list)) else ()
    if len(names) != 2 or len(set(names)) != 2 or set(names) == {"gamma", "omega"} or any(
            n not in CURVE_PARAMS for n in names):
        raise ParameterError(f"params = {params!r} is not allowed; give two different names of "
                             f"{', '.join(CURVE_PARAMS)} (not both gamma and omega)")
    return names  # type: ignore[return-value]


def check_curve_args(model, kind, period, params, start, bounds=None):
    """The arguments of :func:`continue_curve` checked (a one-line ParameterError naming the
    first bad one): (kind, period, params, start values, bounds)."""
    if kind not in CURVE_KINDS:
        raise ParameterError(f"kind = {kind!r} is not allowed; choose one of "
                             f"{', '.join(CURVE_KINDS)}")
    k = setting("newton", "period", period)
    names = _check_params(params)
    if not isinstance(start, Mapping) or set(start) != set(names):
        raise ParameterError(f"start = {start!r} is not allowed; give both {names[0]} and "
                             f"{names[1]}, e.g. {{{names[0]!r}: ..., {names[1]!r}: ...}}")
    p0 = np.array([CURVE_PARAMS[n].check(start[n], "start ") for n in names])
    lims = []
    for j, n in enumerate(names):
        spec = CURVE_PARAMS[n]
        b = (bounds or {}).get(n, (spec.lo, spec.hi))
        try:
            lo, hi = (float(b[0]), float(b[1]))
        except (TypeError, ValueError, IndexError):
            raise ParameterError(f"bounds[{n!r}] = {b!r} is not allowed; give (lo, hi) within "
                                 f"{spec.range_text()}") from None
        if not (spec.lo <= lo < hi <= spec.hi) or not (lo <= p0[j] <= hi):
            raise ParameterError(f"bounds[{n!r}] = ({lo:g}, {hi:g}) is not allowed; give lo < "
                                 f"hi within {spec.range_text()} around the start {p0[j]:g}")
        lims.append((lo, hi))
    model.replace(**dict(zip(names, p0, strict=True)))  # the start is a valid model
    return kind, k, names, p0, tuple(lims)


def start_point(model, period: int, z0=None) -> np.ndarray | None:
    """A fixed point of ``P^period`` to start from: Newton from ``z0`` if given, else the
    preferred period-1 gait (:func:`preferred_p1`) or the first orbit of minimal period
    ``period`` the default guesses reach; None if none."""
    if z0 is not None:
        fp = fixed_point(model, pad(model, z0), period)
        return fp.z if fp.ok else None
    if period == 1:
        fp = preferred_p1(model)
        return None if fp is None else fp.z
    found = [f for f in find_fixed_points(model, period) if f.period == period]
    return found[0].z if found else None


def continue_curve(model, kind: str, period: int, params, start: Mapping[str, float], *,
                   bounds: Mapping[str, tuple[float, float]] | None = None,
                   max_points: int = 200, step: float = 0.02, tol: float = 1e-9,
                   locate_tol: float = 1e-8, direction: Any = 1, z0=None,
                   stop_on_flags: bool = True,
                   progress: Callable[[int, int], None] | None = None) -> Curve:
    """A codimension-1 bifurcation curve of a DSAC gait (a fixed point of ``P^period``) in two
    parameters, by pseudo-arclength continuation (docs/CURVES.md).

    Parameters
    ----------
    model : dsac.Model
        The model; every other parameter keeps its value.
    kind : {"pd", "fold", "ns"}
        Period doubling (a multiplier -1), fold (+1), Neimark-Sacker (a complex pair on the
        unit circle; on the 3-D map of release "contact" the general condition).
    period : int
        k: the gait is a fixed point of ``P^k``.
    params : tuple of 2 str, or "A,omega"
        Two names of :data:`CURVE_PARAMS` (the parameter table's, and omega in rad/s).
    start : dict
        Both parameters' values near the bifurcation (units of each). The gait is found there
        (``z0``: Newton from it) and the bifurcation located from there along the first
        parameter by Newton on the augmented system; where that fails, by the
        one-parameter continuation along it (:func:`scan_start`), then Newton.
    bounds : dict, optional
        ``{name: (lo, hi)}`` (units of each); default the parameter table's range.
    max_points : int
        Points at most (``direction="both"``: in all).
    step : float
        The first arclength step in the scaled variables (the state; each parameter over its
        start value), adapted between ``step / 1e4`` and ``4 step``.
    tol : float
        The corrector's tolerance on its scaled step.
    locate_tol : float
        The bisection tolerance (scaled arclength) of the codimension-2 points and the ends.
    direction : {1, -1, "both"}
        1: the second parameter increases from the start; -1: decreases; "both".
    z0 : array_like, optional
        A state near the gait at the start.
    stop_on_flags : bool
        End where the flags that judge admissibility (tension, friction) change.
    progress : callable, optional
        ``progress(i, max_points)`` after each point (i: the points so far).

    Returns
    -------
    Curve
        Its ``status`` says where it ended; "no_start" (no points) when no gait or no
        bifurcation was found from the start.
    """
    kind, k, names, p0, lims = check_curve_args(model, kind, period, params, start, bounds)
    max_points = _MAX_POINTS.check(max_points)
    step, tol, locate_tol = check_numbers(step, tol, locate_tol)
    fam = DsacFamily(model, names)
    m0 = fam.at(p0)
    z = start_point(m0, k, z0)
    if z is None:
        return Curve.empty(kind, k, names, fam.units, model.state_dim, "no_start", fam.state)
    scale = np.concatenate([np.ones(z.size), np.where(p0 != 0, np.abs(p0), 1.0)])
    kw = dict(free=0, scale=scale, bounds=lims, max_points=max_points, step=step, tol=tol,
              locate_tol=locate_tol, h=DSAC_H, direction=direction,
              stop_on_flags=stop_on_flags, progress=progress)
    c = continue_map(fam, kind, k, z, p0, **kw)
    if c.status != "no_start":
        return c
    for v, zv in scan_start(m0, kind, k, names[0], p0[0], lims[0], z):
        c = continue_map(fam, kind, k, zv, np.array([v, p0[1]]), **kw)
        if c.status != "no_start":
            break
    return c


#: the one-parameter continuation's boundary kinds of each curve kind
_ROW_KIND = {"pd": "period_doubling", "fold": "fold", "ns": "neimark_sacker"}
#: how far :func:`scan_start` looks on each side of the start: this fraction of the start's
#: value (at least of 1), in steps
SCAN_REACH, SCAN_STEPS = 1.0, 40


def scan_start(model, kind: str, period: int, name: str, value: float,
               bound: tuple[float, float], z: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """Where Newton on the augmented system does not reach the bifurcation from the start:
    the one-parameter continuation (:func:`dsac.analysis.bifurcations.continuation`) along
    ``name`` from ``value`` towards each side (:data:`SCAN_REACH` of it, within ``bound``), its
    boundaries of ``kind`` nearest first, each as (value, the fixed point beside it)."""
    from .bifurcations import continuation

    reach = SCAN_REACH * max(1.0, abs(value))
    found = []
    for end in (min(bound[1], value + reach), max(bound[0], value - reach)):
        if end == value:
            continue
        try:
            row = continuation(model, name, value, end, SCAN_STEPS, guess=z, period=period,
                               tol=max(1e-6, 1e-6 * abs(value)))
        except (ParameterError, ValueError):  # an end the table does not allow
            continue
        for b in row.boundaries:
            if b.kind == _ROW_KIND[kind]:
                i = int(np.argmin(np.abs(row.values - b.value)))
                pts = [(j, p) for j, p in enumerate(row.points) if p.ok]
                if pts:
                    _j, near = min(pts, key=lambda jp: abs(jp[0] - i))
                    found.append((float(b.value), near.z))
    return sorted(found, key=lambda f: abs(f[0] - value))


__all__ = ["CURVE_PARAMS", "DSAC_H", "DsacFamily", "map_and_jacobian", "check_curve_args",
           "check_numbers",
           "start_point", "scan_start", "continue_curve"]
