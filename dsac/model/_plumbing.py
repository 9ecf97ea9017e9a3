"""The analysis layer's entries to the Newton, Jacobian and Lyapunov kernels: not a user's.

A user calls :class:`dsac.Model` (``newton``, ``lyapunov``, ...) or :mod:`dsac.analysis`; the
analysis calls these, each one numba call over a :class:`~dsac.Model`:

* :func:`newton_first` -- :meth:`dsac.Model.newton` from many starts in turn, up to the first
  that reaches an orbit of the period wanted (:func:`dsac.analysis.first_orbit`);
* :func:`map_jacobian` -- ``P^k(z)`` and its Jacobian (:func:`dsac.analysis.map_jacobian`);
* :func:`lyapunov_along` -- the largest Lyapunov exponent along given map points
  (:func:`dsac.analysis.lyapunov_along`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import kernels as K
from ..params import MAX_PERIOD, STATUSES, Count, ParameterError, check_state, setting
from .newton import NEWTON, MapJacobian, NewtonOptions, jacobian_code, newton_result


def _rows(model, values: Any, name: str, empty: bool) -> np.ndarray:
    """``values`` as rows of the map's dimension (n x state_dim, contiguous; none only if
    ``empty``), else a ParameterError naming ``name``."""
    flat = np.asarray(values, dtype=float)
    d = model.state_dim
    if (flat.size == 0 and not empty) or flat.size % d:
        raise ParameterError(f"{name} has {flat.size} numbers; allowed: rows of {d} (the map "
                             f"of release {model.reading.release!r})")
    return np.ascontiguousarray(flat.reshape(-1, d))


def newton_first(model, starts: Any, first: int = 0, period: int = 1, want_period: int = 0,
                 options: NewtonOptions = NEWTON, avoid: Any = None, avoid_tol: float = 0.0):
    """:meth:`dsac.Model.newton` (``options``; ``avoid`` and ``avoid_tol`` as there) from each
    row of ``starts`` (n x state_dim) in turn from row ``first``, up to the first that ends "ok"
    with minimal period ``want_period`` (any period if ``want_period <= 0``), in one numba call:
    (its row, its :class:`~dsac.model.NewtonResult`), or (-1, the last row's result)."""
    period = setting("newton", "period", period)
    avoid_tol = setting("newton", "avoid_tol", avoid_tol)
    g = _rows(model, starts, "starts", empty=False)
    for j, row in enumerate(g):
        check_state(row, model.state_dim, f"starts[{j}]")
    first = Count("first", "first row tried", 0, g.shape[0] - 1).check(first)
    want = Count("want_period", "period wanted (0: any)", 0, MAX_PERIOD).check(want_period)
    av = g[0] if avoid is None else check_state(avoid, model.state_dim, "avoid", nonfinite=False)
    o = options
    i, out = K.newton_first_kernel(  # type: ignore[attr-defined]
        g, first, period, model._q, o.code, o.step, o.tol, o.max_iter, o.same_point, av,
        avoid_tol, want)
    return int(i), newton_result(out)


def map_jacobian(model, z: Any, period: int = 1, jacobian: str = NEWTON.jacobian,
                 step: float = NEWTON.step) -> MapJacobian:
    """``P^period(z)`` and its Jacobian, a :class:`~dsac.model.newton.MapJacobian`, in one
    numba call; NaNs when a leap fails (the status names the first that did), NaN columns
    where finite differences cannot be formed."""
    period = setting("newton", "period", period)
    z = check_state(z, model.state_dim)
    pz, jac, st = K.map_jacobian_kernel(z, period, model._q,  # type: ignore[attr-defined]
                                        jacobian_code(jacobian), setting("newton", "step", step))
    return MapJacobian(pz, jac, STATUSES[st])


def lyapunov_along(model, points: Any, jacobian: str = "exact", step: float = 1e-7) -> float:
    """Largest Lyapunov exponent along consecutive map points (``points[i + 1] =
    P(points[i])``, n x state_dim) in one numba call; NaN if a Jacobian cannot be formed."""
    pts = _rows(model, points, "points", empty=True)
    return float(K.lyapunov_along_kernel(  # type: ignore[attr-defined]
        pts, model._q, jacobian_code(jacobian), setting("newton", "step", step)))


__all__ = ["newton_first", "map_jacobian", "lyapunov_along"]
