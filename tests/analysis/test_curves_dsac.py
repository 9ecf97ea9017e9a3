"""The bifurcation curves of DSAC (dsac.analysis.dsac_curves): the period-doubling curve of the
Table I gait in (A, omega) agrees with the per-row boundary search (a one-parameter
continuation per omega, bisected to its tolerance), satisfies the PD condition by the SciPy
reference map's own finite differences, and its derivatives are as accurate as documented."""

from __future__ import annotations

import numpy as np
import pytest
from support import difference_step_changes

from dsac import Model
from dsac.analysis.bifurcations import continuation
from dsac.analysis.dsac_curves import continue_curve
from dsac.params import ParameterError, gamma_from_omega
from dsac.reference import reference_fixed_point

ROW_TOL = 1e-6  # the per-row bisection tolerance in A (rad)


@pytest.fixture(scope="module")
def pd_curve():
    """The PD curve from A = 0.8, omega = 65 both ways, ending at omega = 45 and 90."""
    return continue_curve(Model(), "pd", 1, ("A", "omega"), {"A": 0.8, "omega": 65.0},
                          bounds={"omega": (45.0, 90.0)}, direction="both", max_points=60)


def test_curve_ends_at_the_bounds(pd_curve):
    c = pd_curve
    assert c.status_first == "bound" and c.status == "bound"
    assert c.values[0, 1] == pytest.approx(45.0, abs=1e-5)
    assert c.values[-1, 1] == pytest.approx(90.0, abs=1e-5)
    assert np.all(np.diff(c.values[:, 1]) > 0)  # omega increases along it
    assert np.all(c.residual < 1e-8)
    assert np.max(np.abs(np.min(np.abs(c.multipliers + 1), axis=1))) < 1e-8
    assert np.all(c.admissible) and np.all(c.climb > 0)
    assert c.special == ()


@pytest.mark.parametrize("omega", [45.0, 65.0, 90.0])
def test_per_row_boundary_lies_on_the_curve(pd_curve, omega, gait):
    row = continuation(Model().replace(omega=omega), "A", 0.7, 0.9, 10, guess=gait,
                       tol=ROW_TOL)
    pds = [b for b in row.boundaries if b.kind == "period_doubling"]
    assert len(pds) == 1
    lo, hi = pds[0].bracket
    i = int(np.argmin(np.abs(pd_curve.values[:, 1] - omega)))
    assert pd_curve.values[i, 1] == pytest.approx(omega, abs=1e-5)
    # the curve's A at this omega (to ~1e-9) lies in the row's bracket (width <= ROW_TOL)
    a = pd_curve.values[i, 0]
    assert lo - 1e-9 <= a <= hi + 1e-9


@pytest.mark.parametrize("which", [0, -1])
def test_pd_condition_holds_by_the_reference_maps_differences(pd_curve, which):
    A, omega = pd_curve.values[which]
    z, _jac, eig = reference_fixed_point(pd_curve.z[which], A=A,
                                         gamma=gamma_from_omega(omega))
    assert np.max(np.abs(z - pd_curve.z[which])) < 1e-7
    assert np.min(np.abs(eig + 1)) < 1e-6


def test_derivative_error_is_as_documented(pd_curve):
    """Central differences of the map and of its exact Jacobian with h = DSAC_H: halving and
    doubling h changes dH/dv by < 1e-6 of its size (the estimate: truncation ~h^2 = 1e-8, the
    integrator's noise over h below it; measured 4e-9 and 1.6e-8)."""
    halved, doubled = difference_step_changes(pd_curve)
    assert max(halved, doubled) < 1e-6, (halved, doubled)


def test_bad_arguments_are_one_line_errors():
    m = Model()
    with pytest.raises(ParameterError, match="params"):
        continue_curve(m, "pd", 1, ("A", "A"), {"A": 0.8})
    with pytest.raises(ParameterError, match="kind"):
        continue_curve(m, "hopf", 1, ("A", "omega"), {"A": 0.8, "omega": 65})
    with pytest.raises(ParameterError, match="start"):
        continue_curve(m, "pd", 1, ("A", "omega"), {"A": 0.8})
    with pytest.raises(ParameterError, match="bounds"):
        continue_curve(m, "pd", 1, ("A", "omega"), {"A": 0.8, "omega": 65},
                       bounds={"omega": (70, 90)})


def test_contact_release_pd_curve_meets_the_rows():
    """On the 3-D map of release "contact" (theta, theta', tau; tau wrapped), the PD curve in
    (A, omega) from A = 0.8, omega = 18.5 ends at the bounds A = 0.6 and 1.0, where the
    per-row continuation along omega brackets its omega."""
    from dsac import Reading

    m = Model(reading=Reading(release="contact"))
    c = continue_curve(m, "pd", 1, ("A", "omega"), {"A": 0.8, "omega": 18.5},
                       bounds={"A": (0.6, 1.0)}, direction="both", max_points=60)
    assert (c.status_first, c.status) == ("bound", "bound") and c.z.shape[1] == 3
    assert c.state == ("theta", "theta_dot", "tau")
    assert np.all(c.residual < 1e-9)
    for end in (0, -1):
        A, omega = c.values[end]
        row = continuation(m.replace(A=float(A)), "omega", 10.0, 40.0, 15, tol=ROW_TOL)
        (pd,) = [b for b in row.boundaries if b.kind == "period_doubling"]
        lo, hi = pd.bracket
        assert lo - 1e-9 <= omega <= hi + 1e-9


def test_neimark_sacker_curve_meets_the_row_and_passes_a_1_3_point():
    """The P1's NS curve in (omega, leg_com) through leg_com = 0.55 (docs/REPRODUCTION.md §8:
    the NS near omega = 42.3 rad/s): at leg_com = 0.55 its omega lies in the bracket of the
    continuation along omega; towards low omega it passes a 1:3 resonance (angle 120 deg)."""
    m = Model()
    c = continue_curve(m, "ns", 1, ("omega", "leg_com"), {"omega": 42.3, "leg_com": 0.55},
                       direction=-1, max_points=40, stop_on_flags=False)
    row = continuation(m.replace(leg_com=0.55), "omega", 30.0, 60.0, 15, tol=ROW_TOL)
    (ns,) = [b for b in row.boundaries if b.kind == "neimark_sacker"]
    lo, hi = ns.bracket
    assert c.values[0, 1] == 0.55 and lo - 1e-9 <= c.values[0, 0] <= hi + 1e-9
    assert np.max(np.abs(np.abs(c.multipliers[:, :2]) - 1)) < 1e-8  # the pair on the circle
    ok = np.isfinite(c.ns_angle)
    assert ok.all() and np.all(c.multipliers[:, 0].imag != 0)
    (r13,) = [sp for sp in c.special if sp.kind == "1:3"]
    assert r13.ns_angle == pytest.approx(2 * np.pi / 3, abs=1e-6)
    assert np.max(np.abs(r13.multipliers[:2] ** 3 - 1)) < 1e-6
    assert c.values[r13.index + 1, 0] < r13.values[0] < c.values[r13.index, 0]


def test_the_dataset_passes_the_cf_checker(tmp_path):
    from dsac.cli import main

    c = continue_curve(Model().replace(omega=25.0), "pd", 1, ("leg_com", "A"),
                       {"leg_com": 0.6, "A": 1.13}, max_points=6, direction="both")
    assert [sp.kind for sp in c.special] == ["1:2"]
    ds = c.to_xarray()
    assert ds["A"].attrs["units"] == "rad" and ds["leg_com"].attrs["units"] == "1"
    assert ds.sizes["point"] == len(c) and ds.sizes["special"] == 1
    path = tmp_path / "curve.nc"
    ds.to_netcdf(path)
    assert main(["check-cf", str(path)]) == 0


def test_a_far_start_is_located_by_the_one_parameter_continuation():
    """From A = 0.3 (omega 65) Newton on the augmented system does not reach the doubling;
    the continuation along A finds it, and the curve starts where the near start's does."""
    near = continue_curve(Model(), "pd", 1, ("A", "omega"), {"A": 0.8, "omega": 65.0},
                          max_points=2)
    far = continue_curve(Model(), "pd", 1, ("A", "omega"), {"A": 0.3, "omega": 65.0},
                         max_points=2)
    assert far.status == "max_points" and far.values[0, 1] == 65.0
    assert far.values[0, 0] == pytest.approx(near.values[0, 0], abs=1e-9)
