"""The numba map (``Model.leap`` / ``Model.map``) against numbers it did not make.

* ``tests/data/leaps.csv``: 60 one-leap vectors of two other implementations of docs/MODEL.md
  (6-D Lagrangian and closed forms), matched to 1e-9 (tests/data/README.md).
* docs/MODEL.md §10: the Table I leap, the period-1 fixed point (by a Newton iteration written
  here), its multipliers and the period-doubling amplitude.
* The plain SciPy reference (``dsac.reference``, solve_ivp with events, no shared code): a
  property test over random admissible states and parameters for each of the 16 readings and
  both release rules; the state after one leap agrees to 1e-9.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from conftest import GAIT, GAIT_4
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from dsac import Model, Options, Params, Reading
from dsac import kernels as K
from dsac.params import STATUSES as K_STATUS
from dsac.params import flag_names, pack
from dsac.reference import reference_fixed_point, reference_leap

TOL = 1e-9
TWO_PI = 2.0 * math.pi


def _wrap(d: float) -> float:
    """An angle difference reduced into [-pi, pi)."""
    return (d + math.pi) % TWO_PI - math.pi


# --------------------------------------------------------------------------------------------
# leaps.csv and docs/MODEL.md §10
# --------------------------------------------------------------------------------------------
def test_leaps_csv(leap_row, model_of_row):
    """Each of the 60 independent vectors: Model.leap reproduces theta1, theta_dot1, climb and
    flight_time to 1e-9, with status ok and the next release at tau = 0 (paper rule)."""
    r = model_of_row(leap_row).leap(leap_row["theta0"], leap_row["theta_dot0"], 0.0)
    assert r.status == leap_row["status"] == "ok"
    dev = {
        "theta": abs(r.theta - leap_row["theta1"]),
        "theta_dot": abs(r.theta_dot - leap_row["theta_dot1"]),
        "climb": abs(r.climb - leap_row["climb"]),
        "flight_time": abs(r.flight_time - leap_row["flight_time"]),
    }
    assert max(dev.values()) <= TOL, dev
    assert r.tau == 0.0
    # landing at flight_time + pi after the flip, release at the next multiple of 2 pi
    landing = (r.flight_time + math.pi) % TWO_PI
    assert r.stance_time == pytest.approx(TWO_PI - landing, abs=1e-12)


@pytest.mark.nojit
def test_leaps_csv_all_rows_summary(leap_rows, model_of_row):
    """All rows at once (one assertion on the largest deviation over the file, 1e-9)."""
    worst = 0.0
    for row in leap_rows:
        r = model_of_row(row).leap(row["theta0"], row["theta_dot0"])
        worst = max(worst, abs(r.theta - row["theta1"]), abs(r.theta_dot - row["theta_dot1"]),
                    abs(r.climb - row["climb"]), abs(r.flight_time - row["flight_time"]))
    assert len(leap_rows) == 60
    assert worst <= TOL


@pytest.mark.nojit
def test_model_check_leap(gait_4):
    """docs/MODEL.md §10: one leap from (-0.3874, 0.3713) at tau = 0, to the printed digits."""
    r = Model().leap(*gait_4, 0.0)
    assert r.status == "ok"
    assert round(r.flight_time, 7) == 1.5500999
    assert round(r.climb, 7) == 0.7731509
    assert round(r.theta, 7) == -0.3873330
    assert round(r.theta_dot, 7) == 0.3714271
    assert r.tau == 0.0
    # §7: the body swings out past the far wall at this gait, and the tip dips into the wall
    # it leaves (by less than blocked_depth)
    assert "body_crosses_wall" in r.flags
    assert "tip_into_wall" in r.flags
    assert r.max_lambda_n < 0.0  # the wall pushes throughout the stance


def test_the_sampler_writes_the_columns_of_traj_fields():
    """One function writes a trajectory row, its parameters named and ordered as TRAJ_FIELDS."""
    import inspect

    from dsac.kernels.leap import _put_sample

    assert tuple(inspect.signature(_put_sample.py_func).parameters)[2:] == K.TRAJ_FIELDS


def test_leap_many_equals_leap_bit_for_bit(gait_4):
    """Model.leap_many (one numba call for N states) gives what Model.leap gives on each state,
    bit for bit, failed leaps included (status, flags, NaNs), and broadcasts its inputs."""
    m = Model(Params(A=1.02))
    rng = np.random.default_rng(7)
    th = np.concatenate([gait_4[0] + 0.05 * rng.standard_normal(12), [2.5, math.nan, 0.0]])
    thd = np.concatenate([gait_4[1] + 0.05 * rng.standard_normal(12), [-4.0, 0.3, 60.0]])
    tau = rng.uniform(0.0, 0.3, th.size)
    many = m.leap_many(th, thd, tau)
    statuses = set()
    for i in range(th.size):
        r = m.leap(th[i], thd[i], tau[i])
        statuses.add(r.status)
        assert r.status == K_STATUS[int(many.status_codes[i])]
        assert r.flags == tuple(flag_names(int(many.flag_bits[i])))
        for name in K.LEAP_FIELDS[:8]:
            a, b = getattr(r, name), getattr(many, name)[i]
            assert (math.isnan(a) and math.isnan(b)) or a == b, (i, name, a, b)
    assert "ok" in statuses and len(statuses) >= 2  # failing rows are covered too
    grid = m.leap_many(np.linspace(-0.42, -0.36, 4)[:, None], np.linspace(0.34, 0.40, 3))
    assert grid.theta.shape == (4, 3) and grid.status_codes.shape == (4, 3)
    assert grid.climb[1, 2] == m.leap(np.linspace(-0.42, -0.36, 4)[1], 0.40).climb
    with pytest.raises(ValueError, match="broadcast"):
        m.leap_many(np.zeros(3), np.zeros(4))


@pytest.mark.nojit
def test_kernel_results_by_name(gait_4):
    """The kernels' one-leap result is the namedtuple K.Leap; leap_kernel hands Python its first
    ten fields in LeapResult's order (then LeapResult's optional ``jacobian``), the iterate
    columns start with its first eight."""
    from dataclasses import fields

    from dsac.model import LeapResult

    assert (*K.LEAP_KERNEL_FIELDS, "jacobian") == tuple(f.name for f in fields(LeapResult))
    assert K.LEAP_FIELDS[:8] == K.Leap._fields[:8]
    r = K._leap(*gait_4, 0.0, Model().q, np.empty((1, 4)))
    assert isinstance(r, K.Leap) and r.status == K.OK and r.n_rec == 0
    assert K.leap_kernel(*gait_4, 0.0, Model().q) == tuple(r[:10])
    assert (r.theta_land, r.theta_dot_land) == (-K.flight(0.0, *gait_4, Model().q)[2],
                                                -K.flight(0.0, *gait_4, Model().q)[3])


#: Model.stance_profile / Model.wall_force against the numbers of the functions they replace
#: (dsac.reproduction.stance_profile / release_force at commit 8e5f944): (model, z, size of
#: the profile, (index, tau, lambda_n, lambda_t) at 4 indices, sum of lambda_n and of
#: lambda_t, (lambda_n, lambda_t) at the release tau = 2 pi of z)
PROFILES = [
    (Model(), GAIT, 135,
     [(0, 4.691691612271134, -0.19683871033492545, 0.7785112436908317),
      (7, 4.785308888442219, -0.20188876921752302, 0.7732814582120291),
      (67, 5.488750234296416, -0.29185145944734653, 0.35538581074770714),
      (134, 6.283185307179586, -0.3898822658751691, -0.9409151742670353)],
     (-42.46266478693572, 21.334826798970912), (-0.38988239239279376, -0.9409144514774279)),
    (Model(reading=Reading(release="contact")), (*GAIT, 0.05), 139,
     [(0, 4.6858270403347495, -0.2171658661715007, 0.774742189402567),
      (7, 4.7850871297221405, -0.22366151359500203, 0.7685281243668556),
      (69, 5.655249073096588, -0.35008216872370246, 0.0851324871267069),
      (138, 6.608514071979063, 6.661338147750939e-16, -0.6829429198875895)],
     (-41.02657329647603, -5.030398304223972), (-0.38988239239279376, -0.9409144514774279)),
    (Model(Params(A=1.02)), (-0.40, 0.36), 138,
     [(0, 4.513789074228233, -0.32429863975362994, 0.995526591521522),
      (7, 4.6127374472757365, -0.3452751874539388, 0.9921420393497274),
      (69, 5.412737447275734, -0.4850544450862484, 0.5559408047522414),
      (137, 6.283185307179586, 0.10304959119638679, -1.9597651258903355)],
     (-53.4940078556606, 12.789865212990087), (-0.6007522730326558, -1.4064083354749806)),
]


@pytest.mark.parametrize(("model", "z", "size", "points", "sums", "release"), PROFILES)
def test_stance_profile_and_wall_force(model, z, size, points, sums, release):
    """Model.stance_profile (RK steps plus 120 uniform points, quintic Hermite between steps)
    and Model.wall_force give the numbers the reproduction functions they replace gave, and a
    profile ends at the release force; a failed leap gives empty arrays and its status."""
    pr = model.stance_profile(z)
    assert pr.status == "ok" and pr.tau.size == pr.lambda_n.size == size
    assert np.all(np.diff(pr.tau) > 0.0)
    for i, tau, lam, lt in points:
        assert (pr.tau[i], pr.lambda_n[i], pr.lambda_t[i]) == pytest.approx(
            (tau, lam, lt), rel=1e-12, abs=1e-14)
    assert (pr.lambda_n.sum(), pr.lambda_t.sum()) == pytest.approx(sums, rel=1e-12)
    f = model.wall_force(TWO_PI, z[0], z[1])
    assert (f.lambda_n, f.lambda_t) == pytest.approx(release, rel=1e-12)
    r = model.leap(*z)
    if model.reading.release == "paper":  # the profile's last point is the release of z's leap
        f = model.wall_force(pr.tau[-1], r.theta, r.theta_dot)
        assert (f.lambda_n, f.lambda_t) == (pr.lambda_n[-1], pr.lambda_t[-1])
    assert pr.lambda_n.max() == pytest.approx(r.max_lambda_n, abs=1e-6)
    assert model.stance_profile(z, n=7).tau.size < size
    failed = model.stance_profile((2.5, -4.0))
    assert failed.status == "blocked" and failed.lambda_n.size == 0

def _newton_fixed_point(model: Model, z0, h: float = 1e-6, tol: float = 1e-14):
    """Newton-Raphson on F(z) = z - P(z) with a central-difference Jacobian of P."""
    z = np.asarray(z0, dtype=float)
    jac = np.empty((2, 2))
    for _ in range(30):
        pz = model.map(z).z
        assert model.map(z).status == "ok"
        for j in range(2):
            dz = np.zeros(2)
            dz[j] = h
            jac[:, j] = (model.map(z + dz).z - model.map(z - dz).z) / (2 * h)
        step = np.linalg.solve(np.eye(2) - jac, z - pz)
        z = z - step
        if np.abs(step).max() < tol:
            break
    return z, jac


@pytest.fixture(scope="module")
def fixed_point():
    return _newton_fixed_point(Model(), [*GAIT_4])


@pytest.mark.nojit
def test_model_fixed_point(gait, fixed_point):
    """docs/MODEL.md §10: the period-1 fixed point (-0.387448, 0.371349), multipliers
    -0.83504 +- 0.40925i (|lambda| = 0.92993, stable), climbing 0.7731 per leap."""
    z, jac = fixed_point
    m = Model()
    assert np.abs(z - m.map(z).z).max() < 1e-12
    assert round(z[0], 6) == gait[0]
    assert round(z[1], 6) == gait[1]
    eig = sorted(np.linalg.eigvals(jac), key=lambda v: v.imag)
    assert round(eig[0].real, 5) == round(eig[1].real, 5) == -0.83504
    assert round(eig[0].imag, 5) == -0.40925
    assert round(eig[1].imag, 5) == 0.40925
    assert round(abs(eig[0]), 5) == 0.92993
    assert max(abs(v) for v in eig) < 1.0
    assert math.floor(m.leap(*z).climb * 1e4) / 1e4 == 0.7731  # docs/MODEL.md truncates 0.773175


def test_fixed_point_matches_reference(gait_4, fixed_point):
    """The numba fixed point and Jacobian equal those of the SciPy reference map (1e-9, 1e-6)."""
    z, jac = fixed_point
    z_ref, jac_ref, _eig = reference_fixed_point([*gait_4])
    assert np.abs(z - z_ref).max() < TOL
    assert np.abs(jac - jac_ref).max() < 1e-6


def test_period_doubling_amplitude(fixed_point):
    """docs/MODEL.md §10: the gait loses stability when a real multiplier crosses -1, at A ~ 1.0053.

    det(I + DP) = 1 + tr DP + det DP is the characteristic polynomial at -1; it changes sign
    there. The fixed point is continued in A from Table I."""
    state = {"z": fixed_point[0]}

    def char_at_minus_one(A):
        m = Model().replace(A=A)
        z, jac = _newton_fixed_point(m, state["z"])
        state["z"] = z
        return 1.0 + np.trace(jac) + np.linalg.det(jac)

    for A in np.arange(0.85, 1.0, 0.05):  # continue the branch to the bracket
        char_at_minus_one(A)
    assert char_at_minus_one(1.0) > 0 > char_at_minus_one(1.01)
    A_pd = brentq(char_at_minus_one, 1.0, 1.01, xtol=1e-7)
    assert round(A_pd, 4) == 1.0053
    _z, jac = _newton_fixed_point(Model().replace(A=A_pd), state["z"])
    eig = np.linalg.eigvals(jac)
    assert np.abs(eig.imag).max() < 1e-6  # real multipliers at the crossing
    assert np.min(np.abs(eig + 1.0)) < 1e-4


# --------------------------------------------------------------------------------------------
# the optional coefficient table of the stance right-hand side
# --------------------------------------------------------------------------------------------
GEOMETRIES = list(itertools.product(("below", "above"), ("folded", "straight"), (1, -1)))


@pytest.mark.nojit
@pytest.mark.parametrize(("leg", "body", "s"), GEOMETRIES)
def test_stance_table_matches_direct(leg, body, s):
    """The RK stages' right-hand side from the coefficient table (Chebyshev pieces, evaluated
    4-wide by the _horner4 vector intrinsic when jitted, in plain Python otherwise) equals the
    direct stance equation, stance_accel, to ~1e-14; without a table it is the direct one."""
    q = pack(Params(A=1.1, l_s=0.9), Reading(leg=leg, body=body, phase_sign=s))  # no table
    qt = K.build_table(q)
    assert np.array_equal(Model(Params(A=1.1, l_s=0.9), Reading(leg=leg, body=body,
                                                                 phase_sign=s)).q, qt)
    rng = np.random.default_rng(3)
    for tau, theta, theta_dot in rng.uniform([-7, -3.5, -3], [20, 3.5, 3], (200, 3)):
        direct = K.stance_accel(tau, theta, theta_dot, q)
        sth, cth = math.sin(theta), math.cos(theta)
        assert K._stage_rhs(tau, sth, cth, theta_dot, q) == pytest.approx(direct, rel=1e-14,
                                                                          abs=1e-15)
        tab = K._stage_rhs(tau, sth, cth, theta_dot, qt)
        assert abs(tab - direct) <= 1e-14 * (1.0 + abs(direct) + abs(theta_dot))
        a, b, g1, g2 = K._table_coefficients(tau, qt)
        assert np.allclose((a, b, g1, g2), K.time_coefficients(tau, q), rtol=0.0, atol=1e-13)
        # the step-end observation (theta'', wall force, crossing flags, sin/cos theta) from
        # both table blocks equals the direct one
        obs_t = K._stance_observe(tau, theta, theta_dot, qt)
        obs_d = K._stance_observe(tau, theta, theta_dot, q)
        assert obs_t[3] == obs_d[3] and obs_t[4:] == obs_d[4:]
        assert np.allclose(obs_t[:3], obs_d[:3], rtol=1e-13, atol=1e-13)


def test_node_trig_has_the_bits_the_kernels_compute():
    """build_table reads tau, sin tau, cos tau at its nodes from table_nodes (computed once in
    Python): the bits the compiled arithmetic and math.sin give, so a table is the one each Model
    would compute itself (2 of its 4 trig calls a node: a Model's table in ~half the time)."""
    import math

    from numba import njit

    from dsac.kernels import table_nodes as T

    @njit
    def node_trig(n, x):
        w = T.TWO_PI / n
        t, s, c = np.empty((n, x.size)), np.empty((n, x.size)), np.empty((n, x.size))
        for i in range(n):
            for k in range(x.size):
                t[i, k] = tau = w * (i + 0.5) + 0.5 * w * x[k]
                s[i, k], c[i, k] = math.sin(tau), math.cos(tau)
        return t, s, c

    t, s, c = node_trig(T.NTAB_INTERVALS, T.CHEB_X)
    assert t.tobytes() == T.NODE_TAU.tobytes()
    assert s.tobytes() == T.NODE_SIN.tobytes() and c.tobytes() == T.NODE_COS.tobytes()


@pytest.mark.nojit
def test_flight_table_integrates_its_nodes_exactly():
    """The flight table's integrals come from the rates at each interval's 8 Chebyshev nodes
    (table_nodes.INT_TO_NODE, INT_WHOLE): exact for polynomials of degree <= 7 to rounding, and
    the table's F, W agree with Gauss-Legendre quadrature of the rates (no table) to 1e-13."""
    from dsac.kernels import equations as E
    from dsac.kernels import table_nodes as T

    x = T.CHEB_X
    for deg in range(T.NCHEB):
        want = (x ** (deg + 1) - (-1.0) ** (deg + 1)) / (deg + 1)
        assert np.max(np.abs(T.INT_TO_NODE @ x**deg - want)) < 5e-16
        assert abs(T.INT_WHOLE @ x**deg - (1.0 - (-1.0) ** (deg + 1)) / (deg + 1)) < 5e-16
    rng = np.random.default_rng(5)
    for leg_com, A in ((0.6, 0.8), (0.0, 1.2), (0.5, 0.3)):
        q = pack(Params(A=A, leg_com=leg_com))
        qt = K.build_table(q)
        for t0, dt in rng.uniform([0.0, 0.0], [20.0, 3.0], (100, 2)):
            tab = np.array(E.flight_integrals(t0 + dt, t0, qt))
            quad = np.array(E.flight_integrals(t0 + dt, t0, q))
            assert np.max(np.abs(tab - quad) / np.maximum(1.0, np.abs(quad))) < 1e-12


@pytest.mark.nojit
def test_rk_step_is_what_the_generator_writes():
    """dsac/kernels/dop853.py's unrolled DOP853 step is tools/gen_rk_step.py's output, not a
    hand edit (the generator and the file had drifted apart once: decorator flags)."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("gen_rk_step", root / "tools" / "gen_rk_step.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    text = (root / "dsac" / "kernels" / "dop853.py").read_text()
    head = "# <rk-step> (generated by tools/gen_rk_step.py; do not edit by hand)\n"
    block = text[text.index(head) + len(head):text.index("# </rk-step>")]
    assert block == gen.generate()



def test_numba_cache_stamp_covers_every_kernel_file():
    """numba stamps a cached function with its own file only: a kernel in leap.py stayed cached
    after an edit of equations.py that it inlines. dsac.kernels.cache adds a digest of every
    kernel module and dsac/params.py to the stamp of every kernel."""
    from pathlib import Path

    from dsac.kernels import cache

    pkg = Path(cache.__file__).resolve().parent
    assert set(cache.SOURCES) == {*pkg.glob("*.py"), pkg.parent / "params.py"}
    for kernel in (K._leap, K.leap_kernel, K.iterate_kernel, K._rk_step, K.stance, K.flight,
                   K.build_table):
        locator = kernel._cache._impl.locator
        assert isinstance(locator, cache.KernelsLocator)
        assert locator.get_source_stamp()[1] == cache.sources_digest()

# --------------------------------------------------------------------------------------------
# numba vs the SciPy reference, property-based, every reading and release rule
# --------------------------------------------------------------------------------------------
KEYS = list(itertools.product(("below", "above"), ("folded", "straight"), (1, -1), (1.0, 2.0),
                              ("paper", "contact")))
#: Admissible parameter box of the random draws (inside the declared ranges of dsac.params).
BOX = {"A": (0.3, 1.4), "gamma": (0.01, 0.12), "l_s": (0.4, 1.2), "m_s": (0.3, 0.9),
       "L_s": (1.0, 2.5), "J_Ls": (0.0, 0.02)}
#: Fine stance tolerances for the comparison (the reference runs at rtol = atol = 1e-12).
FINE = Options(rtol=1e-12, atol=1e-14)


def _key_id(key) -> str:
    leg, body, s, gap, rel = key
    return f"{leg}-{body}-s{s:+d}-D{gap:g}-{rel}"


def _model(key, pk, options=None) -> Model:
    leg, body, s, gap, rel = key
    return Model(Params(**pk), Reading(leg=leg, body=body, phase_sign=s, wall_gap=gap, release=rel),
                 options or Options())


def _robust_ok(model: Model, th: float, thd: float, tau: float, delta: float = 0.02) -> bool:
    """The state and its 6 neighbours at +-delta in each coordinate all leap ok."""
    for d in ((0, 0, 0), (delta, 0, 0), (-delta, 0, 0), (0, delta, 0), (0, -delta, 0),
              (0, 0, delta), (0, 0, -delta)):
        if model.leap(th + d[0], thd + d[1], tau + d[2]).status != "ok":
            return False
    return True


@pytest.fixture(scope="module")
def ok_seeds(request):
    """Per reading and release rule, 12 release states (with parameters) whose neighbourhood
    leaps ok: the CSV states for the readings it covers, the rest by a random search (numba)."""
    rows = request.getfixturevalue("leap_rows")
    rng = np.random.default_rng(20100503)
    seeds = {}
    for key in KEYS:
        leg, body, s, gap, rel = key
        found = []
        for row in rows:
            if (row["leg"], row["body"], row["phase_sign"], row["wall_gap"]) != key[:4]:
                continue
            pk = {k: row[k] for k in BOX}
            if _robust_ok(_model(key, pk), row["theta0"], row["theta_dot0"], 0.0):
                found.append((pk, row["theta0"], row["theta_dot0"], 0.0))
            if len(found) >= 4:
                break
        for _ in range(2000):
            if len(found) >= 12:
                break
            pk = {k: float(rng.uniform(*v)) for k, v in BOX.items()}
            th, thd = rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5)
            tau = float(rng.uniform(0, TWO_PI)) if rel == "contact" else 0.0
            if _robust_ok(_model(key, pk), th, thd, tau):
                found.append((pk, float(th), float(thd), tau))
        assert len(found) >= 6, key
        seeds[key] = found
    return seeds


def _draw(seed, dparams, dstate, scale):
    pk, th, thd, tau = seed
    pk = {k: float(np.clip(v * (1.0 + 0.05 * d), *BOX[k]))
          for (k, v), d in zip(pk.items(), dparams, strict=True)}
    pk["J_Ls"] = max(pk["J_Ls"], 0.0)
    return pk, th + scale * dstate[0], thd + scale * dstate[1], tau + scale * dstate[2]


def _deviation(r, ref) -> dict:
    return {
        "theta": abs(r.theta - ref["theta"]),
        "theta_dot": abs(r.theta_dot - ref["theta_dot"]),
        "tau": abs(_wrap(r.tau - ref["tau"])),
        "climb": abs(r.climb - ref["climb"]),
        "flight_time": abs(r.flight_time - ref["flight_time"]),
        "stance_time": abs(r.stance_time - ref["stance_time"]),
    }


unit = st.floats(-1.0, 1.0, allow_nan=False)


@pytest.mark.parametrize("key", KEYS, ids=_key_id)
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pick=st.integers(0, 1 << 30), dparams=st.tuples(*[unit] * 6),
       dstate=st.tuples(unit, unit, unit), scale=st.sampled_from([0.02, 0.02, 0.02, 0.02, 0.3]))
def test_numba_matches_reference(key, ok_seeds, leap_tally, pick, dparams, dstate, scale):
    """Random admissible states and parameters near known ok leaps (and 1 in 5 farther away):
    numba and SciPy give the same status; for an ok leap the same state after it (theta,
    theta', tau) and climb, flight and stance time to 1e-9 (numba at stance rtol 1e-12; at the
    default rtol 1e-10, to 1e-8); consistent tension_landing / tip_into_wall flags; and
    numba's max lambda_n (taken at its steps) never above the reference's (dense).

    A contact stance whose first lambda_n > 0 window lies inside one numba step is a known
    kernel bug (see test_statuses.py); such a draw is counted and must agree at max_step 0.02."""
    seeds = ok_seeds[key]
    pk, th, thd, tau = _draw(seeds[pick % len(seeds)], dparams, dstate, scale)
    rel = key[4]
    if rel == "paper":
        tau = 0.0
    ref = reference_leap(th, thd, tau, release=rel, **pk, leg=key[0], body=key[1],
                         phase_sign=key[2], wall_gap=key[3])
    fine = _model(key, pk, FINE).leap(th, thd, tau)
    dflt = _model(key, pk).leap(th, thd, tau)
    leap_tally["numba vs reference"][ref["status"]] += 1
    event(f"status {ref['status']}")
    statuses = {fine.status, dflt.status, ref["status"]}
    if len(statuses) > 1:
        # the only tolerated disagreement: a tip depth within the numba grid's resolution of
        # blocked_depth (numba samples the flight every 0.05 tau, the reference refines)
        assert statuses <= {"ok", "blocked"}, statuses
        assert abs(ref["tip_depth"] - Options().blocked_depth) < 5e-3, ref["tip_depth"]
        event("borderline blocked")
        return
    if ref["status"] != "ok":
        return
    checked = []
    for r, tol, options in ((fine, TOL, FINE), (dflt, 10 * TOL, Options())):
        dev = _deviation(r, ref)
        if max(dev.values()) > tol and rel == "contact" and r.stance_time > ref["stance_time"]:
            # known kernel bug (test_statuses.py::test_brief_tension_ends_contact_stance): a
            # window of lambda_n > 0 inside one accepted step is not seen; the same leap with
            # short steps must then agree
            event("known bug: lambda_n > 0 window inside one step")
            leap_tally["numba vs reference"]["(known bug: missed contact crossing)"] += 1
            r = _model(key, pk, options.replace(max_step=0.02)).leap(th, thd, tau)
            dev = _deviation(r, ref)
        assert max(dev.values()) <= tol, (options, dev)
        checked.append(r)
    fine = checked[0]
    lam_land = ref["lambda_n_landing"]
    if abs(lam_land) > 1e-9:
        assert ("tension_landing" in fine.flags) == (lam_land > 0.0)
    if ref["tip_depth"] > 1e-3:
        assert "tip_into_wall" in fine.flags
    elif ref["tip_depth"] <= 1e-12:
        assert "tip_into_wall" not in fine.flags
    # both sides estimate a continuous maximum (numba: samples <= max_step apart plus parabola
    # refinement; reference: 401-point scan plus a bounded search, which can miss a peak at the
    # landing instant by ~1e-7 to 3e-6; checked against dense trajectory sampling)
    assert fine.max_lambda_n == pytest.approx(ref["max_lambda_n"], rel=2e-5, abs=1e-6)
    if "tension_stance" in fine.flags:
        assert ref["max_lambda_n"] > 0.0
