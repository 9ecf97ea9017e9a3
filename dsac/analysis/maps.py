"""The Poincaré map as arrays: padding a state to the map's dimension, differences with the
phase wrapped, and ``k`` leaps in one numba call through :class:`dsac.Model`.

The map (docs/MODEL.md §6) is 2-D ``(theta, theta')`` for release "paper" and 3-D
``(theta, theta', tau)`` for release "contact"; tau is taken mod 2 pi everywhere in the analysis.
Everything above this module reaches the kernels only through :meth:`Model.map` and
:meth:`Model.iterate` (here) and :meth:`Model.leap` (the classification's flags).
"""

from __future__ import annotations

import math

import numpy as np

from ..params import STATUS, STATUSES
from ..results import Iteration

TWO_PI = 2.0 * math.pi


def pad(model, z) -> np.ndarray:
    """``z`` as a state of ``model``'s map: a 2-element guess gets tau = 0 on the 3-D map;
    extra components are dropped on the 2-D map."""
    z = np.asarray(z, dtype=float).ravel()
    dim = model.state_dim
    if z.size == dim:  # the usual case, first: a search pads every guess
        return z
    if dim == 3 and z.size == 2:
        return np.array([z[0], z[1], 0.0])
    return z[:dim]


def diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a - b with the phase component (3-D map) wrapped into [-pi, pi)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if d.shape[-1] == 3:
        d[..., 2] = (d[..., 2] + math.pi) % TWO_PI - math.pi
    return d


def norm(v: np.ndarray) -> float:
    """Max norm (0 for an empty vector)."""
    return float(np.max(np.abs(v))) if v.size else 0.0


def canon(z: np.ndarray) -> np.ndarray:
    """A copy of ``z`` with the phase (3-D map) in [0, 2 pi)."""
    z = np.array(z, dtype=float)
    if z.shape[-1] == 3:
        z[..., 2] = z[..., 2] % TWO_PI
    return z


def status_name(code: int) -> str:
    """The leap status named by a kernel status code."""
    return STATUSES[code] if 0 <= code < len(STATUSES) else str(code)


def leaps(model, z, n: int) -> Iteration:
    """:meth:`Model.iterate` for ``n`` leaps from the map state ``z`` (padded, see :func:`pad`)."""
    z = pad(model, z)
    tau = float(z[2]) if z.size > 2 else 0.0
    return model.iterate(float(z[0]), float(z[1]), tau, int(n))


def states(model, it: Iteration, lo: int, hi: int) -> np.ndarray:
    """Map states ``lo:hi`` of a :func:`leaps` result, one row per leap (a copy)."""
    cols = (it.theta, it.theta_dot, it.tau)[: model.state_dim]
    return np.column_stack([c[lo:hi] for c in cols])


def iterate_map(model, z, k: int = 1) -> tuple[np.ndarray, np.ndarray, int, int]:
    """``k`` leaps from ``z`` in one numba call.

    Returns ``(states, climbs, status, n_ok)``: ``states`` (k x dim, NaN after a failed leap),
    the climb of each leap, the status code of the first non-ok leap (0 if all ok) and the
    number of ok leaps.
    """
    it = leaps(model, z, k)
    st = 0 if it.n_ok == k else int(it.status_codes[it.n_ok])
    return states(model, it, 0, k), it.climb.copy(), st, it.n_ok


def power_map(model, z, k: int = 1) -> tuple[np.ndarray, float, int]:
    """``P^k(z)``: returns ``(P^k(z), total climb, status code)``; NaNs on a failed leap."""
    if k == 1:
        r = model.map(z)
        return r.z, r.climb, STATUS[r.status]
    sts, climbs, st, n_ok = iterate_map(model, z, k)
    if n_ok < k:
        return np.full(model.state_dim, math.nan), math.nan, st
    return sts[-1], float(np.sum(climbs)), 0


__all__ = ["TWO_PI", "pad", "diff", "norm", "canon", "status_name", "leaps", "states",
           "iterate_map", "power_map"]
