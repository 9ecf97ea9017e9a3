"""Files: the one atomic writer, temporaries of killed writers, future mtimes, the job log
(and the kernels' compile notice a command or job asks for, :func:`compile_notice`).

Part of :mod:`dsac.io` (its docstring says what each writer promises); this module knows
nothing of NetCDF.
"""

from __future__ import annotations

import glob
import hashlib
import os
import socket
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


class UnreadableFileError(OSError):
    """A results file that cannot be read (truncated, corrupted, not NetCDF): one line naming it."""


# ============================================================================================
# atomic writes
# ============================================================================================
#: the longest file name most filesystems allow (bytes)
NAME_MAX = 255


def _temporary_stem(name: str) -> str:
    """``name``, or when ``.<name>.<host>.<pid>.tmp`` could pass :data:`NAME_MAX` bytes, its
    head and a digest of it (a final name of 255 bytes has a temporary too)."""
    budget = NAME_MAX - len(os.fsencode(f"..{socket.gethostname()}..tmp")) - 10  # 10: any pid
    utf8 = _is_utf8(name)
    if utf8 and len(os.fsencode(name)) <= budget:
        return name
    digest = "~" + hashlib.sha256(os.fsencode(name)).hexdigest()[:16]
    head = name if utf8 else ""  # a name that is not UTF-8: the digest alone (NetCDF needs UTF-8)
    while head and len(os.fsencode(head + digest)) > budget:
        head = head[:-1]
    return head + digest


def _is_utf8(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:  # bytes that are not UTF-8, surrogate-escaped by os.fsdecode
        return False
    return True


@contextmanager
def _utf8_path(path: Path, writing: bool) -> Iterator[str]:
    """``path`` as netCDF4 can open it: netCDF4 encodes a path as UTF-8, and a folder or file
    whose name is not UTF-8 is reached through ``/proc/self/fd`` (Linux) instead."""
    import errno

    if _is_utf8(os.path.abspath(path)):  # xarray makes a relative path absolute
        yield str(path)
        return
    if not os.path.isdir("/proc/self/fd") or (writing and not _is_utf8(path.name)):
        raise OSError(errno.EINVAL, "NetCDF cannot open a path that is not UTF-8", str(path))
    fd = os.open(path.parent if writing else path, os.O_RDONLY)
    try:
        yield f"/proc/self/fd/{fd}/{path.name}" if writing else f"/proc/self/fd/{fd}"
    finally:
        os.close(fd)


def _temporary_name(path: Path) -> Path:
    """``.<name>.<host>.<pid>.tmp`` beside ``path``: unique per writer, never a final name."""
    stem = _temporary_stem(path.name)
    return path.with_name(f".{stem}.{socket.gethostname()}.{os.getpid()}.tmp")


def _fsync(path: Path) -> None:
    """Flush a file's (or a directory's entries') data to disk, where the filesystem can."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:  # e.g. a directory on a filesystem that does not sync directories
        pass
    finally:
        os.close(fd)


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. PermissionError: it exists, under another user
        return True
    return True


def _stale(tmp: Path, target_name: str | None = None) -> bool:
    """Whether ``tmp`` is a temporary (``.<name>.<host>.<pid>.tmp``, of ``target_name`` when
    given) of a writer on this host that no longer runs."""
    core = tmp.name
    if not (core.startswith(".") and core.endswith(".tmp")):
        return False
    core = core[1:-len(".tmp")]
    mark = f".{socket.gethostname()}."
    cut = core.rfind(mark)
    if cut <= 0 or (target_name is not None and core[:cut] != target_name):
        return False
    pid = core[cut + len(mark):]
    return pid.isdigit() and int(pid) != os.getpid() and not pid_alive(int(pid))


def _unlink(paths) -> list[Path]:
    gone = []
    for tmp in paths:
        try:
            tmp.unlink()
            gone.append(tmp)
        except FileNotFoundError:  # removed meanwhile by another cleaner
            pass
    return gone


def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Delete the temporaries of ``path`` left by writers on this host that no longer run
    (a job killed mid-write); returns them. Another host's, or a live writer's, are kept."""
    path = Path(path)
    stem = _temporary_stem(path.name)
    return _unlink([t for t in path.parent.glob(f".{glob.escape(stem)}.*.tmp")
                    if _stale(t, stem)])


def remove_stale_temporaries_under(folder: str | os.PathLike) -> list[Path]:
    """Delete every stale temporary (:func:`remove_stale_temporaries`) below ``folder``: those
    of files no job writes again (a figure killed mid-plot whose job is not rerun, a GIF, a
    NetCDF file; the workflow calls this when it starts). Returns them."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    return _unlink([t for t in folder.rglob(".*.tmp") if t.is_file() and _stale(t)])


def clamp_future_mtimes(folder: str | os.PathLike, slack: float = 2.0) -> list[Path]:
    """Set to now the modification time of every file below ``folder`` dated more than
    ``slack`` seconds in the future (written under a clock that ran ahead, or since set back, or
    touched): Snakemake touches each output when its job ends and refuses it when it is older
    than an input, so one such input would fail its job on every run until the clock caught up.
    Returns the files moved (their dependants rerun, with the same bytes)."""
    import time

    folder = Path(folder)
    if not folder.is_dir():
        return []
    now = time.time_ns()
    moved = []
    for p in folder.rglob("*"):
        try:
            st = p.lstat()
            if p.is_file() and not p.is_symlink() and st.st_mtime_ns > now + int(slack * 1e9):
                os.utime(p, ns=(st.st_atime_ns, now))
                moved.append(p)
        except OSError:  # removed meanwhile, or not ours to change
            continue
    return moved


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; write the file there. On success it is synced
    and renamed over ``path`` (a file under its final name is always complete); on an error it
    is removed. The parent directory is created; stale temporaries of ``path`` are removed.

    The temporary name ends in ``.tmp``: writers that infer the format from the suffix must be
    told it (``savefig(tmp, format="png")``, ``Image.save(tmp, format="GIF")``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    tmp = _temporary_name(path)
    try:
        yield tmp
        _fsync(tmp)  # the bytes reach the disk before the name does (a crash, not only a kill)
        os.replace(tmp, path)
        _fsync(path.parent)
    except OSError as e:
        if e.filename is not None or e.errno is None:
            raise
        # a writer's OSError names no file (savefig, Pillow): name the target
        raise OSError(e.errno, _reason(e.errno, e.strerror), str(path)) from None
    finally:
        if tmp.exists():
            tmp.unlink()


def _reason(err: int | None, text: str | None) -> str:
    """The words of an errno, for one line (``cannot write, no space left on device``)."""
    import errno as _errno

    if err in (_errno.ENOSPC, getattr(_errno, "EDQUOT", -1)):
        return "cannot write, no space left on device" + (
            " (disk quota exceeded)" if err != _errno.ENOSPC else "")
    return text or os.strerror(err or _errno.EIO)


def _disk_full(folder: Path) -> bool:
    """Whether the filesystem of ``folder`` is (nearly) full: under 1 MiB free."""
    try:
        st = os.statvfs(folder)
    except (OSError, AttributeError):
        return False
    return st.f_bavail * st.f_frsize < 2**20


# ============================================================================================
# the job log
# ============================================================================================
class Tee:
    """Write log lines to a file (and optionally stderr); a callable for
    :func:`dsac.study.run_shard`'s ``log``."""

    def __init__(self, path: str | os.PathLike | None = None, echo: bool = False) -> None:
        self.f = open(path, "w") if path else None  # noqa: SIM115 - closed in close()
        self.echo = echo

    def __call__(self, line: str) -> None:
        if self.f and not self.f.closed:
            self.f.write(line + "\n")
            self.f.flush()
        if self.echo or not self.f:
            print(line, file=sys.stderr)

    def close(self) -> None:
        if self.f:
            self.f.close()


#: the environment variable that asks dsac.kernels.cache for its compile notice (its
#: ``NOTICE_ENV``: the kernels' layer cannot import this one, nor this one load the kernels)
COMPILE_NOTICE_ENV = "DSAC_COMPILE_NOTICE"


@contextmanager
def compile_notice() -> Iterator[None]:
    """While a ``dsac`` command or a workflow job runs: the first compilation of a kernel says
    "dsac: compiling kernels (first run only, ...)" once on stderr, terminal or not (a log, a
    CI run, a Snakemake job's log), so a cold cache does not sit silent for the minute it
    takes. numba compiles only a kernel not in its on-disk cache: a warm cache says nothing.
    Sets :data:`COMPILE_NOTICE_ENV` (numba is not imported here: a command or job that
    computes nothing does not load it), and puts back what was there."""
    old = os.environ.get(COMPILE_NOTICE_ENV)
    os.environ[COMPILE_NOTICE_ENV] = "1"
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(COMPILE_NOTICE_ENV, None)
        else:
            os.environ[COMPILE_NOTICE_ENV] = old


def in_chain(e: BaseException | None, kind: type) -> Any:
    """The exception of type ``kind`` behind ``e`` (its causes and contexts), or None."""
    for _ in range(20):
        if e is None or isinstance(e, kind):
            return e
        e = e.__cause__ or e.__context__
    return None
