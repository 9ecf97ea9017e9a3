"""The 1:2 resonance of P1 (dsac.reproduction.resonance): both multipliers -1, solved by
Newton's method in (leg_com, A) at fixed omega, against the independent audit's value."""

import math
import re
from pathlib import Path

import pytest

from dsac.reproduction import resonance as RS

#: the audit quotes 4 decimals and its outside model agrees with ours to 5-6 digits: 2e-4
TOL = 2e-4


def test_the_1to2_point_at_25_rad_s_is_the_audits():
    r = RS.solve_1to2(25.0)
    assert r["status"] == "ok" and r["residual"] < RS.TOL_1TO2
    lc, a = RS.AUDIT_1TO2[(25.0, 0.0)]
    assert r["leg_com"] == pytest.approx(lc, abs=TOL)
    assert r["A"] == pytest.approx(a, abs=TOL)
    for lam in r["multipliers"]:  # a double multiplier -1 (split ~ sqrt(residual))
        assert abs(lam + 1) < 1e-5
    assert "tension_stance" in r["flags"]


def test_no_p1_at_a_bad_guess_is_a_status():
    r = RS.solve_1to2(25.0, guess=(0.3, 0.05))
    assert r["status"] != "ok"
    assert not math.isfinite(r.get("A", math.nan))


def test_the_documented_row_at_25_rad_s_is_the_computed_one():
    """docs/REPRODUCTION.md §9 prints the 1:2 table of resonance_1to2.csv; its omega-25 row
    holds the point this code computes (5 decimals)."""
    doc = (Path(__file__).resolve().parents[2] / "docs" / "REPRODUCTION.md").read_text("utf-8")
    doc = re.sub(r"<!--.*?-->", "", doc)  # the cells' data markers (tests/docs/test_doc_numbers.py)
    row = next(line for line in doc[doc.index("**The 1:2 resonance.**"):].splitlines()
               if line.startswith("| 25 | 0 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    r = RS.solve_1to2(25.0)
    assert float(cells[2]) == pytest.approx(r["leg_com"], abs=5e-6)
    assert float(cells[3]) == pytest.approx(r["A"], abs=5e-6)
