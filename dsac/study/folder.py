"""The folder of a ``dsac study``: what counts as one, who runs in it, and a workflow that ends
with the command that started it.

* A *study folder* is one whose ``config/config.yaml`` starts with :data:`MARK` (written by
  ``dsac study``); a folder that is empty, or holds only :data:`PIDFILE`, is a new one.
* :func:`claim`: one ``dsac study`` at a time per folder. It holds an exclusive ``flock`` on
  ``DIR/.dsac-study.pid`` while it runs (the kernel releases it however the command ends) and
  writes its pid, its start time (``/proc``, against pid reuse) and host there.
* :func:`running_snakemakes`: any Snakemake working in the folder (started by hand, or left
  over), seen in ``/proc`` by its working directory.
* :func:`release_stale_lock`: Snakemake's lock (``DIR/.snakemake/locks``) left by a ``dsac
  study`` that has ended (``kill -9``): its last jobs are waited for (they carry
  :data:`OWNER_ENV`), then the lock is removed.
* :func:`die_with_parent`: Snakemake started by ``dsac study`` gets ``PR_SET_PDEATHSIG``
  (SIGKILL, Linux): it dies with the command; its jobs then stop themselves
  (:func:`dsac.study.jobs.stop_with_parent`). SIGKILL, not SIGTERM: on SIGTERM Snakemake
  waits for its running jobs to finish.
"""

from __future__ import annotations

import os
import signal
import socket
import sys
import time
from collections.abc import Callable
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path

from .jobs import _is_snakemake
from .studyfile import MARK

#: the file ``dsac study`` locks (flock) and writes its pid into, in the study folder
PIDFILE = ".dsac-study.pid"
#: the environment variable Snakemake and its jobs get: the pid and start time of their
#: ``dsac study`` (a later run finds the jobs of an ended one by it)
OWNER_ENV = "DSAC_STUDY_OWNER"
#: how long a later run waits for the last jobs of a killed one to stop, s (they stop within
#: the grace of :func:`~dsac.study.jobs.stop_with_parent`, 5 s, after their compiled call)
LINGER_S = 20.0


def is_study_folder(folder: Path) -> bool:
    """``folder/config/config.yaml`` was written by ``dsac study``."""
    try:
        with open(folder / "config" / "config.yaml", encoding="utf-8", errors="replace") as f:
            return f.readline().startswith(MARK)
    except OSError:
        return False


def foreign_entries(folder: Path) -> list[str]:
    """What a folder that is not a study folder holds, other than a new study's pid file
    (sorted; empty for a new or empty folder)."""
    try:
        return sorted(p.name for p in folder.iterdir() if p.name != PIDFILE)
    except OSError:
        return []


def process_start(pid: int) -> str:
    """The start time of process ``pid`` (clock ticks since boot, field 22 of
    ``/proc/PID/stat``); "" where there is no ``/proc`` or no such process."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return ""


@dataclass(frozen=True)
class Owner:
    """The ``dsac study`` named by a folder's :data:`PIDFILE`."""

    pid: int
    start: str
    host: str

    @classmethod
    def me(cls) -> Owner:
        return cls(os.getpid(), process_start(os.getpid()), socket.gethostname())

    @classmethod
    def parse(cls, text: str) -> Owner | None:
        parts = text.split()
        if len(parts) != 3 or not parts[0].isdigit():
            return None
        return cls(int(parts[0]), parts[1], parts[2])

    def line(self) -> str:
        return f"{self.pid} {self.start or '-'} {self.host}\n"

    @property
    def token(self) -> str:
        return f"{self.pid}:{self.start or '-'}"

    def alive(self) -> bool | None:
        """Whether it still runs: None when it ran on another host (cannot be told here)."""
        if self.host != socket.gethostname():
            return None
        if process_start(os.getpid()):  # /proc: the same pid and start time
            now = process_start(self.pid)
            return bool(now) and self.start in ("-", now)
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True


class Busy(Exception):
    """Another ``dsac study`` holds the folder: ``pid`` (None when its pid file is unreadable)."""

    def __init__(self, pid: int | None) -> None:
        super().__init__(pid)
        self.pid = pid


class Claim:
    """The folder held by this process (:func:`claim`): ``previous`` is the owner its pid file
    named before (None for a new folder); :meth:`write` names this process."""

    def __init__(self, fd: int, previous: Owner | None) -> None:
        self.fd, self.previous = fd, previous

    def write(self) -> None:
        data = Owner.me().line().encode()
        os.ftruncate(self.fd, 0)
        os.pwrite(self.fd, data, 0)  # one write: a reader sees the line or nothing

    def close(self) -> None:
        with suppress(OSError):
            os.close(self.fd)  # the lock goes with it

    def __enter__(self) -> Claim:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _read(fd: int) -> str:
    return os.pread(fd, 4096, 0).decode("ascii", "replace")


def claim(folder: Path) -> Claim:
    """Hold ``folder`` (created with its parents) for this process; :class:`Busy` when another
    ``dsac study`` holds it. The lock is not inherited by child processes (close-on-exec)."""
    import fcntl

    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder / PIDFILE, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        owner = None
        for _ in range(20):  # the holder writes its line just after it took the lock
            owner = Owner.parse(_read(fd))
            if owner is not None and owner.alive() is not False:
                break
            time.sleep(0.05)
        os.close(fd)
        raise Busy(owner.pid if owner is not None else None) from None
    except BaseException:
        os.close(fd)
        raise
    return Claim(fd, Owner.parse(_read(fd)))


def _proc_pids() -> list[int]:
    try:
        return [int(p) for p in os.listdir("/proc") if p.isdigit()]
    except OSError:
        return []


def running_snakemakes(folder: Path) -> list[int]:
    """The Snakemake processes (of this user, on this host) whose working directory is
    ``folder``; empty where there is no ``/proc``."""
    me, out = os.getpid(), []
    for pid in _proc_pids():
        if pid == me:
            continue
        try:
            cwd = os.readlink(f"/proc/{pid}/cwd")
        except OSError:
            continue
        if os.path.realpath(cwd) == str(folder) and _is_snakemake(pid):
            out.append(pid)
    return sorted(out)


def descendants(pid: int) -> list[int]:
    """The children of ``pid``, theirs, ... (``/proc/PID/task/*/children``; empty without)."""
    todo, seen = [pid], []
    while todo:
        for task in Path(f"/proc/{todo.pop()}/task").glob("*"):
            with suppress(OSError, ValueError):
                kids = [int(c) for c in (task / "children").read_text().split()]
                seen += kids
                todo += kids
    return seen


def processes_of(owner: Owner) -> list[int]:
    """The processes that carry ``owner``'s :data:`OWNER_ENV` (its Snakemake and jobs)."""
    want = f"{OWNER_ENV}={owner.token}".encode()
    out = []
    for pid in _proc_pids():
        try:
            env = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (OSError, IndexError):
            continue
        if want in env and state != "Z":
            out.append(pid)
    return sorted(out)


def release_stale_lock(folder: Path, previous: Owner | None,
                       say: Callable[[str], None]) -> bool:
    """Remove Snakemake's lock in ``folder`` when the ``dsac study`` that ran there has ended:
    wait (up to :data:`LINGER_S`) for its last jobs to stop, then say so in one line. Returns
    whether a lock was removed (False: no lock, or one this cannot vouch for, which Snakemake
    then reports itself)."""
    import shutil

    locks = folder / ".snakemake" / "locks"
    if not any(locks.glob("*.lock")) or previous is None or previous.alive() is not False:
        return False
    t0 = time.monotonic()
    while processes_of(previous) and time.monotonic() - t0 < LINGER_S:
        time.sleep(0.1)
    left = processes_of(previous)
    if left:
        raise Busy(left[0])
    shutil.rmtree(locks, ignore_errors=True)
    say(f"Snakemake's lock in {folder} was left by dsac study pid {previous.pid}, which has "
        "ended (killed?): unlocked")
    return True


def die_with_parent() -> Callable[[], None] | None:
    """A ``preexec_fn`` that makes the child die (SIGKILL) when this process ends: Linux's
    ``PR_SET_PDEATHSIG``, set by the child itself, which then checks that its parent has not
    already gone. None elsewhere (no such call). Call from the thread that starts the child
    and outlives it (the signal fires when that thread ends)."""
    if not sys.platform.startswith("linux"):
        return None
    import ctypes

    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    parent = os.getpid()
    pr_set_pdeathsig = 1

    def preexec() -> None:
        prctl(pr_set_pdeathsig, ctypes.c_ulong(int(signal.SIGKILL)), 0, 0, 0)
        if os.getppid() != parent:  # the parent ended before the call
            os.kill(os.getpid(), signal.SIGKILL)

    return preexec


__all__ = ["PIDFILE", "OWNER_ENV", "Owner", "Busy", "Claim", "claim", "is_study_folder",
           "foreign_entries", "running_snakemakes", "descendants", "processes_of",
           "release_stale_lock", "die_with_parent"]
