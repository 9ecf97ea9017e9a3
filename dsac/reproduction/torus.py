"""The torus test of the Neimark-Sacker scan: does an orbit started next to a point that has
just lost stability through a complex pair settle on an invariant curve (quasi-periodic), on
a periodic orbit, or neither?

:func:`torus_test` starts an orbit :data:`TORUS_OFFSET` from the unstable period-k point and
runs :func:`torus_leaps` leaps, then reads the second half:

* it fails: **escapes** (the gait fails after n leaps);
* it repeats with a period p <= :data:`TORUS_MAX_PERIOD` (to 1e-6, the classification's
  :func:`dsac.analysis.detect_period`): **periodic** (period p), or **returns** when that is
  the point itself;
* its largest distance from the point still grows (last tenth >= 1.5 x the middle tenth):
  **escapes (distance still growing)**;
* otherwise it is **quasi-periodic** only when it fills a closed curve around each point of
  the orbit: seen from the orbit point it is nearest, the angles of its points leave no gap
  wider than :data:`TORUS_GAP_DEG` (a period-q orbit leaves gaps of 360/q deg, so a gap below
  360 / (2 x max_period) rules out every period up to max_period even before the orbit has
  converged to it). Its rotation number (mean angle advanced per period, in turns) is
  reported. An orbit that neither repeats nor fills is **not decided**.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..analysis import detect_period, diff, fixed_point, map_jacobian

#: the orbit starts this far (theta, rad) from the unstable point
TORUS_OFFSET = 1e-3
#: e-foldings of the unstable point's growth |lambda|^n the test runs: ln(0.3 / 1e-3) = 5.7 to
#: grow to the size of the curves found (0.1-0.3), the rest to settle on the attractor (an
#: invariant curve born at the bifurcation attracts at ~ 2 ln|lambda| per leap)
TORUS_EFOLDS = 20.0
#: the fewest and the most leaps of one test (300000 leaps ~ 7 s)
TORUS_LEAPS_MIN = 20000
TORUS_LEAPS_MAX = 300000
#: periods up to this count as "periodic" (the classification's max_period)
TORUS_MAX_PERIOD = 64
#: the largest angular gap (deg) of a filled curve: 360 / (2 x TORUS_MAX_PERIOD)
TORUS_GAP_DEG = 360.0 / (2 * TORUS_MAX_PERIOD)
#: a rotation number within LOCK_NEAR / q of p/q makes period q a candidate for locking
LOCK_NEAR = 0.01
#: the points of the kept half read for the filling and the rotation number (the last ones)
TORUS_KEEP = 20000


def torus_leaps(modulus: float) -> int:
    """Leaps of a test next to a point whose largest multiplier modulus is ``modulus``:
    :data:`TORUS_EFOLDS` / ln(modulus), within [TORUS_LEAPS_MIN, TORUS_LEAPS_MAX]."""
    if not modulus > 1.0:
        return TORUS_LEAPS_MIN
    n = math.ceil(TORUS_EFOLDS / math.log(modulus))
    return int(min(TORUS_LEAPS_MAX, max(TORUS_LEAPS_MIN, n)))


def _angles(pts: np.ndarray, orb: np.ndarray, adj: list | None = None
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(index of the nearest orbit point, distance to it, angle about it) of each point; the
    angle is that of the complex coordinate conj(p) . (z - z_j) of the point's eigenplane
    (``adj[j]``: the adjoint eigenvector p of P^k at orbit point j, where the linear map is a
    rotation by arg lambda), else of (theta, theta') - z_j."""
    rel = np.stack([diff(pts, o) for o in orb])  # (k, n, dim)
    dist = np.hypot(rel[..., 0], rel[..., 1])
    j = np.argmin(dist, axis=0)
    idx = np.arange(len(pts))
    sel = rel[j, idx]
    if adj is None:
        return j, dist[j, idx], np.arctan2(sel[:, 1], sel[:, 0])
    w = np.einsum("nd,nd->n", np.conj(np.stack(adj))[j], sel)
    return j, dist[j, idx], np.angle(w)


def _adjoints(m, orb: np.ndarray, k: int) -> list | None:
    """The adjoint eigenvector of the complex pair of P^k at each orbit point (None when a
    point has no complex pair or its Jacobian fails)."""
    out = []
    for o in orb:
        r = map_jacobian(m, o, k, "exact")
        jac = r.jacobian
        if not r.ok or not np.all(np.isfinite(jac)):
            return None
        w, v = np.linalg.eig(jac)
        i = int(np.argmax(w.imag))
        if not w[i].imag > 1e-9:
            return None
        wt, vt = np.linalg.eig(jac.T)
        p = vt[:, int(np.argmin(np.abs(wt - np.conj(w[i]))))]
        out.append(p / np.conj(np.vdot(p, v[:, i])))
    return out


def _filling(j: np.ndarray, ang: np.ndarray, k: int) -> tuple[float, float]:
    """(largest angular gap in deg over the orbit's points, rotation number in turns per
    period k: the mean angle in [0, 2 pi) advanced from a point to the one k leaps later)."""
    gap = 0.0
    for i in range(k):
        a = np.sort(ang[j == i])
        if a.size < 2:
            return 360.0, math.nan
        gaps = np.diff(np.concatenate([a, a[:1] + 2 * math.pi]))
        gap = max(gap, math.degrees(float(np.max(gaps))))
    step = (ang[k:] - ang[:-k]) % (2 * math.pi)  # the eigenplane turns by +arg lambda
    return gap, float(np.mean(step) / (2 * math.pi)) if step.size else math.nan


def _locked(m, z, rot: float, k: int, max_period: int):
    """A stable periodic orbit of period q k <= max_period that Newton reaches from ``z`` for
    the q of the fractions p/q next to the rotation number (|rot q - p| < LOCK_NEAR, the
    smallest q first): an orbit still converging to a locked cycle (slowly: its multiplier is
    near 1) before it repeats to 1e-6. None if none."""
    if not math.isfinite(rot):
        return None
    qs = [q for q in range(1, max_period // k + 1)
          if abs(rot * q - round(rot * q)) < LOCK_NEAR][:3]
    for q in qs:
        f = fixed_point(m, z, q * k)
        if f.ok and f.stable and f.period > k:
            return f
    return None


def torus_test(make: Callable[[float], Any], value: float, z, period: int,
               n: int | None = None, max_period: int = TORUS_MAX_PERIOD) -> dict[str, Any]:
    """The test (module docstring) next to the unstable period-``period`` point near ``z`` of
    ``make(value)``; ``n`` leaps (default :func:`torus_leaps` of its largest modulus).

    Returns ``torus`` (the verdict), ``value``, ``leaps``, ``leaps_ok``, ``d_first``,
    ``d_middle``, ``d_last`` (largest distance from the orbit in the first, middle and last
    tenth), ``period`` (the one found, 0 if none), ``rotation`` and ``gap_deg`` (of a curve),
    ``moduli`` (of the point)."""
    m = make(value)
    fp = fixed_point(m, z, period)
    if not fp.ok or fp.period != period:
        return {"torus": "no point", "value": float(value)}
    n = int(n if n is not None else torus_leaps(fp.max_modulus))
    z0 = np.asarray(fp.z, dtype=float) + TORUS_OFFSET * np.eye(fp.z.size)[0]
    it = m.iterate(float(z0[0]), float(z0[1]), float(z0[2]) if z0.size > 2 else 0.0, n)
    n_ok = int(it["n_ok"])
    cols = [it["theta"][:n_ok], it["theta_dot"][:n_ok]]
    if m.state_dim == 3:
        cols.append(it["tau"][:n_ok])
    pts = np.column_stack(cols)
    orb = np.asarray(fp.orbit, dtype=float)
    out: dict[str, Any] = {"value": float(value), "leaps": n, "leaps_ok": n_ok, "period": 0,
                           "rotation": math.nan, "gap_deg": math.nan,
                           "moduli": [float(x) for x in fp.moduli]}
    if n_ok < n:
        out.update(torus=f"escapes (the gait fails after {n_ok} leaps)", d_first=math.nan,
                   d_middle=math.nan, d_last=math.nan)
        return out
    _j, d, _a = _angles(pts, orb)
    tenth = max(1, n // 10)
    out.update(d_first=float(np.max(d[:tenth])), d_middle=float(np.max(d[n // 2 - tenth:n // 2])),
               d_last=float(np.max(d[n - tenth:])))
    kept = pts[max(n // 2, n - TORUS_KEEP):]
    p = detect_period(kept, tol=1e-6, max_period=max_period)
    if p:
        out["period"] = p
        near = out["d_last"] <= 10 * TORUS_OFFSET
        out["torus"] = ("returns (to the point)" if near and p == fp.period
                        else f"periodic (period {p}): not a torus")
        return out
    if not out["d_last"] < 1.5 * out["d_middle"]:
        out["torus"] = "escapes (distance still growing)"
        return out
    j, _dk, ang = _angles(kept, orb, _adjoints(m, orb, fp.period))
    gap, rot = _filling(j, ang, fp.period)
    out.update(gap_deg=gap, rotation=rot)
    locked = _locked(m, kept[-1], rot, fp.period, max_period)
    if locked is not None:
        out["period"] = locked.period
        out["torus"] = (f"periodic (locked: a stable period {locked.period} next to the orbit, "
                        f"|lambda| {locked.max_modulus:.5f}): not a torus")
        return out
    if gap < TORUS_GAP_DEG:
        out["torus"] = f"quasi-periodic (fills a curve: gap {gap:.2g} deg, rotation {rot:.4f})"
    else:
        out["torus"] = f"not decided (no period <= {max_period}, curve not filled: gap {gap:.3g} deg)"
    return out


__all__ = ["TORUS_OFFSET", "TORUS_EFOLDS", "TORUS_LEAPS_MIN", "TORUS_LEAPS_MAX",
           "TORUS_MAX_PERIOD", "TORUS_GAP_DEG", "torus_leaps", "torus_test"]
