"""Invariants on random leaps (hypothesis): a random admissible leap is ok with finite outputs
and docs/MODEL.md §9's flight and impact momentum laws, or a non-ok status; never an
exception or NaN with ok. The draws' statuses are counted in the terminal summary.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import count as _count

from dsac import Model, Params, Reading
from dsac import kernels as K
from dsac.params import (
    MODEL_PARAMS,
    Q_A,
    Q_A0,
    Q_B0,
    Q_GAMMA,
    Q_J,
    Q_JB,
    Q_L,
    Q_LB,
    Q_MB,
    Q_MJ,
    Q_R,
    Q_S,
    Q_WALL_GAP,
    STATUSES,
)

pytestmark = pytest.mark.usefixtures("reliability_tally")

TWO_PI = 2.0 * math.pi


def _e(a):
    return np.array([-math.sin(a), math.cos(a)])


def _n(a):
    return np.array([-math.cos(a), -math.sin(a)])


def _cross(u, v) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def momentum_errors(q, th0, thd0, tau) -> dict[str, float] | None:
    """Relative errors of docs/MODEL.md §9 along one flight that reaches the far wall (else None):
    H_c about the COM from the point masses with finite-difference velocities (constant, equal
    to flight_state's), the COM on the parabola of the release geometry, and H_P about the
    contact point before (free flight) and after (pinned robot) the impact.

    Positions are O(1 + flight); a link shorter than 1e-6 of that is below what differences of
    positions resolve in double precision, so the momentum laws are then not measurable from
    positions ({"unresolved": ...}: the caller counts those and checks the rest); and H_c is
    compared to the resolution of finite differences of double positions (~100 ulp / h).
    """
    tau0 = tau % TWO_PI
    st_, t_hit, th_hit, thd_plus, _climb, _flags = K.flight(tau0, th0, thd0, q)
    if st_ != K.OK:
        return None
    hc, cx0, cy0, vx0, vy0 = K.flight_state(tau0, th0, thd0, q)
    Mj, mb, L, l, Jl, s, A, g = (q[Q_MJ], q[Q_MB], q[Q_L], q[Q_LB], q[Q_J], q[Q_S], q[Q_A],
                                 q[Q_GAMMA])
    rc, Jb = q[Q_R], q[Q_JB]  # the leg's centre of mass K = P + rc (J - P); the body's inertia
    size = 1.0 + L + l + abs(vx0 * (t_hit - tau0)) + abs(vy0 * (t_hit - tau0)) \
        + 0.5 * g * (t_hit - tau0) ** 2
    if min(L, l) < 1e-6 * size:
        return {"unresolved": 1.0}

    def at(t):
        return np.array(K.flight_points(t, tau0, th0, hc, cx0, cy0, vx0, vy0, q))

    phi, phid = A * math.sin(tau0), A * math.cos(tau0)
    aL = th0 + q[Q_A0]
    aB = aL + q[Q_B0] + s * phi
    P0 = np.array([0.5 * q[Q_WALL_GAP], 0.0])
    J0 = P0 + L * _e(aL)
    B0 = J0 + l * _e(aB)
    vJ0 = L * _n(aL) * thd0
    vB0 = vJ0 + l * _n(aB) * (thd0 + s * phid)
    K0, vK0 = P0 + rc * (J0 - P0), rc * vJ0
    C0, V0 = Mj * K0 + mb * B0, Mj * vK0 + mb * vB0
    err = {"H_c": 0.0, "parabola": 0.0, "H_P": 0.0}
    for t in np.linspace(tau0, t_hit, 6):
        p = at(t)
        h = 1e-3 / max(1.0, abs(p[1]), abs(p[11]))  # step below the fastest rotation
        d = (-at(t + 2 * h) + 8 * at(t + h) - 8 * at(t - h) + at(t - 2 * h)) / (12 * h)
        P, J, B = p[4:6], p[6:8], p[8:10]
        Kp, vK = P + rc * (J - P), d[4:6] + rc * (d[6:8] - d[4:6])
        C = Mj * Kp + mb * B
        # two masses about their COM: K - C = -m'(B - K), B - C = M'(B - K), so H_c =
        # mu (B - K) x (B - K)' + J' theta' + J_B' beta' (no cancellation when m' or M' is tiny)
        r, vr = B - Kp, d[8:10] - vK
        bd = d[0] + s * A * math.cos(t)
        H = Mj * mb * _cross(r, vr) + Jl * d[0] + Jb * bd
        scale = (Mj * mb * np.linalg.norm(r) * np.linalg.norm(vr) + Jl * abs(d[0]) + Jb * abs(bd)
                 + 1e-300)
        # what finite differences of double positions resolve: ~100 ulp / h per velocity
        floor = 1e-14 / h * ((Jl + Jb) * (1.0 + abs(p[0])) + Mj * mb * np.linalg.norm(r) * size)
        err["H_c"] = max(err["H_c"], abs(H - hc) / (max(scale, abs(hc)) + 1e7 * floor))
        dt = t - tau0
        par = C0 + V0 * dt - np.array([0.0, 0.5 * g * dt * dt])
        size = 1.0 + np.abs(C0).max() + np.abs(V0).max() * abs(dt) + 0.5 * g * dt * dt
        err["parabola"] = max(err["parabola"], float(np.abs(C - par).max() / size))
    p = at(t_hit)
    P, J, B = p[4:6], p[6:8], p[8:10]
    phid = A * math.cos(t_hit)
    aL = th_hit + q[Q_A0]
    aB = aL + q[Q_B0] + s * A * math.sin(t_hit)
    VC = np.array([vx0, vy0 - g * (t_hit - tau0)])
    Kp = P + rc * (J - P)
    # the free robot: rho = B - K = (1 - rc) L e(aL) + l e(aB) turns with theta' and beta'
    vrho = (1.0 - rc) * L * _n(aL) * p[1] + l * _n(aB) * p[11]
    vK = VC - mb * vrho
    vB = VC + Mj * vrho
    before = Mj * _cross(Kp - P, vK) + mb * _cross(B - P, vB) + Jl * p[1] + Jb * p[11]
    vJp = L * _n(aL) * thd_plus
    vKp = rc * vJp
    bdp = thd_plus + s * phid
    vBp = vJp + l * _n(aB) * bdp
    after = Mj * _cross(Kp - P, vKp) + mb * _cross(B - P, vBp) + Jl * thd_plus + Jb * bdp
    scale = (Mj * np.linalg.norm(Kp - P) * (np.linalg.norm(vK) + np.linalg.norm(vKp))
             + mb * np.linalg.norm(B - P) * (np.linalg.norm(vB) + np.linalg.norm(vBp))
             + (Jl + Jb) * (abs(p[1]) + abs(thd_plus) + abs(p[11]) + abs(bdp)) + 1e-300)
    err["H_P"] = abs(before - after) / scale
    return err


#: the leg's centre of mass and the body inertia: drawn over their whole range by _PARAMS; near
#: the gait (where the J_Bs range up to 10 would dwarf every other inertia) over [0.5, 1] and
#: [0, 0.05]
_MASS_LAYOUT = ("leg_com", "J_Bs")
_PARAMS = st.fixed_dictionaries({name: st.floats(spec.lo, spec.hi, exclude_min=spec.lo_open,
                                                 exclude_max=spec.hi_open, allow_nan=False)
                                 for name, spec in MODEL_PARAMS.items()})
_READINGS = st.fixed_dictionaries({"leg": st.sampled_from(["below", "above"]),
                                   "body": st.sampled_from(["folded", "straight"]),
                                   "phase_sign": st.sampled_from([1, -1]),
                                   "wall_gap": st.one_of(st.sampled_from([1.0, 2.0]),
                                                         st.floats(0.01, 100.0)),
                                   "release": st.sampled_from(["paper", "contact"])})
_STATE = st.tuples(st.floats(-math.pi, math.pi), st.floats(-3.0, 3.0), st.floats(0.0, TWO_PI))
#: near Table I and the gait, where most leaps are ok (the full ranges mostly miss the wall)
_NEAR = st.fixed_dictionaries({name: st.floats(0.7, 1.4).map(lambda f, d=spec.default: d * f)
                               for name, spec in MODEL_PARAMS.items()
                               if name != "m_s" and name not in _MASS_LAYOUT}
                              ).map(lambda d: {**d, "m_s": 0.7, "A": min(d["A"], 3.0)})
_NEAR = st.tuples(_NEAR, st.floats(0.5, 1.0), st.floats(0.0, 0.05)).map(
    lambda t: {**t[0], "leg_com": t[1], "J_Bs": t[2]})
_NEAR_STATE = st.tuples(st.floats(-0.6, -0.2), st.floats(0.2, 0.6), st.floats(0.0, 0.5))


def _check_leap(params: dict, reading: dict, z, tally) -> str:
    m = Model(Params(**params), Reading(**reading))
    r = m.leap(*z)
    tally[r.status] += 1
    assert r.status in STATUSES
    vals = (r.theta, r.theta_dot, r.tau, r.climb, r.flight_time, r.stance_time)
    if r.status == "ok":
        assert all(math.isfinite(v) for v in vals), r
        assert not (math.isnan(r.max_lambda_n) or math.isnan(r.friction_demand)), r
        assert 0.0 < r.flight_time <= m.options.flight_limit + 1e-9, r
        assert 0.0 <= r.stance_time <= m.options.stance_limit + 1e-9, r
        assert 0.0 <= r.tau < TWO_PI
        if reading["release"] == "paper":  # released where tau = 0 (mod 2 pi)
            assert min(r.tau, TWO_PI - r.tau) < 1e-9, r
    elif r.status in ("no_wall", "blocked", "nonfinite"):
        assert math.isnan(r.theta) and math.isnan(r.theta_dot), r
    err = momentum_errors(m.q, *z)
    if r.status == "ok":
        assert err is not None
    if err is not None and "unresolved" in err:
        tally["(flights with a link below resolution)"] += 1
    elif err is not None:
        tally["(flights checked)"] += 1
        assert err["H_c"] < 1e-7, (err, params, reading, z)
        assert err["parabola"] < 1e-12, (err, params, reading, z)
        assert err["H_P"] < 1e-9, (err, params, reading, z)
    # N leaps: the first equals the single leap; ok leaps first, then one end, then not_run
    it = m.iterate(*z, n=3)
    codes = [STATUSES[c] for c in it.status_codes]
    n_ok = it.n_ok
    assert codes[:n_ok] == ["ok"] * n_ok
    assert all(c == "not_run" for c in codes[n_ok + 1:]), codes
    assert codes[0] == r.status
    if r.status == "ok":
        assert (it.theta[0], it.theta_dot[0], it.climb[0]) == (r.theta, r.theta_dot,
                                                                         r.climb)
    assert np.all(np.isfinite(it.theta[:n_ok])) and np.all(np.isnan(it.theta[n_ok:]))
    return r.status


@settings(max_examples=300, deadline=None)
@given(params=_PARAMS, reading=_READINGS, z=_STATE)
def test_random_admissible_leaps_conserve_or_have_a_status(params, reading, z, leap_tally):
    """Any admissible parameters (the full ranges of dsac/params.py), reading, release and
    state: never an exception; ok means finite outputs and the §9 momentum laws hold."""
    _check_leap(params, reading, z, leap_tally["reliability: random admissible leaps"])
    _count("random admissible leaps")


@settings(max_examples=200, deadline=None)
@given(params=_NEAR, reading=_READINGS, z=_NEAR_STATE)
def test_random_leaps_near_the_gait(params, reading, z, leap_tally):
    """The same near Table I and the gait, where most leaps are ok (so §9 is checked often)."""
    _check_leap(params, reading, z, leap_tally["reliability: random leaps near the gait"])
    _count("random leaps near the gait")
