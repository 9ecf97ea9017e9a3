"""The period-2 search of the Neimark-Sacker scan (dsac.reproduction.neimark): P2 is looked
for at every doubling of every P1 branch, stable or not, on both sides, and followed back to
its birth as well as on."""

import pytest

from dsac.analysis import follow, preferred_p1
from dsac.reproduction import neimark as NS

FIXED_06 = {"omega": 25.0, "l_s": 0.8, "leg_com": 0.6, "J_Bs": 0.0}


@pytest.fixture(scope="module")
def rows_06():
    """leg_com 0.6 along A at omega 25 (the audit's blind spot), A from 1.0 to 1.3."""
    scan = {"param": "A", "start": 1.0, "stop": 1.3, "ls_mode": "L_s_fixed", "fixed": FIXED_06}
    return NS.run_scan(scan, n_steps=20)


def test_the_p1_doubles_after_it_lost_stability(rows_06):
    """The P1 loses stability through a complex pair at A = 1.0983 and then a real multiplier
    crosses -1 at A = 1.1407 while the other is outside the circle: a doubling of an unstable
    P1, which the continuation's stability boundaries do not show."""
    make = NS.family("A", FIXED_06)
    p1 = preferred_p1(make(1.0), wide=True)
    cont = follow(make, 1.0, 1.3, p1.z, 20, 1e-4)
    assert [b.kind for b in cont.boundaries] == ["neimark_sacker"]
    (v_pd,) = NS.doublings(make, cont)
    assert v_pd == pytest.approx(1.1407, abs=2e-4)
    at = preferred_p1(make(v_pd + 0.005), [p1.z])
    assert at.max_modulus > 1.05  # the other multiplier is outside the circle


def test_the_p2_born_there_gains_stability_through_a_complex_pair(rows_06):
    """The audit's P2 (outside check: its complex pair crosses the circle at A = 1.1496)."""
    p2 = [r for r in rows_06 if r["orbit"] == "P2"]
    assert len(p2) == 1
    (r,) = p2
    assert r["born_at"] == pytest.approx(1.1407, abs=2e-4)
    assert r["start"] == pytest.approx(r["born_at"], abs=0.01)  # followed back to its birth
    assert r["ns_direction"] == "gains_stability"
    assert r["ns_value"] == pytest.approx(1.1496, abs=3e-4)
    assert r["ns_angle_deg"] == pytest.approx(19.5, abs=0.5)
    assert r["criticality"] == "subcritical" and r["l1"] > 0
    assert "tension_stance" in r["ns_flags"]  # the wall pulls: not an admissible gait


def test_a_doubling_of_a_stable_p1_is_still_followed():
    """Table I's layout along A: the stable P1 doubles at A = 1.0053 and its P2 is found."""
    fixed = {"omega": 25.0, "l_s": 0.8, "leg_com": 1.0, "J_Bs": 0.0}
    scan = {"param": "A", "start": 0.9, "stop": 1.2, "ls_mode": "L_s_fixed", "fixed": fixed}
    rows = NS.run_scan(scan, n_steps=15)
    p2 = [r for r in rows if r["orbit"] == "P2"]
    assert p2 and p2[0]["born_at"] == pytest.approx(1.0053, abs=2e-4)
    assert p2[0]["boundaries"].startswith("lost at 1.11")  # blocked_depth 0.1 (§1, claim 8)
