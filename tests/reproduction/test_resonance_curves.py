"""The 1:2 resonance of P1 read off its doubling and Neimark-Sacker curves in (A, leg_com):
at omega 25 and 60 rad/s it is the audit's point and the direct Newton solution's, on both
curves; tests/data/reproduction/resonance_curves.csv.gz (the numbers docs/REPRODUCTION.md §9
quotes) is what the code writes, its omega-25 rows recomputed."""

from __future__ import annotations

import csv
import gzip
from pathlib import Path

import pytest

from dsac.reproduction import resonance_curves as RC
from dsac.reproduction.resonance import AUDIT_1TO2

ROOT = Path(__file__).resolve().parents[2]
COPY = ROOT / "tests" / "data" / "reproduction" / "resonance_curves.csv.gz"


@pytest.fixture(scope="module")
def pd25():
    return RC.curve_1to2(25.0, 0.0, "pd", RC.PD_SEED_LEG_COM)


@pytest.mark.parametrize("omega", [25.0, 60.0])
def test_the_doubling_curves_1to2_point_is_the_audits(omega):
    r = RC.curve_1to2(omega, 0.0, "pd", RC.PD_SEED_LEG_COM)
    assert r["status"] == "ok" and "1:2" in r["specials"].split()
    lc, a = AUDIT_1TO2[(omega, 0.0)]
    assert r["leg_com"] == pytest.approx(lc, abs=1e-4)  # the audit quotes 4 decimals
    assert r["A"] == pytest.approx(a, abs=1e-4)
    # both multipliers -1 there
    assert (r["mult1_re"], r["mult2_re"]) == (pytest.approx(-1, abs=1e-4),) * 2
    # and Newton on tr J = -2, det J = 1 from the curve's point stays on it
    assert abs(r["d_newton_leg_com"]) < 1e-7 and abs(r["d_newton_A"]) < 1e-7


def test_the_neimark_sacker_curve_meets_the_doubling_curve_there(pd25):
    ns = RC.curve_1to2(25.0, 0.0, "ns", pd25["leg_com"] - RC.NS_OFFSET)
    assert ns["status"] == "ok"
    assert ns["seed_leg_com"] < pd25["leg_com"]  # seeded off the point, found it again
    assert ns["leg_com"] == pytest.approx(pd25["leg_com"], abs=1e-7)
    assert ns["A"] == pytest.approx(pd25["A"], abs=1e-7)


def test_the_copy_is_what_the_code_writes(pd25, tmp_path):
    from dsac.reproduction.search import write_table

    with gzip.open(COPY, "rt", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [(r["omega"], r["J_Bs"], r["curve"]) for r in rows[:2]] == [("25", "0", "pd"),
                                                                      ("25", "0", "ns")]
    assert len(rows) == 2 * 9 and rows[0].keys() == set(RC.CURVE_COLUMNS)
    write_table([pd25], tmp_path / "one.csv", RC.CURVE_COLUMNS)
    with open(tmp_path / "one.csv", newline="", encoding="utf-8") as f:
        (fresh,) = list(csv.DictReader(f))
    assert fresh == rows[0]
