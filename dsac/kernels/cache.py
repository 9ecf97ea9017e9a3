"""numba's on-disk cache of the kernels: stamped with every kernel file, verified before use.

The stamp. numba stamps a cached function with its own source file only, so ``_leap``
(leap.py) would stay cached after an edit of the stance equation (equations.py) that its machine
code inlines: the next process would run the old equation. Every kernel of this package is
stamped here with a digest of all the files its compiled code depends on, the modules of
dsac/kernels/ and dsac/params.py (whose ``Q_*`` indices and codes are compiled in as constants).

The check. numba unpickles a cache file as it finds it and links the machine code in it: one
flipped bit gives other numbers or a signal death, a truncated index a traceback on every call.
A kernel's files (index ``.nbi`` and data ``.nbc``, where numba puts them: ``NUMBA_CACHE_DIR``
or ``__pycache__``) are written here with a sha256 in their first bytes, over the file's own
name and the rest of its bytes (:class:`VerifiedCacheFile`); a reader checks it before it
unpickles anything. A data file also holds the stamp and the index key it was compiled for (a
file of another source version or signature is a miss, never loaded). Each file is written
whole under a temporary name and renamed (numba's ``_open_for_write``), so a process reading
while another writes sees the old file or the new one, each with its own digest. A file that
fails the check is deleted and its kernel compiled again, with one line on stderr per folder and
process; where the file cannot be deleted, :class:`KernelCacheError` (the CLI: one line, exit
2). An index in numba's own format (code that does not seal its files wrote it) is a miss, as
any stale stamp, unless its stamp is this version's (then it fails the check).

The notice. numba compiles only a kernel its cache does not hold: the first compilation of a
kernel in a process says :data:`NOTICE` on stderr, once, where the environment asks for it
(:data:`NOTICE_ENV`, set by the ``dsac`` command and by every workflow job,
:func:`dsac.io.compile_notice`), terminal or not; a warm cache says nothing, and neither does a
recompilation the check has already given its line for.

Imported first by dsac/kernels/__init__.py, before any ``@njit(cache=True)`` runs.
"""

from __future__ import annotations

import errno
import functools
import hashlib
import itertools
import os
import pickle
import sys
from pathlib import Path

import numba
from numba.core import caching, event

HERE = Path(__file__).resolve().parent
#: Every file the compiled kernels depend on.
SOURCES = (*sorted(HERE.glob("*.py")), HERE.parent / "params.py")
#: the first bytes of every cache file written here; the sha256 (32 bytes) follows
MAGIC = b"dsac-kernel-cache 1\n"
_HEAD = len(MAGIC) + 32
#: how a file's body starts, as numba's own index: numba's version, pickled (another version's
#: file is a miss, never unpickled)
_NUMBA_HEAD = pickle.dumps(numba.__version__, protocol=-1)
#: the folders whose failed check this process has reported (one line each)
REPORTED: set[str] = set()
#: the line of the first compilation of a kernel, and the environment variable that asks for it
NOTICE = "dsac: compiling kernels (first run only, usually a minute or two)"
NOTICE_ENV = "DSAC_COMPILE_NOTICE"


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


class KernelCacheError(OSError):
    """A kernel's cache file failed its check and cannot be deleted (a folder that cannot be
    written): the kernel would be compiled again in every process."""


class _Unverified(Exception):
    """A cache file whose digest is missing or wrong (``name``: its file name)."""

    def __init__(self, name: str, why: str) -> None:
        super().__init__(f"{name}: {why}")
        self.name, self.why = name, why


class _Stale(Exception):
    """A cache file written by another numba version: a miss."""


def _digest(name: str, body) -> bytes:
    h = hashlib.sha256(MAGIC + name.encode() + b"\0")
    h.update(body)  # no copy of the body (a few hundred kB a kernel)
    return h.digest()


def seal(name: str, body: bytes) -> bytes:
    """The bytes of cache file ``name`` holding ``body``: :data:`MAGIC`, the digest, ``body``."""
    return MAGIC + _digest(name, body) + body


def unseal(name: str, blob: bytes) -> memoryview:
    """``body`` of :func:`seal`'s ``blob`` (a view, not a copy); :class:`_Unverified` if its
    digest is not right."""
    if not blob.startswith(MAGIC):
        raise _Unverified(name, "no digest")
    body = memoryview(blob)[_HEAD:]
    if blob[len(MAGIC):_HEAD] != _digest(name, body):
        raise _Unverified(name, "digest mismatch")
    return body


class VerifiedCacheFile(caching.IndexDataCacheFile):
    """numba's index and data files of one kernel, sealed with a digest (:func:`seal`) and
    checked before anything in them is unpickled. The index is numba's (version, then stamp and
    overloads); a data file holds (version, then stamp, index key and numba's data)."""

    def load(self, key):
        try:
            data_name = self._load_index().get(key)
            if data_name is None:
                return None
            try:
                stamp, stored_key, data = self._load_data(data_name)
            except (OSError, _Stale):  # removed or rewritten meanwhile, another version's
                return None
        except _Unverified as bad:
            self._reject(bad)
            return None
        if stamp != self._source_stamp or stored_key != key:
            return None  # a file of another source version or signature: a miss
        return data

    def save(self, key, data):
        try:
            overloads = self._load_index()
        except _Unverified:  # rejected by load already, or broken since: replaced here
            overloads = {}
        data_name = overloads.get(key)
        if data_name is None:
            used = set(overloads.values())
            data_name = next(n for n in map(self._data_name, itertools.count(1))
                             if n not in used)
        # the data before the index: an index never names a data file not yet written
        self._save_data(data_name, (self._source_stamp, key, data))
        if overloads.get(key) != data_name:
            overloads[key] = data_name
            self._save_index(overloads)

    def _read(self, name: str):
        """The object in cache file ``name``; :class:`_Stale` if another numba wrote it."""
        with open(os.path.join(self._cache_path, name), "rb") as f:
            blob = f.read()
        body = unseal(name, blob)
        if body[:len(_NUMBA_HEAD)] != _NUMBA_HEAD:
            raise _Stale(name)
        return pickle.loads(body[len(_NUMBA_HEAD):])

    def _write(self, name: str, obj) -> None:
        body = _NUMBA_HEAD + self._dump(obj)
        with self._open_for_write(os.path.join(self._cache_path, name)) as f:
            f.write(seal(name, body))

    def _load_index(self):
        try:
            stamp, overloads = self._read(self._index_name)
        except FileNotFoundError:
            return {}
        except _Stale:
            return {}
        except _Unverified as bad:
            if bad.why == "no digest" and self._numba_index_of_another_version():
                return {}
            raise
        return overloads if stamp == self._source_stamp else {}

    def _numba_index_of_another_version(self) -> bool:
        """Whether the index is numba's own, of a stamp other than this version's."""
        try:
            with open(self._index_path, "rb") as f:
                if f.read(len(_NUMBA_HEAD)) != _NUMBA_HEAD:
                    return False
                stamp, _ = pickle.load(f)
        except Exception:  # noqa: BLE001  (broken: it fails the check)
            return False
        return stamp != self._source_stamp

    def _save_index(self, overloads):
        self._write(self._index_name, (self._source_stamp, overloads))

    def _load_data(self, name):
        return self._read(name)

    def _save_data(self, name, data):
        self._write(name, data)

    def _reject(self, bad: _Unverified) -> None:
        """Delete the file that failed its check and say so (once per folder)."""
        folder = self._cache_path
        try:
            os.unlink(os.path.join(folder, bad.name))
        except FileNotFoundError:
            pass  # another process deleted it first
        except OSError as e:
            raise KernelCacheError(
                e.errno or errno.EACCES,
                f"kernel cache in {folder} failed verification ({bad}) and cannot be rewritten "
                f"({e.strerror}): delete it, or set NUMBA_CACHE_DIR to a writable folder"
            ) from None
        if folder not in REPORTED:
            REPORTED.add(folder)
            try:
                print(f"dsac: kernel cache in {folder} failed verification ({bad}); recompiling",
                      file=sys.stderr, flush=True)
            except (OSError, AttributeError, ValueError):  # no stderr to say it on
                pass


class _CompileNotice(event.Listener):
    """Says :data:`NOTICE` at the process's first compilation of a kernel of this package,
    where :data:`NOTICE_ENV` is set (a library process's first compilation says nothing, and
    a command it then runs in-process nothing more)."""

    said = False

    def on_start(self, ev) -> None:
        py_func = getattr(ev.data.get("dispatcher"), "py_func", None)
        if self.said or not str(getattr(py_func, "__module__", "")).startswith("dsac."):
            return
        self.said = True
        if os.environ.get(NOTICE_ENV, "") in ("", "0") or REPORTED:  # REPORTED: said why
            return
        try:
            print(NOTICE, file=sys.stderr, flush=True)
        except (OSError, AttributeError, ValueError):  # no stderr to say it on
            pass

    def on_end(self, ev) -> None:
        pass


def _cache_init(self, py_func) -> None:
    """numba's ``Cache.__init__``, then a kernel's files as :class:`VerifiedCacheFile`."""
    _cache_init.numba(self, py_func)
    if isinstance(self._impl.locator, KernelsLocator):
        plain = self._cache_file
        self._cache_file = VerifiedCacheFile(plain._cache_path, self._impl.filename_base,
                                             plain._source_stamp)


if getattr(caching.Cache.__init__, "numba", None) is None:  # not on a re-import
    _cache_init.numba = caching.Cache.__init__
    caching.Cache.__init__ = _cache_init
    event.register("numba:compile", _CompileNotice())

_impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # the older name
_locators = _impl._locator_classes
_NUMBA_LOCATORS = [c for c in _locators if c.__name__ != KernelsLocator.__name__]
_locators[:] = [KernelsLocator, *_NUMBA_LOCATORS]  # idempotent on a re-import
