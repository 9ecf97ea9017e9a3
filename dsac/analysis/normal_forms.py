"""The criticality of a Neimark-Sacker bifurcation: the first Lyapunov coefficient of its
normal form, from the second and third derivatives of the map at the fixed point.

At a fixed point x* of a map F with a simple pair of multipliers e^{+-i theta0} on the unit
circle, the map restricted to its centre manifold has the normal form
``w -> e^{i theta0} w (1 + d |w|^2) + O(|w|^4)`` (Kuznetsov, *Elements of Applied Bifurcation
Theory*, 3rd ed., §5.4). With ``A = DF(x*)``, ``B`` and ``C`` the second and third derivatives
(multilinear forms), ``A q = e^{i theta0} q``, ``A^T p = e^{-i theta0} p``, ``<p, q> = 1``
(``<p, q> = conj(p) . q``) and ``<q, q> = 1`` (d scales with |q|^2: only its sign is
invariant)::

    d = 1/2 Re{ e^{-i theta0} [ <p, C(q, q, conj q)>
                               + 2 <p, B(q, (I - A)^{-1} B(q, conj q))>
                               + <p, B(conj q, (e^{2 i theta0} I - A)^{-1} B(q, q))> ] }

``d < 0``: supercritical (a stable invariant curve on the side where the point is unstable);
``d > 0``: subcritical. The formula assumes no strong resonance, ``e^{i k theta0} != 1`` for
k = 1..4: at 1:1 and 1:3 a resolvent above is singular, and at 1:2 and 1:4 a resonant term of
order <= 3 competes with the cubic one, so near them :func:`ns_criticality` says "not
determined" (:data:`RESONANCE_WINDOW`).

``B`` and ``C`` come from central differences of the exact Jacobian
(:func:`dsac.analysis.map_jacobian`) along the eigenvector's real and imaginary parts:
``B(u, .) = (J(x + h u) - J(x - h u)) / 2h`` and ``C(u, v, .)`` the mixed second difference of
J, both O(h^2); the result at h and 2h gives the error estimate.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..results import Result
from .jacobians import map_jacobian

#: the step (state units, the eigenvector normalised to length 1) of the differences of the
#: exact Jacobian: the error is O(h^2); at the DSAC map's Neimark-Sacker points d changes by
#: ~1e-5 relative from h = 1e-3 to 1e-4 and d - d_2h is ~2e-6 (d ~ -0.2)
NF_STEP = 1e-3
#: |e^{i k theta0} - 1| below this for some k = 1..4 is "near the 1:k strong resonance": the
#: normal form's coefficients carry 1 / (e^{i k theta0} - 1), which then exceeds 4 (angular
#: half-widths 2 asin(0.125) / k: 14.4 deg at 1:1, 7.2 at 1:2, 4.8 at 1:3, 3.6 at 1:4)
RESONANCE_WINDOW = 0.25


@dataclass(frozen=True)
class NormalForm(Result):
    """The cubic coefficient of a Neimark-Sacker normal form, :func:`lyapunov_ns`.

    Attributes
    ----------
    mu : complex
        The critical multiplier [1] (plain ``[re, im]``).
    angle_deg, modulus : float
        Its argument [deg] and modulus [1].
    d, d_2h : float
        The first Lyapunov coefficient at step h and at 2h [1] (|d - d_2h| ~ 3/4 of d's
        truncation error; d scales with |q|^2, |q| = 1: only its sign is invariant).
    """

    mu: complex
    angle_deg: float
    modulus: float
    d: float
    d_2h: float


@dataclass(frozen=True)
class Criticality(Result):
    """The criticality of a Neimark-Sacker bifurcation, :func:`ns_criticality`.

    Attributes
    ----------
    criticality : str
        "supercritical", "subcritical", or "not determined (why)" [names].
    l1, l1_error : float
        The first Lyapunov coefficient d and its error estimate |d - d_2h| [1] (NaN when
        there is no complex pair).
    angle_deg : float
        The argument of the critical multiplier [deg] (NaN when there is no complex pair).
    """

    criticality: str
    l1: float
    l1_error: float
    angle_deg: float = math.nan


def resonance_near(theta0: float, window: float = RESONANCE_WINDOW) -> int:
    """The k in 1..4 with |e^{i k theta0} - 1| < ``window`` (theta0 in radians), else 0."""
    for k in (1, 2, 3, 4):
        if abs(complex(math.cos(k * theta0), math.sin(k * theta0)) - 1.0) < window:
            return k
    return 0


def _eig_pair(a: np.ndarray) -> tuple[complex, np.ndarray, np.ndarray]:
    """(mu, q, p): the multiplier with the largest positive imaginary part, its right
    eigenvector q (|q| = 1) and the adjoint one p with A^T p = conj(mu) p, <p, q> = 1."""
    w, v = np.linalg.eig(a)
    i = int(np.argmax(w.imag))
    mu = complex(w[i])
    q = v[:, i] / np.linalg.norm(v[:, i])
    wt, vt = np.linalg.eig(a.T)
    p = vt[:, int(np.argmin(np.abs(wt - mu.conjugate())))]
    p = p / np.vdot(p, q).conjugate()  # conj(p) . q = 1
    return mu, q, p


def lyapunov_ns(jac: Callable[[np.ndarray], np.ndarray], x0, h: float = NF_STEP) -> NormalForm:
    """The first Lyapunov coefficient ``d`` of the Neimark-Sacker normal form of a map at its
    fixed point ``x0`` (module docstring); ``jac(x)`` is the map's Jacobian at ``x``.

    A :class:`NormalForm`: ``d`` (at step ``h``), ``d_2h`` (at 2h: ``|d - d_2h|`` ~ 3/4 of
    d's truncation error), ``mu`` (the critical multiplier), ``angle_deg`` (arg mu) and
    ``modulus``.
    ValueError when the Jacobian at ``x0`` has no complex pair.
    """
    x0 = np.asarray(x0, dtype=float)
    a = np.asarray(jac(x0), dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError("the Jacobian at the fixed point is not finite")
    mu, q, p = _eig_pair(a)
    if not mu.imag > 0:
        raise ValueError(f"no complex pair of multipliers (largest imaginary part {mu.imag:g})")
    n = x0.size
    d, d_2h = (_coefficient(jac, x0, a, mu, q, p, n, step) for step in (h, 2.0 * h))
    return NormalForm(mu, math.degrees(math.atan2(mu.imag, mu.real)), abs(mu), d, d_2h)


def _coefficient(jac, x0, a, mu, q, p, n, h) -> float:
    qr, qi = q.real, q.imag

    def dj(u):  # d/de J(x0 + e u), a real direction u
        return (jac(x0 + h * u) - jac(x0 - h * u)) / (2.0 * h)

    def d2j(u, v):  # d^2/de1 de2 J(x0 + e1 u + e2 v)
        return (jac(x0 + h * (u + v)) - jac(x0 + h * (u - v)) - jac(x0 - h * (u - v))
                + jac(x0 - h * (u + v))) / (4.0 * h * h)

    djr, dji = dj(qr), dj(qi)

    def b(u_is_q: bool, v):  # B(q, v) or B(conj q, v): B(u, v) = DJ(u) v, linear in u
        return (djr + (1j if u_is_q else -1j) * dji) @ v

    rr, ii, ri = d2j(qr, qr), d2j(qi, qi), d2j(qr, qi)
    dq_dq = rr - ii + 2j * ri  # D2J(q, q)
    c_qqq = dq_dq @ q.conjugate()  # C(q, q, conj q)
    b_qqc = b(True, q.conjugate())  # B(q, conj q)
    b_qq = b(True, q)  # B(q, q)
    eye = np.eye(n)
    e = mu / abs(mu)  # e^{i theta0}: the formula's, on the circle
    t1 = np.linalg.solve(eye - a, b_qqc)
    t2 = np.linalg.solve(e * e * eye - a, b_qq)
    inner = (np.vdot(p, c_qqq) + 2.0 * np.vdot(p, b(True, t1))
             + np.vdot(p, b(False, t2)))
    return float(0.5 * (inner * e.conjugate()).real)


def ns_criticality(model, z, period: int = 1, h: float = NF_STEP,
                   window: float = RESONANCE_WINDOW) -> Criticality:
    """The criticality of a Neimark-Sacker bifurcation of the period-``period`` point ``z`` of
    ``model`` (at, or next to, the bifurcation): :func:`lyapunov_ns` on ``P^period`` with its
    exact Jacobian, and a verdict "supercritical" (d < 0), "subcritical" (d > 0), or "not
    determined" near a strong resonance 1:1-1:4 (:func:`resonance_near`), when the leaps at
    the differences' points fail, or when d's sign is within its error estimate: a
    :class:`Criticality`."""
    k = int(period)

    def jac(x):
        r = map_jacobian(model, x, k, "exact")
        return r.jacobian if r.ok else np.full((x.size, x.size), math.nan)

    try:
        r = lyapunov_ns(jac, z, h)
    except ValueError as e:
        return Criticality(f"not determined ({e})", math.nan, math.nan)
    err = abs(r.d - r.d_2h)
    res = resonance_near(math.radians(r.angle_deg), window)
    if res:
        verdict = (f"not determined (arg {r.angle_deg:.1f} deg is near the 1:{res} "
                   "strong resonance)")
    elif not (math.isfinite(r.d) and abs(r.d) > 2.0 * err):
        verdict = "not determined (the coefficient is within its error)"
    else:
        verdict = "supercritical" if r.d < 0 else "subcritical"
    return Criticality(verdict, r.d, err, r.angle_deg)


__all__ = ["NormalForm", "Criticality", "NF_STEP", "RESONANCE_WINDOW", "resonance_near",
           "lyapunov_ns", "ns_criticality"]
