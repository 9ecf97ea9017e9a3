"""The SciPy reference map (dsac.reference) against independent numbers.

* ``tests/data/leaps.csv``: 60 one-leap vectors made by two other implementations of
  docs/MODEL.md (6-D Lagrangian and closed forms), to 1e-9 (tests/data/README.md).
* docs/MODEL.md §10: the Table I leap, fixed point and multipliers, to the printed digits.
* A symbolic (sympy) Euler-Lagrange derivation of the stance equation, and the closed-form flight
  of docs/MODEL.md §4, against the reference's own ODE right-hand sides.
* The mass layout (``leg_com``, ``J_Bs``): its defaults given explicitly are the reference
  without them; off them its ODE flight conserves H_c, keeps C on the parabola and equals a
  quadrature of theta'; the numba kernels equal it to 1e-9 on hypothesis draws; its fixed points
  reproduce an independent probe (a sympy Lagrangian and a SciPy map outside this project).
  (The equations themselves are checked against sympy in tests/properties/test_symbolic.py.)

The CSV and §10 report the Table I gait as ``ok`` although its tip dips ~0.006 d_wall into
the wall it leaves; the reference's default ``blocked_depth=0.1`` allows that, ``blocked_depth=0``
is docs/MODEL.md §7's literal rule (see test_blocked_depth).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import GAIT_4
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from dsac.reference import flight as rflight
from dsac.reference import geometry as rgeometry
from dsac.reference import reference_fixed_point, reference_leap, reference_map
from dsac.reference import stance as rstance

TOL = 1e-9
PARAM_COLUMNS = ("A", "gamma", "l_s", "m_s", "L_s", "J_Ls")
READINGS = [
    (leg, body, s) for leg in ("below", "above") for body in ("folded", "straight") for s in (1, -1)
]


LEAPS_CSV = Path(__file__).resolve().parents[1] / "data" / "leaps.csv"


def _csv_rows():
    with LEAPS_CSV.open(newline="") as f:  # part of the repository: missing is an error
        rows = list(csv.DictReader(f))
    return [pytest.param(row, id=f"{i:02d}-{row['case']}") for i, row in enumerate(rows)]


def _row_kwargs(row) -> dict:
    kw = {k: float(row[k]) for k in PARAM_COLUMNS}
    kw.update(
        leg=row["leg"],
        body=row["body"],
        phase_sign=int(row["phase_sign"]),
        wall_gap=float(row["wall_gap"]),
    )
    return kw


# --------------------------------------------------------------------------------------------
# independent vectors
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("row", _csv_rows())
def test_leaps_csv(row):
    r = reference_leap(
        float(row["theta0"]),
        float(row["theta_dot0"]),
        0.0,
        **_row_kwargs(row),
    )
    assert r["status"] == row["status"]
    for mine, theirs in (
        ("theta", "theta1"),
        ("theta_dot", "theta_dot1"),
        ("climb", "climb"),
        ("flight_time", "flight_time"),
    ):
        assert abs(r[mine] - float(row[theirs])) <= TOL, (mine, r[mine], float(row[theirs]))
    assert r["tau"] == 0.0


def test_model_check_leap(gait_4):
    """docs/MODEL.md §10: one leap from (-0.3874, 0.3713) at tau = 0."""
    r = reference_leap(*gait_4, 0.0)
    assert r["status"] == "ok"
    assert round(r["flight_time"], 7) == 1.5500999
    assert round(r["climb"], 7) == 0.7731509
    assert round(r["theta"], 7) == -0.3873330
    assert round(r["theta_dot"], 7) == 0.3714271
    # flight, then stance to the next tau = 2 pi: landing at pi + flight_time after the flip
    assert r["stance_time"] == pytest.approx(math.pi - r["flight_time"], abs=1e-12)


def test_model_fixed_point(gait, gait_4):
    """docs/MODEL.md §10: the period-1 fixed point and its multipliers."""
    z, jac, eig = reference_fixed_point([*gait_4])
    assert np.abs(z - reference_map(z)).max() < 1e-12
    assert round(z[0], 6) == gait[0]
    assert round(z[1], 6) == gait[1]
    eig = sorted(eig, key=lambda v: v.imag)
    assert round(eig[0].real, 5) == -0.83504 and round(eig[1].real, 5) == -0.83504
    assert round(eig[0].imag, 5) == -0.40925 and round(eig[1].imag, 5) == 0.40925
    assert round(abs(eig[0]), 5) == 0.92993
    assert jac.shape == (2, 2)
    climb = reference_leap(*z)["climb"]
    assert abs(climb - 0.7731) < 1e-4  # docs/MODEL.md prints 0.7731 for 0.773175 (truncated)


# --------------------------------------------------------------------------------------------
# the reference's equations against independent derivations
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("leg", "body", "s"), READINGS)
def test_stance_equation_symbolic(leg, body, s):
    """docs/MODEL.md §3's theta equation equals the Euler-Lagrange equation derived by sympy."""
    import sympy as sp
    A, gamma, l_s, m_s, L_s, J_Ls = 0.8, 0.03486, 0.8, 0.7, 5 / 3, 0.00355
    p = rgeometry._make_model(A, gamma, l_s, m_s, L_s, J_Ls, leg, body, s, 1.0)

    t = sp.symbols("t")
    th = sp.Function("theta")(t)
    phi = A * sp.sin(t)
    aL = th + (sp.pi if leg == "below" else 0)
    aB = aL + (sp.pi if body == "folded" else 0) + s * phi
    Jp = sp.Matrix([-p.L * sp.sin(aL), p.L * sp.cos(aL)])
    Bp = Jp + sp.Matrix([-p.l * sp.sin(aB), p.l * sp.cos(aB)])
    Jd, Bd = Jp.diff(t), Bp.diff(t)
    T = (p.M * Jd.dot(Jd) + p.J * th.diff(t) ** 2 + p.m * Bd.dot(Bd)) / 2
    V = p.g * (p.M * Jp[1] + p.m * Bp[1])
    Lag = T - V
    el = sp.diff(Lag.diff(th.diff(t)), t) - Lag.diff(th)
    q, qd, qdd = sp.symbols("q qd qdd")
    el = el.subs(th.diff(t, 2), qdd).subs(th.diff(t), qd).subs(th, q)
    # the equation is linear in theta'': el = a qdd + b
    a, b = el.diff(qdd), el.subs(qdd, 0)
    fa, fb = (sp.lambdify((t, q, qd), e, "math") for e in (a, b))

    def f(*x):
        return -fb(*x) / fa(*x)

    rng = np.random.default_rng(7)
    for tau, theta, theta_dot in rng.uniform([0, -1.5, -2], [2 * math.pi, 1.5, 2], (5, 3)):
        assert rstance._stance_theta_ddot(p, tau, theta, theta_dot) == pytest.approx(
            f(tau, theta, theta_dot), rel=1e-11, abs=1e-13
        )


def test_flight_against_closed_form(gait_4):
    """The ODE flight (and its wall event) agrees with docs/MODEL.md §4's closed form."""
    p = rgeometry._make_model(0.8, 0.03486, 0.8, 0.7, 5 / 3, 0.00355, "below", "folded", 1, 1.0)
    theta0, theta_dot0, tau0 = *gait_4, 0.0
    y0 = rflight._release_state(p, theta0, theta_dot0, tau0)
    assert np.abs(rflight._flight_tip_velocity(p, tau0, y0)).max() < 1e-15  # tip at rest
    (tau1, y1), sol, tau_end = rflight._fly(p, y0, tau0, 4 * math.pi, 1e-12, 1e-12)
    assert tau_end == tau1
    assert np.abs(sol(tau1) - y1).max() < 1e-12  # the dense output ends at the event

    dt = tau1 - tau0
    k = p.J + p.mu * p.l**2
    H_c = p.J * theta_dot0 + p.mu * p.l**2 * (theta_dot0 + p.s * p.A * math.cos(tau0))
    theta1 = theta0 + (H_c * dt - p.mu * p.l**2 * p.s * p.A * (math.sin(tau1) - math.sin(tau0))) / k
    C1 = y0[0:2] + y0[2:4] * dt - np.array([0.0, 0.5 * p.g * dt**2])
    assert y1[4] == pytest.approx(theta1, abs=1e-11)
    assert np.abs(y1[0:2] - C1).max() < 1e-11
    H_c1 = p.J * y1[5] + p.mu * p.l**2 * (y1[5] + p.s * p.A * math.cos(tau1))
    assert H_c1 == pytest.approx(H_c, abs=1e-11)
    assert rflight._flight_tip(p, tau1, y1)[0] == pytest.approx(-0.5, abs=1e-12)


# --------------------------------------------------------------------------------------------
# the mass layout: the leg's centre of mass along the leg (leg_com), the body's inertia (J_Bs)
# --------------------------------------------------------------------------------------------
TABLE_I = {"A": 0.8, "gamma": 0.03486, "l_s": 0.8, "m_s": 0.7, "L_s": 5 / 3, "J_Ls": 0.00355}
LEAP_KEYS = ("theta", "theta_dot", "tau", "climb", "flight_time", "stance_time", "max_lambda_n")


def test_mass_layout_defaults_are_the_reference_without_them(gait, leap_rows):
    """leg_com = 1, J_Bs = 0 given explicitly is the reference without them, to 1e-13, on the
    first CSV row of each case (every reading there) and on contact leaps; the CSV rows are the
    reference's leaps (test_leaps_csv). A layout a hair off the defaults (r = 1 - 1e-7,
    J_Bs = 1e-9) moves the gait's leap continuously: by more than 1e-12 and less than 1e-5."""
    seen, n = set(), 0
    for row in leap_rows:
        if row["case"] in seen:
            continue
        seen.add(row["case"])
        for release in ("paper", "contact"):
            kw = dict(_row_kwargs(row), release=release)
            a = reference_leap(row["theta0"], row["theta_dot0"], 0.0, **kw)
            b = reference_leap(row["theta0"], row["theta_dot0"], 0.0, leg_com=1.0, J_Bs=0.0, **kw)
            assert a["status"] == b["status"]
            if a["status"] == "ok":
                n += 1
                for k in LEAP_KEYS:
                    assert abs(a[k] - b[k]) <= 1e-13, (k, a[k], b[k])
    assert n >= 6
    z = gait
    base = reference_leap(*z)
    near = reference_leap(*z, leg_com=1.0 - 1e-7, J_Bs=1e-9)
    dev = max(abs(near[k] - base[k]) for k in ("theta", "theta_dot", "climb", "flight_time"))
    assert 1e-12 < dev < 1e-5, dev


@pytest.mark.parametrize(("leg_com", "J_Bs", "z"), [(0.5, 0.02, (-0.5766, 0.9540, 0.0)),
                                                    (0.3, 0.0, (*GAIT_4, 0.7)),
                                                    (0.8, 0.05, (-0.4, 0.35, 1.0))])
def test_layout_flight_conserves_momentum(leg_com, J_Bs, z):
    """Off the defaults theta' varies in flight even at constant H_c (the inertia about C depends
    on phi): along the reference's ODE flight, H_c from the masses stays at its release value
    (1e-11), C stays on the release parabola (1e-11), and theta at the wall hit equals theta0 +
    the quadrature of theta' = (H_c - K_C(phi) s phi') / I_C(phi) (1e-10), with I_C = J' + J_B'
    + mu |B - K|^2 and K_C = J_B' + mu (l'^2 + d l' c) (tests/properties/test_symbolic.py checks
    both against the free robot)."""
    p = rgeometry._make_model(*TABLE_I.values(), "below", "folded", 1, 1.0, leg_com, J_Bs)
    th0, thd0, tau0 = z
    y0 = rflight._release_state(p, th0, thd0, tau0)
    hit, sol, tau_end = rflight._fly(p, y0, tau0, 4 * math.pi, 1e-12, 1e-12)
    assert hit is not None and tau_end > tau0 + 0.5
    tau1, y1 = hit
    H0 = rflight._flight_H_c(p, tau0, y0)
    for t in np.linspace(tau0, tau1, 40):
        y = sol(t)
        assert abs(rflight._flight_H_c(p, t, y) - H0) < 1e-11
        par = y0[0:2] + y0[2:4] * (t - tau0) - np.array([0.0, 0.5 * p.g * (t - tau0) ** 2])
        assert np.abs(y[0:2] - par).max() < 1e-11

    def theta_dot(t):
        c, _ = rgeometry._c(p, p.A * math.sin(t))
        return (H0 - rgeometry._coupling_C(p, c) * p.s * p.A * math.cos(t)) / rgeometry._I_C(p, c)

    assert y1[4] == pytest.approx(th0 + quad(theta_dot, tau0, tau1, epsabs=1e-13, epsrel=1e-13,
                                             limit=200)[0], abs=1e-10)
    assert y1[5] == pytest.approx(theta_dot(tau1), abs=1e-11)
    # theta' is not constant plus a multiple of phi' as at r = 1 (the layout matters in flight)
    assert abs(rgeometry._I_C(p, 1.0) - rgeometry._I_C(p, -1.0)) > 1e-3


def test_layout_fixed_points_reproduce_the_probe(gait_4):
    """The independent probe (a sympy Lagrangian and a SciPy map outside this project): with the
    leg's mass at the leg's midpoint (J_L about it), Table I, A = 0.8, the period-1 point's
    complex pair has |lambda| 0.977 at omega = 15 rad/s and 1.005 at 20 (a Neimark-Sacker
    bifurcation between), arg lambda ~ 141 deg at 55; with the mass at the joint, 0.93. The
    reference gives 0.97704, 1.00479, 141.08 deg and 0.92993 (omega -> gamma with footnote 1's
    g = 0.98, d_wall = 0.045)."""
    def multipliers(leg_com, omega):
        kw = dict(TABLE_I, gamma=0.98 / (0.045 * omega**2), leg_com=leg_com, rtol=1e-11,
                  atol=1e-12)
        _z, _jac, eig = reference_fixed_point([*gait_4], **kw)
        return eig[np.argmax(eig.imag)]

    assert abs(multipliers(0.5, 15.0)) == pytest.approx(0.97704, abs=2e-5)
    assert abs(multipliers(0.5, 20.0)) == pytest.approx(1.00479, abs=2e-5)
    assert math.degrees(np.angle(multipliers(0.5, 55.0))) == pytest.approx(141.08, abs=0.02)
    assert abs(multipliers(1.0, 25.0)) == pytest.approx(0.92993, abs=2e-5)


#: The numba leap at fine stance tolerances (the reference runs at rtol = atol = 1e-12).
_FINE = dict(rtol=1e-12, atol=1e-14)


@settings(max_examples=24, deadline=None, derandomize=True, phases=(Phase.generate,),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(leg_com=st.floats(0.3, 1.0), J_Bs=st.floats(0.0, 0.05),
       scale=st.tuples(*[st.floats(0.9, 1.1)] * 5),
       z=st.tuples(st.floats(-0.55, -0.25), st.floats(0.25, 0.6), st.floats(0.0, 0.5)),
       release=st.sampled_from(["paper", "contact"]))
def test_numba_matches_reference_mass_layout(leap_tally, leg_com, J_Bs, scale, z, release):
    """numba Model(Params(leg_com=..., J_Bs=...)).leap equals the reference to 1e-9 (theta,
    theta', tau, climb, flight time, stance time), with the same status and the same largest
    normal force over the stance (2e-5) and tension_landing flag, at leg_com in [0.3, 1],
    J_Bs in [0, 0.05], A, gamma, l_s, L_s, J_Ls within 10 % of Table I, releases near the gait,
    both release rules (24 derandomized draws)."""
    from dsac import Model, Options, Params, Reading

    pk = {k: v * f for (k, v), f in zip({k: TABLE_I[k] for k in TABLE_I if k != "m_s"}.items(),
                                        scale, strict=True)}
    pk.update(m_s=0.7, leg_com=leg_com, J_Bs=J_Bs)
    th, thd, tau = z
    if release == "paper":
        tau = 0.0
    ref = reference_leap(th, thd, tau, release=release, **pk)
    r = Model(Params(**pk), Reading(release=release), Options(**_FINE)).leap(th, thd, tau)
    leap_tally["numba vs reference, mass layout"][ref["status"]] += 1
    assert r.status == ref["status"], (r.status, ref["status"], pk, z)
    if r.status != "ok":
        return
    dev = {"theta": abs(r.theta - ref["theta"]), "theta_dot": abs(r.theta_dot - ref["theta_dot"]),
           "tau": abs((r.tau - ref["tau"] + math.pi) % (2 * math.pi) - math.pi),
           "climb": abs(r.climb - ref["climb"]),
           "flight_time": abs(r.flight_time - ref["flight_time"]),
           "stance_time": abs(r.stance_time - ref["stance_time"])}
    assert max(dev.values()) <= TOL, (dev, pk, z, release)
    # the wall force along the stance: both estimate a continuous maximum (test_kernels.py)
    assert r.max_lambda_n == pytest.approx(ref["max_lambda_n"], rel=2e-5, abs=1e-6)
    if abs(ref["lambda_n_landing"]) > 1e-9:
        assert ("tension_landing" in r.flags) == (ref["lambda_n_landing"] > 0.0)


LAYOUT_KEYS = [(*g, gap, rel) for g in READINGS for gap in (1.0, 2.0)
               for rel in ("paper", "contact")]
#: Admissible parameter box of the all-readings draws (as tests/kernels/test_kernels.py), and
#: the layout.
BOX = {"A": (0.3, 1.4), "gamma": (0.01, 0.12), "l_s": (0.4, 1.2), "m_s": (0.3, 0.9),
       "L_s": (1.0, 2.5), "J_Ls": (0.0, 0.02), "leg_com": (0.3, 1.0), "J_Bs": (0.0, 0.05)}


@pytest.mark.parametrize("key", LAYOUT_KEYS, ids=lambda k: "-".join(map(str, k)))
def test_numba_matches_reference_mass_layout_every_reading(key):
    """Every reading and rule, parameters anywhere in BOX (leg_com in [0.3, 1], J_Bs in [0,
    0.05]): the first 2 seeded random releases that numba leaps ok, the reference leaps ok too,
    to 1e-9 (theta, theta', tau, climb, flight time, stance time; measured worst 1.3e-11)."""
    from dsac import Model, Options, Params, Reading

    leg, body, s, gap, rel = key
    reading = dict(leg=leg, body=body, phase_sign=s, wall_gap=gap)
    rng = np.random.default_rng(LAYOUT_KEYS.index(key))
    n = 0
    for _ in range(2000):
        if n >= 2:
            break
        pk = {k: float(rng.uniform(*v)) for k, v in BOX.items()}
        z = (rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5),
             0.0 if rel == "paper" else rng.uniform(0.0, 2 * math.pi))
        r = Model(Params(**pk), Reading(release=rel, **reading), Options(**_FINE)).leap(*z)
        if r.status != "ok":
            continue
        ref = reference_leap(*z, release=rel, **reading, **pk)
        assert ref["status"] == "ok", (ref, pk, z)
        for mine, theirs in ((r.theta, ref["theta"]), (r.theta_dot, ref["theta_dot"]),
                             (r.climb, ref["climb"]), (r.flight_time, ref["flight_time"]),
                             (r.stance_time, ref["stance_time"])):
            assert abs(mine - theirs) <= TOL, (pk, z, r, ref)
        assert abs((r.tau - ref["tau"] + math.pi) % (2 * math.pi) - math.pi) <= TOL
        n += 1
    assert n == 2


@pytest.mark.parametrize(("leg_com", "J_Bs"), [(0.0, 0.0), (0.0, 0.05), (0.6, 10.0),
                                            (1.0 - 1e-6, 1e-6)])
def test_numba_matches_reference_layout_edges(leg_com, J_Bs):
    """The ends of the declared ranges: the leg's mass at the tip (leg_com = 0), the largest body
    inertia (J_Bs = 10) and a layout a hair off the defaults (the kernels' quadrature flight next
    to its closed form): 6 seeded releases near the gait, both rules, same status and the same
    leap to 1e-9 (measured <= 4e-12)."""
    from dsac import Model, Options, Params, Reading

    rng = np.random.default_rng(int(leg_com * 100 + J_Bs))
    ok = 0
    for k in range(6):
        rel = ("paper", "contact")[k % 2]
        pk = dict(TABLE_I, A=0.8 * rng.uniform(0.9, 1.1), J_Ls=0.00355 * rng.uniform(0.0, 2.0),
                  leg_com=leg_com, J_Bs=J_Bs)
        z = (rng.uniform(-1.0, 0.0), rng.uniform(0.0, 1.2), 0.0 if rel == "paper" else
             rng.uniform(0.0, 0.5))
        ref = reference_leap(*z, release=rel, **pk)
        r = Model(Params(**pk), Reading(release=rel), Options(**_FINE)).leap(*z)
        assert r.status == ref["status"], (pk, z, r.status, ref["status"])
        if r.status != "ok":
            continue
        ok += 1
        for mine, theirs in ((r.theta, ref["theta"]), (r.theta_dot, ref["theta_dot"]),
                             (r.climb, ref["climb"]), (r.flight_time, ref["flight_time"])):
            assert abs(mine - theirs) <= TOL, (pk, z, r, ref)
        assert abs((r.tau - ref["tau"] + math.pi) % (2 * math.pi) - math.pi) <= TOL
    assert ok >= 3


def test_layout_fixed_point_numba_equals_reference():
    """The period-1 point with the leg's mass at the leg's midpoint and J_Bs = 0.01, omega = 20
    rad/s (past the Neimark-Sacker bifurcation of the independent probe): dsac.analysis.fixed_point
    (numba, exact Jacobian) equals reference_fixed_point (SciPy, central differences) to 1e-9
    in the point and 1e-6 in the multipliers (measured 1e-12 and 5e-9; |lambda| = 1.00963)."""
    from dsac import Model, Options, Params
    from dsac.analysis import fixed_point

    kw = dict(TABLE_I, gamma=0.98 / (0.045 * 20.0**2), leg_com=0.5, J_Bs=0.01)
    z_ref, _jac, eig_ref = reference_fixed_point([-0.58, 0.97], **kw)
    m = Model(Params(**kw), options=Options(**_FINE))
    fp = fixed_point(m, (-0.58, 0.97))
    assert fp.ok
    assert np.abs(np.asarray(fp.z) - z_ref).max() < 1e-9
    lam = np.sort_complex(np.asarray(fp.multipliers))
    assert np.abs(lam - np.sort_complex(eig_ref)).max() < 1e-6
    assert abs(lam[0]) == pytest.approx(1.00963, abs=1e-5)


# --------------------------------------------------------------------------------------------
# behaviour of the reference
# --------------------------------------------------------------------------------------------
def test_blocked_depth(gait):
    """Documents a conflict in the spec and its resolution: at the §10 gait the paper-release tip
    accelerates into the wall it leaves (the wall still pushes, lambda_n < 0) and dips ~0.006
    d_wall into it, so the literal docs/MODEL.md §7 "blocked" test (``blocked_depth=0``) ends the
    very leaps that §10 and leaps.csv report as ok; the default depth 0.1 lets them through,
    and a depth below the dip blocks them again."""
    theta, theta_dot = gait
    p = rgeometry._make_model(0.8, 0.03486, 0.8, 0.7, 5 / 3, 0.00355, "below", "folded", 1, 1.0)
    y0 = rflight._release_state(p, theta, theta_dot, 0.0)
    assert rflight._flight_tip_acceleration(p, 0.0, y0)[0] == pytest.approx(0.397, abs=1e-3)
    assert rstance._lambda_n(p, 0.0, theta, theta_dot) == pytest.approx(-0.390, abs=1e-3)
    assert reference_leap(theta, theta_dot, blocked_depth=0.0)["status"] == "blocked"
    ok = reference_leap(theta, theta_dot)
    assert ok["status"] == "ok"
    assert 0.004 < ok["tip_depth"] < 0.008
    half = reference_leap(theta, theta_dot, blocked_depth=0.5 * ok["tip_depth"])
    assert half["status"] == "blocked"
    assert reference_leap(theta, theta_dot, blocked_depth=1.01 * ok["tip_depth"])["status"] == "ok"
    with pytest.raises(ValueError):
        reference_leap(theta, theta_dot, blocked_depth=-1.0)


def test_contact_release(gait):
    """release="contact" at the gait: lambda_n crosses zero ~0.35 rad after tau = 2 pi (§6)."""
    r = reference_leap(*gait, release="contact")
    assert r["status"] == "ok"
    assert 0.3 < r["tau"] < 0.4
    assert abs(r["max_lambda_n"]) < 1e-9  # the stance ends at lambda_n = 0, its largest value
    # lambda_n = 0 at release leaves only the tangential force: even the literal test passes it
    r2 = reference_leap(r["theta"], r["theta_dot"], r["tau"], release="contact", blocked_depth=0.0)
    assert r2["status"] == "ok"


def test_statuses_and_bad_input(gait):
    z = gait
    assert reference_leap(*z, flight_limit=1.0)["status"] == "no_wall"
    assert reference_leap(*z, stance_limit=1.0)["status"] == "fall"
    fall = reference_leap(*z, release="contact", stance_limit=0.1)
    assert fall["status"] == "fall"
    assert reference_leap(math.nan, 0.3)["status"] == "nonfinite"
    assert np.isnan(reference_map([math.nan, 0.0])).all()
    with pytest.raises(ValueError):
        reference_leap(*z, leg="sideways")
    with pytest.raises(ValueError):
        reference_leap(*z, release="sometimes")
    with pytest.raises(ValueError):
        reference_map(z, release="contact")


def test_max_lambda_n_peak_in_the_last_scan_interval():
    """A hypothesis draw (reading above/folded/+1/D=2, paper release): the stance runs 6.24 into
    the next period and lambda_n peaks 0.0062 before the release, between the reference's last
    two scan samples. The reference refines every local maximum of its scan, the ends included
    (refining only an interior largest sample gives 1.8858343). A dense scan
    of its own solution (200,001 points) and the numba kernel (samples <= max_step apart plus
    parabola checks; also at max_step 0.001) give 1.8864967."""
    pk = {"A": 1.283739459183141, "gamma": 0.09025991862130735, "l_s": 1.046509368724996,
          "m_s": 0.6713766114693187, "L_s": 1.5204825820023178, "J_Ls": 0.01566657720199914}
    z = (1.8732866239731296, -0.9667726434362768)
    reading = {"leg": "above", "body": "folded", "phase_sign": 1, "wall_gap": 2.0}
    ref = reference_leap(*z, 0.0, release="paper", **pk, **reading)
    assert ref["status"] == "ok"
    assert ref["stance_time"] == pytest.approx(6.2403914339, abs=1e-8)
    assert ref["max_lambda_n"] == pytest.approx(1.88649675, abs=2e-8)
    from dsac import Model, Options, Params, Reading

    m = Model(Params(**pk), Reading(**reading), Options(rtol=1e-12))
    assert m.leap(*z).max_lambda_n == pytest.approx(ref["max_lambda_n"], abs=1e-8)  # parabola
    assert m.replace(max_step=0.001).leap(*z).max_lambda_n == pytest.approx(ref["max_lambda_n"],
                                                                             abs=1e-9)


def test_reference_imports_nothing_of_the_package():
    """The oracle shares no code with what it checks: its modules import only the standard
    library, numpy, scipy and each other."""
    import ast

    import dsac.reference

    allowed = {"__future__", "math", "dataclasses", "numpy", "scipy"}
    for path in Path(dsac.reference.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                roots = {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                if node.level == 1:  # a sibling module of dsac.reference
                    continue
                roots = {(node.module or "").split(".")[0]}
            else:
                continue
            assert roots <= allowed, (path.name, roots)
