"""The basin of attraction of a stable period-1 gait in the (theta, theta') section of the
map (release "paper", tau = 0): where each initial state goes under forward iteration."""

from __future__ import annotations

import json
from collections.abc import Sequence

import numpy as np

from ..params import setting
from .fixed_points import FixedPoint
from .orbits import detect_period

#: the codes are stored in data files (basin.nc): never reorder, only append
BASIN_OUTCOMES = ("gait", "other_attractor", "not_settled", "no_wall", "blocked", "fall",
                  "nonfinite", "flagged", "step_limit")
BASIN_MEANING = {
    "gait": "converges to the Table I gait",
    "other_attractor": "every leap ok, settles on another periodic orbit",
    "not_settled": "every leap ok for n_max leaps, neither at the gait nor periodic",
    "no_wall": "a leap ends: the tip does not reach the other wall",
    "blocked": "a leap ends: at release the tip would move into the wall it leaves",
    "fall": "a leap ends: stance longer than its limit",
    "nonfinite": "a leap ends: non-finite state",
    "flagged": "a leap ends: a strict-mode flag",
    "step_limit": "a leap ends: the stance used up its step budget (numerical, not physical)",
}


def _contraction_basis(fp: FixedPoint) -> np.ndarray:
    """Inverse of the real eigenbasis at a stable fixed point: in these coordinates the
    linearised map is a rotation-and-scaling (complex pair) or diagonal (real pair), so the
    Euclidean norm there shrinks every leap near the fixed point. (The whole basis, not the
    least stable direction alone: :func:`.jacobians.least_stable_direction` does not serve.)"""
    w, v = np.linalg.eig(fp.jacobian)
    if abs(w[0].imag) > 1e-12:
        basis = np.column_stack([v[:, 0].real, v[:, 0].imag])
    else:
        basis = np.real(v)
    return np.linalg.inv(basis)


def basin(model, fp: FixedPoint, theta: Sequence[float], theta_dot: Sequence[float],
          n_max: int = 200, chunk: int = 10, radius: float = 0.05):
    """Basin of attraction of the stable period-1 point ``fp`` in the (theta, theta') section
    (release "paper", tau = 0): each grid state is iterated with :meth:`dsac.Model.iterate` in
    chunks of ``chunk`` leaps, up to ``n_max``, and ends as one of :data:`BASIN_OUTCOMES`.

    Convergence: the state is within ``radius`` of ``fp`` in its real eigenbasis (where the
    linearised map contracts every leap). Returns an ``xarray.Dataset`` with ``outcome``
    (codes, ``flag_meanings``), ``n_leaps`` (leaps to converge or to the failing leap) and
    ``period`` (of an other attractor, else 0), dims (theta_dot, theta); attributes the gait
    and the leaps done (no wall-clock time: the same inputs give the same bytes; the caller
    times it, the workflow in its log and benchmark file).
    """
    import xarray as xr

    n_max, chunk, radius = (setting("basin", name, v) for name, v in
                            (("n_max", n_max), ("chunk", chunk), ("radius", radius)))
    if model.state_dim != 2:
        raise ValueError("basin: the (theta, theta') section needs release 'paper'")
    if not fp.stable:
        raise ValueError("basin: the fixed point is not stable")
    th = np.asarray(theta, dtype=float)
    td = np.asarray(theta_dot, dtype=float)
    vi = _contraction_basis(fp)
    zs = fp.z[:2]
    out = np.zeros((td.size, th.size), dtype=np.int8)
    nl = np.zeros((td.size, th.size), dtype=np.int32)
    per = np.zeros((td.size, th.size), dtype=np.int16)
    code = {n: i for i, n in enumerate(BASIN_OUTCOMES)}
    total = 0
    for i, b in enumerate(td):
        for j, a in enumerate(th):
            z0, z1, k = float(a), float(b), 0
            res = None
            if float(np.linalg.norm(vi @ (np.array([z0, z1]) - zs))) < radius:
                res = "gait"
            while res is None and k < n_max:
                n = min(chunk, n_max - k)
                it = model.iterate(z0, z1, 0.0, n)
                n_ok = it.n_ok
                total += n_ok + (n_ok < n)
                k += n_ok
                if n_ok < n:
                    res = it.status if it.status in code else "nonfinite"
                    k += 1
                    break
                z0, z1 = float(it.theta[-1]), float(it.theta_dot[-1])
                if float(np.linalg.norm(vi @ (np.array([z0, z1]) - zs))) < radius:
                    res = "gait"
            if res is None:
                it = model.iterate(z0, z1, 0.0, 64)
                total += 64
                pts = np.column_stack([it.theta, it.theta_dot])
                p = detect_period(pts, tol=1e-6, max_period=16) if it.n_ok == 64 else 0
                res = "other_attractor" if p else "not_settled"
                per[i, j] = p
            out[i, j] = code[res]
            nl[i, j] = k
    ds = xr.Dataset(
        {
            "outcome": (("theta_dot", "theta"), out, {
                "long_name": "fate of the release state under forward iteration", "units": "1",
                "flag_values": np.arange(len(BASIN_OUTCOMES), dtype=np.int8),
                "flag_meanings": " ".join(BASIN_OUTCOMES)}),
            "n_leaps": (("theta_dot", "theta"), nl, {
                "long_name": "leaps to converge or to the failing leap", "units": "1"}),
            "period": (("theta_dot", "theta"), per, {
                "long_name": "period of another attractor (0: none)", "units": "1"}),
        },
        coords={"theta": ("theta", th, {"long_name": "leg angle at release", "units": "rad"}),
                "theta_dot": ("theta_dot", td, {"long_name": "d theta / d tau at release",
                                                "units": "rad"})},
        attrs={"title": "basin of attraction of the stable period-1 gait (tau = 0 section)",
               "gait_theta": float(zs[0]), "gait_theta_dot": float(zs[1]),
               "gait_max_modulus": float(fp.max_modulus), "n_max": int(n_max),
               "radius": float(radius), "leaps": int(total),
               "model": json.dumps(model.describe())},
    )
    return ds


__all__ = ["BASIN_OUTCOMES", "BASIN_MEANING", "basin"]
