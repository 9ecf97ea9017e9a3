"""Whether the P1 at the 1:2 point read off its curves is a gait: at omega 25 rad/s it is not
(the wall would have to pull, and the tip needs friction far above MU_MAX), and the table
docs/REPRODUCTION.md §9 reads (tests/data/reproduction/resonance_curves.csv.gz) says so of
every 1:2 point it lists."""

from __future__ import annotations

import csv
import gzip
from pathlib import Path

from dsac.params import MU_MAX
from dsac.reproduction import resonance_curves as RC

ROOT = Path(__file__).resolve().parents[2]
COPY = ROOT / "tests" / "data" / "reproduction" / "resonance_curves.csv.gz"


def test_the_1to2_gait_at_omega_25_is_not_a_gait():
    r = RC.curve_1to2(25.0, 0.0, "pd", RC.PD_SEED_LEG_COM)
    assert r["status"] == "ok" and r["admissible"] == "false"
    assert r["inadmissible_why"].split() == ["tension_landing", "tension_stance", "friction"]
    assert r["friction_demand"] > 100 * MU_MAX and r["max_lambda_n"] > 0.0  # the wall pulls
    assert 0 <= r["admissible_points"] <= r["points"]


def test_every_1to2_point_of_the_table_says_whether_it_is_a_gait():
    with gzip.open(COPY, "rt", newline="", encoding="utf-8") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    assert len(rows) == 16
    for r in rows:
        why = r["inadmissible_why"].split()
        assert r["admissible"] == ("true" if not why else "false")
        assert ("friction" in why) == (float(r["friction_demand"]) > MU_MAX)
        assert ("tension_stance" in why or "tension_landing" in why) <= (
            float(r["max_lambda_n"]) > 0.0)
