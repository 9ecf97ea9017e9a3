"""THE table of dynamical regimes: one record per regime (name, code, legend label, colour,
meaning, short text), read by the classification, the sweep data, the figures, the command line
and the reproduction study's tables.

The codes are stored in data files (a sweep's ``regime`` variable): never reorder, only append.

``no_fixed_point``
    no period-1 point found and forward iteration does not settle (the paper's bottom-left
    region of Fig. 3: the tip does not reach the other wall, or every orbit ends).
``stable_p1``
    a stable period-1 gait that climbs (its climb per leap is not negative; the centre of
    Fig. 3).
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
    a numerical failure (non-finite state or estimate, a stance that used up its step budget
    ``step_limit``): never a physical outcome. (An exception is a fault, not a regime: it
    raises.)
``unstable_no_attractor``
    a period-1 point exists but is unstable and the forward orbit from it ends in a failed leap
    (blocked / no_wall / fall) before settling: there is no stable gait. (Added after the
    original six; at Table I this is A > ~1.1 where the period-2 orbit's tip digs into the wall.)
``stable_p1_descending``
    a stable period-1 gait whose climb per leap is negative: the robot slides down the walls
    (added after ``unstable_no_attractor``; at Table I's l_s, m_s it is the low-A edge of Fig. 3,
    e.g. ``dsac classify --A 0.1``). The paper's regions are about climbing gaits, so Fig. 3's
    "stable period-1" is ``stable_p1`` alone.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Regime:
    """One regime: ``code`` is its index in :data:`REGIMES` (stored in data files); ``short``
    the text of one classification in a table row, a ``str.format`` template over its
    ``period`` and ``orbit_status`` (``"P{period}"``: P2; the reproduction study's readings.csv
    stores these texts)."""

    name: str
    code: int
    label: str
    colour: str
    meaning: str
    short: str


#: (name, legend label, colour, meaning, short text) of every regime, in code order
_ROWS = (
    ("no_fixed_point", "no fixed point", "#d9d9d9",
     "no period-1 point found and no attractor reached by forward iteration", "no fixed point"),
    ("stable_p1", "stable period-1", "#9ecae1", "stable period-1 gait that climbs", "P{period}"),
    ("unstable_p1_stable_p2", "unstable P1 + stable period-2", "#fdae6b",
     "period-1 point unstable, stable period-2 attractor", "P{period}"),
    ("stable_pk", "stable period-k (k > 2)", "#e6550d", "stable period-k attractor (k in `period`)",
     "P{period}"),
    ("quasi_periodic", "quasi-periodic", "#a1d99b",
     "aperiodic attractor with largest Lyapunov exponent ~ 0", "quasi-periodic"),
    ("chaotic", "chaotic", "#31a354", "aperiodic attractor with positive largest Lyapunov exponent",
     "chaos"),
    ("failed", "numerical failure", "#000000",
     "numerical failure (non-finite state or estimate, or step_limit)", "failed"),
    ("unstable_no_attractor", "unstable P1, orbit ends (no gait)", "#fbe3d6",
     "unstable period-1 point; forward orbit ends in a failed leap", "no gait ({orbit_status})"),
    ("stable_p1_descending", "stable period-1, descending", "#756bb1",
     "stable period-1 gait with a negative climb per leap (it slides down)", "P{period} down"),
)
TABLE: tuple[Regime, ...] = tuple(Regime(n, i, lab, col, mean, short)
                                  for i, (n, lab, col, mean, short) in enumerate(_ROWS))

REGIME: dict[str, Regime] = {r.name: r for r in TABLE}
REGIMES: tuple[str, ...] = tuple(r.name for r in TABLE)
REGIME_CODE: dict[str, int] = {r.name: r.code for r in TABLE}
REGIME_MEANING: dict[str, str] = {r.name: r.meaning for r in TABLE}
REGIME_LABEL: dict[str, str] = {r.name: r.label for r in TABLE}
REGIME_COLOUR: dict[str, str] = {r.name: r.colour for r in TABLE}



def stable_p1_regime(climb_per_leap: float) -> str:
    """The regime of a stable period-1 gait: ``stable_p1_descending`` when it loses height
    (climb per leap < 0), else ``stable_p1`` (a NaN climb is not called descending)."""
    return "stable_p1_descending" if climb_per_leap < 0 else "stable_p1"


#: the coarser verdicts of :func:`dsac.analysis.classification.cell_regime` (the reproduction
#: study's (A, omega) maps store these codes)
CELL_REGIMES: tuple[str, ...] = ("no_fp", "stable_p1", "p2", "unstable")
CELL_REGIME_MEANING: dict[str, str] = {
    "no_fp": "no period-1 point found",
    "stable_p1": "stable period-1 gait",
    "p2": "period-1 point unstable, stable period-2 orbit",
    "unstable": "period-1 point unstable, no stable period-2 orbit",
}

__all__ = ["Regime", "TABLE", "REGIME", "REGIMES", "REGIME_CODE", "REGIME_MEANING",
           "REGIME_LABEL", "REGIME_COLOUR", "stable_p1_regime", "CELL_REGIMES",
           "CELL_REGIME_MEANING"]
