"""Fixed points of P^k, multipliers and continuation (dsac.analysis: fixed_points, jacobians,
continuation), against the SciPy reference map, docs/MODEL.md §10 and brute force.

Numbers used below (default reading, release "paper", Table I unless stated):

* the period-1 gait (docs/MODEL.md §10): (-0.387448, 0.371349), multipliers -0.83504 +- 0.40925i;
* it loses stability by period doubling at A ~ 1.0053;
* at A = 1.03 the stable period-2 orbit passes through (-0.5937077, 0.4495963);
* with ``blocked_depth`` lifted, the doubling cascade continues: period 4 at A = 1.25,
  period 8 at A = 1.28.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import GAIT_4

from dsac import Model, Reading
from dsac.analysis import (
    CLASSIFY_P2_OFFSETS,
    P2_OFFSETS,
    TABLE_I_GAIT,
    FixedPoint,
    attractor_start,
    continuation,
    default_guesses,
    diff,
    find_fixed_points,
    fixed_point,
    follow,
    iterate_map,
    jacobian,
    least_stable_direction,
    nudge,
    orbit_jacobians,
    p2_near,
    pad,
    power_map,
    preferred_p1,
)
from dsac.analysis.fixed_points import AVOID_TOL, first_orbit

P2_POINT = (-0.5937077, 0.4495963)  # on the stable period-2 orbit at A = 1.03


@pytest.fixture(scope="module")
def table1():
    return Model()


@pytest.fixture(scope="module")
def fp1(table1):
    fp = fixed_point(table1, GAIT_4)
    assert fp.status == "ok"
    return fp


@pytest.fixture(scope="module")
def reference():
    """The SciPy reference map's Newton solution at Table I (independent code)."""
    from dsac.reference import reference_fixed_point, reference_leap

    z, jac, eig = reference_fixed_point([*GAIT_4])
    climb = reference_leap(float(z[0]), float(z[1]), 0.0)["climb"]
    return z, jac, eig, climb


# --------------------------------------------------------------------------------------------
# the Table I gait
# --------------------------------------------------------------------------------------------
def test_table1_against_reference(fp1, reference):
    z, _jac, eig, climb = reference
    assert np.max(np.abs(fp1.z - z)) <= 1e-8
    mine = sorted(fp1.multipliers, key=lambda v: v.imag)
    theirs = sorted(eig, key=lambda v: v.imag)
    assert np.max(np.abs(np.array(mine) - np.array(theirs))) <= 1e-8
    assert abs(fp1.climb_per_leap - climb) <= 1e-8


def test_table1_is_a_fixed_point(table1, fp1):
    r = table1.map(fp1.z)
    assert r.status == "ok"
    assert np.max(np.abs(r.z - fp1.z)) <= 1e-10
    assert r.climb == pytest.approx(fp1.climb_per_leap, abs=1e-12)


def test_table1_model_md_values(gait, fp1):
    """docs/MODEL.md §10 to its printed digits."""
    assert round(float(fp1.z[0]), 6) == gait[0]
    assert round(float(fp1.z[1]), 6) == gait[1]
    lam = sorted(fp1.multipliers, key=lambda v: v.imag)
    assert round(lam[1].real, 5) == -0.83504 and round(lam[1].imag, 5) == 0.40925
    assert round(lam[0].imag, 5) == -0.40925
    assert round(float(fp1.moduli[0]), 5) == 0.92993
    assert fp1.stable and fp1.period == 1
    assert fp1.climb_per_leap == pytest.approx(0.7731747, abs=1e-7)


def test_forward_differences_and_step(gait_4, table1, fp1):
    """The paper's forward differences agree with central ones to O(step)."""
    fwd = fixed_point(table1, gait_4, jacobian="forward")
    assert fwd.ok
    assert np.max(np.abs(fwd.z - fp1.z)) <= 1e-10  # the root does not depend on the Jacobian
    assert np.max(np.abs(np.sort_complex(fwd.multipliers)
                         - np.sort_complex(fp1.multipliers))) < 1e-5
    for h in (1e-5, 1e-7):
        j = jacobian(table1, fp1.z, step=h)
        assert np.max(np.abs(j - fp1.jacobian)) < 1e-6


def test_to_dict_keys(fp1):
    d = fp1.to_dict()
    for key in ("theta", "theta_dot", "tau", "period", "multipliers", "moduli", "stable",
                "climb_per_leap", "status"):
        assert key in d
    assert d["tau"] == 0.0
    assert d["multipliers"][0] == [fp1.multipliers[0].real, fp1.multipliers[0].imag]
    assert isinstance(d["stable"], bool)


def test_default_guesses_find_the_gait(table1, fp1):
    fps = find_fixed_points(table1, 1)
    assert fps and fps[0].stable
    assert np.max(np.abs(fps[0].z - fp1.z)) < 1e-9
    assert len(default_guesses(table1, 1)) > 5


# --------------------------------------------------------------------------------------------
# failures never raise
# --------------------------------------------------------------------------------------------
def test_leap_failed_status():
    m = Model().replace(A=0.02)  # the tip cannot leave the wall: every leap is blocked
    fp = fixed_point(m, TABLE_I_GAIT)
    assert isinstance(fp, FixedPoint)
    assert fp.status == "leap_failed" and fp.leap_status == "blocked"
    assert not fp.stable and fp.multipliers.size == 0 and math.isnan(fp.climb_per_leap)
    assert fp.to_dict()["status"] == "leap_failed"


def test_no_convergence_status(table1):
    fp = fixed_point(table1, (-0.2, 0.1), max_iter=1)
    assert fp.status == "no_convergence" and fp.iterations == 1


def test_bad_arguments_raise(table1):
    with pytest.raises(ValueError):
        fixed_point(table1, (0.1, 0.2, 0.3))  # 3 components for the 2-D map
    with pytest.raises(ValueError):
        fixed_point(table1, TABLE_I_GAIT, period=0)
    with pytest.raises(ValueError):
        jacobian(table1, TABLE_I_GAIT, method="backward")


# --------------------------------------------------------------------------------------------
# period 2 and higher
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def a103():
    return Model().replace(A=1.03)


def test_period2_is_a_fixed_point_of_p2_not_p(a103):
    fp = fixed_point(a103, P2_POINT, 2)
    assert fp.ok and fp.period == 2 and fp.stable
    p2, _c, st = power_map(a103, fp.z, 2)
    assert st == 0 and np.max(np.abs(p2 - fp.z)) <= 1e-10
    p1, _c, _st = power_map(a103, fp.z, 1)
    assert np.max(np.abs(p1 - fp.z)) > 0.1
    assert np.max(np.abs(p1 - fp.orbit[1])) <= 1e-10  # the orbit's second point
    # the climb alternates; its mean over the two leaps
    _s, climbs, _st, _n = iterate_map(a103, fp.z, 2)
    assert fp.climb_per_leap == pytest.approx(float(np.mean(climbs)), abs=1e-12)
    assert abs(climbs[0] - climbs[1]) > 0.1


def test_period2_multipliers_are_product_eigenvalues(a103):
    """Multipliers of P^2 = eigenvalues of J(z1) J(z0), either order, and chain=True."""
    fp = fixed_point(a103, P2_POINT, 2)
    j0, j1 = orbit_jacobians(a103, fp.orbit)
    want = np.sort_complex(fp.multipliers)
    for prod in (j1 @ j0, j0 @ j1, jacobian(a103, fp.z, 2, chain=True)):
        got = np.sort_complex(np.linalg.eigvals(prod).astype(complex))
        assert np.max(np.abs(got - want)) < 1e-6
    # the other point of the orbit has the same multipliers
    other = fixed_point(a103, fp.orbit[1], 2)
    assert np.max(np.abs(np.sort_complex(other.multipliers) - want)) < 1e-6


def test_minimal_period_reported(gait_4, table1, fp1, a103):
    """A period-1 point found while solving P^2 (or P^4) is reported as period 1."""
    for k in (2, 4):
        fp = fixed_point(table1, gait_4, k)
        assert fp.ok and fp.period == 1 and fp.requested_period == k
        assert np.max(np.abs(fp.z - fp1.z)) < 1e-9
    fp = fixed_point(a103, P2_POINT, 10)  # a period-2 orbit solves P^10 too
    assert fp.ok and fp.period == 2 and fp.orbit.shape == (2, 2)


def test_find_period2_with_unstable_p1(a103):
    """The paper's top-right region: period 1 unstable together with a stable period 2."""
    fps = find_fixed_points(a103, 2)
    by_period = {f.period: f for f in fps}
    assert set(by_period) >= {1, 2}
    assert by_period[2].stable and not by_period[1].stable
    assert fps[0].stable  # sorted stable first
    lam = by_period[1].multipliers[0]
    assert abs(lam.imag) < 1e-12 and lam.real < -1.0
    # deduplicated: the same orbit from both of its points is one orbit
    again = find_fixed_points(a103, 2, [P2_POINT, by_period[2].orbit[1], P2_POINT])
    assert len(again) == 1 and again[0].period == 2


@pytest.mark.parametrize(("A", "k"), [(1.25, 4), (1.28, 8)])
def test_period4_and_8_of_the_cascade(A, k):
    m = Model().replace(A=A, blocked_depth=1e9)
    z0, p1 = attractor_start(m)  # the unstable period-1 point, nudged off it
    assert p1 is not None and not p1.stable
    states, _c, st, n_ok = iterate_map(m, z0, 600)  # settle on the attractor
    assert n_ok == 600
    fp = fixed_point(m, states[-1], k)
    assert fp.ok and fp.period == k and fp.stable
    pk, _c, _st = power_map(m, fp.z, k)
    assert np.max(np.abs(pk - fp.z)) <= 1e-10
    half, _c, _st = power_map(m, fp.z, k // 2)
    assert np.max(np.abs(half - fp.z)) > 1e-3
    prod = np.eye(2)
    for jj in orbit_jacobians(m, fp.orbit):
        prod = jj @ prod
    got = np.sort_complex(np.linalg.eigvals(prod).astype(complex))
    assert np.max(np.abs(got - np.sort_complex(fp.multipliers))) < 1e-5


def test_contact_release_3d_map():
    m = Model(reading=Reading(release="contact"))
    fp = fixed_point(m, (-0.2, 0.35, 0.3))
    assert fp.ok and fp.z.size == 3 and fp.multipliers.size == 3
    r = m.map(fp.z)
    assert r.status == "ok" and np.max(np.abs(r.z - fp.z)) <= 1e-10
    # the release is a section of the flow: one multiplier is ~0
    assert min(fp.moduli) < 1e-6
    assert fp.to_dict()["tau"] == pytest.approx(float(fp.z[2]))


# --------------------------------------------------------------------------------------------
# continuation
# --------------------------------------------------------------------------------------------
def test_continuation_finds_the_period_doubling(table1):
    c = continuation(table1, "A", 0.9, 1.1, n_steps=20, guess=TABLE_I_GAIT, tol=1e-4)
    assert len(c.boundaries) == 1
    b = c.boundaries[0]
    assert b.kind == "period_doubling" and b.direction == "loses_stability"
    assert b.value == pytest.approx(1.0053, abs=1e-3)
    assert b.bracket[1] - b.bracket[0] <= 1e-4
    lam = b.multipliers[0]
    assert abs(lam + 1.0) < 1e-2 and abs(lam.imag) < 1e-9
    assert len(c.values) == 21 and len(c.points) == 21
    assert c.points[0].stable and not c.points[-1].stable

    # brute force: the largest modulus on a fine scan crosses 1 inside the bracket
    values = np.linspace(1.000, 1.010, 21)
    guess = c.points[10].z
    mods = []
    for v in values:
        fp = fixed_point(table1.replace(A=float(v)), guess)
        assert fp.ok and fp.period == 1
        guess = fp.z
        mods.append(fp.max_modulus)
    mods = np.array(mods)
    i = int(np.argmax(mods > 1.0))
    assert i > 0 and np.all(mods[:i] < 1.0) and np.all(mods[i:] > 1.0)
    a_cross = np.interp(1.0, mods[i - 1: i + 1], values[i - 1: i + 1])
    assert abs(a_cross - b.value) < 1e-4
    # the critical multiplier is real and crosses -1 there
    fp = fixed_point(table1.replace(A=float(values[i])), guess)
    assert fp.multipliers[0].real < -1.0 and abs(fp.multipliers[0].imag) < 1e-12


def test_continuation_in_omega_and_bad_values(table1):
    c = continuation(table1.replace(A=0.9), "omega", 25.0, 45.0, n_steps=8)
    assert [b.kind for b in c.boundaries] == ["period_doubling"]
    assert c.boundaries[0].value == pytest.approx(33.59, abs=0.02)
    from dsac import ParameterError

    with pytest.raises(ParameterError):
        continuation(table1, "A", 0.5, 0.0, n_steps=4)
    with pytest.raises(ValueError):
        continuation(table1, "A", 0.5, 0.6, n_steps=0)


def test_continuation_reports_a_lost_branch():
    """The period-2 orbit ends near A = 1.114 where its tip digs into the wall it leaves."""
    m = Model().replace(A=1.05)
    c = continuation(m, "A", 1.05, 1.15, n_steps=10, guess=(-0.67, 0.46), period=2)
    assert c.points[0].period == 2
    ends = [b for b in c.boundaries if b.direction == "ends"]
    assert len(ends) == 1 and ends[0].kind == "lost"
    assert 1.10 < ends[0].value < 1.12
    assert all(not p.ok for p in c.points[7:])  # from A = 1.12 on


# --------------------------------------------------------------------------------------------
# the shared helpers: pad, the least stable direction, the P1 and P2 searches, follow
# --------------------------------------------------------------------------------------------
def test_pad_and_diff():
    paper, contact = Model(), Model(reading=Reading(release="contact"))
    assert pad(contact, (0.1, 0.2)).tolist() == [0.1, 0.2, 0.0]
    assert pad(contact, (0.1, 0.2, 0.3)).tolist() == [0.1, 0.2, 0.3]
    assert pad(paper, (0.1, 0.2, 0.3)).tolist() == [0.1, 0.2]
    d = diff(np.array([0.0, 0.0, 2 * math.pi - 1e-3]), np.array([0.0, 0.0, 1e-3]))
    assert d[2] == pytest.approx(-2e-3, abs=1e-12)  # the phase wraps


def test_least_stable_direction():
    jac = np.array([[-1.2, 0.0], [0.0, 0.5]])
    assert np.abs(least_stable_direction(jac)).tolist() == [1.0, 0.0]
    assert np.abs(least_stable_direction(jac, 0.45)).tolist() == [0.0, 1.0]


def test_nudge_and_p2_near(fp1, a103):
    assert np.array_equal(nudge(fp1), fp1.z)  # stable: not moved
    assert p2_near(a103, fp1) is None and p2_near(a103, None) is None
    p1 = preferred_p1(a103)
    assert p1 is not None and not p1.stable and p1.multipliers[0].real < -1.0
    moved = nudge(p1, 1e-3)
    assert np.linalg.norm(moved - p1.z) == pytest.approx(1e-3, rel=1e-9)
    # the period-2 orbit lies 0.15 along the critical eigenvector: classify's wider offsets
    # reach it, p2_near's default ones (the reproduction study's) do not
    assert p2_near(a103, p1) is None
    p2 = p2_near(a103, p1, CLASSIFY_P2_OFFSETS, max_iter=15)
    assert p2 is not None and p2.period == 2 and p2.stable
    assert min(np.max(np.abs(p - np.array(P2_POINT))) for p in p2.orbit) < 1e-6
    assert P2_OFFSETS == CLASSIFY_P2_OFFSETS[:4]


def test_first_orbit_is_the_loop_over_guesses(gait, a103):
    """first_orbit (one numba call over all guesses) = fixed_point per guess in turn: the same
    first guess that converges to the period asked for, the same point to the bit; none: -1."""
    guesses = [(5.0, 5.0), (-0.2, 0.2), (-0.45, 0.45), gait, (-0.6, 0.6)]
    for period in (1, 2):
        want = next(((i, f) for i, f in ((i, fixed_point(a103, g, period, max_iter=20))
                                        for i, g in enumerate(guesses))
                     if f.ok and f.period == period), (-1, None))
        for first in (0, 1, 3):
            i, f = first_orbit(a103, guesses, period, first, max_iter=20)
            w = want if want[0] >= first else next(
                ((j, g) for j, g in ((j, fixed_point(a103, guesses[j], period, max_iter=20))
                                     for j in range(first, len(guesses)))
                 if g.ok and g.period == period), (-1, None))
            assert i == w[0]
            if i >= 0:
                assert np.array_equal(f.z, w[1].z) and f.iterations == w[1].iterations
                assert np.array_equal(f.multipliers, w[1].multipliers) and f.flags == w[1].flags
            else:
                assert f is None
    assert first_orbit(a103, guesses, 1, len(guesses)) == (-1, None)
    assert first_orbit(a103, [(5.0, 5.0)], 1) == (-1, None)  # its leap fails: no orbit


def test_a_search_gives_up_a_crawling_start(table1):
    """In a search over several starts a solve that crawls (3 steps in a row damped below 1/16)
    gives way to the next start; a single fixed_point from the same guess crawls on to the
    root. At A = 0.1, omega = 10 rad/s the start (0.2, -0.2) converges in 13 iterations alone."""
    m = table1.replace(A=0.1, omega=10.0)
    alone = fixed_point(m, (0.2, -0.2), 1, max_iter=25)
    assert alone.ok and alone.iterations == 13 and alone.residual < 1e-11
    assert first_orbit(m, [(0.2, -0.2)], 1, max_iter=25) == (-1, None)
    i, f = first_orbit(m, [(0.2, -0.2), (0.1, -0.2)], 1, max_iter=25)
    other = fixed_point(m, (0.1, -0.2), 1, max_iter=25)
    assert i == 1 and np.array_equal(f.z, other.z) and f.iterations == other.iterations == 8
    # the same point, from the start that does not crawl
    assert np.max(np.abs(f.z - alone.z)) < 1e-9


def test_p2_search_stops_when_it_returns_to_p1(a103):
    """p2_near's searches that head back to the unstable P1 stop there (status reached_avoid,
    no more iterations, no polish on P^1) and p2_near's answers are those of the full searches:
    the offsets that return to P1 end at P1 (period 1) without ``avoid`` too, and the one that
    finds the period-2 orbit finds the same orbit, to the bit."""
    p1 = preferred_p1(a103)
    vec = least_stable_direction(p1.jacobian, p1.multipliers[0])
    returned = 0
    for c in CLASSIFY_P2_OFFSETS:
        full = fixed_point(a103, p1.z + c * vec, 2, max_iter=15)
        short = fixed_point(a103, p1.z + c * vec, 2, max_iter=15, avoid=p1.z)
        if short.status == "reached_avoid":
            returned += 1
            assert full.ok and full.period == 1 and np.max(np.abs(full.z - p1.z)) < 1e-9
            assert short.iterations <= full.iterations  # and no polish on P^1 after
            assert np.max(np.abs(short.z - p1.z)) < AVOID_TOL
        else:
            assert short.status == full.status and short.period == full.period
            assert np.array_equal(short.z, full.z) and short.iterations == full.iterations
    assert returned >= 2  # the small offsets fall back to P1 (measured: 4 of 6)
    p2 = p2_near(a103, p1, CLASSIFY_P2_OFFSETS, max_iter=15)
    assert p2 is not None and min(np.max(np.abs(p - np.array(P2_POINT))) for p in p2.orbit) < 1e-6


def test_preferred_p1_prefers_the_stable_climbing_gait(gait_4, table1, fp1):
    fp = preferred_p1(table1, [None, gait_4])
    assert fp.stable and np.max(np.abs(fp.z - fp1.z)) < 1e-9
    # at A = 0.1 only the wide scan finds a period-1 point, and it descends
    assert preferred_p1(table1.replace(A=0.1)) is None
    low = preferred_p1(table1.replace(A=0.1), wide=True)
    assert low.period == 1 and low.climb_per_leap < 0


def test_follow_a_family(table1):
    c = follow(lambda a: table1.replace(A=a), 0.95, 1.05, TABLE_I_GAIT, 4, 1e-3)
    assert [b.kind for b in c.boundaries] == ["period_doubling"]
    assert c.boundaries[0].value == pytest.approx(1.0053, abs=2e-3)
