"""Which gaits are physical (dsac.params.ADMISSIBILITY, docs/MODEL.md §7), and a claim shown only
by an inadmissible gait gets a verdict of its own, which the search does not count as agree."""

from __future__ import annotations

import math

import pytest

from dsac.analysis import Admissibility, admissibility, cell_regime, classify, preferred_p1
from dsac.params import ADMISSIBILITY, FLAGS, INADMISSIBLE_FLAGS, MU_MAX
from dsac.reproduction import Setup, get_preset
from dsac.reproduction.claims import INADMISSIBLE, VERDICTS, gait_admissibility, judge
from dsac.reproduction.search import score


def test_the_table_judges_every_flag_and_states_why():
    assert set(FLAGS) <= set(ADMISSIBILITY)
    assert INADMISSIBLE_FLAGS == ("tension_landing", "tension_stance")
    assert ADMISSIBILITY["friction"][0] and MU_MAX == 10.0
    assert all(len(why) > 30 for _bad, why in ADMISSIBILITY.values())
    assert VERDICTS[-1] == INADMISSIBLE == "reproduced only by an inadmissible gait"


def test_table_i_gait_is_admissible():
    m = Setup("x").model()
    p1 = preferred_p1(m, wide=True)
    a = admissibility(m, p1.orbit, p1.flags)
    assert a.admissible and a.why == ()
    assert a.friction_demand == pytest.approx(3.9551, abs=1e-4)
    assert a.max_lambda_n == pytest.approx(-0.19684, abs=1e-5)
    assert a.flags == ("body_crosses_wall", "tip_into_wall")  # admitted, recorded


def test_the_leg_com_055_torus_needs_the_wall_to_pull():
    """The quasi-periodic motion at leg_com 0.55, omega 47 rad/s: tension at landing and in
    stance, so the claim it shows (Fig. 6's closed curve) is not reproduced by it."""
    m = Setup("x", leg_com=0.55).model(omega=47.0)
    cl = classify(m, n_transient=300, n_keep=200)
    assert cl.regime == "quasi_periodic" and cl.climb_per_leap > 0
    a = gait_admissibility(m, cl)
    assert not a.admissible
    assert a.why[:2] == ("tension_landing", "tension_stance")


def test_friction_above_mu_max_under_eq3_only():
    """The literal model's P2 at (A, omega) = (0.85, 50) needs friction 11.4 > MU_MAX; the
    preset paper_fit's P1 (release eq. (2)) samples 10.6, which eq. (2) does not judge."""
    m = Setup("x").model(A=0.85, omega=50.0)
    cell = cell_regime(m, [])
    assert cell.regime == "p2"
    a = gait_admissibility(m, cell.p2)
    assert a.why == ("friction",) and a.friction_demand == pytest.approx(11.38, abs=0.01)
    mf = get_preset("paper_fit").model()
    p1 = preferred_p1(mf, wide=True)
    b = gait_admissibility(mf, p1)
    assert b.friction_demand > MU_MAX and b.admissible


def test_judge_turns_only_agree_into_inadmissible():
    bad = Admissibility(False, ("tension_stance",), (), 336.0, 0.08)
    good = Admissibility(True, (), (), 3.9, -0.2)
    data: dict = {}
    v, txt = judge("agree", "quasi-periodic", [good, bad], data)
    assert v == INADMISSIBLE and txt.endswith("inadmissible gait: tension_stance")
    assert data == {"admissible": False, "inadmissible_why": ["tension_stance"],
                    "friction_demand": 336.0, "max_lambda_n": 0.08}
    assert judge("differ", "P1", [bad]) == ("differ", "P1")
    assert judge("agree", "P1", [good]) == ("agree", "P1")
    assert judge("agree", "P1", [])[0] == "agree"  # nothing to judge


def test_the_score_does_not_count_an_inadmissible_agreement():
    rows = [{"claim": c, "verdict": v, "ours": "", "value": math.nan}
            for c, v in (("table1_p1", "agree"), ("qp_55", INADMISSIBLE),
                         ("ls_cascade[L_s_fixed]", "differ"), ("ls_cascade[l_fixed]", "agree"),
                         ("exp_15_3", "agree"))]
    s = score(rows, "L_s_fixed")
    assert (s["agree"], s["inadmissible"], s["differ"], s["claims"]) == (2, 1, 1, 4)
    assert s["agreed"] == "table1_p1 exp_15_3" and s["inadmissible_claims"] == "qp_55"


def test_the_preset_is_the_search_best_with_admissibility():
    """paper_fit is rank 1 of the search scored with admissibility (the checked-in copy of
    search.csv, tests/data/reproduction/: tests/docs/test_doc_numbers.py proves it current), and
    the 7 claims it reproduces are all by admissible gaits."""
    import csv
    import gzip
    from pathlib import Path

    data = Path(__file__).resolve().parents[1] / "data" / "reproduction" / "search.csv.gz"
    with gzip.open(data, "rt", newline="", encoding="utf-8") as f:
        best = next(r for r in csv.DictReader(f) if r["rank"] == "1")
    su = get_preset("paper_fit").setup
    assert (best["release"], float(best["leg_com"]), float(best["J_Bs"]), best["ls_mode"]) == (
        su.reading.release, su.leg_com, su.J_Bs, su.ls_mode)
    assert float(best["omega_scale"]) == pytest.approx(float(su.omega_scale), abs=1e-4)
    assert (int(best["agree"]), int(best["inadmissible"]), int(best["claims"])) == (7, 0, 13)


def test_the_torus_pulls_on_most_leaps():
    """From 1e-3 off the leg_com 0.55 P1 (a leap-sampled counterpart of torus.nc's stance
    counts, which docs/REPRODUCTION.md §6 quotes), leaps 1500-2500 need the wall to pull on
    98 % of the leaps at 47 rad/s (max lambda_n +0.011) and 57 % at 55 (+0.042, locked to
    period 5), with leap-sampled friction demands in the hundreds (median)."""
    import numpy as np

    from dsac.analysis.maps import leaps

    got = {}
    for w in (47.0, 55.0):
        m = Setup("x", leg_com=0.55).model(omega=w)
        p1 = preferred_p1(m, wide=True)
        it = leaps(m, np.asarray(p1.z) + np.array([1e-3, 0.0]), 2500)
        assert it.n_ok == 2500
        lam = np.asarray(it.max_lambda_n)[1500:]
        fd = np.asarray(it.friction_demand)[1500:]
        got[w] = (round(float(lam.max()), 3), round(float(np.mean(lam > 0)), 2),
                  float(np.median(fd)))
    assert got[47.0][:2] == (0.011, 0.98) and got[55.0][:2] == (0.042, 0.57)
    assert got[47.0][2] == pytest.approx(427, abs=1) and got[55.0][2] == pytest.approx(176, abs=1)
