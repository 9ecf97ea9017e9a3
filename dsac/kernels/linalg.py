"""Small dense linear algebra for the kernels (n = 2 or 3), without LAPACK: Gaussian
elimination with partial pivoting and the 2-norm condition number (Newton's singular test,
:mod:`dsac.kernels.newton`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def _solve(a, b, n, x):
    """x <- a^-1 b for n <= 3 (Gaussian elimination with partial pivoting on copies).
    Returns False when a pivot is 0 or not finite."""
    m = a.copy()
    y = b.copy()
    for c in range(n):
        p = c
        for i in range(c + 1, n):
            if abs(m[i, c]) > abs(m[p, c]):
                p = i
        piv = m[p, c]
        if not (piv != 0.0 and math.isfinite(piv)):
            return False
        if p != c:
            for j in range(n):
                m[c, j], m[p, j] = m[p, j], m[c, j]
            y[c], y[p] = y[p], y[c]
        for i in range(c + 1, n):
            f = m[i, c] / piv
            for j in range(c + 1, n):
                m[i, j] -= f * m[c, j]
            y[i] -= f * y[c]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for j in range(i + 1, n):
            s -= m[i, j] * x[j]
        x[i] = s / m[i, i]
    return True


@njit(cache=True, error_model="numpy")
def _sym_max_eig(s, n):
    """Largest eigenvalue of the symmetric n x n (n = 2 or 3) matrix s (closed forms)."""
    if n == 2:
        t = 0.5 * (s[0, 0] + s[1, 1])
        d = 0.5 * (s[0, 0] - s[1, 1])
        return t + math.sqrt(d * d + s[0, 1] * s[0, 1])
    p1 = s[0, 1] ** 2 + s[0, 2] ** 2 + s[1, 2] ** 2
    qq = (s[0, 0] + s[1, 1] + s[2, 2]) / 3.0
    p2 = (s[0, 0] - qq) ** 2 + (s[1, 1] - qq) ** 2 + (s[2, 2] - qq) ** 2 + 2.0 * p1
    if p2 == 0.0:
        return qq
    p = math.sqrt(p2 / 6.0)
    b00 = (s[0, 0] - qq) / p
    b11 = (s[1, 1] - qq) / p
    b22 = (s[2, 2] - qq) / p
    b01 = s[0, 1] / p
    b02 = s[0, 2] / p
    b12 = s[1, 2] / p
    det = (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
           + b02 * (b01 * b12 - b11 * b02))
    rr = min(1.0, max(-1.0, 0.5 * det))
    return qq + 2.0 * p * math.cos(math.acos(rr) / 3.0)


@njit(cache=True, error_model="numpy")
def _norm2(a, n):
    """The spectral norm of the n x n matrix a: sqrt of the largest eigenvalue of a^T a."""
    s = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            t = 0.0
            for m in range(n):
                t += a[m, i] * a[m, j]
            s[i, j] = t
    return math.sqrt(max(_sym_max_eig(s, n), 0.0))


@njit(cache=True, error_model="numpy")
def cond2(a, n):
    """The 2-norm condition number ||a|| ||a^-1|| of an n x n matrix (n = 2 or 3), a^-1 from
    the adjugate: inf (or NaN) for a singular or non-finite matrix. numpy.linalg.cond's number
    up to rounding, without LAPACK."""
    inv = np.empty((n, n))
    if n == 2:
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
        inv[0, 0] = a[1, 1] / det
        inv[0, 1] = -a[0, 1] / det
        inv[1, 0] = -a[1, 0] / det
        inv[1, 1] = a[0, 0] / det
    else:
        c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
        c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
        c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
        det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
        inv[0, 0] = c00 / det
        inv[1, 0] = c01 / det
        inv[2, 0] = c02 / det
        inv[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) / det
        inv[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) / det
        inv[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) / det
        inv[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) / det
        inv[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) / det
        inv[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) / det
    for i in range(n):
        for j in range(n):
            if not math.isfinite(inv[i, j]):
                return math.inf
    return _norm2(a, n) * _norm2(inv, n)
