"""The criticality of a Neimark-Sacker bifurcation (dsac.analysis.normal_forms): the first
Lyapunov coefficient of the normal form, checked on maps whose coefficient is known, and the
strong-resonance window in which it is not used."""

import math

import numpy as np
import pytest

from dsac.analysis import preferred_p1
from dsac.analysis.normal_forms import lyapunov_ns, ns_criticality, resonance_near
from dsac.reproduction.neimark import family


def _numeric_jacobian(f, h=1e-6):
    return lambda x: np.column_stack([(f(x + h * e) - f(x - h * e)) / (2 * h)
                                      for e in np.eye(len(x))])


@pytest.mark.parametrize("a", [-0.7, 0.3])
def test_the_coefficient_of_a_map_in_normal_form(a):
    """z -> e^{i theta} z (1 + a |z|^2) in real coordinates: with <q, q> = 1 the centre
    coordinate is w = z / sqrt(2), so d = 2a; its sign is a's."""
    theta = 1.0

    def f(x):
        z = complex(x[0], x[1])
        w = np.exp(1j * theta) * z * (1 + a * abs(z) ** 2)
        return np.array([w.real, w.imag])

    r = lyapunov_ns(_numeric_jacobian(f), np.zeros(2))
    assert r.angle_deg == pytest.approx(math.degrees(theta), abs=1e-9)
    assert r.d == pytest.approx(2 * a, abs=1e-6)


def _planar_d(r):
    """Kuznetsov's planar formula (complex coordinate, §4.7): c1 from g20, g11, g02, g21,
    d = Re(e^{-i theta} c1), for the delayed logistic map x' = r x (1 - y), y' = x."""
    x0 = 1 - 1 / r
    a = np.array([[r * (1 - x0), -r * x0], [1.0, 0.0]])
    w, v = np.linalg.eig(a)
    i = int(np.argmax(w.imag))
    mu, q = w[i], v[:, i] / np.linalg.norm(v[:, i])
    wt, vt = np.linalg.eig(a.T)
    p = vt[:, int(np.argmin(abs(wt - np.conj(mu))))]
    p = p / np.conj(np.vdot(p, q))

    def b(u, s):  # the map's only second derivative: d2 f1 / dx dy = -r
        return np.array([-r * (u[0] * s[1] + u[1] * s[0]), 0.0])

    g20, g11 = np.vdot(p, b(q, q)), np.vdot(p, b(q, np.conj(q)))
    g02 = np.vdot(p, b(np.conj(q), np.conj(q)))
    c1 = (g20 * g11 * (1 - 2 * mu) / (2 * (mu ** 2 - mu)) + abs(g11) ** 2 / (1 - np.conj(mu))
          + abs(g02) ** 2 / (2 * (mu ** 2 - np.conj(mu))))  # g21 = 0: no cubic term
    return float((c1 / mu).real)


def test_the_delayed_logistic_map_is_supercritical_at_r_2():
    """x' = r x (1 - y), y' = x: the Neimark-Sacker bifurcation at r = 2 (multipliers
    e^{+-i pi/3}) is supercritical; the invariant formula agrees with the planar one."""
    r = 2.0

    def jac(x):  # exact
        return np.array([[r * (1 - x[1]), -r * x[0]], [1.0, 0.0]])

    out = lyapunov_ns(jac, np.array([0.5, 0.5]))
    assert out.angle_deg == pytest.approx(60.0, abs=1e-6)
    assert out.modulus == pytest.approx(1.0, abs=1e-9)
    assert out.d == pytest.approx(_planar_d(r), abs=1e-6)
    assert out.d == pytest.approx(-1.0, abs=1e-6)
    assert abs(out.d - out.d_2h) < 1e-6


def test_the_strong_resonance_window():
    assert [resonance_near(math.radians(t)) for t in (0, 10, 15, 174, 186, 172, 119.2, 125.5,
                                                      91, 95, 143)] == \
        [1, 1, 0, 2, 2, 0, 3, 0, 4, 0, 0]


def test_the_leg_com_055_bifurcation_along_omega_is_supercritical():
    """The P1 Neimark-Sacker at omega = 42.31 rad/s (leg_com 0.55, A 0.8; the audit's torus):
    d ~ -0.193, converged in the step (d - d_2h below 1e-5)."""
    m = family("omega", {"A": 0.8, "l_s": 0.8, "leg_com": 0.55, "J_Bs": 0.0})(42.3135)
    r = ns_criticality(m, preferred_p1(m, wide=True).z)
    assert r.criticality == "supercritical"
    assert r.l1 == pytest.approx(-0.19258, abs=1e-4)
    assert r.l1_error < 1e-5
    assert r.angle_deg == pytest.approx(142.82, abs=0.01)


def test_the_leg_com_05_bifurcation_is_next_to_the_1_3_resonance():
    """omega = 18.62 rad/s at leg_com 0.5: arg 119.2 deg, 0.8 deg from 1:3: not determined."""
    m = family("omega", {"A": 0.8, "l_s": 0.8, "leg_com": 0.5, "J_Bs": 0.0})(18.6229)
    r = ns_criticality(m, preferred_p1(m, wide=True).z)
    assert r.criticality.startswith("not determined") and "1:3" in r.criticality
    assert r.angle_deg == pytest.approx(119.24, abs=0.01)
