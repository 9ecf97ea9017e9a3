"""The classification of a parameter point into a regime of :mod:`dsac.analysis.regimes`
(:func:`classify`: period-1 search, the period-2 orbit of a doubling, forward iteration, period,
Lyapunov exponent), and the coarser verdict of one cell of Fig. 3 (:func:`cell_regime`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..params import FLAG, JACOBIANS, ParameterError, flag_names, setting
from ..results import Result
from .fixed_points import (
    P1_MAX_ITER,
    FixedPoint,
    check_guess,
    default_guesses,
    first_leaping_guess,
    first_orbit,
    fixed_point,
    grid_candidates,
    nudge,
    p2_near,
    preferred_p1,
)
from .maps import leaps, pad, states
from .orbits import PERIOD_TOL, detect_period, lyapunov_along
from .regimes import REGIME_CODE, stable_p1_regime

#: |lyapunov| below this (per leap) counts as zero: quasi-periodic, not chaotic
LYAP_ZERO = 0.02
#: leap statuses that are numerical ends, never physical ones: an orbit (or every start of
#: the search) that ends in one makes the classification "failed", not a physical regime
NUMERICAL_ENDS = ("nonfinite", "step_limit")
_NUMERICAL_MESSAGE = {"nonfinite": "non-finite state on the forward orbit",
                      "step_limit": "a stance used up its step budget (step_limit) on the "
                                    "forward orbit"}
#: offsets along the critical eigenvector where :func:`classify` looks for the period-2 orbit
#: of a doubling (wider than :func:`dsac.analysis.fixed_points.p2_near`'s default)
CLASSIFY_P2_OFFSETS = (0.02, -0.02, 0.06, -0.06, 0.15, -0.15)


@dataclass(frozen=True)
class Classification(Result):
    """What a parameter point does, :func:`classify` (:mod:`dsac.analysis.regimes`).

    Attributes
    ----------
    regime : str
        The regime [names] (:data:`dsac.analysis.regimes.REGIMES`).
    code : int
        Its code [1] (``REGIME_CODE[regime]``, the sweep files' integer).
    p1 : FixedPoint or None
        The period-1 point found, stable or not [rad, 1(, rad)].
    p2 : FixedPoint or None
        The period-2 attractor orbit when there is one [rad, 1(, rad)].
    period : int
        The attractor's period [1] (0 if none or aperiodic).
    lyapunov : float
        The largest Lyapunov exponent [1] (per leap).
    climb_per_leap : float
        Mean climb per leap on the attractor [d_wall].
    attractor : FixedPoint or None
        The Newton-refined periodic attractor of any period [rad, 1(, rad)].
    orbit_status : str
        How the forward orbit ended [names]: a leap status ("ok" when it did not end) or
        "no_ok_leap".
    flags : tuple of str
        The flags seen on the attractor's leaps [names].
    n_leaps : int
        How many leaps the classification cost [1] (not in :meth:`to_dict`).
    message : str
        Why, for "failed" and for a period seen by iteration only [names] (free text).
    """

    regime: str
    code: int
    p1: FixedPoint | None = None
    p2: FixedPoint | None = None
    period: int = 0
    lyapunov: float = math.nan
    climb_per_leap: float = math.nan
    attractor: FixedPoint | None = None
    orbit_status: str = "ok"
    flags: tuple[str, ...] = ()
    n_leaps: int = 0
    message: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "flags", tuple(self.flags))

    def to_dict(self) -> dict[str, Any]:
        """The classification as plain data (the points by :meth:`FixedPoint.to_dict`)."""
        def fp(f):
            return f.to_dict() if f is not None else None

        return {
            "regime": self.regime,
            "code": self.code,
            "period": int(self.period),
            "lyapunov": float(self.lyapunov),
            "climb_per_leap": float(self.climb_per_leap),
            "orbit_status": self.orbit_status,
            "flags": list(self.flags),
            "p1": fp(self.p1),
            "p2": fp(self.p2),
            "attractor": fp(self.attractor),
            "message": self.message,
        }


def _make(regime: str, **kw) -> Classification:
    if regime == "stable_p1":  # climbing and descending gaits are separate regimes
        regime = stable_p1_regime(kw.get("climb_per_leap", math.nan))
    return Classification(regime=regime, code=REGIME_CODE[regime], **kw)


def _orbit_flags(model, pts: np.ndarray) -> list[str]:
    """Names of the flags (docs/MODEL.md §7) raised by the leaps from ``pts``."""
    bits = 0
    for z in pts:
        z = pad(model, z)
        tau = float(z[2]) if z.size > 2 else 0.0
        for name in model.leap(float(z[0]), float(z[1]), tau).flags:
            bits |= FLAG[name]
    return flag_names(bits)


def classify(model, guesses=None, n_transient: int = 300, n_keep: int = 200, *,
             warm: Any = None, chunk: int = 50, max_period: int = 64,
             jacobian: str = "exact") -> Classification:
    """Classify one parameter point (``failed`` only for a numerical failure: a non-finite
    state or estimate, a stance that used up its step budget; a bug raises, as in any function).

    1. Period-1 search: Newton from ``warm`` (a neighbouring cell's :class:`FixedPoint` or
       :class:`Classification`), then ``guesses`` (default:
       :func:`dsac.analysis.fixed_points.default_guesses` without the grid scan, and the grid
       scan only if nothing converged). A stable period-1 point ends the search: regime
       ``stable_p1``, lyapunov = log of its largest modulus.
    2. Otherwise the stable period-2 orbit of a period doubling, along the critical eigenvector
       (:func:`dsac.analysis.fixed_points.p2_near`); then forward iteration from the unstable
       point (nudged along its unstable direction) or from a guess, in chunks of ``chunk`` leaps
       up to ``n_transient + n_keep``; as soon as the tail looks periodic (to 1e-4), Newton on
       P^k refines it; a stable orbit of minimal period k is the attractor.
    3. No period: the largest Lyapunov exponent on the last ``n_keep`` points separates
       quasi-periodic (|lambda| <= LYAP_ZERO) from chaotic.

    ``jacobian`` ("exact", "forward" or "central") is that of every Newton solve (so of the
    multipliers) and of the Lyapunov exponent.
    """
    if not isinstance(jacobian, str) or jacobian not in JACOBIANS:
        raise ParameterError(f"jacobian = {jacobian!r} is not allowed; choose one of "
                             f"{', '.join(JACOBIANS)}")
    n_transient, n_keep, chunk, max_period = (
        setting("classify", name, value) for name, value in (
            ("n_transient", n_transient), ("n_keep", n_keep), ("chunk", chunk),
            ("max_period", max_period)))
    if guesses is not None:
        guesses = [check_guess(model, g, f"guesses[{i}]") for i, g in enumerate(guesses)]
    return _classify(model, guesses, n_transient, n_keep, warm, chunk, max_period, jacobian)


def _warm_points(model, warm) -> tuple[list[np.ndarray], list[FixedPoint]]:
    p1s: list[np.ndarray] = []
    others: list[FixedPoint] = []
    items = []
    if isinstance(warm, Classification):
        items = [warm.p1, warm.attractor, warm.p2]
    elif warm is not None:
        items = [warm]
    for f in items:
        if f is None or not getattr(f, "ok", False):
            continue
        if f.period == 1:
            p1s.append(pad(model, f.z))
        else:
            others.append(f)
    return p1s, others


def _classify(model, guesses, n_transient, n_keep, warm, chunk, max_period,
              jacobian) -> Classification:
    leaps_done = 0
    warm_p1, warm_other = _warm_points(model, warm)
    if guesses is None:
        g1 = warm_p1 + default_guesses(model, 1, n_grid=0)
    else:
        g1 = warm_p1 + [pad(model, g) for g in guesses]
    _i, p1 = first_orbit(model, g1, 1, max_iter=P1_MAX_ITER, jacobian=jacobian)
    if p1 is None and guesses is None:
        _i, p1 = first_orbit(model, grid_candidates(model, 6), 1, max_iter=P1_MAX_ITER,
                             jacobian=jacobian)
    if p1 is not None and p1.stable:
        lyap = math.log(p1.max_modulus) if p1.max_modulus > 0 else -math.inf
        return _make("stable_p1", p1=p1, period=1, lyapunov=lyap, climb_per_leap=p1.climb_per_leap,
                     attractor=p1, flags=list(p1.flags))

    # a neighbour's periodic attractor may be ours too
    for f in warm_other:
        fk = fixed_point(model, pad(model, f.z), f.period, max_iter=15, jacobian=jacobian)
        if fk.ok and fk.stable and fk.period > 1:
            return _periodic(model, p1, fk)

    # a period doubling of the period-1 point (forward iteration leaves it slowly)
    f2 = p2_near(model, p1, CLASSIFY_P2_OFFSETS, max_iter=15, jacobian=jacobian)
    if f2 is not None:
        return _periodic(model, p1, f2, leaps_done)

    # forward iteration
    if p1 is not None:
        z = nudge(p1, 1e-2)
    else:
        z, ends = first_leaping_guess(model, g1)
        if z is None:
            if "step_limit" in ends:  # no start got through a stance: nothing is known
                return _make("failed", orbit_status="step_limit",
                             message="a stance used up its step budget (step_limit) at the "
                                     "starts of the search; no start had an ok leap")
            return _make("no_fixed_point", orbit_status="no_ok_leap")
    total = n_transient + n_keep
    pts = np.empty((0, model.state_dim))
    tried: set[int] = set()
    done = 0
    while done < total:
        n = min(chunk, total - done)
        it = leaps(model, z, n)
        n_ok = it.n_ok
        leaps_done += n_ok
        new = states(model, it, 0, n_ok)
        pts = np.vstack([pts, new])[-(n_keep + max_period + 1):]
        done += n_ok
        if n_ok < n:
            st = it.status
            if st in NUMERICAL_ENDS:
                return _make("failed", p1=p1, orbit_status=st, n_leaps=leaps_done,
                             message=_NUMERICAL_MESSAGE[st])
            regime = "unstable_no_attractor" if p1 is not None else "no_fixed_point"
            return _make(regime, p1=p1, orbit_status=st, n_leaps=leaps_done)
        z = new[-1]
        k = detect_period(pts, tol=1e-4, max_period=max_period)
        if k and k not in tried:
            tried.add(k)
            res = _stable_attractor(model, p1, pts[-1], k, leaps_done, jacobian)
            if res is not None:
                return res
    # slow convergence (a multiplier near the unit circle, e.g. just past a period doubling):
    # let Newton try the loosely detected period and the low periods from the last point
    cands = [detect_period(pts, tol=1e-2, max_period=max_period), 2, 1, 4]
    for k in dict.fromkeys(c for c in cands if c and c not in tried):
        tried.add(k)
        res = _stable_attractor(model, p1, pts[-1], k, leaps_done, jacobian)
        if res is not None:
            return res
    k = detect_period(pts[-n_keep:], tol=PERIOD_TOL, max_period=max_period)
    kept = pts[-n_keep:]
    if k:  # periodic to 1e-6 although Newton did not confirm it: report what iteration shows
        it = leaps(model, kept[-1], k)
        climb = float(np.mean(it.climb[: it.n_ok]))
        regime = "stable_p1" if k == 1 else (
            "unstable_p1_stable_p2" if k == 2 and p1 is not None else "stable_pk")
        lyap = lyapunov_along(model, kept[-min(len(kept), 100):], jacobian=jacobian)
        return _make(regime, p1=p1, period=k, lyapunov=lyap, climb_per_leap=climb,
                     n_leaps=leaps_done, message="period detected by iteration only")
    lyap = lyapunov_along(model, kept, jacobian=jacobian)
    it = leaps(model, kept[-1], min(n_keep, 50))
    climb = float(np.mean(it.climb[: it.n_ok])) if it.n_ok else math.nan
    if not math.isfinite(lyap):
        return _make("failed", p1=p1, n_leaps=leaps_done, message="Lyapunov estimate not finite")
    regime = "chaotic" if lyap > LYAP_ZERO else "quasi_periodic"
    return _make(regime, p1=p1, period=0, lyapunov=lyap, climb_per_leap=climb, n_leaps=leaps_done,
                 flags=_orbit_flags(model, kept[-20:]))


def _stable_attractor(model, p1, z, k: int, leaps_done: int,
                      jacobian: str) -> Classification | None:
    """Newton for a period-k point from z on the attractor; the classification if it is stable."""
    fk = fixed_point(model, z, k, max_iter=20, jacobian=jacobian)
    if not (fk.ok and fk.stable):
        return None
    if fk.period == 1:
        return _make("stable_p1", p1=fk, period=1,
                     lyapunov=math.log(max(fk.max_modulus, 1e-300)),
                     climb_per_leap=fk.climb_per_leap, attractor=fk,
                     flags=list(fk.flags), n_leaps=leaps_done)
    return _periodic(model, p1, fk, leaps_done)


def _periodic(model, p1, fk: FixedPoint, leaps_done: int = 0) -> Classification:
    k = fk.period
    regime = "unstable_p1_stable_p2" if (k == 2 and p1 is not None) else "stable_pk"
    lyap = math.log(max(fk.max_modulus, 1e-300)) / k
    return _make(regime, p1=p1, p2=fk if k == 2 else None, period=k, lyapunov=lyap,
                 climb_per_leap=fk.climb_per_leap, attractor=fk, flags=list(fk.flags),
                 n_leaps=leaps_done)


@dataclass(frozen=True)
class CellRegime(Result):
    """Fig. 3's verdict of one (A, omega) cell, :func:`cell_regime`.

    Attributes
    ----------
    regime : str
        The verdict [names]: one of :data:`dsac.analysis.regimes.CELL_REGIMES`.
    p1 : FixedPoint or None
        The period-1 point [rad and 1] (None: ``"no_fp"``).
    p2 : FixedPoint or None
        The stable period-2 orbit [rad and 1] (None unless ``"p2"``).
    """

    regime: str
    p1: FixedPoint | None
    p2: FixedPoint | None


def cell_regime(model, warm: Iterable = (), attractor: bool = True, *, jacobian: str = "exact"
                ) -> CellRegime:
    """Fig. 3's verdict of one (A, omega) cell (:data:`dsac.analysis.regimes.CELL_REGIMES`):
    ``"no_fp"``, ``"stable_p1"``, ``"p2"`` (P1 unstable, a stable period-2 orbit: looked for
    along the critical eigenvector of a doubling, then, with ``attractor``, by :func:`classify`
    from the P1) or ``"unstable"`` (P1 unstable, no stable P2). A :class:`CellRegime`: the
    ``regime``, its ``p1`` and ``p2``."""
    p1 = preferred_p1(model, warm, jacobian=jacobian)
    if p1 is None:
        return CellRegime("no_fp", None, None)
    if p1.stable:
        return CellRegime("stable_p1", p1, None)
    p2 = p2_near(model, p1, jacobian=jacobian)
    if p2 is None and attractor:
        cl = classify(model, n_transient=200, n_keep=100, warm=p1, jacobian=jacobian)
        if cl.attractor is not None and cl.attractor.period == 2 and cl.attractor.stable:
            p2 = cl.attractor
    return CellRegime("p2" if p2 is not None else "unstable", p1, p2)


__all__ = ["Classification", "classify", "CellRegime", "cell_regime", "LYAP_ZERO",
           "CLASSIFY_P2_OFFSETS", "NUMERICAL_ENDS"]
