"""The torus test of the Neimark-Sacker scan (dsac.reproduction.torus): periodic orbits, up
to max_period, are told from quasi-periodic ones, and the test runs long enough."""

import pytest

from dsac.analysis import preferred_p1
from dsac.reproduction import torus as T
from dsac.reproduction.neimark import family

W_055 = {"A": 0.8, "l_s": 0.8, "leg_com": 0.55, "J_Bs": 0.0}


def _test(fixed, param, value):
    make = family(param, fixed)
    return T.torus_test(make, value, preferred_p1(make(value), wide=True).z, 1)


def test_the_leaps_grow_with_one_over_ln_modulus():
    assert T.torus_leaps(0.99) == T.TORUS_LEAPS_MIN
    assert T.torus_leaps(1.0 + 3.5e-4) == pytest.approx(20.0 / 3.5e-4, rel=1e-3)
    assert T.torus_leaps(1.0 + 1e-6) == T.TORUS_LEAPS_MAX
    assert T.TORUS_GAP_DEG == pytest.approx(360 / 128)


def test_a_stable_p2_next_to_the_unstable_p1_is_not_a_torus():
    """leg_com 0.6, omega 25, A 1.1583: the orbit settles on the stable P2 (|lambda| 0.9986)."""
    r = _test({"omega": 25.0, "l_s": 0.8, "leg_com": 0.6, "J_Bs": 0.0}, "A", 1.1583)
    assert r["torus"].startswith("periodic") and r["period"] == 2


def test_quasi_periodic_just_past_the_leg_com_055_bifurcation():
    """44.5 rad/s, 2.2 rad/s past the Neimark-Sacker at 42.31: |lambda| - 1 = 3.5e-4, so the
    test runs 20 / 3.5e-4 ~ 57000 leaps; the orbit fills a curve turning 0.397 per leap (arg
    lambda = 143 deg at the bifurcation)."""
    r = _test(W_055, "omega", 44.514)
    assert r["leaps"] == pytest.approx(57000, rel=0.01) and r["leaps_ok"] == r["leaps"]
    assert r["torus"].startswith("quasi-periodic")
    assert r["gap_deg"] < T.TORUS_GAP_DEG
    assert r["rotation"] == pytest.approx(0.3974, abs=1e-3)
    assert r["d_last"] == pytest.approx(0.0868, abs=1e-3)


def test_locked_to_period_5_at_53_rad_s():
    """53.3 rad/s: the curve has locked to a stable 5-cycle (rotation ~ 2/5), which the orbit
    has not yet reached to 1e-6 in 20000 leaps: Newton on P^5 from its last point finds it."""
    r = _test(W_055, "omega", 53.314)
    assert r["torus"].startswith("periodic (locked") and r["period"] == 5
    assert r["rotation"] == pytest.approx(0.4, abs=2e-3)
