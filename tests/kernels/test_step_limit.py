"""The stance step cap is the status ``step_limit`` (never ``ok`` or ``nonfinite``), covered
by the declared range of ``max_step``, and a failed sweep cell.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from support import cli_capsys as _cli
from support import run_sweep as _run_sweep

from dsac import Model
from dsac import study as S

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


#: a leg 1e-5 d_wall long between walls 6e-6 apart under gamma = 100: its stance swings so fast
#: that the error control cuts the steps far below max_step, and every default start of the
#: period-1 search uses up the step budget (found by a scan; ~0.04 s a leap)
STIFF = {"params": {"gamma": 100.0, "L_s": 1e-5}, "reading": {"wall_gap": 6e-6}}


def _stiff_model():
    from dsac import Params, Reading

    return Model(Params(**STIFF["params"]), Reading(**STIFF["reading"]))


def test_step_limit_is_appended_to_the_statuses():
    from dsac.params import STATUSES

    old = ("ok", "no_wall", "blocked", "fall", "nonfinite", "flagged", "not_run")
    assert STATUSES[: len(old)] == old and STATUSES[len(old)] == "step_limit"
    # the sweep's orbit-status codes keep theirs too (stored files hold "no_ok_leap" as 7)
    assert S.ORBIT_STATUSES.index("no_ok_leap") == 7
    assert S.ORBIT_STATUSES.index("step_limit") == 8
    assert S.CELL_STATUSES[:2] == ("ok", "analysis_error")
    from dsac.analysis import BASIN_OUTCOMES

    assert BASIN_OUTCOMES[-1] == "step_limit"
    assert "step_limit" in (ROOT / "docs" / "MODEL.md").read_text()


def test_leap_at_max_step_1e_5_is_ok(gait, capsys):
    """`dsac leap --theta -0.387448 --theta-dot 0.371349 --max-step 1e-5` is ok, at the gait
    (the step budget covers the 1.59 stance: 100,000 steps of 1e-5 would cover 1.0 of it)."""
    code, out, _ = _cli(capsys, "leap", "--theta", str(gait[0]), "--theta-dot", str(gait[1]),
                        "--max-step", "1e-5", "--json")
    import json

    d = json.loads(out)
    assert code == 0 and d["status"] == "ok"
    ref = Model().leap(*gait)
    assert d["theta"] == pytest.approx(ref.theta, abs=1e-9)
    assert d["stance_time"] == pytest.approx(ref.stance_time, abs=1e-12)


@pytest.mark.parametrize("release", ["paper", "contact"])
def test_smallest_declared_max_step_reaches_the_release(gait, release):
    """max_step's declared range is (1e-6, 10]: the step budget max(1e5, 2 ceil(span /
    max_step)) covers a stance of steps max_step long, so the smallest max_step works (a paper
    stance of 1.59 needs 1.6e6 steps, ~0.5 s) and agrees with the default."""
    from dsac import Options, Reading
    from dsac.params import OPTION_PARAMS

    lo = OPTION_PARAMS["max_step"].lo
    m = Model(reading=Reading(release=release))
    fine = m.replace(max_step=math.nextafter(lo, 1.0))
    assert isinstance(fine.options, Options)
    a, b = m.leap(*gait), fine.leap(*gait)
    assert b.status == a.status == "ok"
    assert b.theta == pytest.approx(a.theta, abs=1e-8)


def test_step_budget_used_up_is_step_limit_never_ok_or_nonfinite(gait, capsys):
    m = _stiff_model()
    r = m.leap(*gait)
    assert r.status == "step_limit" and math.isnan(r.theta)
    it = m.iterate(*gait, 0.0, 3)
    from dsac.params import STATUSES

    assert [STATUSES[s] for s in it.status_codes] == ["step_limit", "not_run", "not_run"]
    assert it.status == "step_limit"
    code, out, _ = _cli(capsys, "leap", "--theta", str(gait[0]), "--theta-dot", str(gait[1]),
                        "--gamma", "100", "--L-s", "1e-5", "--wall-gap", "6e-6")
    assert "step_limit" in out


def test_classify_a_step_limit_is_failed_not_no_fixed_point():
    """Every start of the search ends at the step limit: nothing is known about the point,
    so the regime is failed (a numerical end), not no_fixed_point (a physical answer)."""
    from dsac.analysis import classify, default_guesses

    m = _stiff_model()
    c = classify(m, guesses=default_guesses(m, 1, n_grid=0), n_transient=10, n_keep=8)
    assert c.regime == "failed" and c.orbit_status == "step_limit"
    assert "step_limit" in c.message


def test_sweep_cell_that_hits_the_step_limit_is_failed():
    """A cell whose leaps use up the step budget is counted in cells_failed with status
    step_limit (the reason in the log), never ok."""
    ds, lines = _run_sweep({"grid": {"A": {"values": [0.8]}}, "fixed": STIFF["params"],
                            "reading": STIFF["reading"],
                            "analysis": {"orbit": {"n_maps": 2, "n_transient": 1},
                                         "climb": {"n": 1, "n_transient": 0}}})
    assert int(ds.status.values[0]) == S.CELL_STATUSES.index("step_limit")
    assert ds.attrs["cells_failed"] == 1
    assert S.ORBIT_STATUSES[int(ds.orbit_status.values[0])] == "step_limit"
    assert any("orbit: a stance used up its step budget (step_limit)" in ln for ln in lines)
    assert "step_limit" in ds.status.attrs["flag_meanings"].split()


def test_sweep_at_max_step_1e_5_finds_the_table_i_gait(gait):
    """The issue's sweep: max_step 1e-5 stored no_fixed_point at Table I with status ok and
    cells_failed 0. Now the leaps reach the release: stable_p1 at the gait."""
    ds, _ = _run_sweep({"grid": {"A": {"values": [0.8]}}, "options": {"max_step": 1e-5},
                        "analysis": {"classify": {"n_transient": 10, "n_keep": 8}}})
    from dsac.analysis import REGIMES

    assert REGIMES[int(ds.regime.values[0])] == "stable_p1"
    assert int(ds.status.values[0]) == 0 and ds.attrs["cells_failed"] == 0
    assert float(ds.theta_star.values[0]) == pytest.approx(gait[0], abs=1e-6)
