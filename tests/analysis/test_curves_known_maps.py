"""The generic curve continuation (dsac.analysis.curves) on maps whose bifurcation curves are
known in closed form: the Hénon map's fold and period-doubling curves with their 1:1 and 1:2
points, and the Neimark-Sacker curve of a delayed logistic map with an added constant."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dsac.analysis.curve_tests import SPECIAL_KINDS, compound2, condition, ns_kappa
from dsac.analysis.curves import SmoothMap, continue_map


def _henon() -> SmoothMap:
    """x' = 1 - a x^2 + y, y' = b x; parameters (a, b)."""
    return SmoothMap(lambda x, p: np.array([1 - p[0] * x[0] ** 2 + x[1], p[1] * x[0]]),
                     lambda x, p: np.array([[-2 * p[0] * x[0], 1.0], [p[1], 0.0]]), ("a", "b"))


def _logistic() -> SmoothMap:
    """The delayed logistic map with a constant: x' = r x (1 - y) + c, y' = x; (r, c). Its
    fixed point is x = y with det J = r x, so the NS curve (r x = 1) is c = 2 / r - 1, with
    tr J = r - 1: kappa = (r - 1) / 2 (1:1 at r = 3, 1:4 at r = 1); c = 0: r = 2."""
    return SmoothMap(lambda x, p: np.array([p[0] * x[0] * (1 - x[1]) + p[1], x[0]]),
                     lambda x, p: np.array([[p[0] * (1 - x[1]), -p[0] * x[0]], [1.0, 0.0]]),
                     ("r", "c"))


BOUNDS = ((-5.0, 10.0), (-1.5, 1.2))


@pytest.mark.parametrize("kind, a0, closed", [
    ("fold", -0.1, lambda b: -(1 - b) ** 2 / 4),
    ("pd", 0.35, lambda b: 3 * (1 - b) ** 2 / 4),
])
def test_henon_curve_matches_the_closed_form(kind, a0, closed):
    c = continue_map(_henon(), kind, 1, [0.5, 0.15], [a0, 0.3], bounds=BOUNDS, step=0.05,
                     direction="both", max_points=300)
    a, b = c.values.T
    assert len(c) > 100 and c.kind == kind and c.params == ("a", "b")
    assert np.max(np.abs(a - closed(b))) < 1e-8
    assert b.min() == pytest.approx(BOUNDS[1][0], abs=1e-6)  # one end at the bound b = -1.5
    assert "bound" in (c.status, c.status_first)
    # the fixed point and the multiplier along it
    f = _henon()
    for i in range(0, len(c), 25):
        xk, jac, _ok = f.power(c.z[i], c.values[i], 1)
        assert np.max(np.abs(xk - c.z[i])) < 1e-9
        own = -1.0 if kind == "pd" else 1.0
        assert np.min(np.abs(c.multipliers[i] - own)) < 1e-8
    assert np.all(c.residual < 1e-9)


@pytest.mark.parametrize("kind, label, where", [("pd", "1:2", (3.0, -1.0)),
                                                ("fold", "1:1", (-1.0, -1.0))])
def test_henon_strong_resonance_located_to_the_tolerance(kind, label, where):
    tol = 1e-10
    a0 = 0.35 if kind == "pd" else -0.1
    c = continue_map(_henon(), kind, 1, [0.5, 0.15], [a0, 0.3], bounds=BOUNDS, step=0.05,
                     direction=-1, max_points=200, locate_tol=tol)
    found = [sp for sp in c.special if sp.kind == label]
    assert len(found) == 1, [sp.kind for sp in c.special]
    sp = found[0]
    # arclength tolerance 1e-10 along a curve of slope <= 6: the point within ~1e-9
    assert np.max(np.abs(sp.values - np.array(where))) < 10 * tol * 6
    own = -1.0 if kind == "pd" else 1.0
    assert np.max(np.abs(sp.multipliers - own)) < 1e-4  # a double root: ~sqrt of the error
    assert c.values[sp.index, 1] >= -1.0 >= c.values[sp.index + 1, 1]
    d = sp.to_dict()
    assert d["kind"] == label and len(d["multipliers"]) == 2


def test_delayed_logistic_neimark_sacker_at_r_2():
    c = continue_map(_logistic(), "ns", 1, [0.5, 0.5], [1.9, 0.0], bounds=((0.6, 3.5),
                     (-2.0, 2.0)), step=0.05, direction="both", max_points=300, locate_tol=1e-10)
    r, cc = c.values.T
    assert np.max(np.abs(cc - (2 / r - 1))) < 1e-8
    # the start: located along r at c = 0
    i0 = int(np.argmin(np.abs(cc)))
    assert abs(cc[i0]) < 1e-12 and r[i0] == pytest.approx(2.0, abs=1e-9)
    assert c.ns_angle[i0] == pytest.approx(math.pi / 3, abs=1e-8)  # kappa = (r - 1) / 2
    kinds = {sp.kind: sp for sp in c.special}
    assert set(kinds) >= {"1:1", "1:4"}
    assert kinds["1:1"].values == pytest.approx([3.0, -1 / 3], abs=1e-8)
    assert kinds["1:4"].values == pytest.approx([1.0, 1.0], abs=1e-8)
    assert kinds["1:4"].ns_angle == pytest.approx(math.pi / 2, abs=1e-8)
    assert kinds["1:1"].ns_angle == pytest.approx(0.0, abs=1e-4)  # sqrt of the distance
    # beyond 1:1 (r > 3) the pair is real: a neutral saddle, no NS angle
    assert np.all(np.isnan(c.ns_angle[r > 3 + 1e-6]))
    assert np.all(np.isfinite(c.ns_angle[(r > 1.01) & (r < 2.99)]))


def test_test_functions_are_the_multiplier_conditions():
    rng = np.random.default_rng(3)
    for n in (2, 3):
        jac = rng.normal(size=(n, n))
        mu = np.linalg.eigvals(jac)
        assert condition("pd", jac) == pytest.approx(np.prod(mu + 1).real)
        assert condition("fold", jac) == pytest.approx(np.prod(mu - 1).real)
        pairs = [mu[i] * mu[j] for i in range(n) for j in range(i + 1, n)]
        assert np.sort_complex(np.linalg.eigvals(compound2(jac))) == pytest.approx(
            np.sort_complex(np.array(pairs)))
        assert condition("ns", jac) == pytest.approx(np.prod(np.array(pairs) - 1).real)
    # a 3-D Jacobian with a pair exp(+-i 0.7) and a third multiplier 0.4
    q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    rot = np.array([[math.cos(0.7), -math.sin(0.7), 0], [math.sin(0.7), math.cos(0.7), 0],
                    [0, 0, 0.4]])
    assert ns_kappa(q @ rot @ q.T) == pytest.approx(math.cos(0.7))


def test_curve_results_to_dict_and_xarray():
    c = continue_map(_henon(), "pd", 1, [0.5, 0.15], [0.35, 0.3], bounds=BOUNDS, step=0.05,
                     direction=-1, max_points=40)
    d = c.to_dict()
    assert d["kind"] == "pd" and d["status"] in ("max_points", "bound")
    assert len(d["values"]) == len(c) == len(d["multipliers"]) == len(d["point_flags"])
    assert d["multipliers"][0][1] == [pytest.approx(c.multipliers[0, 1].real), 0.0]
    ds = c.to_xarray()
    assert ds.sizes["point"] == len(c) and ds.sizes["special"] == len(c.special) == 1
    assert ds["a"].attrs["units"] == "1"
    code = int(ds["special_kind"].values[0])  # a CF flag: the index in SPECIAL_KINDS
    assert SPECIAL_KINDS[code] == "1:2"
    assert ds["special_kind"].attrs["flag_meanings"].split()[code] == "resonance_1_2"
    np.testing.assert_array_equal(ds["b"].values, c.values[:, 1])


def test_henon_period_two_doubling_and_its_strong_resonances():
    """The 2-cycle's multipliers have product b^2 and sum 4((1 - b)^2 - a) + 2b, so its PD
    curve is a = (1 - b)^2 + (1 + b)^2 / 4, with 1:2 where b^2 = 1: (4, -1) and (1, 1)."""
    c = continue_map(_henon(), "pd", 2, [1.387, -0.071], [0.6, 0.3], step=0.05,
                     bounds=((-5.0, 10.0), (-1.2, 1.2)), direction="both", max_points=300)
    a, b = c.values.T
    assert c.period == 2 and (c.status_first, c.status) == ("bound", "bound")
    assert np.max(np.abs(a - ((1 - b) ** 2 + (1 + b) ** 2 / 4))) < 1e-8
    assert b.min() == pytest.approx(-1.2, abs=1e-6) and b.max() == pytest.approx(1.2, abs=1e-6)
    assert [sp.kind for sp in c.special] == ["1:2", "1:2"]
    assert c.special[0].values == pytest.approx([4.0, -1.0], abs=1e-8)
    assert c.special[1].values == pytest.approx([1.0, 1.0], abs=1e-8)
    # a point of the 2-cycle, not a fixed point of f
    xk, _jac, _ok = _henon().power(c.z[5], c.values[5], 1)
    assert np.max(np.abs(xk - c.z[5])) > 0.1


def test_a_closed_curve_ends_closed():
    """x0' = x0 + x0^2 - (1 - a^2 - b^2), x1' = x1 / 2: its fold (x0 = 0) is the unit circle."""
    fam = SmoothMap(lambda x, p: np.array([x[0] + x[0] ** 2 - (1 - p[0] ** 2 - p[1] ** 2),
                                           0.5 * x[1]]),
                    lambda x, p: np.array([[1 + 2 * x[0], 0.0], [0.0, 0.5]]))
    c = continue_map(fam, "fold", 1, [0.1, 0.0], [0.9, 0.1], step=0.05, max_points=500)
    assert c.status == "closed" and 20 < len(c) < 500
    assert np.max(np.abs(np.hypot(*c.values.T) - 1)) < 1e-10
    angles = np.unwrap(np.arctan2(c.values[:, 1], c.values[:, 0]))
    assert abs(angles[-1] - angles[0]) > 2 * math.pi - 0.3  # once around


def test_three_dimensional_neimark_sacker_by_the_compound_matrix():
    """The delayed logistic map with a passive third coordinate z' = 0.4 z + 0.3 x: the same
    NS curve c = 2 / r - 1, found by det(J (.) J - I) and kappa = (tr J - det J) / 2."""
    fam = SmoothMap(lambda x, p: np.array([p[0] * x[0] * (1 - x[1]) + p[1], x[0],
                                           0.4 * x[2] + 0.3 * x[0]]),
                    lambda x, p: np.array([[p[0] * (1 - x[1]), -p[0] * x[0], 0.0],
                                           [1.0, 0.0, 0.0], [0.3, 0.0, 0.4]]), ("r", "c"))
    c = continue_map(fam, "ns", 1, [0.5, 0.5, 0.2], [1.9, 0.0], bounds=((0.6, 3.5), (-2, 2)),
                     step=0.05, direction="both", max_points=300, locate_tol=1e-10)
    r, cc = c.values.T
    assert np.max(np.abs(cc - (2 / r - 1))) < 1e-8
    assert np.min(np.abs(c.multipliers - 0.4), axis=1).max() < 1e-8  # the passive multiplier
    kinds = {sp.kind: sp for sp in c.special}
    assert kinds["1:1"].values == pytest.approx([3.0, -1 / 3], abs=1e-8)
    assert kinds["1:4"].values == pytest.approx([1.0, 1.0], abs=1e-8)


def test_progress_counts_up_to_max_points_both_ways():
    seen = []
    c = continue_map(_henon(), "pd", 1, [0.5, 0.15], [0.35, 0.3], step=0.05,
                     direction="both", max_points=21, progress=lambda i, n: seen.append((i, n)))
    assert len(c) == 21 and {n for _i, n in seen} == {21}
    assert [i for i, _n in seen] == sorted(i for i, _n in seen) and seen[-1][0] <= 21
