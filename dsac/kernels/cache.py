"""numba's on-disk cache, made to notice an edit of any kernel module.

numba stamps a cached function with its own source file only, so ``_leap`` (leap.py) stayed
cached after an edit of the stance equation (equations.py) that its machine code inlines: the
next process ran the old equation. Every kernel of this package is stamped here with a digest of
all the files its compiled code depends on, the modules of dsac/kernels/ and dsac/params.py
(whose ``Q_*`` indices and codes are compiled in as constants). The cache files stay where
numba puts them (``NUMBA_CACHE_DIR`` or ``__pycache__``).

Imported first by dsac/kernels/__init__.py, before any ``@njit(cache=True)`` runs.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from numba.core import caching

HERE = Path(__file__).resolve().parent
#: Every file the compiled kernels depend on.
SOURCES = (*sorted(HERE.glob("*.py")), HERE.parent / "params.py")


@functools.lru_cache(maxsize=1)
def sources_digest() -> str:
    """sha256 over the names and contents of :data:`SOURCES` (once per process)."""
    h = hashlib.sha256()
    for path in SOURCES:
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


class KernelsLocator(caching._CacheLocator):
    """numba's own locator for a kernel's file, with :func:`sources_digest` in its stamp."""

    def __init__(self, inner: caching._CacheLocator) -> None:
        self._inner = inner

    def ensure_cache_path(self):
        return self._inner.ensure_cache_path()

    def get_cache_path(self):
        return self._inner.get_cache_path()

    def get_disambiguator(self):
        return self._inner.get_disambiguator()

    def get_source_stamp(self):
        return self._inner.get_source_stamp(), sources_digest()

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != HERE:
            return None  # not a kernel of this package: numba's locators as usual
        for other in _NUMBA_LOCATORS:
            inner = other.from_function(py_func, py_file)
            if inner is not None:
                return cls(inner)
        return None


_impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # the older name
_locators = _impl._locator_classes
_NUMBA_LOCATORS = [c for c in _locators if c.__name__ != KernelsLocator.__name__]
_locators[:] = [KernelsLocator, *_NUMBA_LOCATORS]  # idempotent on a re-import
