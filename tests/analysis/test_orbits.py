"""Forward orbits, period detection, Lyapunov exponents, climb rates and the classification
(dsac.analysis.orbits, dsac.analysis.classification), checked against Newton results and
against plain forward iteration.

Hand-checked points (default reading, Table I unless stated):

* Table I: stable period 1, |lambda| = 0.92993, 0.77317 d_wall per leap;
* A = 1.03: period 1 unstable (lambda = -1.097), stable period 2;
* A = 1.2: period 1 unstable, and the forward orbit ends ``blocked`` (no stable gait);
* with ``blocked_depth`` lifted: period 4 at A = 1.25 and chaos at A = 1.3 (lambda ~ 0.2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dsac import Model, ParameterError, Physical
from dsac.analysis import (
    LYAP_ZERO,
    REGIMES,
    Classification,
    attractor_start,
    classify,
    climb_rate,
    detect_period,
    fixed_point,
    iterate_map,
    lyapunov,
    orbit,
)

GAIT = (-0.3874482286639, 0.3713492566774)


@pytest.fixture(scope="module")
def table1():
    return Model()


def test_regimes_contract():
    assert REGIMES[:7] == ("no_fixed_point", "stable_p1", "unstable_p1_stable_p2", "stable_pk",
                           "quasi_periodic", "chaotic", "failed")
    c = classify(Model())
    assert c.code == REGIMES.index(c.regime)


def test_one_regime_table():
    """Codes are the order (stored in data files); every regime has a label, colour, meaning."""
    from dsac.analysis import regimes as RG

    assert [r.code for r in RG.TABLE] == list(range(len(REGIMES)))
    assert RG.REGIMES == tuple(r.name for r in RG.TABLE) == REGIMES
    assert RG.REGIME_CODE == {name: i for i, name in enumerate(REGIMES)}
    for table in (RG.REGIME_LABEL, RG.REGIME_COLOUR, RG.REGIME_MEANING):
        assert tuple(table) == REGIMES and all(table.values())
    assert all(c.startswith("#") and len(c) == 7 for c in RG.REGIME_COLOUR.values())
    assert tuple(RG.CELL_REGIME_MEANING) == RG.CELL_REGIMES


def test_analysis_reaches_the_kernels_only_through_the_model():
    """No module of dsac.analysis imports dsac.kernels (or anything above the analysis): the
    model layer (a Model, Newton's options, the analysis plumbing) is its one way in."""
    import ast
    import pathlib

    import dsac.analysis

    allowed = {"dsac.params", "dsac.results", "dsac.model", "dsac.model.newton"} | {
        f"dsac.analysis.{p.stem}" for p in pathlib.Path(dsac.analysis.__file__).parent.glob("*.py")}
    for path in pathlib.Path(dsac.analysis.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = "dsac" if node.level == 2 else "dsac.analysis"
                names = ([f"{base}.{node.module}"] if node.module else  # `from . import maps`
                         [f"{base}.{a.name}" for a in node.names])
                assert set(names) <= allowed, (path.name, names)
            elif isinstance(node, ast.Import | ast.ImportFrom):
                mods = ([a.name for a in node.names] if isinstance(node, ast.Import)
                        else [node.module])
                assert not any(m.startswith("dsac") for m in mods), (path.name, mods)


# --------------------------------------------------------------------------------------------
# period detection
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
def test_detect_period_synthetic():
    rng = np.random.default_rng(1)
    base = rng.normal(size=(5, 2))
    for p in (1, 2, 3, 5):
        seq = np.tile(base[:p], (40, 1))
        assert detect_period(seq) == p
        assert detect_period(seq + 1e-9 * rng.normal(size=seq.shape)) == p
    assert detect_period(rng.normal(size=(200, 2))) == 0
    assert detect_period(np.tile(base[:3], (40, 1)), max_period=2) == 0
    # a slowly converging orbit is periodic only to a loose tolerance
    conv = np.array([[(-1) ** i * (1 + 0.9**i), 0.0] for i in range(100)])
    assert detect_period(conv, tol=1e-6) == 0
    assert detect_period(conv, tol=1e-2) == 2
    # 3-D points: the phase wraps
    seq = np.tile([[0.1, 0.2, 2 * math.pi - 1e-12], [0.1, 0.2, 1e-12]], (20, 1))
    assert detect_period(seq) == 1
    assert detect_period(np.array([1.0, np.nan, 1.0])) == 0


# --------------------------------------------------------------------------------------------
# orbits and climb
# --------------------------------------------------------------------------------------------
def test_orbit_table1(table1):
    r = orbit(table1, n_maps=50, n_transient=10)
    assert r.status == "ok" and r.n_ok == 60
    for key in ("theta", "theta_dot", "tau", "climb"):
        assert len(getattr(r, key)) == 50
    assert np.max(np.abs(r.theta - GAIT[0])) < 1e-9
    assert np.max(np.abs(r.theta_dot - GAIT[1])) < 1e-9
    assert np.allclose(r.climb, 0.7731746805, atol=1e-9)


def test_orbit_period2_matches_newton():
    m = Model().replace(A=1.03)
    r = orbit(m, n_maps=100, n_transient=500)
    pts = np.column_stack([r.theta, r.theta_dot])
    assert detect_period(pts) == 2
    fp = fixed_point(m, pts[-1], 2)
    assert fp.ok and fp.period == 2 and fp.stable
    for p in pts[-2:]:
        assert min(np.max(np.abs(p - q)) for q in fp.orbit) < 1e-9


def test_orbit_that_ends():
    r = orbit(Model().replace(A=1.2), n_maps=100, n_transient=100)
    assert r.status == "blocked" and r.n_ok < 200
    assert len(r.theta) == r.n_ok - min(100, r.n_ok)


def test_climb_rate(table1):
    r = climb_rate(table1)
    assert r.n == 50 and r.units == "footnote_1"
    assert r.climb_per_leap == pytest.approx(0.7731746805, abs=1e-9)
    assert r.leap_time == pytest.approx(math.pi, abs=1e-9)  # half a drive period per leap
    # d_wall = 0.045 m, omega = 25 rad/s (gamma 0.03486 with footnote 1's g): one leap in pi/omega s
    omega = table1.omega
    assert r.climb_speed == pytest.approx(0.7731746805 * 0.045 * omega / math.pi, rel=1e-9)
    phys = Model.from_physical(Physical(omega=20.0, d_wall=0.05, g=0.98 * 0.05 / 0.045))
    rp = climb_rate(phys)
    assert rp.units == "physical"
    assert rp.climb_speed == pytest.approx(rp.climb_per_leap * 0.05 * 20.0 / rp.leap_time,
                                              rel=1e-12)


# --------------------------------------------------------------------------------------------
# Lyapunov exponent
# --------------------------------------------------------------------------------------------
def test_lyapunov_at_the_stable_gait(table1):
    fp = fixed_point(table1, GAIT)
    lam = lyapunov(table1, fp.z, n=300, n_transient=0)
    assert lam < 0
    assert lam == pytest.approx(math.log(fp.max_modulus), abs=5e-3)  # log 0.92993 = -0.0726


def test_lyapunov_chaos_against_two_nearby_orbits():
    m = Model().replace(A=1.3, blocked_depth=1e9)
    z0, _p1 = attractor_start(m)
    states, _c, _st, n_ok = iterate_map(m, z0, 400)
    assert n_ok == 400
    z = states[-1]
    lam = lyapunov(m, z, n=200, n_transient=0)
    assert lam > LYAP_ZERO
    # nearby orbits separate: positive exponent. 120 leaps at lam ~ 0.16 is a growth of ~e^19
    # on average; the local stretching varies along the attractor (from this point: 740x after
    # 60 leaps, 2e7x after 120), so the bound asks for far less than the average
    a, _c, _s, na = iterate_map(m, z, 120)
    b, _c, _s, nb = iterate_map(m, z + np.array([1e-9, 0.0]), 120)
    assert na == nb == 120
    sep = np.max(np.abs(a - b), axis=1)
    assert sep[-1] > 1e3 * 1e-9
    assert detect_period(a, tol=1e-6) == 0


# --------------------------------------------------------------------------------------------
# classification
# --------------------------------------------------------------------------------------------
def test_classify_table1(table1):
    c = classify(table1)
    assert isinstance(c, Classification)
    assert c.regime == "stable_p1" and c.period == 1 and c.p2 is None
    assert np.max(np.abs(c.p1.z - np.array(GAIT))) < 1e-9
    assert c.lyapunov == pytest.approx(math.log(0.9299336), abs=1e-6)
    assert c.climb_per_leap == pytest.approx(0.7731746805, abs=1e-9)
    assert "body_crosses_wall" in c.flags  # docs/MODEL.md §7: the body swings past the wall
    # forward iteration agrees
    r = orbit(table1, GAIT + np.array([1e-3, 0.0]), n_maps=20, n_transient=400)
    assert np.max(np.abs(r.theta - c.p1.z[0])) < 1e-8
    d = c.to_dict()
    assert d["regime"] == "stable_p1" and d["p1"]["stable"] is True


def test_classify_period2_agrees_with_iteration():
    m = Model().replace(A=1.03)
    c = classify(m)
    assert c.regime == "unstable_p1_stable_p2" and c.period == 2
    assert c.p1 is not None and not c.p1.stable and c.p1.multipliers[0].real < -1
    assert c.p2 is not None and c.p2.stable and c.p2.period == 2
    assert c.lyapunov == pytest.approx(math.log(c.p2.max_modulus) / 2)
    r = orbit(m, n_maps=40, n_transient=600)
    pts = np.column_stack([r.theta, r.theta_dot])
    assert detect_period(pts) == 2
    assert min(np.max(np.abs(pts[-1] - q)) for q in c.p2.orbit) < 1e-8
    assert c.climb_per_leap == pytest.approx(float(np.mean(r.climb)), abs=1e-8)


def test_classify_period4_and_chaos():
    c4 = classify(Model().replace(A=1.25, blocked_depth=1e9))
    assert c4.regime == "stable_pk" and c4.period == 4 and c4.attractor.stable
    assert c4.lyapunov < 0
    r = orbit(Model().replace(A=1.25, blocked_depth=1e9), n_maps=64, n_transient=800)
    assert detect_period(np.column_stack([r.theta, r.theta_dot])) == 4
    cc = classify(Model().replace(A=1.3, blocked_depth=1e9))
    assert cc.regime == "chaotic" and cc.period == 0 and cc.lyapunov > LYAP_ZERO
    assert cc.p1 is not None and not cc.p1.stable


def test_classify_without_a_gait_never_raises():
    c = classify(Model().replace(A=1.2))  # unstable period 1, orbit ends blocked
    assert c.regime == "unstable_no_attractor" and c.orbit_status == "blocked"
    assert c.p1 is not None and not c.p1.stable and c.period == 0
    c = classify(Model().replace(A=0.02))  # every leap blocked
    assert c.regime == "no_fixed_point" and c.p1 is None
    c = classify(Model().replace(flight_limit=0.1))  # the tip never reaches the other wall
    assert c.regime == "no_fixed_point"
    with pytest.raises(ParameterError, match=r"guesses\[0\] = .* is not a state"):
        classify(Model(), guesses=[("not", "numbers")])  # bad input: refused before any work


def test_classify_warm_start(table1):
    near = classify(table1.replace(A=0.81))
    c = classify(table1, warm=near)
    assert c.regime == "stable_p1"
    assert np.max(np.abs(c.p1.z - np.array(GAIT))) < 1e-9
    c2 = classify(Model().replace(A=1.031), warm=classify(Model().replace(A=1.03)))
    assert c2.regime == "unstable_p1_stable_p2"
    c3 = classify(table1, warm=near.p1)  # a FixedPoint works too
    assert c3.regime == "stable_p1"
