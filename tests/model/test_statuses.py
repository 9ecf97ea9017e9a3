"""Statuses and flags of a leap (docs/MODEL.md §7), orbits that end, and parameter validation.

Every status and flag is produced by a constructed case and reported by ``Model.leap`` as such,
never as an exception; where the SciPy reference can tell (status, normal force at landing,
largest normal force, tip depth), it is asked too. ``Options(strict=...)`` turns flags into the
status ``flagged``; ``Model.iterate`` stops at the first leap that is not ``ok``. Bad parameters
raise ``ParameterError`` naming the parameter and its range. Footnote 1's physical set converts
to Table I.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import GAIT

from dsac import Model, Options, ParameterError, Params, Physical, Reading
from dsac.params import (
    D_WALL,
    FLAGS,
    MODEL_PARAMS,
    OPTION_PARAMS,
    PHYSICAL_PARAMS,
    READINGS,
    RELEASES,
    STATUSES,
    G,
    gamma_from_omega,
    omega_from_gamma,
)
from dsac.reference import reference_leap

#: constructed cases (default reading and Table I unless stated), found once by a search
DIVE = (1.24, -1.5)  # the tip swings ~0.94 d_wall deep into the wall it leaves
TENSION_LANDING = (-0.28, 1.09)  # lambda_n = +0.43 just after impact
TENSION_STANCE = (-0.64, -0.07)  # lambda_n = -0.67 at landing, up to +0.92 later in the stance
JOINT_ONLY = (-0.05, 0.88)  # the joint passes a wall's plane, the body does not
#: contact release, A = 0.16, gamma = 0.13, body straight: lambda_n stays <= -0.0138 for 4 pi
NEVER_RELEASES = (0.0, -0.26, 0.28)


def _assert_result_shape(r):
    assert r.status in STATUSES
    assert set(r.flags) <= set(FLAGS)
    if r.status == "ok":
        assert all(math.isfinite(v) for v in (r.theta, r.theta_dot, r.tau, r.climb,
                                               r.flight_time, r.stance_time))


# --------------------------------------------------------------------------------------------
# statuses
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
def test_no_wall():
    """no_wall: a flight limit shorter than the gait's flight (1.55), and a robot that barely
    moves its body (A = 0.01) released at rest, whose tip never reaches the far wall within
    4 pi; the reference agrees. The flight time reported is the limit."""
    r = Model(options=Options(flight_limit=1.0)).leap(*GAIT)
    assert r.status == "no_wall" and r.flight_time == pytest.approx(1.0)
    assert math.isnan(r.theta) and math.isnan(r.climb)
    _assert_result_shape(r)
    still = Model(Params(A=0.01)).leap(GAIT[0], 0.0)
    assert still.status == "no_wall"
    assert still.flight_time == pytest.approx(4 * math.pi)
    assert reference_leap(GAIT[0], 0.0, A=0.01)["status"] == "no_wall"
    assert reference_leap(*GAIT, flight_limit=1.0)["status"] == "no_wall"


@pytest.mark.nojit
def test_blocked():
    """blocked: the literal rule (blocked_depth = 0) blocks the Table I gait, whose tip only
    dips ~0.006 d_wall into the wall it leaves (ok at the default 0.1); a state whose tip swings
    0.94 d_wall into that wall is blocked at the default, and at depth 0.5; reference agrees."""
    literal = Model(options=Options(blocked_depth=0.0)).leap(*GAIT)
    assert literal.status == "blocked"
    assert "tip_into_wall" in literal.flags
    assert Model().leap(*GAIT).status == "ok"
    assert reference_leap(*GAIT, blocked_depth=0.0)["status"] == "blocked"
    for depth in (0.1, 0.5):
        r = Model(options=Options(blocked_depth=depth)).leap(*DIVE)
        assert r.status == "blocked"
        assert "tip_into_wall" in r.flags
        _assert_result_shape(r)
    ref = reference_leap(*DIVE)
    assert ref["status"] == "blocked"
    assert ref["tip_depth"] == pytest.approx(0.94, abs=0.01)
    assert Model(options=Options(blocked_depth=1.0)).leap(*DIVE).status != "blocked"


@pytest.mark.nojit
def test_fall():
    """fall: a paper-release stance longer than stance_limit (the gait's lasts 1.59), a contact
    release whose stance_limit is 0.1, and a contact release where lambda_n never crosses zero
    within 4 pi (the reference's dense maximum of lambda_n is -0.0138)."""
    paper = Model(options=Options(stance_limit=1.0)).leap(*GAIT)
    assert paper.status == "fall"
    contact = Model(reading=Reading(release="contact"),
                    options=Options(stance_limit=0.1)).leap(*GAIT)
    assert contact.status == "fall"
    assert contact.stance_time == pytest.approx(0.1, abs=1e-12)
    never = Model(Params(A=0.16, gamma=0.13), Reading(body="straight", release="contact"))
    r = never.leap(*NEVER_RELEASES)
    assert r.status == "fall"
    assert r.stance_time == pytest.approx(4 * math.pi, abs=1e-12)
    assert r.max_lambda_n < 0
    ref = reference_leap(*NEVER_RELEASES, A=0.16, gamma=0.13, body="straight", release="contact")
    assert ref["status"] == "fall"
    assert ref["max_lambda_n"] == pytest.approx(-0.0138, abs=1e-4)
    for x in (paper, contact, r):
        _assert_result_shape(x)


@pytest.mark.nojit
@pytest.mark.parametrize("bad", [(math.nan, 0.37, 0.0), (-0.39, math.inf, 0.0),
                                 (-0.39, 0.37, math.nan), (-math.inf, 0.0, 0.0)])
@pytest.mark.parametrize("release", ("paper", "contact"))
def test_nonfinite_input(bad, release):
    """nonfinite: a NaN or infinite state is a status, not an exception; map() gives NaNs."""
    m = Model(reading=Reading(release=release))
    r = m.leap(*bad)
    assert r.status == "nonfinite"
    assert math.isnan(r.theta) and math.isnan(r.theta_dot)
    z = np.array(bad[: m.state_dim])
    if np.isfinite(z).all():
        return  # the paper map (theta, theta') -> (theta, theta') has no tau to spoil
    pz = m.map(z)
    assert pz.status == "nonfinite" and np.isnan(pz.z).all()


# --------------------------------------------------------------------------------------------
# flags
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
def test_gait_flags():
    """At the Table I gait: body_crosses_wall (the body swings out to x ~ -0.85, docs/MODEL.md §7)
    and tip_into_wall (~0.006 deep), neither tension flag, the joint stays between the walls;
    the real-frame trajectory shows the same."""
    m = Model()
    r = m.leap(*GAIT)
    assert r.status == "ok"
    assert set(r.flags) == {"body_crosses_wall", "tip_into_wall"}
    tr = m.trajectory(*GAIT, n_leaps=1, dt=0.002)
    flight = tr.stance == 0
    assert tr.body_x[flight].min() == pytest.approx(-0.85, abs=0.01)
    assert np.abs(tr.joint_x).max() < 0.5
    assert tr.tip_x[flight].max() - 0.5 == pytest.approx(0.006, abs=0.001)
    assert reference_leap(*GAIT)["tip_depth"] == pytest.approx(0.006, abs=0.001)


@pytest.mark.nojit
def test_tension_landing():
    """tension_landing: lambda_n > 0 just after impact (the reference: +0.43)."""
    r = Model().leap(*TENSION_LANDING)
    assert r.status == "ok"
    assert "tension_landing" in r.flags
    assert reference_leap(*TENSION_LANDING)["lambda_n_landing"] == pytest.approx(0.430, abs=1e-3)
    # with the contact release the stance then has zero length
    c = Model(reading=Reading(release="contact")).leap(*TENSION_LANDING)
    assert c.status == "ok" and "tension_landing" in c.flags and c.stance_time == 0.0


def test_tension_stance():
    """tension_stance: compression at landing, tension (+0.92) later in the paper stance."""
    r = Model().leap(*TENSION_STANCE)
    assert r.status == "ok"
    assert "tension_stance" in r.flags and "tension_landing" not in r.flags
    ref = reference_leap(*TENSION_STANCE)
    assert ref["lambda_n_landing"] < -0.6
    assert ref["max_lambda_n"] == pytest.approx(0.917, abs=1e-3)
    assert r.max_lambda_n == pytest.approx(ref["max_lambda_n"], abs=0.05)


def test_joint_crosses_wall():
    """joint_crosses_wall without body_crosses_wall, confirmed on the real-frame trajectory."""
    m = Model()
    r = m.leap(*JOINT_ONLY)
    assert r.status == "ok"
    assert "joint_crosses_wall" in r.flags and "body_crosses_wall" not in r.flags
    tr = m.trajectory(*JOINT_ONLY, n_leaps=1, dt=0.002)
    assert np.abs(tr.joint_x).max() > 0.5 + 1e-3
    assert np.abs(tr.body_x).max() < 0.5


@pytest.mark.nojit
def test_strict_flags_end_a_leap():
    """Options(strict=...) turns a flag into the status flagged (the flags are still reported);
    flags not listed leave the leap ok."""
    m = Model(options=Options(strict=("body_crosses_wall",)))
    r = m.leap(*GAIT)
    assert r.status == "flagged" and "body_crosses_wall" in r.flags
    assert Model(options=Options(strict=("tip_into_wall",))).leap(*GAIT).status == "flagged"
    strict = Options(strict=("tension_landing", "joint_crosses_wall"))
    assert Model(options=strict).leap(*GAIT).status == "ok"
    strict = Options(strict=("tension_landing",))
    assert Model(options=strict).leap(*TENSION_LANDING).status == "flagged"
    it = m.iterate(*GAIT, n=5)
    assert STATUSES[it.status_codes[0]] == "flagged" and it.status == "flagged" and it.n_ok == 0


@pytest.mark.nojit
def test_iterate_stops_at_first_failure():
    """Model.iterate from (0.1, 0.37): four ok leaps (each equal to chained Model.leap calls),
    then blocked, then not_run with NaN values for the rest of the orbit."""
    m = Model()
    it = m.iterate(0.1, 0.37, 0.0, n=12)
    st = [STATUSES[s] for s in it.status_codes]
    assert st == ["ok"] * 4 + ["blocked"] + ["not_run"] * 7
    assert it.n_ok == 4 and it.status == "blocked"
    z = (0.1, 0.37, 0.0)
    for i in range(4):
        r = m.leap(*z)
        assert r.status == "ok"
        assert (it.theta[i], it.theta_dot[i], it.climb[i]) == (r.theta, r.theta_dot,
                                                                         r.climb)
        z = (r.theta, r.theta_dot, r.tau)
    assert m.leap(*z).status == "blocked"
    assert np.isnan(it.theta[4:]).all() and np.isnan(it.climb[5:]).all()
    assert np.all(np.diff(it.t_release[:4]) > 0)
    with pytest.raises(ValueError):
        m.iterate(*GAIT, n=0)


# --------------------------------------------------------------------------------------------
# lambda_n between samples, the contact release point
# --------------------------------------------------------------------------------------------
def test_tension_between_steps_is_seen():
    """From (-0.7392924344486261, 0.6685056812909871) (default reading, Table I) lambda_n rises
    to +3.27e-4 mid-stance (reference dense scan; also Model.trajectory at dt = 1e-3), but
    Model.leap reports max_lambda_n = -1.1e-4 and no tension_stance flag."""
    z = (-0.7392924344486261, 0.6685056812909871)
    ref = reference_leap(*z)
    assert ref["max_lambda_n"] == pytest.approx(3.27e-4, abs=1e-5)
    r = Model().leap(*z)
    assert r.max_lambda_n == pytest.approx(ref["max_lambda_n"], abs=1e-6)
    assert "tension_stance" in r.flags


def test_contact_release_max_lambda_n():
    """At the gait with the contact release the stance ends where lambda_n crosses zero, so its
    largest lambda_n is 0 (reference: |max| < 1e-9); Model.leap reports -0.035."""
    ref = reference_leap(*GAIT, release="contact")
    assert abs(ref["max_lambda_n"]) < 1e-9
    r = Model(reading=Reading(release="contact")).leap(*GAIT)
    assert abs(r.max_lambda_n) < 1e-6


# --------------------------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
def test_physical_to_table_one():
    """Footnote 1's physical set converts to Table I: m_s 0.7, l_s 0.8, L_s 1.667, J_Ls
    0.00356, gamma 0.0348 at omega = 25 rad/s (docs/MODEL.md §1: 0.003556 and 0.03484)."""
    p = Physical().to_params()
    assert p.m_s == pytest.approx(0.7, abs=1e-15)
    assert p.l_s == pytest.approx(0.8, abs=1e-15)
    assert round(p.L_s, 3) == 1.667
    assert round(p.J_Ls, 5) == 0.00356 and round(p.J_Ls, 6) == 0.003556
    assert round(p.gamma, 4) == 0.0348 and round(p.gamma, 5) == 0.03484
    assert p.gamma == pytest.approx(0.98 / (0.045 * 25.0**2), rel=1e-15)
    assert p.A == 0.8
    assert float(gamma_from_omega(25.0)) == pytest.approx(p.gamma, rel=1e-15)
    assert Model().replace(omega=25.0).params.gamma == pytest.approx(p.gamma, rel=1e-15)
    assert Model.from_physical(Physical(omega=30.0)).params.gamma == pytest.approx(
        0.98 / (0.045 * 900.0), rel=1e-15)



@pytest.mark.nojit
def test_defaults_come_from_the_tables():
    """Each dataclass has exactly the fields of its table, with the table's defaults; the
    omega <-> gamma conversions default to footnote 1's g and d_wall (G, D_WALL)."""
    from dataclasses import fields

    for cls, table in ((Params, MODEL_PARAMS), (Physical, PHYSICAL_PARAMS),
                       (Options, OPTION_PARAMS)):
        own = {f.name: f.default for f in fields(cls) if f.name != "strict"}
        assert own == {name: spec.default for name, spec in table.items()}, cls.__name__
    r = Reading()
    assert (r.leg, r.body, r.phase_sign, r.wall_gap) == tuple(v[0] for v in READINGS.values())
    assert r.release == RELEASES[0]
    assert (G, D_WALL) == (Physical().g, Physical().d_wall) == (0.98, 0.045)
    for w in (7.77, 13.7, 19.3, 25.0, 31.1):  # the conversions every caller had, to the bit
        assert gamma_from_omega(w) == 0.98 / (0.045 * w**2)
        assert gamma_from_omega(w) == Physical(omega=w).to_params().gamma
        assert gamma_from_omega(w) == Model().replace(omega=w).params.gamma
        assert omega_from_gamma(gamma_from_omega(w)) == pytest.approx(w, rel=1e-15)
    ws = np.array([7.77, 25.0])
    assert np.array_equal(gamma_from_omega(ws), 0.98 / (0.045 * ws * ws))
    assert np.allclose(omega_from_gamma(gamma_from_omega(ws)), ws, rtol=1e-15, atol=0.0)
    gs = np.array([0.03486, 0.0712])
    assert np.array_equal(omega_from_gamma(gs), np.sqrt(0.98 / (0.045 * gs)))  # the sweeps'
    assert omega_from_gamma(0.03486) == Model().omega == math.sqrt(0.98 / 0.045 / 0.03486)
    assert omega_from_gamma(1e-320) == math.inf == omega_from_gamma(np.array([1e-320]))[0]
    assert gamma_from_omega(25.0, g=1.0, d_wall=1.0) == 1.0 / 625.0
    assert gamma_from_omega(1e-3, d_wall=1e-320) == math.inf  # d_wall omega^2 underflows

BAD_VALUES = [
    (Params, "A", -0.1), (Params, "A", 4.0), (Params, "A", math.nan), (Params, "m_s", 1.0),
    (Params, "m_s", 0.0), (Params, "gamma", math.inf), (Params, "gamma", 0.0),
    (Params, "l_s", -1.0), (Params, "L_s", "abc"), (Params, "J_Ls", -1e-9),
    (Options, "rtol", 0.0), (Options, "atol", math.nan), (Options, "flight_limit", -1.0),
    (Options, "stance_limit", math.inf), (Options, "blocked_depth", -0.1),
    (Physical, "M", -0.3), (Physical, "omega", math.inf), (Physical, "d_wall", 0.0),
    (Physical, "J_L", None),
]
SPECS = {Params: MODEL_PARAMS, Options: OPTION_PARAMS, Physical: PHYSICAL_PARAMS}


@pytest.mark.nojit
@pytest.mark.parametrize(("cls", "name", "value"), BAD_VALUES,
                         ids=[f"{c.__name__}-{n}-{v}" for c, n, v in BAD_VALUES])
def test_parameter_errors_name_parameter_and_range(cls, name, value):
    """An out-of-range, non-finite or non-numeric value raises ParameterError with a one-line
    message naming the parameter and its allowed range."""
    with pytest.raises(ParameterError) as e:
        cls(**{name: value})
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith(name + " ") or f" {name} " in msg or msg.startswith(name)
    assert SPECS[cls][name].range_text() in msg


@pytest.mark.nojit
@pytest.mark.parametrize(("kw", "word"), [
    ({"leg": "sideways"}, "leg"), ({"body": "bent"}, "body"), ({"phase_sign": 0}, "phase_sign"),
    ({"phase_sign": 0.5}, "phase_sign"), ({"wall_gap": -1.0}, "wall_gap"),
    ({"wall_gap": math.nan}, "wall_gap"), ({"release": "sometimes"}, "release"),
])
def test_reading_errors(kw, word):
    """Bad readings raise ParameterError naming the field (and the choices)."""
    with pytest.raises(ParameterError, match=word):
        Reading(**kw)


@pytest.mark.nojit
def test_strict_must_name_flags():
    with pytest.raises(ParameterError, match="strict"):
        Options(strict=("body_hits_wall",))
    assert Options(strict=FLAGS).strict == FLAGS


@pytest.mark.parametrize("z", [(-3.0, 1e250), (-1.6, 1e300)])
def test_huge_finite_state_is_refused(z):
    """A finite state far outside the state domain (dsac.params.STATE) is a ParameterError
    naming the component and the domain, not a ZeroDivisionError from the numba kernel."""
    with pytest.raises(ParameterError, match=r"theta_dot = 1e\+\d+ is out of range; "
                       r"allowed \[-1000, 1000\]"):
        Model().leap(*z)


def test_tiny_leg_length_does_not_raise():
    """An admissible parameter value must give a Model (or a ParameterError if the range is
    narrowed), not a ZeroDivisionError from the coefficient table."""
    try:
        Model(Params(L_s=1e-200)).leap(*GAIT)
    except ParameterError:
        pass


def test_brief_tension_ends_contact_stance():
    """Reading below/straight/s=+1/D=2, contact release: lambda_n crosses zero upward 1.2340
    after landing and stays > 0 for ~0.08 (peak +7.9e-4, Model.trajectory shows it too); the
    reference releases there, Model.leap only at 2.3067 (theta 0.199 vs -0.303). With
    max_step <= 0.1 the kernel agrees to 1e-11."""
    pk = {"A": 1.2206199340613206, "gamma": 0.05444786576412048, "l_s": 0.524215794328424,
          "m_s": 0.7994674163230469, "L_s": 2.1966081128809134, "J_Ls": 0.010717333531405264}
    z = (-1.347378652559288, 1.450041083968604, 4.919895751387271)
    reading = {"leg": "below", "body": "straight", "phase_sign": 1, "wall_gap": 2.0}
    ref = reference_leap(*z, release="contact", **pk, **reading)
    assert ref["status"] == "ok"
    assert ref["stance_time"] == pytest.approx(1.2340024326, abs=1e-9)
    m = Model(Params(**pk), Reading(release="contact", **reading))
    assert m.replace(max_step=0.05).leap(*z).stance_time == pytest.approx(ref["stance_time"],
                                                                           abs=1e-9)
    r = m.leap(*z)
    assert r.stance_time == pytest.approx(ref["stance_time"], abs=1e-9)
    assert r.theta == pytest.approx(ref["theta"], abs=1e-9)
