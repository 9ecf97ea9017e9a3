"""The leg's centre of mass (``leg_com``) and the body inertia (``J_Bs``), docs/MODEL.md §1-§5.

* Given explicitly at their defaults (r = 1, J_B' = 0: leg mass at the joint, point body) every
  leap is the default model's bit for bit, and r -> 1 is continuous (the flight's quadrature
  path meets its closed form).
* The flight table and the table-free quadrature give the same flight.
* The period-1 multipliers agree with an independent probe (a plain sympy Lagrangian and a SciPy
  map, written outside this project): with the leg's
  mass at the leg's midpoint the complex pair leaves the unit circle between omega = 15 and 20
  rad/s, at 0.6 and 0.75 of the leg it stays inside.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import GAIT

from dsac import Model, Params, Reading
from dsac import kernels as K
from dsac.analysis import preferred_p1
from dsac.params import pack


@pytest.mark.parametrize("release", ["paper", "contact"])
def test_explicit_defaults_are_the_default_model_bit_for_bit(release):
    a = Model(reading=Reading(release=release)).iterate(*GAIT, n=20)
    b = Model(Params(leg_com=1.0, J_Bs=0.0), Reading(release=release)).iterate(*GAIT, n=20)
    for key in ("theta", "theta_dot", "climb", "flight_time"):
        assert np.array_equal(getattr(a, key), getattr(b, key), equal_nan=True), key


def test_leg_com_to_one_is_continuous():
    """r = 1 - 1e-9 takes the tabulated flight, r = 1 the closed form: they meet at O(1e-9)."""
    r1 = Model().leap(*GAIT)
    r2 = Model(Params(leg_com=1.0 - 1e-9)).leap(*GAIT)
    assert r2.status == "ok"
    for key in ("theta", "theta_dot", "climb", "flight_time"):
        assert abs(getattr(r1, key) - getattr(r2, key)) < 1e-8, key
        assert getattr(r1, key) != getattr(r2, key), key  # the parameter does act


@pytest.mark.parametrize("leg_com,J_Bs", [(0.5, 0.0), (0.7, 0.01), (0.3, 0.05)])
def test_flight_table_equals_quadrature(leg_com, J_Bs):
    """The flight with the table (Model.q) and without it (quadrature, pack) agree to 1e-13."""
    p = Params(leg_com=leg_com, J_Bs=J_Bs)
    q_table = Model(p).q
    q_plain = pack(p)
    for tau0, th, thd in [(0.0, *GAIT), (0.7, -0.2, 0.5), (5.9, -0.5, 0.3)]:
        a = K.flight(tau0, th, thd, q_table)
        b = K.flight(tau0, th, thd, q_plain)
        assert a[0] == b[0]
        if a[0] == K.OK:
            assert np.allclose(a[1:5], b[1:5], rtol=0, atol=1e-13), (a, b)


@pytest.mark.parametrize("leg_com,omega,modulus", [
    (0.5, 15.0, 0.977), (0.5, 20.0, 1.005), (0.6, 15.0, 0.958), (0.6, 55.0, 0.982),
    (0.75, 15.0, 0.941), (0.75, 55.0, 0.948), (1.0, 25.0, 0.930),
])
def test_p1_multipliers_agree_with_an_independent_probe(leg_com, omega, modulus):
    p1 = preferred_p1(Model(Params(leg_com=leg_com)).replace(omega=omega), wide=True)
    assert p1 is not None and p1.status == "ok"
    lam = np.asarray(p1.multipliers)
    assert abs(lam[0].imag) > 0.1  # a complex pair
    assert abs(np.abs(lam).max() - modulus) < 1.5e-3


def test_midpoint_leg_mass_gives_a_neimark_sacker_pair():
    """Mass at the leg's midpoint, omega = 55: |lambda| > 1 at arg ~ 141 degrees (the probe)."""
    p1 = preferred_p1(Model(Params(leg_com=0.5)).replace(omega=55.0), wide=True)
    lam = np.asarray(p1.multipliers)
    assert np.abs(lam).max() > 1.02
    assert abs(math.degrees(abs(np.angle(lam[0]))) - 141.0) < 1.0
