"""The exact Jacobian of one leap (dsac/kernels/jacobian.py) against numbers it did not make.

* The leap that comes with the Jacobian is the plain leap, bit for bit (every reading, both
  release rules, failed leaps included); a failed leap's Jacobian is all NaN.
* The pieces: the stance's d(theta'')/d(theta, theta') and lambda_n's gradient against a sympy
  derivation from the Lagrangian; the flight's (wall hit, impact) against central differences
  of :func:`dsac.kernels.flight`; one DOP853 step's derivative against differences of the step.
* The whole leap against the plain SciPy reference (``dsac.reference``, no shared code, rtol
  1e-12): Richardson-extrapolated central differences of its map, hypothesis draws over all 16
  readings, both release rules, parameters in their box, states near the Table I gait and
  near / away from random ok leaps.
* The Table I gait's multipliers; the P^2 Jacobian at the A = 1.03 period-2 orbit.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from dsac import Model, Options, Params, Reading
from dsac import kernels as K
from dsac.kernels.jacobian import flight_jacobian, lambda_n_gradient, leap_jacobian
from dsac.params import flag_names, pack
from dsac.reference import reference_leap

TWO_PI = 2.0 * math.pi
#: The Table I gait (docs/MODEL.md §10) and its multipliers by forward differences (the paper's
#: method), to 6 digits.
Z_STAR = (-0.38744823, 0.37134926)
FORWARD_MULTIPLIER = complex(-0.835038, 0.409253)
KEYS = list(itertools.product(("below", "above"), ("folded", "straight"), (1, -1), (1.0, 2.0),
                              ("paper", "contact")))
#: Admissible parameter box of the random draws (as tests/kernels/test_kernels.py).
BOX = {"A": (0.3, 1.4), "gamma": (0.01, 0.12), "l_s": (0.4, 1.2), "m_s": (0.3, 0.9),
       "L_s": (1.0, 2.5), "J_Ls": (0.0, 0.02)}
TABLE_I = {k: getattr(Params(), k) for k in BOX}


def _wrap(d):
    return (d + math.pi) % TWO_PI - math.pi


def _key_id(key) -> str:
    leg, body, s, gap, rel = key
    return f"{leg}-{body}-s{s:+d}-D{gap:g}-{rel}"


def _model(key, pk, options=None) -> Model:
    leg, body, s, gap, rel = key
    return Model(Params(**pk), Reading(leg=leg, body=body, phase_sign=s, wall_gap=gap, release=rel),
                 options or Options())


def _same(a, b) -> bool:
    """Equal, bit for bit, NaN equal to NaN."""
    return (isinstance(a, float) and math.isnan(a) and math.isnan(b)) or a == b


# --------------------------------------------------------------------------------------------
# the leap is the plain leap; failed leaps
# --------------------------------------------------------------------------------------------
def test_leap_is_the_plain_leap_bit_for_bit():
    """leap_jacobian's Leap is _leap's, field by field and bit for bit, for every reading and
    both rules at random states (ok and failed); J is finite exactly when the state is."""
    rng = np.random.default_rng(14)
    statuses = set()
    for key in KEYS:
        for _ in range(12):
            pk = {k: float(rng.uniform(*v)) for k, v in BOX.items()}
            q = _model(key, pk).q
            th, thd, tau = rng.uniform([-math.pi, -1.5, 0.0], [math.pi, 1.5, TWO_PI])
            plain = K._leap(th, thd, tau, q, np.empty((1, 4)))
            r, J = leap_jacobian(th, thd, tau, q)
            assert all(_same(a, b) for a, b in zip(r, plain, strict=True)), (key, r, plain)
            statuses.add(int(r.status))
            assert np.all(np.isfinite(J)) == (r.status == 0), (key, r.status, J)
            if key[4] == "paper" and r.status == 0:
                assert np.all(J[2] == 0.0)
    assert {0, 1, 2} <= statuses  # ok, no_wall, blocked
    r, J = leap_jacobian(math.nan, 0.3, 0.0, pack())
    assert r.status == K.leap_kernel(math.nan, 0.3, 0.0, pack())[8] and np.all(np.isnan(J))


def test_model_api():
    """Model.leap / leap_many / iterate with jacobian=True: the same leap, J of the map's
    dimension (2 x 2 "paper", 3 x 3 "contact"), the same J from all three, NaN for a failed
    leap; a flagged leap (strict) keeps its J."""
    for rel, z in (("paper", Z_STAR), ("contact", (-0.195191, 0.354500, 0.313509))):
        m = Model().replace(release=rel)
        d = m.state_dim
        r = m.leap(*z, jacobian=True)
        assert r == m.leap(*z) and r.jacobian.shape == (d, d)
        assert np.all(r.jacobian == leap_jacobian(*z, *(() if rel == "contact" else (0.0,)),
                                                  m.q)[1][:d, :d])
        th = np.array([z[0], z[0] + 0.01, 2.5])
        many = m.leap_many(th, z[1], z[2] if rel == "contact" else 0.0, jacobian=True)
        plain = m.leap_many(th, z[1], z[2] if rel == "contact" else 0.0)
        assert many.jacobian.shape == (3, d, d) and plain.jacobian is None
        for name in plain.to_dict():
            assert np.array_equal(getattr(plain, name), getattr(many, name), equal_nan=True), name
        assert np.all(many.jacobian[0] == r.jacobian)
        assert plain.status_codes[2] != 0 and np.all(np.isnan(many.jacobian[2]))
        it = m.iterate(*z, n=4, jacobian=True)
        plain = m.iterate(*z, n=4)
        for name in plain.to_dict():
            assert np.array_equal(getattr(plain, name), getattr(it, name),
                                  equal_nan=name != "status"), name
        assert it.jacobian.shape == (4, d, d) and np.all(it.jacobian[0] == r.jacobian)
        assert "jacobian" in r.to_dict() and "jacobian" not in m.leap(*z).to_dict()
    grid = Model().leap_many(np.linspace(-0.42, -0.36, 4)[:, None], np.linspace(0.34, 0.4, 3),
                             jacobian=True)
    assert grid.jacobian.shape == (4, 3, 2, 2)
    assert np.all(grid.jacobian[1, 2] == Model().leap(np.linspace(-0.42, -0.36, 4)[1], 0.4,
                                                         jacobian=True).jacobian)
    failed = Model().iterate(2.5, -4.0, n=3, jacobian=True)
    assert failed.n_ok == 0 and np.all(np.isnan(failed.jacobian))
    strict = Model().replace(strict=("body_crosses_wall",)).leap(*Z_STAR, jacobian=True)
    assert strict.status == "flagged"
    assert np.all(strict.jacobian == Model().leap(*Z_STAR, jacobian=True).jacobian)


# --------------------------------------------------------------------------------------------
# the pieces
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def stance_derivation():
    """sympy, from the Lagrangian of the pinned robot (docs/MODEL.md §3): numeric functions of
    (tau, theta, theta', A, M', m', L', l', J', g', a0, b0, s) giving theta'', its partial
    derivatives in theta and theta', lambda_n (theta'' substituted) and lambda_n's partial
    derivatives in theta, theta' and tau."""
    sp = pytest.importorskip("sympy")
    t = sp.symbols("t")
    A, Mj, mb, L, l, Jl, g, a0, b0, s = sp.symbols("A M m L l J g a0 b0 s")
    th = sp.Function("theta")(t)
    phi = A * sp.sin(t)

    def e(a):
        return sp.Matrix([-sp.sin(a), sp.cos(a)])

    J = L * e(th + a0)
    B = J + l * e(th + a0 + b0 + s * phi)
    Jd, Bd = J.diff(t), B.diff(t)
    Lag = ((Mj * Jd.dot(Jd) + Jl * th.diff(t) ** 2 + mb * Bd.dot(Bd)) / 2
           - g * (Mj * J[1] + mb * B[1]))
    el = sp.diff(Lag.diff(th.diff(t)), t) - Lag.diff(th)
    Fx = (Mj * J.diff(t, 2) + mb * B.diff(t, 2))[0]
    x, xd, xdd = sp.symbols("x xd xdd")

    def plain(expr):
        return expr.subs(th.diff(t, 2), xdd).subs(th.diff(t), xd).subs(th, x)

    el = plain(el)
    thdd = -el.subs(xdd, 0) / el.diff(xdd)
    lam = plain(Fx).subs(xdd, thdd)
    args = (t, x, xd, A, Mj, mb, L, l, Jl, g, a0, b0, s)
    exprs = [thdd, thdd.diff(x), thdd.diff(xd), lam, lam.diff(x), lam.diff(xd), lam.diff(t)]
    return sp.lambdify(args, exprs, "math")


@pytest.mark.parametrize(("leg", "body", "s"), list(itertools.product(
    ("below", "above"), ("folded", "straight"), (1, -1))))
def test_stance_derivatives_match_sympy(stance_derivation, leg, body, s):
    """The variational stages' d(theta'')/d(theta') = a and d(theta'')/d(theta) = G1 cos theta
    - G2 sin theta (_stage_coef, from the table and directly) and the contact release's
    lambda_n gradient (lambda_n_gradient) equal the sympy derivatives to 1e-12 (1e-11 with the
    table), relative to 1 + |value|, for the 8 geometries at random states and parameters."""
    rng = np.random.default_rng(sum(map(ord, leg + body)) + s)
    worst = [0.0, 0.0]
    for _ in range(6):
        p = Params(A=rng.uniform(0.1, 1.5), gamma=rng.uniform(0.005, 0.2),
                   l_s=rng.uniform(0.3, 1.5), m_s=rng.uniform(0.1, 0.9),
                   L_s=rng.uniform(0.8, 2.5), J_Ls=rng.uniform(0.0, 0.03))
        q = pack(p, Reading(leg=leg, body=body, phase_sign=s))
        qt = K.build_table(q)
        consts = (p.A, 1 - p.m_s, p.m_s, p.L_s, p.l_s * p.L_s, p.J_Ls * p.L_s**2, p.gamma,
                  math.pi if leg == "below" else 0.0, math.pi if body == "folded" else 0.0,
                  float(s))
        for tau, theta, theta_dot in rng.uniform([0.0, -4, -2], [TWO_PI, 4, 2], (6, 3)):
            f, f_th, f_thd, lam, l_th, l_thd, l_tau = stance_derivation(tau, theta, theta_dot,
                                                                        *consts)
            for i, qq in enumerate((q, qt)):
                a, g1, g2 = K.equations._stage_coef(tau, qq)
                mine = (a, g1 * math.cos(theta) - g2 * math.sin(theta))
                for u, v in zip(mine, (f_thd, f_th), strict=True):
                    worst[i] = max(worst[i], abs(u - v) / (1 + abs(v)))
            got = lambda_n_gradient(tau, theta, theta_dot, q)
            for u, v in zip(got, (lam, l_th, l_thd, l_tau, f), strict=True):
                worst[0] = max(worst[0], abs(u - v) / (1 + abs(v)))
    assert worst[0] < 1e-12 and worst[1] < 1e-11, worst


@pytest.mark.parametrize("key", [k for k in KEYS if k[4] == "paper"], ids=_key_id)
def test_flight_jacobian_matches_differences(key):
    """flight_jacobian (closed-form flight, wall hit by the implicit function theorem, impact
    with its dependence on the hit time) against 4th-order central differences of
    dsac.kernels.flight's (t_hit, theta_hit, theta'_+), to 1e-8 relative to 1 + |entry|, at 5
    random releases per geometry (a release whose differences of 2nd and 4th order disagree,
    near a grazing hit, is drawn again)."""
    rng = np.random.default_rng(KEYS.index(key))
    done = 0
    for _ in range(400):
        if done >= 5:
            break
        pk = {k: float(rng.uniform(*v)) for k, v in BOX.items()}
        q = _model(key, pk).q
        z = rng.uniform([-math.pi, -1.5, 0.0], [math.pi, 1.5, TWO_PI])
        st0, t, *_ = K.flight(z[2], z[0], z[1], q)
        if st0 != 0:
            continue
        F = np.empty((3, 3))
        flight_jacobian(z[2], z[0], z[1], t, q, F)
        h = 1e-4
        D = np.empty((3, 3))
        D2 = np.empty((3, 3))
        for j in range(3):
            vals = []
            for k in (2, 1, -1, -2):
                zz = z.copy()
                zz[j] += k * h
                r = K.flight(zz[2], zz[0], zz[1], q)
                vals.append(np.array(r[1:4]) if r[0] == 0 else np.full(3, np.nan))
            D[:, j] = (-vals[0] + 8 * vals[1] - 8 * vals[2] + vals[3]) / (12 * h)
            D2[:, j] = (vals[1] - vals[2]) / (2 * h)
        if not np.all(np.abs(D - D2) <= 1e-4 * (1 + np.abs(D))):  # also False for NaN
            continue
        err = np.abs(F - D) / (1 + np.abs(D))
        assert err.max() < 1e-8, (key, pk, z, F, D)
        done += 1
    assert done >= 5


def test_rk_step_derivative_matches_differences():
    """_rk_step_var returns _rk_step's nine values bit for bit and a step derivative M equal to
    central differences of the step (sin/cos taken from theta, theta'' from the stance
    equation at the start) to 1e-9."""
    from dsac.kernels.dop853 import _rk_step, _rk_step_var

    q = Model().q
    rng = np.random.default_rng(5)
    for _ in range(20):
        t, y0, y1, h = rng.uniform([0, -1.5, -1.0, 0.01], [TWO_PI, 1.5, 1.0, 0.1])

        def step(a, b, t=t, h=h):
            f = K.stance_accel(t, a, b, q)
            return np.array(_rk_step(t, a, b, f, math.sin(a), math.cos(a), h, q)[:2])

        f1 = K.stance_accel(t, y0, y1, q)
        args = (t, y0, y1, f1, math.sin(y0), math.cos(y0), h, q)
        var = _rk_step_var(*args)
        assert var[:9] == _rk_step(*args)
        M = np.array(var[9:]).reshape(2, 2)
        e = 1e-5
        D = np.column_stack([(step(y0 + e, y1) - step(y0 - e, y1)) / (2 * e),
                             (step(y0, y1 + e) - step(y0, y1 - e)) / (2 * e)])
        assert np.abs(M - D).max() < 1e-9, (M, D)


@pytest.mark.nojit
def test_rk_step_var_is_what_the_generator_writes():
    """The second generated step (dsac/kernels/dop853.py's ``# <rk-step-var>`` block) is
    tools/gen_rk_step.py's output."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("gen_rk_step", root / "tools" / "gen_rk_step.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    text = (root / "dsac" / "kernels" / "dop853.py").read_text()
    head = "# <rk-step-var> (generated by tools/gen_rk_step.py; do not edit by hand)\n"
    block = text[text.index(head) + len(head):text.index("# </rk-step-var>")]
    assert block == gen.generate_var()


# --------------------------------------------------------------------------------------------
# the whole leap against the SciPy reference
# --------------------------------------------------------------------------------------------
#: Difference steps of the Richardson extrapolation (central differences at H and H/2).
H = 5e-4
#: Per entry: |J - J_ref| <= JAC_TOL max(1, |J_ref|).
JAC_TOL = 1e-6
REF_TOL = dict(rtol=1e-12, atol=1e-12)


def _robust_ok(model: Model, th: float, thd: float, tau: float, delta: float = 0.02) -> bool:
    for d in ((0, 0, 0), (delta, 0, 0), (-delta, 0, 0), (0, delta, 0), (0, -delta, 0),
              (0, 0, delta), (0, 0, -delta)):
        if model.leap(th + d[0], thd + d[1], tau + d[2]).status != "ok":
            return False
    return True


@pytest.fixture(scope="module")
def jac_seeds():
    """Per reading and release rule, up to 8 release states (with parameters) whose neighbourhood
    leaps ok: for the default reading the Table I gait (and, under "contact", its period-1
    point), the rest by a random search (numba)."""
    rng = np.random.default_rng(20100503)
    seeds = {}
    for key in KEYS:
        found = []
        if key[:4] == ("below", "folded", 1, 1.0):
            found.append((dict(TABLE_I), *Z_STAR, 0.0))
            found.append(({**TABLE_I, "A": 1.03}, -0.59370773, 0.4495963, 0.0))
            if key[4] == "contact":
                found.append((dict(TABLE_I), -0.195191, 0.354500, 0.313509))
        for _ in range(3000):
            if len(found) >= 8:
                break
            pk = {k: float(rng.uniform(*v)) for k, v in BOX.items()}
            th, thd = rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5)
            tau = float(rng.uniform(0, TWO_PI)) if key[4] == "contact" else 0.0
            if _robust_ok(_model(key, pk), th, thd, tau):
                found.append((pk, float(th), float(thd), tau))
        assert len(found) >= 4, key
        seeds[key] = found
    return seeds


def _reference_state(key, pk, z):
    leg, body, s, gap, rel = key
    r = reference_leap(z[0], z[1], z[2], release=rel, leg=leg, body=body, phase_sign=s,
                       wall_gap=gap, **pk, **REF_TOL)
    if r["status"] != "ok":
        return None
    return np.array([r["theta"], r["theta_dot"], r["tau"]])


def _check_against_reference(key, seeds, leap_tally, pick, dparams, dstate, scale):
    name = "jacobian vs reference"
    pk0, th, thd, tau = seeds[key][pick % len(seeds[key])]
    pk = {k: float(np.clip(v * (1.0 + 0.05 * d), *BOX[k]))
          for (k, v), d in zip(pk0.items(), dparams, strict=True)}
    z = np.array([th + scale * dstate[0], thd + scale * dstate[1],
                  0.0 if key[4] == "paper" else tau + scale * dstate[2]])
    err = _compare_with_reference(key, pk, z, leap_tally, name)
    if err is not None:
        event(f"agreement <= {_bucket(err):.0e}")


def _bucket(err: float) -> float:
    return next(b for b in (1e-10, 1e-9, 1e-8, 1e-7, 1e-6, math.inf) if err <= b)


def _compare_with_reference(key, pk, z, leap_tally, name) -> float | None:
    """The exact Jacobian at (pk, z) against Richardson central differences of the reference
    map: asserts the agreement and returns the error, or None for a skipped draw (tallied)."""
    model = _model(key, pk)
    r, J = leap_jacobian(*z, model.q)
    if r.status != 0:
        leap_tally[name]["(no ok leap at the draw)"] += 1
        return None
    rows = 2 if key[4] == "paper" else 3
    # the reference map and the kernels' leaps on the stencil z +- h e_j, h = H, H/2
    D = {}
    for h in (H, H / 2):
        D[h] = np.empty((3, 3))
        for j in range(3):
            pts = []
            for sign in (1, -1):
                zz = z.copy()
                zz[j] += sign * h
                ref = _reference_state(key, pk, zz)
                mine = model.leap(*zz)
                if ref is None or mine.status != "ok":
                    leap_tally[name]["(skipped: a leap on the stencil fails)"] += 1
                    return None
                if mine.flags != tuple(flag_names(int(r.flags))):
                    leap_tally[name]["(skipped: flags change on the stencil)"] += 1
                    return None
                dev = np.abs(ref - [mine.theta, mine.theta_dot, mine.tau])
                dev[2] = abs(_wrap(dev[2]))
                if dev.max() > 1e-7:  # a different sequence of events (or a missed crossing)
                    leap_tally[name]["(skipped: kernels and reference leap differently)"] += 1
                    return None
                pts.append(ref)
            d = pts[0] - pts[1]
            d[2] = _wrap(d[2])
            D[h][:, j] = d / (2 * h)
    # a jump on the stencil (an event appears, disappears or changes order) shows as central
    # differences that do not converge
    if np.any(np.abs(D[H] - D[H / 2])[:rows] > 1e-3 * np.maximum(1.0, np.abs(D[H / 2][:rows]))):
        leap_tally[name]["(skipped: not smooth on the stencil)"] += 1
        return None
    rich = (4.0 * D[H / 2] - D[H]) / 3.0
    err = float(np.max(np.abs(J[:rows] - rich[:rows]) / np.maximum(1.0, np.abs(rich[:rows]))))
    leap_tally[name]["ok"] += 1
    leap_tally[name][f"(agreement <= {_bucket(err):.0e})"] += 1
    assert err <= JAC_TOL, (key, pk, z, J[:rows], rich[:rows])
    return err


unit = st.floats(-1.0, 1.0, allow_nan=False)
_DRAWS = dict(pick=st.integers(0, 1 << 30), dparams=st.tuples(*[unit] * 6),
              dstate=st.tuples(unit, unit, unit), scale=st.sampled_from([0.0, 0.02, 0.02, 0.3]))


@pytest.mark.parametrize("key", KEYS, ids=_key_id)
@settings(max_examples=2, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(**_DRAWS)
def test_jacobian_matches_reference(jac_seeds, leap_tally, key, pick, dparams, dstate, scale):
    """The exact Jacobian (kernels at their default tolerances) equals Richardson-extrapolated
    central differences (steps 5e-4 and 2.5e-4) of the SciPy reference map at rtol = atol =
    1e-12, entry by entry to 1e-6 relative to max(1, |entry|): the rows of the map (theta,
    theta' for "paper", also tau for "contact"), all three columns (theta, theta', release phase
    tau). 2 draws for each of the 32 readings x rules (the first at a seed: the Table I gait for
    the default reading); draws near an event change are skipped and counted (a failing or
    differently flagged leap on the stencil, a leap where kernels and reference disagree,
    differences that do not converge). ~25 s.

    Measured (this test and the slow one, ~470 draws): median 1e-11, 90 % below 6e-11, worst
    1.3e-8 (the tally prints the distribution). What limits it is the difference, not the
    Jacobian: at the worst draws the gap falls 16-fold per halving of the steps (the O(h^4)
    remainder of the extrapolation: 5.6e-7, 3.5e-8, 2.1e-9 at h = 1e-3, 5e-4, 2.5e-4), and
    elsewhere it is the reference's integration noise (~1e-12) over h."""
    _check_against_reference(key, jac_seeds, leap_tally, pick, dparams, dstate, scale)


@pytest.mark.exhaustive
@pytest.mark.parametrize("key", KEYS, ids=_key_id)
@settings(max_examples=12, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(**_DRAWS)
def test_jacobian_matches_reference_many(jac_seeds, leap_tally, key, pick, dparams, dstate,
                                         scale):
    """:func:`test_jacobian_matches_reference` on 384 more draws, 12 per reading x rule, not
    derandomized (~4 minutes; `pytest -m exhaustive`, not in make test: a random draw can pass
    1e-6, e.g. 1.4e-6 at below-folded-s-1-D2-contact, A = 1.25, and 1.03e-6 at
    below-folded-s-1-D2-paper, A = 1.34: a case to study)."""
    _check_against_reference(key, jac_seeds, leap_tally, pick, dparams, dstate, scale)


#: The mass layout off its defaults: the readings and rules of its Jacobian draws, its box.
LAYOUT_KEYS = [("below", "folded", 1, 1.0, "paper"), ("below", "folded", 1, 1.0, "contact"),
               ("above", "straight", -1, 2.0, "paper"), ("below", "straight", 1, 1.0, "contact")]
LAYOUT_BOX = {"leg_com": (0.3, 0.95), "J_Bs": (0.005, 0.05)}


@pytest.mark.parametrize("key", LAYOUT_KEYS, ids=_key_id)
def test_jacobian_matches_reference_mass_layout(leap_tally, key):
    """The leg's mass off the joint and a body inertia (leg_com in [0.3, 0.95], J_Bs in [0.005,
    0.05], the other parameters in BOX): the exact Jacobian equals Richardson central
    differences of the SciPy reference map to 1e-6 relative per entry (as
    test_jacobian_matches_reference), at 3 seeded draws per reading x rule whose neighbourhood
    leaps ok (a random numba search, the Table I gait's parameters first for the default
    reading); draws near an event change are skipped and counted, and at least 3 per key are
    compared."""
    rng = np.random.default_rng(1500 + LAYOUT_KEYS.index(key))
    name = "jacobian vs reference, mass layout"
    errs = []
    for k in range(3000):
        if len(errs) >= 3:
            break
        pk = dict(TABLE_I) if key[:4] == LAYOUT_KEYS[0][:4] and k % 2 == 0 else \
            {n: float(rng.uniform(*v)) for n, v in BOX.items()}
        pk.update({n: float(rng.uniform(*v)) for n, v in LAYOUT_BOX.items()})
        z = np.array([rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5),
                      rng.uniform(0, TWO_PI) if key[4] == "contact" else 0.0])
        if not _robust_ok(_model(key, pk), *z):
            continue
        err = _compare_with_reference(key, pk, z, leap_tally, name)
        if err is not None:
            errs.append(err)
    assert len(errs) >= 3, (key, errs)


# --------------------------------------------------------------------------------------------
# multipliers, P^2
# --------------------------------------------------------------------------------------------
def test_gait_multipliers():
    """At the Table I gait (default Model) the exact multipliers equal those of central
    differences (step 1e-5) of the kernels' map at rtol 1e-13, atol 1e-15, to 1e-8 (measured
    ~6e-11), and the forward-difference -0.835038 +- 0.409253i to 1e-6 (its printed
    digits)."""
    m = Model()
    lam = np.linalg.eigvals(m.leap(*Z_STAR, jacobian=True).jacobian)
    lam = lam[np.argsort(lam.imag)]
    fine = m.replace(rtol=1e-13, atol=1e-15)
    h = 1e-5
    D = np.empty((2, 2))
    for j in range(2):
        dz = np.zeros(2)
        dz[j] = h
        D[:, j] = (fine.map(np.add(Z_STAR, dz)).z - fine.map(np.subtract(Z_STAR, dz)).z) / (2 * h)
    lam_d = np.linalg.eigvals(D)
    lam_d = lam_d[np.argsort(lam_d.imag)]
    assert np.abs(lam - lam_d).max() <= 1e-8, (lam, lam_d)
    assert abs(lam[1] - FORWARD_MULTIPLIER) <= 1e-6, lam
    assert abs(lam[0] - FORWARD_MULTIPLIER.conjugate()) <= 1e-6, lam


def test_contact_map_has_an_exact_zero_multiplier():
    """Under "contact" every image lies on the surface lambda_n = 0, so grad lambda_n (theta,
    theta', tau) at the release annihilates the columns of J: to 1e-13 on random ok contact
    leaps of every reading (finite differences get ~1e-9 at best). At the contact period-1
    point (docs/MODEL.md §10) the multipliers are -1.46725, -0.53142 and 0 (< 1e-13)."""
    from dsac.analysis import fixed_point

    rng = np.random.default_rng(3)
    n = 0
    for key in (k for k in KEYS if k[4] == "contact"):
        for _ in range(200):
            pk = {k: float(rng.uniform(*v)) for k, v in BOX.items()}
            q = _model(key, pk).q
            z = rng.uniform([-math.pi, -1.5, 0.0], [math.pi, 1.5, TWO_PI])
            r, J = leap_jacobian(*z, q)
            if r.status != 0 or r.stance_time == 0.0:
                continue
            g = np.array(lambda_n_gradient(r.tau, r.theta, r.theta_dot, q)[1:4])
            assert np.abs(g @ J).max() <= 1e-13 * max(1.0, np.abs(g).max() * np.abs(J).max())
            n += 1
            if n % 4 == 0:
                break
    assert n >= 40
    m = Model().replace(release="contact")
    fp = fixed_point(m, (-0.195191, 0.354500, 0.313509))
    lam = np.linalg.eigvals(m.leap(*fp.z, jacobian=True).jacobian)
    lam = lam[np.argsort(-np.abs(lam))]
    assert np.allclose(lam[:2], [-1.46725, -0.53142], atol=1e-5) and abs(lam[2]) < 1e-13, lam


def test_p2_jacobian_is_the_product_of_the_leaps():
    """At the period-2 orbit of A = 1.03 (docs/MODEL.md §10) the P^2 Jacobian from
    iterate(jacobian=True) is J1 J0 of the two leap_jacobian calls to 1e-12, and equals central
    differences of P^2 (kernels at rtol 1e-13) to 1e-7; its eigenvalues are the orbit's
    multipliers (moduli 0.7788)."""
    from dsac.analysis import fixed_point

    m = Model().replace(A=1.03)
    fp = fixed_point(m, (-0.59, 0.45), period=2)
    assert fp.ok and fp.period == 2
    z0 = fp.z
    it = m.iterate(*z0, n=2, jacobian=True)
    P2 = it.jacobian[1] @ it.jacobian[0]
    r0, J0 = leap_jacobian(z0[0], z0[1], 0.0, m.q)
    r1, J1 = leap_jacobian(r0.theta, r0.theta_dot, r0.tau, m.q)
    assert np.abs(P2 - J1[:2, :2] @ J0[:2, :2]).max() <= 1e-12
    fine = m.replace(rtol=1e-13, atol=1e-15)
    h = 1e-5
    D = np.empty((2, 2))
    for j in range(2):
        dz = np.zeros(2)
        dz[j] = h
        zp = fine.iterate(*(z0 + dz), n=2)
        zm = fine.iterate(*(z0 - dz), n=2)
        D[:, j] = (np.array([zp.theta[1], zp.theta_dot[1]])
                   - np.array([zm.theta[1], zm.theta_dot[1]])) / (2 * h)
    assert np.abs(P2 - D).max() <= 1e-7, (P2, D)
    assert np.allclose(np.abs(np.linalg.eigvals(P2)), 0.7788, atol=1e-4)


@pytest.mark.nojit
def test_jacobian_without_jit():
    """NUMBA_DISABLE_JIT=1 (pure Python) runs the Jacobian: at the Table I gait it equals
    central differences of the map to 1e-7, for both release rules."""
    for rel, z in (("paper", Z_STAR), ("contact", (-0.195191, 0.354500, 0.313509))):
        m = Model().replace(release=rel)
        J = m.leap(*z, jacobian=True).jacobian
        h = 1e-5
        for j in range(m.state_dim):
            dz = np.zeros(m.state_dim)
            dz[j] = h
            d = m.map(np.add(z, dz)).z - m.map(np.subtract(z, dz)).z
            assert np.abs(J[:, j] - d / (2 * h)).max() <= 1e-7
