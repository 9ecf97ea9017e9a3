"""Signals as exceptions, raised where Python can pass them on.

The ``dsac`` command turns SIGINT into ``KeyboardInterrupt`` and a workflow job turns SIGTERM,
SIGHUP and SIGINT into :class:`dsac.study.jobs.Stopped`. A Python signal handler runs in the
main thread at the next bytecode, and two kinds of place cannot pass its exception on:

* numba's own Python code, which boxes a compiled call's results (a kernel's first call
  unpickles type data): an exception raised there crashes the process with SIGSEGV;
* a callback from C or a finaliser, such as llvmlite's object-cache notification while a cached
  kernel loads (a ctypes callback): Python prints "Exception ignored ..." and goes on. The
  signal would be lost, and a shard job compute on to the end.

:func:`raise_on_signals` therefore waits 5 ms (SIGALRM, the same handler again) while the
interrupted code is numba's or llvmlite's, and raises once more, 5 ms later, an exception that
is swallowed all the same (``sys.unraisablehook`` receives it).
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Callable, Iterable
from typing import Any

#: the packages whose Python code runs inside a compiled call's machinery
_MACHINERY = ("numba.", "llvmlite.")
#: how long a signal waits while that code runs, or after its exception was swallowed
RETRY_S = 0.005

_make: Callable[[int], BaseException] | None = None  # the exception a signal raises
_pending: int | None = None  # a signal not raised yet (deferred, or swallowed)
_raised: BaseException | None = None  # the last exception raised, to know it when swallowed
_hook_before: Callable[[Any], None] | None = None


def _in_machinery(frame) -> bool:
    return frame is not None and str(frame.f_globals.get("__name__", "")).startswith(_MACHINERY)


def _later(signum: int) -> None:
    global _pending
    _pending = signum
    signal.setitimer(signal.ITIMER_REAL, RETRY_S)


def _handler(signum: int, frame) -> None:
    global _pending, _raised
    if signum == signal.SIGALRM:
        if _pending is None:
            return
        signum = _pending
    if _make is None:  # restored meanwhile
        return
    if _in_machinery(frame):
        _later(signum)
        return
    _pending = None
    _raised = _make(signum)
    raise _raised


def _unraisable(info) -> None:
    """An exception a callback or finaliser could not pass on: ours is raised again shortly."""
    if _raised is not None and info.exc_value is _raised:
        _later(getattr(_raised, "signum", signal.SIGINT))
        return
    (_hook_before or sys.__unraisablehook__)(info)


def raise_on_signals(signals: Iterable[int], make: Callable[[int], BaseException]) -> dict:
    """Raise ``make(signum)`` in the main thread on each of ``signals``, where it can propagate
    (see the module's docstring). Returns what :func:`restore_signals` puts back (the handlers,
    the unraisable hook and the exception maker before this call: installs nest); nothing is
    installed outside the main thread (Python allows handlers only there)."""
    global _make, _hook_before
    if threading.current_thread() is not threading.main_thread():
        return {}
    before = {"make": _make, "hook": sys.unraisablehook, "hook_before": _hook_before}
    _make = make
    before["handlers"] = {sig: signal.signal(sig, _handler) for sig in (*signals, signal.SIGALRM)}
    if sys.unraisablehook is not _unraisable:
        _hook_before = sys.unraisablehook
        sys.unraisablehook = _unraisable
    return before


def restore_signals(before: dict) -> None:
    """Put back what :func:`raise_on_signals` replaced (``before``, what it returned)."""
    global _make, _pending, _raised, _hook_before
    if not before:
        return
    signal.setitimer(signal.ITIMER_REAL, 0)
    for sig, h in before["handlers"].items():
        if h is not None:  # None: a handler not installed from Python, left alone
            signal.signal(sig, h)
    sys.unraisablehook = before["hook"]
    _make, _hook_before = before["make"], before["hook_before"]
    _pending = _raised = None
