"""The coefficient table's fixed numbers: its intervals and Chebyshev nodes, the fit from node
values to each interval's polynomial, sin and cos of the node times, and the exact integration
of an interval's interpolant (the flight's integrals). The same for every model; computed once
at import and compiled into the kernels of :mod:`.equations` as constants.
"""

from __future__ import annotations

import math

import numpy as np

from .intrinsics import NCHEB

TWO_PI = 2.0 * math.pi  # the drive's period in tau, which the table spans
NTAB_INTERVALS = 256  # a power of two (periodic index by bit mask)
CHEB_X = np.cos(np.pi * (np.arange(NCHEB) + 0.5) / NCHEB)
CHEB_T = np.cos(np.pi * np.outer(np.arange(NCHEB), np.arange(NCHEB) + 0.5) / NCHEB) * (2.0 / NCHEB)
CHEB_T[0, :] *= 0.5
# Chebyshev -> monomial coefficients on [-1, 1]: column j holds T_j's monomial coefficients
C2M = np.zeros((NCHEB, NCHEB))
for _j in range(NCHEB):
    _m = np.polynomial.chebyshev.cheb2poly(np.eye(NCHEB)[_j])
    C2M[: len(_m), _j] = _m
FIT = C2M @ CHEB_T  # node values -> monomial coefficients


def _node_times() -> np.ndarray:
    """tau at node k of interval i, as the kernels computed it: w (i + 1/2) + (w/2) x_k."""
    w = TWO_PI / NTAB_INTERVALS
    return np.array([[w * (i + 0.5) + 0.5 * w * float(x) for x in CHEB_X]
                     for i in range(NTAB_INTERVALS)])


#: the table's node times, and their sin and cos: the same for every model (math.sin is the C
#: library's, as the kernels' is: the same bits), so a Model's table makes 2 trig calls a node
NODE_TAU = _node_times()
NODE_SIN = np.array([[math.sin(t) for t in row] for row in NODE_TAU])
NODE_COS = np.array([[math.cos(t) for t in row] for row in NODE_TAU])


# F and W at each table node from F', W' at the interval's nodes: the degree-7 interpolant of the
# rate, integrated exactly from the interval's start (u = -1) to the node -- the rates are smooth
# on an interval of 2 pi / 256, so the interpolant's error (~1e-20) is far below rounding, and 8
# rate evaluations per interval replace the 108 of Gauss-Legendre per node. In the Chebyshev
# basis (no monomial cancellation): int_{-1}^{x} T_j = [T_{j+1}/(j+1) - T_{j-1}/(j-1)]/2 + const.
def _chebyshev_antiderivative_at_nodes() -> tuple[np.ndarray, np.ndarray]:
    """Matrices from the rate at the nodes to its integral from u = -1 to each node, and to 1."""
    def anti(j: int, th: float) -> float:  # int_{-1}^{cos th} T_j(u) du, T_n(cos th) = cos(n th)
        x = math.cos(th)
        if j < 2:
            return x + 1.0 if j == 0 else 0.5 * (x * x - 1.0)
        return (0.5 * (math.cos((j + 1) * th) / (j + 1) - math.cos((j - 1) * th) / (j - 1))
                - 0.5 * ((-1.0) ** (j + 1) / (j + 1) - (-1.0) ** (j - 1) / (j - 1)))

    theta = np.pi * (np.arange(NCHEB) + 0.5) / NCHEB  # CHEB_X = cos(theta)
    to_node = np.array([[anti(j, th) for j in range(NCHEB)] for th in theta])
    whole = np.array([anti(j, 0.0) for j in range(NCHEB)])
    return to_node @ CHEB_T, whole @ CHEB_T


INT_TO_NODE, INT_WHOLE = _chebyshev_antiderivative_at_nodes()
