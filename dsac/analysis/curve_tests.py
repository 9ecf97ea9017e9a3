"""Test functions of codimension-1 and codimension-2 bifurcations of a fixed point of a map,
as smooth functions of the Jacobian ``J`` of ``P^k`` at the point (:mod:`.curves` continues
their zero sets).

Codimension 1 (the bifurcation condition, appended to the fixed-point equations):

* ``"pd"``   (a multiplier -1): ``det(J + I)``
* ``"fold"`` (a multiplier +1): ``det(J - I)``
* ``"ns"``   (a pair ``mu1 mu2 = 1``): ``det(J (.) J - I)`` with ``J (.) J`` the second compound
  matrix (its eigenvalues are the products ``mu_i mu_j``, i < j); in 2-D it is ``det J - 1``.
  The zero set is the Neimark-Sacker curve where the pair is complex (``|kappa| < 1``) and a
  neutral saddle (a real pair ``mu, 1/mu``) beyond it.

Codimension 2 (zeros of these along a curve, located by bisection in :mod:`.curves`):

* on a PD curve: ``det(J - I)`` (fold-flip), ``det(J (.) J - I)`` (1:2 if a second multiplier
  is -1, PD-NS if the two others are a complex pair on the unit circle);
* on a fold curve: ``det(J + I)`` (fold-flip), ``det(J (.) J - I)`` (1:1, or fold-NS);
* on an NS curve, with ``kappa = cos(theta)`` of the pair ``exp(+-i theta)``: ``kappa - 1``
  (1:1), ``kappa + 1`` (1:2), ``kappa + 1/2`` (1:3), ``kappa`` (1:4); in 3-D also
  ``det J + 1`` (PD-NS: the third multiplier is -1) and ``det J - 1`` (fold-NS).

``kappa`` is a smooth function of J on the NS curve: ``tr J / 2`` in 2-D (``det J = 1``), and
``(tr J - det J) / 2`` in 3-D (the third multiplier is ``det J`` when ``mu1 mu2 = 1``).
"""

from __future__ import annotations

import math

import numpy as np

#: the codimension-1 curves
CURVE_KINDS: tuple[str, ...] = ("pd", "fold", "ns")
#: the codimension-2 points (:class:`dsac.analysis.curves.SpecialPoint` ``kind``)
SPECIAL_KINDS: tuple[str, ...] = ("1:1", "1:2", "1:3", "1:4", "fold_flip", "pd_ns", "fold_ns")
#: a multiplier within this of +-1 (or a pair's product of 1) counts as critical when a
#: located codimension-2 zero is named (the zero itself is located far below it)
CRITICAL = 1e-4


def compound2(jac: np.ndarray) -> np.ndarray:
    """The second compound matrix of an n x n matrix (n = 2: the 1 x 1 ``[[det J]]``): the
    2 x 2 minors, rows and columns indexed by the pairs i < j; its eigenvalues are the
    products ``mu_i mu_j`` of the eigenvalues of ``jac``."""
    n = jac.shape[0]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    out = np.empty((len(pairs), len(pairs)))
    for r, (i, j) in enumerate(pairs):
        for c, (k, m) in enumerate(pairs):
            out[r, c] = jac[i, k] * jac[j, m] - jac[i, m] * jac[j, k]
    return out


def condition(kind: str, jac: np.ndarray) -> float:
    """The bifurcation condition of ``kind`` ("pd", "fold", "ns") at a fixed point whose map
    Jacobian is ``jac`` (1: dimensionless); zero on the curve."""
    eye = np.eye(jac.shape[0])
    if kind == "pd":
        return float(np.linalg.det(jac + eye))
    if kind == "fold":
        return float(np.linalg.det(jac - eye))
    if kind == "ns":
        c = compound2(jac)
        return float(np.linalg.det(c - np.eye(c.shape[0])))
    raise ValueError(f"kind = {kind!r} is not allowed; choose one of {', '.join(CURVE_KINDS)}")


def ns_kappa(jac: np.ndarray) -> float:
    """``kappa = cos(theta)`` of the multiplier pair with product 1 (valid on the NS curve):
    ``tr J / 2`` (2-D) or ``(tr J - det J) / 2`` (3-D); |kappa| > 1: a neutral saddle."""
    tr = float(np.trace(jac))
    if jac.shape[0] == 2:
        return 0.5 * tr
    if jac.shape[0] == 3:
        return 0.5 * (tr - float(np.linalg.det(jac)))
    raise ValueError("ns_kappa is defined for 2-D and 3-D maps")


def ns_angle(kind: str, jac: np.ndarray) -> float:
    """The NS angle theta (rad, in [0, pi]) of the pair ``exp(+-i theta)`` on an NS curve; NaN
    on other curves and where the pair is real (a neutral saddle, |kappa| > 1)."""
    if kind != "ns":
        return math.nan
    k = ns_kappa(jac)
    return math.acos(k) if abs(k) <= 1.0 else math.nan


def codim2_tests(kind: str, jac: np.ndarray) -> dict[str, float]:
    """The codimension-2 test functions along a curve of ``kind`` (the module docstring), by a
    name of the zero they locate ("ff", "c2", "1:1", ...); each changes sign there."""
    eye = np.eye(jac.shape[0])
    if kind == "pd":
        c = compound2(jac)
        return {"ff": float(np.linalg.det(jac - eye)),
                "c2": float(np.linalg.det(c - np.eye(c.shape[0])))}
    if kind == "fold":
        c = compound2(jac)
        return {"ff": float(np.linalg.det(jac + eye)),
                "c2": float(np.linalg.det(c - np.eye(c.shape[0])))}
    k = ns_kappa(jac)
    out = {"1:1": k - 1.0, "1:2": k + 1.0, "1:3": k + 0.5, "1:4": k}
    if jac.shape[0] == 3:
        d = float(np.linalg.det(jac))
        out.update({"pd_ns": d + 1.0, "fold_ns": d - 1.0})
    return out


def name_special(kind: str, test: str, mult: np.ndarray) -> str | None:
    """The codimension-2 point a zero of ``test`` on a ``kind`` curve is, from the multipliers
    ``mult`` there (:data:`SPECIAL_KINDS`), or None when it is none of them (a neutral
    saddle's product 1 on a PD or fold curve of a 3-D map)."""
    if kind == "ns":
        return test
    if test == "ff":
        return "fold_flip"
    own = -1.0 if kind == "pd" else 1.0
    rest = list(mult)
    rest.pop(int(np.argmin(np.abs(np.asarray(rest) - own))))  # the curve's own multiplier
    if any(abs(m - own) < CRITICAL for m in rest):
        return "1:2" if kind == "pd" else "1:1"
    if len(rest) == 2 and abs(rest[0].imag) > CRITICAL and abs(abs(rest[0]) - 1) < CRITICAL:
        return "pd_ns" if kind == "pd" else "fold_ns"
    return None


__all__ = ["CURVE_KINDS", "SPECIAL_KINDS", "CRITICAL", "compound2", "condition", "ns_kappa",
           "ns_angle", "codim2_tests", "name_special"]
