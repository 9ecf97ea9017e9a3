"""numba's start for cached kernels: load machine code without the compiler's registries.

What numba does. Before it loads a cached function (``numba.core.caching.Cache.load_overload``)
it calls ``CPUContext.refresh()``: it initialises the runtime (NRT: the allocator that compiled
code links against) and then imports and installs every registry of typing and lowering rules
(``numba.cpython.*``, ``numba.np.*``, ``numba.typed``, jitclass, ...: ~0.07 s, an eighth of a
``dsac fixed-point`` process). Only the compiler reads those registries, and the compiler
refreshes the context itself before each compilation (``CompilerBase.__init__`` in
numba/core/compiler.py); so does ``BaseContext.get_function`` when a rule is missing.

What we skip. :func:`_load_overload` replaces ``Cache.load_overload``: for the CPU target it
initialises the NRT (without it loaded code crashes: the runtime's symbols are not yet defined)
and loads, nothing else. A cached kernel is machine code plus pickled type descriptions:
loading links it, calling it types the arguments (``typeof``, imported with numba), and its
result boxing is compiled in.

Why it is safe. The first compilation of the process (a new signature, a fresh ``@njit``, a
cache miss) runs the full refresh exactly as numba does, so the same registries are installed in
the same order and the compiled bits are those of an unpatched numba (tests pin both: a fresh
process loads, runs and then compiles; the bit tests compare cache-loaded with compiled
results).

scipy. When the registries are installed, ``numba.np.arraymath`` asks
``numba.np.linalg.ensure_blas()`` at import whether BLAS is there -- by importing
``scipy.linalg`` (~0.3 s). The answer only picks how ``np.correlate`` / ``np.convolve`` are
compiled, and the kernels use no BLAS. So the first refresh imports arraymath with that question
answered "yes" without importing anything (:func:`_import_arraymath_without_scipy`);
``ensure_blas`` itself is left as it is, so a function that does use BLAS (``np.dot``,
``np.linalg``) still imports scipy when it is compiled, as in an unpatched numba.

Another numba version. Both patches are made only for the version verified here
(:data:`VERIFIED_NUMBA`) and only when the functions they replace or call exist; otherwise this
module does nothing and numba starts as usual (slower, with the same results).

Imported first by dsac/kernels/__init__.py.
"""

from __future__ import annotations

import os
import sys

from ..params import ParameterError


def _check_numba_environment() -> None:
    """numba reads ``NUMBA_NUM_THREADS`` when it is imported: 0 or less makes its import raise
    a ``ValueError`` (a 37-line traceback), a non-integer gives a warning numba then ignores.
    Either (an empty value too) is one :class:`~dsac.params.ParameterError` naming it, raised
    before numba is imported."""
    value = os.environ.get("NUMBA_NUM_THREADS")
    if value is None:
        return
    try:
        ok = int(value) >= 1
    except ValueError:
        ok = False
    if not ok:
        raise ParameterError(f"environment variable NUMBA_NUM_THREADS = {value!r}; allowed: a "
                             "positive integer (numba's thread count), or unset")


_check_numba_environment()

import numba  # noqa: E402  (after the check: numba reads its environment on import)
from numba.core import caching, cpu  # noqa: E402
from numba.core.runtime import rtsys  # noqa: E402

#: the numba release whose cached-load and refresh code the two patches were checked against
VERIFIED_NUMBA = "0.68.1"


def _import_arraymath_without_scipy() -> None:
    if "numba.np.arraymath" in sys.modules:
        return
    import numba.np.linalg as linalg

    ensure = getattr(linalg, "ensure_blas", None)
    if ensure is None:  # pragma: no cover - another layout: numba imports scipy as usual
        return
    linalg.ensure_blas = lambda: None
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        linalg.ensure_blas = ensure


def _load_overload(self, sig, target_context):
    """``Cache.load_overload`` without the registries: the NRT, then numba's own load (another
    target, e.g. CUDA, refreshes as in numba)."""
    if isinstance(target_context, cpu.CPUContext):
        rtsys.initialize(target_context)
    else:  # pragma: no cover - no other target here
        target_context.refresh()
    with self._guard_against_spurious_io_errors():
        return self._load_overload(sig, target_context)
    # None when the `with` block swallows an exception (as numba's own)


def _refresh(self) -> None:
    """``CPUContext.refresh``, its first run importing arraymath without scipy."""
    _import_arraymath_without_scipy()
    _refresh.numba(self)


def patch() -> bool:
    """Install both patches if this numba is the verified one; True if installed."""
    cache, context = caching.Cache, cpu.CPUContext
    if getattr(context.refresh, "numba", None) is not None:  # installed already (a reload)
        return True
    if numba.__version__ != VERIFIED_NUMBA:
        return False
    needed = [getattr(cache, name, None) for name in
              ("load_overload", "_load_overload", "_guard_against_spurious_io_errors")]
    needed += [getattr(rtsys, "initialize", None), getattr(context, "refresh", None)]
    if not all(callable(f) for f in needed):  # pragma: no cover - checked by the version
        return False
    _refresh.numba = context.refresh
    cache.load_overload = _load_overload
    context.refresh = _refresh
    return True


#: whether numba starts this way in this process (False: numba as usual)
PATCHED = patch()
