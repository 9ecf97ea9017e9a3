"""Forward orbits of the Poincaré map: bifurcation data, periods, Lyapunov exponents, climb
rates and the classification of a parameter point (MODEL.md §8, the paper's Section V).

Every function here iterates with the numba loop behind :meth:`dsac.Model.iterate` (no Python
per leap) except the Lyapunov estimate, which needs the one-leap Jacobian along the orbit.

Regimes (:data:`REGIMES`, the integer code is the index):

``no_fixed_point``
    no period-1 point found and forward iteration does not settle (the paper's bottom-left
    region of Fig. 3: the tip does not reach the other wall, or every orbit ends).
``stable_p1``
    a stable period-1 gait (the centre of Fig. 3).
``unstable_p1_stable_p2``
    the period-1 point is unstable and the attractor is a stable period-2 orbit (top right).
``stable_pk``
    the attractor is a stable period-k orbit (``period`` tells k; also k = 2 without a period-1
    point).
``quasi_periodic``
    no period up to ``max_period``, largest Lyapunov exponent ~ 0 (|lambda| <= LYAP_ZERO).
``chaotic``
    no period, largest Lyapunov exponent > LYAP_ZERO.
``failed``
    a numerical failure (non-finite state, an exception): never a physical outcome.
``unstable_no_attractor``
    a period-1 point exists but is unstable and the forward orbit from it ends in a failed leap
    (blocked / no_wall / fall) before settling: there is no stable gait. (Added after the
    original six; at Table I this is A > ~1.1 where the period-2 orbit's tip digs into the wall.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import kernels as K
from . import poincare as PC
from .params import STATUSES, Physical, flag_names

REGIMES = ("no_fixed_point", "stable_p1", "unstable_p1_stable_p2", "stable_pk", "quasi_periodic",
           "chaotic", "failed", "unstable_no_attractor")
REGIME_CODE = {name: i for i, name in enumerate(REGIMES)}
REGIME_MEANING = {
    "no_fixed_point": "no period-1 point found and no attractor reached by forward iteration",
    "stable_p1": "stable period-1 gait",
    "unstable_p1_stable_p2": "period-1 point unstable, stable period-2 attractor",
    "stable_pk": "stable period-k attractor (k in `period`)",
    "quasi_periodic": "aperiodic attractor with largest Lyapunov exponent ~ 0",
    "chaotic": "aperiodic attractor with positive largest Lyapunov exponent",
    "failed": "numerical failure (non-finite state or exception)",
    "unstable_no_attractor": "unstable period-1 point; forward orbit ends in a failed leap",
}
#: |lyapunov| below this (per leap) counts as zero: quasi-periodic, not chaotic
LYAP_ZERO = 0.02
#: a forward orbit is "periodic" when it repeats to this (max norm) on its last points
PERIOD_TOL = 1e-6


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------
def _pad(model, z) -> np.ndarray:
    z = np.asarray(z, dtype=float).ravel()
    if model.state_dim == 3 and z.size == 2:
        z = np.array([z[0], z[1], 0.0])
    return z[: model.state_dim]


def _iterate(model, z, n: int) -> dict[str, np.ndarray]:
    z = _pad(model, z)
    tau = float(z[2]) if z.size > 2 else 0.0
    return model.iterate(float(z[0]), float(z[1]), tau, int(n))


def _states(model, it: dict[str, np.ndarray], lo: int, hi: int) -> np.ndarray:
    cols = ["theta", "theta_dot", "tau"][: model.state_dim]
    return np.column_stack([it[c][lo:hi] for c in cols])


def _final_status(it: dict[str, np.ndarray]) -> str:
    n_ok = int(it["n_ok"])
    n = len(it["status"])
    return "ok" if n_ok == n else STATUSES[int(it["status"][n_ok])]


def _start(model, z0=None, guesses=None):
    return PC.attractor_start(model, z0, guesses)


def _near(fp: PC.FixedPoint, eps: float = 1e-4) -> np.ndarray:
    return PC.nudge(fp, eps)


def _find_p1(model, guesses, max_iter: int = 25) -> PC.FixedPoint | None:
    """First period-1 point reached from guesses (stable ones preferred), else None."""
    found = None
    for g in guesses:
        fp = PC.fixed_point(model, _pad(model, g), 1, max_iter=max_iter)
        if fp.ok and fp.period == 1:
            if fp.stable:
                return fp
            found = found or fp
            break
    return found


# --------------------------------------------------------------------------------------------
# orbits, periods, Lyapunov, climb
# --------------------------------------------------------------------------------------------
def orbit(model, z0=None, n_maps: int = 2000, n_transient: int = 500) -> dict[str, Any]:
    """Forward iteration for bifurcation diagrams (the paper's Figs. 4 and 8).

    ``n_transient`` maps are dropped, the next ``n_maps`` kept. ``z0=None`` starts at the stable
    period-1 point if one is found (nudged off it along the unstable direction if it is
    unstable), else at the first default guess with a valid leap.
    Returns ``theta, theta_dot, tau, climb`` (kept maps, the map's flipped frame; fewer when the
    orbit ends), ``status`` (final leap status), ``n_ok`` (ok leaps in all) and ``z0``.
    """
    n_maps = int(n_maps)
    n_transient = int(n_transient)
    if n_maps < 1 or n_transient < 0:
        raise ValueError(f"n_maps = {n_maps} must be >= 1 and n_transient = {n_transient} >= 0")
    z, _p1 = _start(model, z0)
    it = _iterate(model, z, n_transient + n_maps)
    n_ok = int(it["n_ok"])
    lo, hi = min(n_transient, n_ok), n_ok
    return {
        "theta": it["theta"][lo:hi].copy(),
        "theta_dot": it["theta_dot"][lo:hi].copy(),
        "tau": it["tau"][lo:hi].copy(),
        "climb": it["climb"][lo:hi].copy(),
        "status": _final_status(it),
        "n_ok": n_ok,
        "z0": z,
    }


def detect_period(points, tol: float = PERIOD_TOL, max_period: int = 64) -> int:
    """Smallest p <= max_period with ``points[i + p] == points[i]`` (to ``tol``, max norm) on the
    last points of the sequence (at least two cycles and 32 points are compared when there are
    enough); 0 when none. ``points``: (n,) or (n, dim)."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 1:
        pts = pts[:, None]
    n = len(pts)
    if n < 2 or not np.all(np.isfinite(pts[-min(n, 2 * max_period + 32):])):
        return 0
    if pts.shape[1] == 3:
        pts = pts.copy()
    for p in range(1, max_period + 1):
        q = min(n - p, max(2 * p, 32))
        if q < p:
            break
        d = pts[n - q:] - pts[n - q - p: n - p]
        if pts.shape[1] == 3:
            d[:, 2] = (d[:, 2] + math.pi) % (2 * math.pi) - math.pi
        if float(np.max(np.abs(d))) <= tol:
            return p
    return 0


def _lyapunov_along(model, pts: np.ndarray, step: float = 1e-7) -> float:
    """Largest Lyapunov exponent from one-leap forward-difference Jacobians along ``pts``
    (consecutive map points), with QR renormalisation of a single tangent vector."""
    dim = pts.shape[1]
    v = np.ones(dim) / math.sqrt(dim)
    total = 0.0
    n = 0
    for i in range(len(pts) - 1):
        z, pz = pts[i], pts[i + 1]
        jac = np.empty((dim, dim))
        for j in range(dim):
            dz = np.zeros(dim)
            dz[j] = step
            fp, _c, st = model.map(z + dz)
            if st != 0:
                fm, _c, st = model.map(z - dz)
                if st != 0:
                    return math.nan
                jac[:, j] = PC._diff(pz, fm) / step
            else:
                jac[:, j] = PC._diff(fp, pz) / step
        v = jac @ v
        g = float(np.linalg.norm(v))
        if not (g > 0 and math.isfinite(g)):
            return math.nan
        total += math.log(g)
        v /= g
        n += 1
    return total / n if n else math.nan


def lyapunov(model, z0, n: int = 500, n_transient: int = 200) -> float:
    """Largest Lyapunov exponent of the map (per leap) on the orbit from ``z0``.

    ``n_transient`` leaps are dropped, then the tangent vector is pushed through ``n`` one-leap
    Jacobians (forward differences), renormalised each leap. At a stable fixed point this tends
    to log of the largest multiplier modulus; ~0 on a quasi-periodic orbit; > 0 on a chaotic one.
    NaN when the orbit ends before ``n`` leaps.
    """
    it = _iterate(model, z0, int(n_transient) + int(n) + 1)
    n_ok = int(it["n_ok"])
    if n_ok < int(n_transient) + int(n) + 1:
        return math.nan
    pts = _states(model, it, int(n_transient), n_ok)
    return _lyapunov_along(model, pts)


def _per_second(model, climb: float, leap_tau: float) -> tuple[float, str]:
    """Climb per leap (d_wall) and mean leap duration (tau) -> m/s, and the unit source."""
    phys = model.physical
    source = "physical" if phys is not None else "footnote_1"
    d_wall = (phys or Physical()).d_wall
    omega = model.omega  # rad/s: the physical set's, or footnote 1's g and d_wall with gamma
    return climb * d_wall * omega / leap_tau, source


def climb_rate(model, z0=None, n: int = 50, n_transient: int = 200) -> dict[str, Any]:
    """Mean climb over ``n`` leaps after ``n_transient`` (the paper's Fig. 7, N ~ 50).

    ``per_leap`` in d_wall; ``per_second`` in m/s, converted with the model's physical set when
    it has one, else with footnote 1's d_wall = 0.045 m and the omega implied by gamma with
    footnote 1's g (``units`` says which); ``leap_time`` mean duration of a leap in tau units.
    """
    z, _p1 = _start(model, z0)
    it = _iterate(model, z, int(n_transient) + int(n))
    n_ok = int(it["n_ok"])
    lo = int(n_transient)
    if n_ok < lo + int(n):
        return {"per_leap": math.nan, "per_second": math.nan, "n": max(0, n_ok - lo),
                "leap_time": math.nan, "units": "physical" if model.physical else "footnote_1",
                "status": _final_status(it)}
    climb = float(np.mean(it["climb"][lo:n_ok]))
    leap_tau = float(np.mean(it["flight_time"][lo:n_ok] + it["stance_time"][lo:n_ok]))
    ps, source = _per_second(model, climb, leap_tau)
    return {"per_leap": climb, "per_second": ps, "n": n_ok - lo, "leap_time": leap_tau,
            "units": source, "status": "ok"}


# --------------------------------------------------------------------------------------------
# classification
# --------------------------------------------------------------------------------------------
@dataclass
class Classification:
    """What a parameter point does (see the module docstring for the regimes).

    ``p1``: the period-1 point found (stable or not) or None; ``p2``: the period-2 attractor
    orbit when there is one; ``attractor``: the Newton-refined periodic attractor of any period;
    ``period``: the attractor's period (0 if none or aperiodic); ``lyapunov`` per leap;
    ``climb_rate`` mean climb per leap on the attractor (d_wall); ``orbit_status`` the last
    leap status of the forward orbit ("ok" when it did not end); ``flags`` the flags seen on
    the attractor's leaps; ``n_leaps`` how many leaps the classification cost.
    """

    regime: str
    code: int
    p1: PC.FixedPoint | None = None
    p2: PC.FixedPoint | None = None
    period: int = 0
    lyapunov: float = math.nan
    climb_rate: float = math.nan
    attractor: PC.FixedPoint | None = None
    orbit_status: str = "ok"
    flags: list[str] = field(default_factory=list)
    n_leaps: int = 0
    message: str = ""

    def as_dict(self) -> dict[str, Any]:
        def fp(f):
            return f.as_dict() if f is not None else None

        return {
            "regime": self.regime,
            "code": self.code,
            "period": int(self.period),
            "lyapunov": float(self.lyapunov),
            "climb_rate": float(self.climb_rate),
            "orbit_status": self.orbit_status,
            "flags": list(self.flags),
            "p1": fp(self.p1),
            "p2": fp(self.p2),
            "attractor": fp(self.attractor),
            "message": self.message,
        }


def _make(regime: str, **kw) -> Classification:
    return Classification(regime=regime, code=REGIME_CODE[regime], **kw)


def _orbit_flags(model, pts: np.ndarray) -> list[str]:
    """Names of the flags (MODEL.md §7) raised by the leaps from ``pts``."""
    bits = 0
    for z in pts:
        z = _pad(model, z)
        tau = float(z[2]) if z.size > 2 else 0.0
        bits |= int(K.leap_kernel(float(z[0]), float(z[1]), tau, model._q)[9])  # type: ignore
    return flag_names(bits)


def classify(model, guesses=None, n_transient: int = 300, n_keep: int = 200, *,
             warm: Any = None, chunk: int = 50, max_period: int = 64) -> Classification:
    """Classify one parameter point (never raises; ``failed`` only for numerical failure).

    1. Period-1 search: Newton from ``warm`` (a neighbouring cell's :class:`FixedPoint` or
       :class:`Classification`), then ``guesses`` (default: :func:`dsac.poincare.default_guesses`
       without the grid scan, and the grid scan only if nothing converged). A stable period-1
       point ends the search: regime ``stable_p1``, lyapunov = log of its largest modulus.
    2. Otherwise forward iteration from the unstable point (nudged along its unstable direction)
       or from a guess, in chunks of ``chunk`` leaps up to ``n_transient + n_keep``; as soon as
       the tail looks periodic (to 1e-4), Newton on P^k refines it; a stable orbit of minimal
       period k is the attractor.
    3. No period: the largest Lyapunov exponent on the last ``n_keep`` points separates
       quasi-periodic (|lambda| <= LYAP_ZERO) from chaotic.
    """
    try:
        return _classify(model, guesses, int(n_transient), int(n_keep), warm, int(chunk),
                         int(max_period))
    except Exception as e:  # noqa: BLE001 - a sweep cell must never raise
        return _make("failed", message=f"{type(e).__name__}: {e}")


def _warm_points(model, warm) -> tuple[list[np.ndarray], list[PC.FixedPoint]]:
    p1s: list[np.ndarray] = []
    others: list[PC.FixedPoint] = []
    items = []
    if isinstance(warm, Classification):
        items = [warm.p1, warm.attractor, warm.p2]
    elif warm is not None:
        items = [warm]
    for f in items:
        if f is None or not getattr(f, "ok", False):
            continue
        if f.period == 1:
            p1s.append(_pad(model, f.z))
        else:
            others.append(f)
    return p1s, others


def _classify(model, guesses, n_transient, n_keep, warm, chunk, max_period) -> Classification:
    leaps = 0
    warm_p1, warm_other = _warm_points(model, warm)
    if guesses is None:
        g1 = warm_p1 + PC.default_guesses(model, 1, n_grid=0)
    else:
        g1 = warm_p1 + [_pad(model, g) for g in guesses]
    p1 = _find_p1(model, g1)
    if p1 is None and guesses is None:
        p1 = _find_p1(model, PC._grid_candidates(model, 6))
    if p1 is not None and p1.stable:
        lyap = math.log(p1.max_modulus) if p1.max_modulus > 0 else -math.inf
        return _make("stable_p1", p1=p1, period=1, lyapunov=lyap, climb_rate=p1.climb_per_leap,
                     attractor=p1, flags=_orbit_flags(model, p1.orbit))

    # a neighbour's periodic attractor may be ours too
    for f in warm_other:
        fk = PC.fixed_point(model, _pad(model, f.z), f.period, max_iter=15)
        if fk.ok and fk.stable and fk.period > 1:
            return _periodic(model, p1, fk)

    # a period doubling of the period-1 point: its period-2 orbit lies along the eigenvector
    # of the multiplier below -1 (forward iteration leaves a weakly unstable point slowly)
    if p1 is not None and p1.jacobian is not None:
        lam = p1.multipliers[0]
        if abs(lam.imag) < 1e-9 and lam.real < -1.0:
            w, v = np.linalg.eig(p1.jacobian)
            vec = np.real(v[:, int(np.argmin(np.abs(w - lam)))])
            vec /= max(float(np.linalg.norm(vec)), 1e-300)
            for c in (0.02, -0.02, 0.06, -0.06, 0.15, -0.15):
                f2 = PC.fixed_point(model, p1.z + c * vec, 2, max_iter=15)
                if f2.ok and f2.period == 2 and f2.stable:
                    return _periodic(model, p1, f2, leaps)

    # forward iteration
    if p1 is not None:
        z = _near(p1, 1e-2)
    else:
        z = None
        for g in g1:
            g = _pad(model, g)
            if model.map(g)[2] == 0:
                z = g
                break
        if z is None:
            return _make("no_fixed_point", orbit_status="no_ok_leap")
    total = n_transient + n_keep
    pts = np.empty((0, model.state_dim))
    tried: set[int] = set()
    done = 0
    while done < total:
        n = min(chunk, total - done)
        it = _iterate(model, z, n)
        n_ok = int(it["n_ok"])
        leaps += n_ok
        new = _states(model, it, 0, n_ok)
        pts = np.vstack([pts, new])[-(n_keep + max_period + 1):]
        done += n_ok
        if n_ok < n:
            st = _final_status(it)
            if st == "nonfinite":
                return _make("failed", p1=p1, orbit_status=st, n_leaps=leaps,
                             message="non-finite state on the forward orbit")
            regime = "unstable_no_attractor" if p1 is not None else "no_fixed_point"
            return _make(regime, p1=p1, orbit_status=st, n_leaps=leaps)
        z = new[-1]
        k = detect_period(pts, tol=1e-4, max_period=max_period)
        if k and k not in tried:
            tried.add(k)
            res = _stable_attractor(model, p1, pts[-1], k, leaps)
            if res is not None:
                return res
    # slow convergence (a multiplier near the unit circle, e.g. just past a period doubling):
    # let Newton try the loosely detected period and the low periods from the last point
    cands = [detect_period(pts, tol=1e-2, max_period=max_period), 2, 1, 4]
    for k in dict.fromkeys(c for c in cands if c and c not in tried):
        tried.add(k)
        res = _stable_attractor(model, p1, pts[-1], k, leaps)
        if res is not None:
            return res
    k = detect_period(pts[-n_keep:], tol=PERIOD_TOL, max_period=max_period)
    kept = pts[-n_keep:]
    climb = math.nan
    if k:  # periodic to 1e-6 although Newton did not confirm it: report what iteration shows
        it = _iterate(model, kept[-1], k)
        climb = float(np.mean(it["climb"][: int(it["n_ok"])]))
        regime = "stable_p1" if k == 1 else (
            "unstable_p1_stable_p2" if k == 2 and p1 is not None else "stable_pk")
        lyap = _lyapunov_along(model, kept[-min(len(kept), 100):])
        return _make(regime, p1=p1, period=k, lyapunov=lyap, climb_rate=climb, n_leaps=leaps,
                     message="period detected by iteration only")
    lyap = _lyapunov_along(model, kept)
    it = _iterate(model, kept[-1], min(n_keep, 50))
    climb = float(np.mean(it["climb"][: int(it["n_ok"])])) if int(it["n_ok"]) else math.nan
    if not math.isfinite(lyap):
        return _make("failed", p1=p1, n_leaps=leaps, message="Lyapunov estimate not finite")
    regime = "chaotic" if lyap > LYAP_ZERO else "quasi_periodic"
    return _make(regime, p1=p1, period=0, lyapunov=lyap, climb_rate=climb, n_leaps=leaps,
                 flags=_orbit_flags(model, kept[-20:]))


def _stable_attractor(model, p1, z, k: int, leaps: int) -> Classification | None:
    """Newton for a period-k point from z on the attractor; the classification if it is stable."""
    fk = PC.fixed_point(model, z, k, max_iter=20)
    if not (fk.ok and fk.stable):
        return None
    if fk.period == 1:
        return _make("stable_p1", p1=fk, period=1,
                     lyapunov=math.log(max(fk.max_modulus, 1e-300)),
                     climb_rate=fk.climb_per_leap, attractor=fk,
                     flags=_orbit_flags(model, fk.orbit), n_leaps=leaps)
    return _periodic(model, p1, fk, leaps)


def _periodic(model, p1, fk: PC.FixedPoint, leaps: int = 0) -> Classification:
    k = fk.period
    regime = "unstable_p1_stable_p2" if (k == 2 and p1 is not None) else "stable_pk"
    lyap = math.log(max(fk.max_modulus, 1e-300)) / k
    return _make(regime, p1=p1, p2=fk if k == 2 else None, period=k, lyapunov=lyap,
                 climb_rate=fk.climb_per_leap, attractor=fk, flags=_orbit_flags(model, fk.orbit),
                 n_leaps=leaps)


__all__ = ["REGIMES", "REGIME_CODE", "REGIME_MEANING", "Classification", "classify", "orbit",
           "detect_period", "lyapunov", "climb_rate", "LYAP_ZERO"]
