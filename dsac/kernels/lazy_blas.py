"""numba without scipy at start-up: the kernels use no BLAS or LAPACK.

When numba's CPU target starts (the first kernel call of a process, even one loaded from the
cache) it imports ``numba.np.arraymath``, which asks ``numba.np.linalg.ensure_blas()`` at once
whether BLAS is there -- by importing ``scipy.linalg`` (~0.3 s, a third of a ``dsac
fixed-point`` process). The answer only picks how ``np.correlate`` / ``np.convolve`` are
compiled. Here arraymath is imported with that question answered "yes" without importing
anything; ``ensure_blas`` itself is left as it is, so a function that does use BLAS (``np.dot``,
``np.linalg``) still imports scipy when it is compiled, as before.

Imported first by dsac/kernels/__init__.py. If numba's internals differ (another version), this
does nothing and numba imports scipy as usual.
"""

from __future__ import annotations

import sys


def _import_arraymath_without_scipy() -> None:
    if "numba.np.arraymath" in sys.modules:
        return
    try:
        import numba.np.linalg as linalg
    except ImportError:  # pragma: no cover - another numba layout
        return
    ensure = getattr(linalg, "ensure_blas", None)
    if ensure is None:  # pragma: no cover
        return
    linalg.ensure_blas = lambda: None
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        linalg.ensure_blas = ensure


_import_arraymath_without_scipy()
