"""The paper's claims (one check each, :data:`CLAIMS`), the verdict vocabulary, the row every
check returns, and how a classification (:func:`dsac.analysis.classify`) reads in a row.

Each claim has a ``title``, what the ``paper`` says and where ours is shown (``evidence``).
The l_s claims are checked once per way of varying l_s (:data:`CLAIM_ROWS`:
``ls_cascade[L_s_fixed]``, ``ls_cascade[l_fixed]``, ...).
"""

from __future__ import annotations

import math
from typing import Any

from ..analysis import REGIME, Admissibility, Classification, admissibility, classify

#: "reproduced only by an inadmissible gait": the claim would agree, but every gait that shows
#: it needs what no wall gives (dsac.params.ADMISSIBILITY: the wall pulls, or too much friction)
INADMISSIBLE = "reproduced only by an inadmissible gait"
VERDICTS = ("agree", "differ", "not reproducible", INADMISSIBLE)
#: the paper's l_s cascade (Figs. 8-9): l_s -> period (0: chaos)
PAPER_LS_CASCADE = ((0.9, 1), (0.8, 2), (0.73, 4), (0.715, 8), (0.69, 0))
#: where the paper's first l_s doubling lies: between its P1 (0.9) and P2 (0.8) samples, +-0.01
LS_PD_WINDOW = (0.79, 0.91)
#: Feigenbaum's constant, and the ratio the paper's l_s sample values imply
FEIGENBAUM = 4.669201609
PAPER_LS_RATIO = (0.8 - 0.73) / (0.73 - 0.715)

#: claim id -> what the paper says and where; "evidence" is where ours is shown
CLAIMS: dict[str, dict[str, str]] = {
    "table1_p1": {
        "title": "stable period-1 gait at Table I",
        "paper": "stable, climbing P1 (Fig. 2; Table I itself lies at the first doubling: "
                 "Fig. 4 doubles at omega~25, Fig. 9 shows P2 at l_s=0.8)",
        "evidence": "dsac fixed-point; results/figures/fig2_cycle.png",
    },
    "fig3_regions": {
        "title": "Fig. 3: no fixed point (low A, low omega) / stable P1 / unstable P1 + stable P2 "
                 "(high A, high omega)",
        "paper": "three regions in that order",
        "evidence": "results/figures/fig3_stability_map.png (200x200, default reading); "
                    "coarse grid per setup here",
    },
    "pd_omega": {
        "title": "first period doubling along omega at A = 0.8 (Fig. 4)",
        "paper": "omega ~ 25 rad/s",
        "evidence": "dsac continue --param omega --from 10 --to 120; "
                    "results/figures/fig4_bifurcation_omega.png",
    },
    "pd_A": {
        "title": "period doubling along A at omega = 25 rad/s (implied by Figs. 3-4)",
        "paper": "A ~ 0.8",
        "evidence": "dsac continue --param A --from 0.3 --to 1.5; "
                    "results/figures/fig3_stability_map.png",
    },
    "qp_55": {
        "title": "quasi-periodic motion at omega = 55 rad/s, A = 0.8 (Fig. 6)",
        "paper": "quasi-periodic (closed curve)",
        "evidence": "dsac classify --omega 55; results/figures/fig6_omega_55_60.png",
    },
    "p10_60": {
        "title": "period-10 at omega = 60 rad/s, A = 0.8 (Fig. 6)",
        "paper": "period 10 (two clusters of five)",
        "evidence": "dsac classify --omega 60; results/figures/fig6_omega_55_60.png",
    },
    "climb_jump": {
        "title": "climb-rate jump at the period doubling (Fig. 7)",
        "paper": "discontinuous jump P1 -> P2; the large-theta leap climbs much more",
        "evidence": "dsac climb --omega W; results/figures/fig7_climb_rate.png",
    },
    "ls_cascade": {
        "title": "l_s cascade P1 0.9, P2 0.8, P4 0.73, P8 0.715, chaos 0.69 (Figs. 8-9)",
        "paper": "periods 1, 2, 4, 8, chaos",
        "evidence": "dsac classify --l-s X; results/figures/fig9_ls_cases.png (L_s fixed)",
    },
    "ls_pd": {
        "title": "P1 stable at l_s ~ 1, first doubling as l_s decreases (Fig. 8)",
        "paper": "doubling between l_s = 0.9 and 0.8",
        "evidence": "dsac continue --param l_s; results/figures/fig8_bifurcation_ls.png",
    },
    "feigenbaum": {
        "title": "Feigenbaum ratio of the cascade",
        "paper": f"(0.8-0.73)/(0.73-0.715) = {PAPER_LS_RATIO:.2f} from the l_s sample values "
                 f"(Feigenbaum delta = {FEIGENBAUM:.3f})",
        "evidence": "dsac continue --param A --period K --blocked-depth inf (K = 1, 2, 4, 8)",
    },
    "eq3": {
        "title": "eq. (3) release 'nearly correct' (vs eq. (2), lambda_n = 0)",
        "paper": "nearly correct in most climbing scenarios",
        "evidence": "dsac fixed-point --release contact; "
                    "results/figures/reproduction_contact_map.png",
    },
    "exp_15_3": {
        "title": "experiment: period-1 at omega = 15.3 rad/s (Fig. 12; A = 0.8 assumed)",
        "paper": "period 1",
        "evidence": "dsac classify --omega 15.3; results/figures/fig12_time_series.png",
    },
    "exp_19": {
        "title": "experiment: period-2 at omega = 19 rad/s (Fig. 12; A = 0.8 assumed)",
        "paper": "period 2",
        "evidence": "dsac classify --omega 19; results/figures/fig12_time_series.png",
    },
}
#: the row ids of one setup, in table order (the l_s claims once per l_s mode)
CLAIM_ROWS: tuple[str, ...] = (
    "table1_p1", "fig3_regions", "pd_omega", "pd_A", "qp_55", "p10_60", "climb_jump",
    "ls_cascade[L_s_fixed]", "ls_cascade[l_fixed]", "ls_pd[L_s_fixed]", "ls_pd[l_fixed]",
    "feigenbaum", "eq3", "exp_15_3", "exp_19",
)


def claim_of(row_id: str) -> str:
    """``"ls_pd[l_fixed]"`` -> ``"ls_pd"``."""
    return row_id.split("[", 1)[0]


def row(setup, rid: str, ours: str, verdict: str, value: float | None = None,
        data: dict | None = None) -> dict[str, Any]:
    """One row of the table: ``setup.describe()`` plus the claim ``rid``, its paper text and
    evidence, ``ours`` (what we find, in words), the ``verdict`` (:data:`VERDICTS`), the main
    number ``value`` (NaN if none) and ``data`` (the numbers behind ``ours``)."""
    c = CLAIMS[claim_of(rid)]
    out = setup.describe()
    out.update({"claim": rid, "title": c["title"], "paper": c["paper"], "ours": ours,
                "verdict": verdict, "value": value if value is not None else math.nan,
                "evidence": c["evidence"], "data": data or {}})
    return out


# --------------------------------------------------------------------------------------------
# a classification (dsac.analysis.classify) as a claim row reads it
# --------------------------------------------------------------------------------------------
#: regimes whose attractor is periodic (``period`` tells its period), and aperiodic ones
PERIODIC = ("stable_p1", "unstable_p1_stable_p2", "stable_pk", "stable_p1_descending")
APERIODIC = ("quasi_periodic", "chaotic")


def climbs(cl: Classification) -> bool:
    """The attractor climbs (mean climb per leap > 0): the paper's gaits all climb."""
    return bool(cl.climb_per_leap > 0)


def regime_text(cl: Classification) -> str:
    """The regime's short text in :mod:`dsac.analysis.regimes` (``P2``, ``chaos``, ``no gait
    (blocked)``, ...); a periodic attractor that does not climb is marked ``(descending)``."""
    text = REGIME[cl.regime].short.format(period=cl.period, orbit_status=cl.orbit_status)
    return text + (" (descending)" if cl.regime in PERIODIC and not climbs(cl) else "")


def classify_point(model, warm=None) -> Classification:
    """:func:`dsac.analysis.classify` with the study's transient (300) and kept (200) leaps."""
    return classify(model, n_transient=300, n_keep=200, warm=warm)


def period_of(cl: Classification) -> int | None:
    """Attractor period (0 for chaos or quasi-periodic), None without an attractor."""
    if cl.regime in PERIODIC:
        return int(cl.period)
    if cl.regime in APERIODIC:
        return 0
    return None


def gait_admissibility(model, gait) -> dict:
    """:func:`dsac.analysis.admissibility` of a gait: a :class:`FixedPoint` (its orbit), a
    :class:`Classification` (its periodic attractor's orbit, or for an aperiodic one the
    flags of its kept leaps) or None (nothing to judge: admissible)."""
    if gait is None:
        return Admissibility(True, (), (), math.nan, math.nan)
    if isinstance(gait, Classification):
        orbit = gait.attractor.orbit if gait.attractor is not None else None
        return admissibility(model, orbit, gait.flags)
    return admissibility(model, gait.orbit, gait.flags)


def judge(verdict: str, txt: str, adms: list[Admissibility],
          data: dict | None = None) -> tuple[str, str]:
    """An "agree" whose gaits (``adms``, :func:`gait_admissibility`) are not all admissible
    becomes :data:`INADMISSIBLE`, its text saying what fails; ``data`` gets ``admissible`` and
    ``inadmissible_why``. Other verdicts pass unchanged."""
    why = list(dict.fromkeys(w for a in adms for w in a.why))
    fd = [a.friction_demand for a in adms if math.isfinite(a.friction_demand)]
    if data is not None:
        data["admissible"] = not why
        data["inadmissible_why"] = why
        data["friction_demand"] = max(fd) if fd else math.nan
        top = [a.max_lambda_n for a in adms if math.isfinite(a.max_lambda_n)]
        data["max_lambda_n"] = max(top) if top else math.nan
    if verdict != "agree" or not why:
        return verdict, txt
    return INADMISSIBLE, txt + f"; inadmissible gait: {', '.join(why)}"


def fmt(x: float | None, nd: int = 3) -> str:
    """A number for a row's text: ``nd`` significant digits, ``-`` for None or NaN."""
    if x is None or not math.isfinite(x):
        return "-" if x is None or math.isnan(x) else ("inf" if x > 0 else "-inf")
    return f"{x:.{nd}g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"


__all__ = ["INADMISSIBLE", "gait_admissibility", "judge", "VERDICTS", "CLAIMS", "CLAIM_ROWS",
           "PAPER_LS_CASCADE", "LS_PD_WINDOW", "FEIGENBAUM", "PAPER_LS_RATIO", "claim_of", "row",
           "PERIODIC", "APERIODIC", "classify_point", "climbs", "regime_text", "period_of",
           "fmt"]
