"""The frame of a workflow job (``workflow/scripts/*.py``): its log, its signals, its parent.

:func:`job` wraps every workflow script: the log (a :class:`dsac.io.Tee`, also ``sys.stderr``),
SIGTERM/SIGHUP/SIGINT as :class:`Stopped` (``finally`` blocks run, temporaries are removed,
one line), an ``OSError`` (a full disk, a read-only folder) as one line naming the file, a bug's
traceback in the log, the kernels' compile notice on a cold cache (one line), and
:func:`stop_with_parent`: the job ends with the Snakemake process that started it (a killed
``snakemake`` left its shard computing on as an orphan).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from ..io import Tee, compile_notice, in_chain, pid_alive, raise_on_signals, restore_signals


class Stopped(SystemExit):
    """Raised in a job's main thread by SIGTERM, SIGHUP or SIGINT (:func:`job`): ``finally`` blocks
    run (an :func:`atomic_path` temporary is removed), the exit code is 128 + the signal."""

    def __init__(self, signum: int) -> None:
        super().__init__(128 + signum)
        self.signum = signum


def _proc_ppid(pid: int) -> int | None:
    """The parent of ``pid`` from /proc (None where there is no /proc or no such process)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return int(stat.rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return None


def _is_snakemake(pid: int) -> bool:
    try:
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[:3]
    except OSError:
        return False
    return any(os.path.basename(a) == b"snakemake" for a in argv)


def watched_parent() -> int:
    """The process a job ends with: its nearest ancestor that is a ``snakemake`` process (the
    scheduler that started it, with any shell between them, e.g. a conda activation), else its
    parent."""
    pid = os.getppid()
    p: int | None = pid
    for _ in range(8):
        if p is None or p <= 1:
            break
        if _is_snakemake(p):
            return p
        p = _proc_ppid(p)
    return pid


def _wait_for_end(pid: int) -> None:
    """Return when process ``pid`` has ended: a pidfd (Linux >= 5.3) becomes readable when it
    exits, whoever its parent; elsewhere poll once a second (the parent also ends when this
    process is re-parented)."""
    import select
    import time

    try:
        fd = os.pidfd_open(pid)
    except (AttributeError, OSError):
        fd = None
    if fd is not None:
        try:
            select.select([fd], [], [])
        finally:
            os.close(fd)
        return
    parent = os.getppid()
    while pid_alive(pid) and os.getppid() == parent:
        time.sleep(1.0)


def stop_with_parent(pid: int | None = None, log=None, grace: float = 5.0):
    """End this process when ``pid`` (default :func:`watched_parent`) ends: a daemon thread
    waits for it, then sends this process SIGTERM (with :func:`job`'s handler, ``finally``
    blocks run and temporaries are removed) and, should the main thread still run ``grace``
    seconds later, exits hard (the temporary a hard exit leaves is removed by the next writer,
    :func:`remove_stale_temporaries`). Returns the thread. A compiled (numba) call holds the
    GIL: the job stops when the call it is in returns (a sweep cell's calls take milliseconds
    to seconds).

    Why not ``prctl(PR_SET_PDEATHSIG)``: it fires when the parent *thread* that forked this
    process ends (Snakemake starts jobs from a thread pool), it sees only the direct parent
    (not Snakemake behind a shell), and it is Linux-only; a pidfd has none of these limits.
    """
    import signal
    import threading
    import time

    target = watched_parent() if pid is None else int(pid)

    def watch() -> None:
        _wait_for_end(target)
        if log is not None:
            log(f"the process that started this job (pid {target}) has ended: stopping")
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(grace)
        os._exit(128 + int(signal.SIGTERM))

    t = threading.Thread(target=watch, name=f"dsac-stop-with-{target}", daemon=True)
    t.start()
    return t


def _os_error_text(e: OSError) -> str:
    """One line for an OSError: the file and the reason (no errno prefix, no traceback)."""
    if e.strerror and e.filename:
        return f"{e.filename}: {e.strerror}"
    return e.strerror or " ".join(str(e).split()) or type(e).__name__


@contextmanager
def job(log_path: str | os.PathLike | None, name: str) -> Iterator[Tee]:
    """The frame of a workflow script (``workflow/scripts/*.py``): yields the job's log (a
    :class:`Tee`, also ``sys.stderr``, so warnings and tracebacks land in it).

    * The job ends with the Snakemake process that started it (:func:`stop_with_parent`): a
      killed Snakemake leaves no orphan computing on.
    * SIGTERM, SIGHUP and SIGINT raise :class:`Stopped` in the main thread: temporaries are
      removed, the log says so, the exit code is 128 + the signal.
    * An ``OSError`` (a full disk, a read-only results folder, ...) is one line in the log
      naming the file and the reason, exit code 1, not a traceback.
    * A cold numba cache: the job's first compilation of a kernel says so, one line in the log
      (:func:`dsac.io.compile_notice`).
    """
    import signal

    log = Tee(log_path)
    if log.f is not None:
        sys.stderr = log.f
    # raised where it can propagate: not inside numba's or llvmlite's own code (dsac.io.signals)
    handlers = raise_on_signals((signal.SIGTERM, signal.SIGHUP, signal.SIGINT), Stopped)
    stop_with_parent(log=log)

    def last_word(line: str) -> None:  # to the log, or to Snakemake's console when the
        try:                              # log cannot be written (the disk is full)
            log(line)
        except OSError:
            print(line, file=sys.__stderr__)

    def log_traceback() -> None:  # a bug: its traceback into the log too (stderr is restored)
        if log.f is not None:
            import traceback

            with suppress(OSError, ValueError):
                traceback.print_exc(file=log.f)

    try:
        with compile_notice():
            yield log
    except Stopped as e:
        last_word(f"{name}: stopped by {signal.Signals(e.signum).name}")
        raise
    except SystemError as e:  # the signal arrived inside a compiled call: numba wraps it
        stop = in_chain(e, Stopped)
        if stop is None:
            log_traceback()
            raise
        last_word(f"{name}: stopped by {signal.Signals(stop.signum).name}")
        raise stop from None
    except OSError as e:
        last_word(f"{name}: error: {_os_error_text(e)}")
        raise SystemExit(1) from None
    except SystemExit:
        raise
    except BaseException:
        log_traceback()
        raise
    finally:
        sys.stderr = sys.__stderr__
        restore_signals(handlers)  # a job run in-process (a test, a notebook) leaves none behind
        with suppress(OSError):
            log.close()


__all__ = ["job", "Stopped", "stop_with_parent", "watched_parent"]
