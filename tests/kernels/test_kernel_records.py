"""The kernels' named results and the layout of ``q``: the fields of ``Leap``, ``Stance``,
``Guard``, ``Peak``, ``Phases`` and the Newton records are the ones docs/ARCHITECTURE.md names,
in that order; ``q`` is :data:`dsac.params.Q_TABLE`; and a seeded sample of leaps gives the bits
pinned below."""

from __future__ import annotations

import dataclasses
import importlib
import math

import numpy as np
import pytest
from conftest import GAIT

from dsac import Model, Params, Reading
from dsac import kernels as K
from dsac import params as P
from dsac.model import LeapResult, NewtonResult

# the modules (dsac.kernels exports functions named flight and stance)
flight, leap, newton, stance = (importlib.import_module(f"dsac.kernels.{m}")
                                for m in ("flight", "leap", "newton", "stance"))



@pytest.mark.nojit
def test_leap_fields_are_the_documented_ones():
    assert K.Leap._fields == ("theta", "theta_dot", "tau", "climb", "flight_time", "stance_time",
                              "max_lambda_n", "friction_demand", "status", "flags", "t_land",
                              "theta_land", "theta_dot_land", "n_rec")
    # leap_kernel's plain tuple is LeapResult's first ten fields, in order (Model.leap relies
    # on it)
    assert K.LEAP_KERNEL_FIELDS == K.Leap._fields[:10]
    assert tuple(f.name for f in dataclasses.fields(LeapResult))[:10] == K.LEAP_KERNEL_FIELDS
    assert leap.Phases._fields == ("leap", "t_hit", "t_release", "p00", "p01", "p10", "p11")
    assert K.N_TRAJ_FIELDS == len(K.TRAJ_FIELDS)
    assert leap.N_LEAP_FIELDS == len(K.LEAP_FIELDS) == 10


@pytest.mark.nojit
def test_stance_guard_peak_fields():
    assert stance.Stance._fields == ("status", "t_release", "theta", "theta_dot", "max_lambda_n",
                                     "friction_demand", "flags", "n_rec", "p00", "p01", "p10",
                                     "p11")
    assert stance.Peak._fields == ("t", "lambda_n", "t0", "theta0", "theta_dot0", "theta_ddot0",
                                   "sin_theta0", "cos_theta0", "lambda_n0")
    assert flight.Guard._fields == ("status", "t", "theta", "com_x", "com_y", "tip_x", "tip_y",
                                    "flags")
    assert newton.Solve._fields == ("z", "pz", "jacobian", "status", "leap_status",
                                    "iterations", "residual", "states", "climbs", "flags")
    assert newton.Orbit._fields == ("z", "period", "orbit", "climbs", "jacobian", "status",
                                    "leap_status", "iterations", "residual", "flags")
    # Model reads newton_kernel's tuple in NewtonResult's field order
    assert tuple(f.name for f in dataclasses.fields(NewtonResult)) == newton.Orbit._fields


@pytest.mark.nojit
def test_named_results_hold_the_leap():
    """The Guard and the Stance of the Table I gait's leap are the Leap's own values."""
    q = Model().q
    r = K._leap(*GAIT, 0.0, q, np.empty((1, 4)))
    assert isinstance(r, K.Leap) and r.status == K.OK
    g = flight.wall_guard(0.0, *GAIT, flight.flight_state(0.0, *GAIT, q), q)
    assert isinstance(g, flight.Guard) and g.status == K.OK
    assert g.tip_y == r.climb and g.t == r.flight_time
    assert g.tip_x == pytest.approx(-0.5 * q[P.Q_WALL_GAP], abs=1e-12)
    s = stance._stance(r.t_land, r.theta_land, r.theta_dot_land, q, np.empty((1, 4)), False)
    assert isinstance(s, stance.Stance) and s.status == K.OK
    assert (s.theta, s.theta_dot, s.max_lambda_n, s.friction_demand) == (
        r.theta, r.theta_dot, r.max_lambda_n, r.friction_demand)
    assert s.t_release == 2.0 * math.pi and s.n_rec == 0
    assert (s.p00, s.p01, s.p10, s.p11) == (1.0, 0.0, 0.0, 1.0)  # no variational matrix asked
    sv = stance._stance(r.t_land, r.theta_land, r.theta_dot_land, q, np.empty((1, 4)), True)
    assert sv[:8] == s[:8] and sv.p00 != 1.0
    o = newton.Orbit(*K.newton_kernel(np.array(GAIT), 1, q, 0, 1e-6, 1e-11, 40, 1e-6,
                                      np.array(GAIT), 0.0))
    assert o.status == newton.N_OK and o.period == 1 and o.iterations >= 1
    assert o.z == pytest.approx(GAIT, abs=1e-6) and o.orbit.shape == (1, 2)


@pytest.mark.nojit
def test_q_layout_is_the_table():
    names = [name for name, _meaning, _value in P.Q_TABLE]
    assert len(set(names)) == len(names) == P.NQ == 31
    assert all(meaning for _name, meaning, _value in P.Q_TABLE)
    indices = {k: v for k, v in vars(P).items() if k.startswith("Q_") and isinstance(v, int)}
    assert indices == {f"Q_{name}": i for i, name in enumerate(names)}  # unique, contiguous
    assert sorted(indices.values()) == list(range(P.NQ))
    for gone in ("Q_G", "Q_D", "Q_DTG", "Q_KA", "Q_KB"):
        assert not hasattr(P, gone)
    q = P.pack(Params(gamma=0.05, leg_com=0.6), Reading(leg="above", wall_gap=2.0))
    assert q.shape == (P.NQ,) and q.dtype == np.float64
    assert q[P.Q_GAMMA] == 0.05 and q[P.Q_WALL_GAP] == 2.0 and q[P.Q_R] == 0.6
    assert q[P.Q_COS_A0] == 1.0 and q[P.Q_COS_B0] == -1.0 and q[P.Q_A0] == 0.0
    assert q[P.Q_FLIGHT_GRID] == P.Options().flight_grid and q[P.Q_NTAB] == q[P.Q_FK] == 0.0


# Leaps pinned bit for bit: (model, status, theta, theta_dot, tau, climb, stance_time) as hex
# floats, from 12 seeded states per model (below).
PINNED = [
    ("table_i", "ok", "-0x1.a2778df9d0202p-2", "0x1.633d86ace517ep-2", "0x0.0p+0",
     "0x1.9da7f99b5a8dap-1", "0x1.943689aacc8b0p+0"),
    ("table_i", "ok", "-0x1.1706202849192p-1", "0x1.05acc2d7436abp-2", "0x0.0p+0",
     "0x1.a872d3eb15877p-1", "0x1.9497ebc467480p+0"),
    ("table_i", "ok", "-0x1.6f08dc1b63751p-2", "0x1.9716fac6ebd71p-2", "0x0.0p+0",
     "0x1.7ebfe18b9e19cp-1", "0x1.9956e2cc00960p+0"),
    ("table_i", "ok", "-0x1.b0f9973defe0ap-2", "0x1.6386799f45eeap-2", "0x0.0p+0",
     "0x1.8fe1c6bf67725p-1", "0x1.9769677549584p+0"),
    ("table_i", "ok", "-0x1.6b030c6cc2667p-2", "0x1.89e073f6a1f18p-2", "0x0.0p+0",
     "0x1.9623d3e36d4cep-1", "0x1.9488857fb4be0p+0"),
    ("table_i", "ok", "-0x1.dc6342c88d122p-2", "0x1.5e2ee9a905675p-2", "0x0.0p+0",
     "0x1.71d04695213bap-1", "0x1.9e67577b53c7cp+0"),
    ("table_i", "ok", "-0x1.8074c47bb5ffep-2", "0x1.81c580e84e409p-2", "0x0.0p+0",
     "0x1.8ec0495df9710p-1", "0x1.968ce978e3114p+0"),
    ("table_i", "ok", "-0x1.3cf3c34570f19p-2", "0x1.a9d17a99f9a99p-2", "0x0.0p+0",
     "0x1.8fa95baa42c2ap-1", "0x1.94bcf5d42ce58p+0"),
    ("table_i", "ok", "-0x1.d03c271d73bf7p-2", "0x1.51316460c97eep-2", "0x0.0p+0",
     "0x1.8eba794df3cf2p-1", "0x1.98524fd0a3128p+0"),
    ("table_i", "ok", "-0x1.a6f9a25bbabc3p-3", "0x1.ddc967a4658cfp-2", "0x0.0p+0",
     "0x1.a0f2e26b6f4d4p-1", "0x1.8e79eff369d08p+0"),
    ("table_i", "ok", "-0x1.dda30db5dde36p-2", "0x1.48c1121f046afp-2", "0x0.0p+0",
     "0x1.8f0b4f3b4fec1p-1", "0x1.988924b9aec84p+0"),
    ("table_i", "ok", "-0x1.75c33cc8b069cp-2", "0x1.84af84f65fccfp-2", "0x0.0p+0",
     "0x1.94216793eaff6p-1", "0x1.9532ecafc7fe0p+0"),
    ("contact", "ok", "-0x1.3ddf63774fa95p-2", "0x1.cbb7458733cbbp-3", "0x1.7dc2ccc1fcb90p-2",
     "0x1.84e2fcca6575cp-2", "0x1.f7a7c209a1e74p+0"),
    ("contact", "ok", "-0x1.0976a2858d70ep-2", "0x1.04285201c5b5bp-2", "0x1.6469f55121e60p-2",
     "0x1.278e95f76255dp-1", "0x1.f3feb2cf0efb8p+0"),
    ("contact", "ok", "-0x1.fb5372342fb62p-4", "0x1.6e98e021dfb18p-2", "0x1.f18704f1d8c00p-3",
     "0x1.393c9898584c6p-1", "0x1.cf0f81e55a6e8p+0"),
    ("contact", "ok", "-0x1.c8a82b360aac6p-3", "0x1.10aa9cc8d36a3p-2", "0x1.4cefef4a485d0p-2",
     "0x1.1496f85dd6350p-1", "0x1.e8a436be20fb8p+0"),
    ("contact", "ok", "-0x1.056b794dbea77p-2", "0x1.15c114fa45877p-2", "0x1.64ab7e0d8d450p-2",
     "0x1.d5f20a92a00e2p-2", "0x1.f5acd2c540f04p+0"),
    ("contact", "ok", "-0x1.4539af1fdb8adp-3", "0x1.3c7d1536c9924p-2", "0x1.1b247d9b717c0p-2",
     "0x1.d6ed74cd6e9e4p-2", "0x1.d1812f0ac86b4p+0"),
    ("contact", "ok", "-0x1.46c32d0f10f25p-4", "0x1.a2959bbecf4cfp-2", "0x1.772f474a22080p-3",
     "0x1.080df105f18c0p-1", "0x1.b99778780f390p+0"),
    ("contact", "ok", "-0x1.d1953ad980737p-3", "0x1.28e0547d16bfep-2", "0x1.53c080ed79fc0p-2",
     "0x1.03e7b82d73478p-1", "0x1.f0de2c9983bb0p+0"),
    ("contact", "ok", "-0x1.80e6533e289bep-3", "0x1.5a3c66dfd57bdp-2", "0x1.397e6d481c570p-2",
     "0x1.8e264c8259aa5p-1", "0x1.e3520b8c22bbcp+0"),
    ("contact", "ok", "-0x1.df9298ed26f18p-3", "0x1.ed984cc073368p-3", "0x1.50ad2c9c7f680p-2",
     "0x1.89a5a1e5ec9a8p-2", "0x1.dc0af7141abe4p+0"),
    ("contact", "ok", "-0x1.9e9e0a185f5a8p-3", "0x1.379aaeed70214p-2", "0x1.423a507537510p-2",
     "0x1.d5011b51a7ec4p-2", "0x1.e8086230c9124p+0"),
    ("contact", "ok", "-0x1.d28fb1188ca8bp-4", "0x1.b409675363335p-2", "0x1.ddde90bc2a260p-3",
     "0x1.04640b9a752a6p-1", "0x1.d7db55ef5af48p+0"),
    ("leg_com", "ok", "0x1.d75f04c2e1d5cp-2", "0x1.8d8206b094909p+0", "0x0.0p+0",
     "0x1.cac9b2644b6c8p-1", "0x1.55e1c392353a0p+0"),
    ("leg_com", "ok", "0x1.d24bc4110ec62p-2", "0x1.8a822113d55a9p+0", "0x0.0p+0",
     "0x1.d75d2be220f9ep-1", "0x1.52a672279b858p+0"),
    ("leg_com", "ok", "0x1.c80725a2fe794p-2", "0x1.86a64fbbec867p+0", "0x0.0p+0",
     "0x1.e33ca79c2f31ap-1", "0x1.4f9a1d1240ac8p+0"),
    ("leg_com", "ok", "0x1.ad87e61940fb0p-2", "0x1.8ec0f7c361520p+0", "0x0.0p+0",
     "0x1.95cab1548b219p-1", "0x1.63bfcf8eed15cp+0"),
    ("leg_com", "ok", "0x1.f558a5ad5524ep-2", "0x1.96d8c5526140fp+0", "0x0.0p+0",
     "0x1.b534b366d26c9p-1", "0x1.5b0bf12af0be0p+0"),
    ("leg_com", "ok", "0x1.18a87ae93eda8p-1", "0x1.a16a14980fbd9p+0", "0x0.0p+0",
     "0x1.ba0f3e67d2cb7p-1", "0x1.590f01d15d67cp+0"),
    ("leg_com", "ok", "0x1.70e2e72ebebe0p-4", "0x1.458ad54600bfcp+0", "0x0.0p+0",
     "0x1.b57860d968c62p-1", "0x1.5e17b2ed9ca40p+0"),
    ("leg_com", "ok", "0x1.c3c5eb3aeb64ap-3", "0x1.5f6246e2d40aep+0", "0x0.0p+0",
     "0x1.bca4fe1ec3c54p-1", "0x1.5b97e033028b4p+0"),
    ("leg_com", "ok", "0x1.7a92c2b9a9d0dp-2", "0x1.81275a3fd3854p+0", "0x0.0p+0",
     "0x1.a9fc4fd49551ep-1", "0x1.5f4a083f2d594p+0"),
    ("leg_com", "ok", "0x1.9bd4634fa00e0p-3", "0x1.5b4432c207a3dp+0", "0x0.0p+0",
     "0x1.bd1075ba4f2fbp-1", "0x1.5b953b4228674p+0"),
    ("leg_com", "ok", "0x1.685dea6e6c257p-3", "0x1.58db2821f4339p+0", "0x0.0p+0",
     "0x1.ae9944d41041bp-1", "0x1.5fa3157e3bf80p+0"),
    ("leg_com", "ok", "0x1.5d31674d61ae3p-2", "0x1.75ea6ef5aef8fp+0", "0x0.0p+0",
     "0x1.c88d7d66b4066p-1", "0x1.579408d72cef4p+0"),
]

MODELS = {"table_i": Model(), "contact": Model(reading=Reading(release="contact")),
          "leg_com": Model(params=Params(leg_com=0.6, J_Bs=0.002))}


def _sample():
    rng = np.random.default_rng(2026)
    for name, m in MODELS.items():
        z = np.array(GAIT) + rng.normal(scale=0.05, size=(12, 2))
        tau = rng.uniform(0.0, 0.5, size=12) if name == "contact" else np.zeros(12)
        for (th, thd), ta in zip(z, tau, strict=True):
            yield name, m, th, thd, ta


def test_seeded_leaps_are_bit_for_bit_the_pinned_ones():
    got = []
    for name, m, th, thd, ta in _sample():
        for jac in (False, True):
            r = m.leap(th, thd, ta, jacobian=jac)
            got.append((name, r.status, *(float(v).hex() for v in (
                r.theta, r.theta_dot, r.tau, r.climb, r.stance_time))))
    assert got[::2] == got[1::2]  # with or without the Jacobian, the same leap
    assert got[::2] == [tuple(row) for row in PINNED]
