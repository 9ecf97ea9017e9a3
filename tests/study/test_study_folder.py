"""The folder of a ``dsac study`` (dsac/study/folder.py, dsac/cli/study.py): the workflow dies
with the command (``kill -9``: no orphan, an immediate rerun unlocks and works), one study at a
time per folder, another study refused unless ``--replace``, ``--out`` refused where it would
write into the repository, the filesystem root, home or a folder of other files, and a dry
run that writes nothing anywhere.

Tests that run Snakemake for real are marked ``slow``.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import cmdline as _cmdline

from dsac.cli import main
from dsac.study.folder import OWNER_ENV, PIDFILE, Owner, is_study_folder

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")

#: a 2 x 2 grid with a cheap analysis: one shard, a few seconds with the kernels cached
TINY = ("sweeps:\n  t:\n    grid: {A: {values: [0.6, 0.8]}, l_s: {values: [0.8, 1.0]}}\n"
        "    analysis: {classify: {n_transient: 20, n_keep: 20}}\nfigures: {}\n")
#: TINY and a shard that runs for about a minute (40,000 cells of ~1 ms: the job stops between
#: two of them)
LONG = TINY.replace("figures: {}\n", "") + (
    "  slow:\n    grid: {A: {start: 0.6, stop: 1.1, num: 40}, omega: {start: 15.0, stop: 60.0, "
    "num: 1000}}\n    analysis: {classify: {n_transient: 300, n_keep: 200}}\nfigures: {}\n")


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _default_signals() -> None:
    """In the child: the dispositions the test relies on, whatever it inherits (nohup)."""
    for sig in (signal.SIGHUP, signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)


def _study(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "dsac", "study", *args], capture_output=True,
                          text=True, env=_env(), timeout=timeout, cwd=ROOT,
                          preexec_fn=_default_signals)


def _file(tmp: Path, name: str, text: str) -> Path:
    p = tmp / name
    p.write_text(text)
    return p


def _stat(pid: int) -> list[str] | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def _alive(pids) -> list[int]:
    """Those of ``pids`` that still run (a zombie has ended; a container's init may not reap)."""
    return [p for p in pids if (s := _stat(p)) is not None and s[0] != "Z"]


def _left(sid: int, folder: Path, but: int) -> list[int]:
    """The live processes of session ``sid``, or whose command line names ``folder`` and are
    not of session ``but``."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        s = _stat(int(d.name))
        if s is None or s[0] == "Z":
            continue
        if int(s[3]) == sid or (int(s[3]) != but and str(folder) in _cmdline(int(d.name))):
            out.append(int(d.name))
    return out


def _snapshot(*roots: Path) -> dict[str, tuple]:
    """Every entry under ``roots`` (folders too): kind, size, mtime in ns."""
    snap = {}
    for root in roots:
        if not root.exists():
            continue
        for p in [root, *root.rglob("*")]:
            st = p.lstat()
            snap[str(p)] = (st.st_mode, st.st_size, st.st_mtime_ns)
    return snap


def _one_line(err: str) -> str:
    assert err.endswith("\n") and err.count("\n") == 1 and "Traceback" not in err, err
    return err.strip()


# ------------------------------------------------------------------------------------------
# --out: refused before anything is written
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("out, why", [
    ("/", "is the filesystem root"),
    ("~", "is your home folder"),
    ("{root}", "is the repository's root"),
    ("{root}/dsac", "is the repository's dsac"),
    ("{root}/tests/data", "is the repository's tests"),
    ("{root}/.snakemake", "is the repository's .snakemake"),
    ("{root}/.venv/x", "is the repository's .venv"),
    ("{root}/workflow/new", "is the repository's workflow"),
    ("{root}/results/x", "is the repository's results"),
    ("{root}/README.md", "is a file"),
])
@pytest.mark.parametrize("dry", [False, True])
def test_out_refused_one_line_nothing_created(tmp_path, capfd, out, why, dry):
    study = _file(tmp_path, "my.yaml", TINY)
    text = str(Path(out.replace("{root}", str(ROOT))).expanduser())
    watched = [Path("/config"), Path("/.snakemake"), ROOT / ".venv" / "x", ROOT / "dsac" / "config",
               ROOT / "workflow" / "new", ROOT / "results" / "x", ROOT / "config" / "config.yaml",
               ROOT / ".snakemake", Path.home() / "config", Path.home() / PIDFILE]
    before = {p: p.exists() and p.stat().st_mtime_ns for p in watched}
    rc = main(["study", str(study), "--out", text, *(["--", "-n"] if dry else [])])
    err = _one_line(capfd.readouterr().err)
    assert rc == 2
    assert err.startswith(f"dsac study: --out = {text!r} {why}; allowed: ")
    assert {p: p.exists() and p.stat().st_mtime_ns for p in watched} == before


def test_every_folder_the_repository_tracks_is_refused(tmp_path, capfd):
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        pytest.skip("needs git and a clone")
    files = subprocess.run([git, "-C", str(ROOT), "ls-files"], capture_output=True, text=True,
                           check=True).stdout.split("\n")
    tops = sorted({f.split("/")[0] for f in files if "/" in f})
    assert {"dsac", "tests", "workflow", "config", "docs"} <= set(tops)
    study = _file(tmp_path, "my.yaml", TINY)
    for top in tops:
        rc = main(["study", str(study), "--out", str(ROOT / top / "new-study"), "--", "-n"])
        assert rc == 2 and f"is the repository's {top};" in capfd.readouterr().err, top
        assert not (ROOT / top / "new-study").exists()


def test_a_folder_of_other_files_is_refused_an_empty_one_is_not(tmp_path, capfd):
    study = _file(tmp_path, "my.yaml", TINY)
    full = tmp_path / "full"
    full.mkdir()
    (full / "notes.txt").write_text("mine\n")
    before = _snapshot(full)
    assert main(["study", str(study), "--out", str(full)]) == 2
    err = _one_line(capfd.readouterr().err)
    assert err == (f"dsac study: --out = '{full}' holds 1 other entries (e.g. 'notes.txt') and "
                   "no study; allowed: a new or empty folder, or one of an earlier dsac study")
    assert _snapshot(full) == before
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["study", str(study), "--out", str(empty), "--", "-n"]) == 0
    assert list(empty.iterdir()) == []


# ------------------------------------------------------------------------------------------
# a dry run writes nothing anywhere
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("flags", [["-n"], ["--summary"], ["-np"]])
def test_dry_run_into_a_new_folder_writes_nothing(tmp_path, capfd, flags):
    study = _file(tmp_path, "my.yaml", TINY)
    out = tmp_path / "new" / "run"
    before = _snapshot(tmp_path, ROOT / "config", ROOT / "results")
    rc = main(["study", str(study), "--out", str(out), "--", *flags])
    cap = capfd.readouterr()
    assert rc == 0, cap.err[-3000:]
    assert "dry run: nothing written" in cap.err
    assert "sweep_shard" in cap.out + cap.err  # the plan: the shard to compute
    assert not (tmp_path / "new").exists()
    assert _snapshot(tmp_path, ROOT / "config", ROOT / "results") == before


# ------------------------------------------------------------------------------------------
# one study at a time
# ------------------------------------------------------------------------------------------
def test_a_folder_held_by_another_study_is_one_line_with_its_pid(tmp_path, capfd):
    """The folder's pid file locked by another process (this one, through a second open file):
    one line naming it, exit 2, Snakemake never started."""
    study = _file(tmp_path, "my.yaml", TINY)
    out = tmp_path / "run"
    out.mkdir()
    fd = os.open(out / PIDFILE, os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        os.write(fd, Owner.me().line().encode())
        assert main(["study", str(study), "--out", str(out)]) == 2
    finally:
        os.close(fd)
    err = _one_line(capfd.readouterr().err)
    assert err == (f"dsac study: another dsac study (pid {os.getpid()}) is running in {out}; "
                   "allowed: wait for it to end, or stop it")
    assert sorted(p.name for p in out.iterdir()) == [PIDFILE]
    assert "--unlock" not in err


def test_a_snakemake_working_in_the_folder_is_one_line_with_its_pid(tmp_path, capfd):
    """A Snakemake started by hand in the folder (its working directory): refused, never
    Snakemake's --unlock advice."""
    study = _file(tmp_path, "my.yaml", TINY)
    out = tmp_path / "run"
    out.mkdir()
    fake = tmp_path / "bin" / "snakemake"  # a process whose argv[0] is snakemake
    fake.parent.mkdir()
    fake.symlink_to(sys.executable)
    proc = subprocess.Popen([str(fake), "-c", "import time; time.sleep(60)"], cwd=out)
    try:
        for _ in range(100):
            if "snakemake" in _cmdline(proc.pid):
                break
            time.sleep(0.05)
        assert main(["study", str(study), "--out", str(out)]) == 2
    finally:
        proc.kill()
        proc.wait()
    err = _one_line(capfd.readouterr().err)
    assert err == (f"dsac study: a Snakemake (pid {proc.pid}) is running in {out}; allowed: "
                   "wait for it to end, or stop it")
    assert not (out / "config").exists()


# ------------------------------------------------------------------------------------------
# a study of its own: another study is refused unless --replace; a dry run changes nothing
# ------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny study run for real into its folder."""
    tmp = tmp_path_factory.mktemp("tiny")
    study = _file(tmp, "tiny.yaml", TINY)
    out = tmp / "run"
    proc = _study(str(study), "--out", str(out), "--cores", "1")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "results/sweeps/t.nc: A 2 x l_s 2" in proc.stdout
    return study, out


@pytest.mark.slow
def test_dry_run_in_a_study_folder_changes_nothing(tiny, tmp_path):
    study, out = tiny
    edited = _file(tmp_path, "edited.yaml", TINY.replace("n_keep: 20", "n_keep: 30"))
    before = _snapshot(out)
    proc = _study(str(study), "--out", str(out), "--", "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr
    # the same file edited: what changed would rerun; nothing is written meanwhile
    study.write_text(edited.read_text())
    try:
        proc = _study(str(study), "--out", str(out), "--", "-n")
    finally:
        study.write_text(TINY)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "sweep_shard        1" in proc.stdout + proc.stderr
    assert "Params have changed since last execution" in proc.stdout + proc.stderr
    assert _snapshot(out) == before


@pytest.mark.slow
def test_another_study_is_refused_unless_replace(tiny, tmp_path):
    study, folder = tiny
    out = tmp_path / "run"
    shutil.copytree(folder, out, symlinks=True)
    old = (out / "results" / "sweeps" / "t.nc").stat().st_mtime_ns
    same = _file(tmp_path, "copy.yaml", TINY)  # another file, the same study: accepted
    proc = _study(str(same), "--out", str(out), "--", "-n")
    assert proc.returncode == 0 and "Nothing to be done" in proc.stdout + proc.stderr
    other = _file(tmp_path, "other.yaml", TINY.replace("t:", "u:", 1))
    before = _snapshot(out)
    for extra in ([], ["--", "-n"]):
        proc = _study(str(other), "--out", str(out), *extra)
        assert proc.returncode == 2 and proc.stdout == ""
        assert _one_line(proc.stderr) == (
            f"dsac study: --out = '{out}' holds another study (from {study}); allowed: that "
            "study's file, a new folder, or --replace (deletes that study's config/, results/ "
            "and .snakemake/ first)")
    assert {k: v for k, v in _snapshot(out).items() if PIDFILE not in k} == \
        {k: v for k, v in before.items() if PIDFILE not in k}
    # --replace with a dry run: the plan of a fresh folder, nothing deleted
    proc = _study(str(other), "--out", str(out), "--replace", "--", "-n")
    assert proc.returncode == 0 and "results/sweeps/u/shard~0.nc" in proc.stdout + proc.stderr
    assert (out / "results" / "sweeps" / "t.nc").stat().st_mtime_ns == old
    proc = _study(str(other), "--out", str(out), "--replace", "--cores", "1")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"dsac study: --replace: deleted another study (from {study}) in {out} (config/, " \
        "results/, .snakemake/)\n" in proc.stderr
    assert sorted(p.name for p in (out / "results" / "sweeps").iterdir()) == ["u", "u.nc"]
    assert is_study_folder(out) and "u:" in (out / "config" / "config.yaml").read_text()
    assert _study(str(other), "--out", str(out), "--", "-n").returncode == 0  # its own study


# ------------------------------------------------------------------------------------------
# kill -9 of dsac study: no orphan; a second study meanwhile refused; an immediate rerun works
# ------------------------------------------------------------------------------------------
def _descendants(pid: int) -> list[int]:
    todo, seen = [pid], []
    while todo:
        for task in Path(f"/proc/{todo.pop()}/task").glob("*"):
            with contextlib.suppress(OSError):
                kids = [int(c) for c in (task / "children").read_text().split()]
                seen += kids
                todo += kids
    return seen


def _start_long(tmp_path: Path, out: Path):
    """``dsac study`` on LONG's slow sweep in its own session; returns (the process, the pid
    of its shard job, the job's log) once the job has logged computed cells."""
    study = _file(tmp_path, "long.yaml", LONG)
    log = open(tmp_path / "first.log", "w")
    proc = subprocess.Popen([sys.executable, "-m", "dsac", "study", str(study), "--out", str(out),
                             "--cores", "1", "--", "results/sweeps/slow.nc"], cwd=ROOT, env=_env(),
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                            preexec_fn=_default_signals)
    log.close()
    t0 = time.monotonic()
    shard_log = out / "results" / "logs" / "sweep_shard" / "slow" / "shard~0.log"
    while time.monotonic() - t0 < 240:
        jobs = [p for p in _descendants(proc.pid) if "sweep_shard.py" in _cmdline(p)]
        if jobs and shard_log.is_file() and "cells" in shard_log.read_text():
            return proc, jobs[0], shard_log
        if proc.poll() is not None:
            break
        time.sleep(0.2)
    _kill_all(proc)
    raise AssertionError("the shard job did not start: "
                         + (tmp_path / "first.log").read_text()[-3000:])


def _kill_all(proc: subprocess.Popen) -> None:
    """What is left of the run ``proc`` started in its own session (a failed test's)."""
    if proc.poll() is None:
        for p in _alive([proc.pid, *_descendants(proc.pid)]):
            with contextlib.suppress(ProcessLookupError):
                os.kill(p, signal.SIGKILL)
    for p in _left(proc.pid, Path("/nonexistent"), but=-1):
        with contextlib.suppress(ProcessLookupError):
            os.kill(p, signal.SIGKILL)
    proc.wait()


@pytest.mark.slow
def test_kill_9_of_dsac_study_leaves_no_process_and_a_rerun_unlocks(tmp_path):
    out = tmp_path / "run"
    study = tmp_path / "long.yaml"
    proc, job, shard_log = _start_long(tmp_path, out)
    rerun = None
    try:
        tree = [proc.pid, *_descendants(proc.pid)]
        env = Path(f"/proc/{job}/environ").read_bytes().split(b"\0")
        assert f"{OWNER_ENV}={Owner(proc.pid, _stat(proc.pid)[19], '').token}".encode() in env
        # a second study meanwhile: one line naming the first, exit code 2
        second = _study(str(study), "--out", str(out))
        assert second.returncode == 2 and second.stdout == ""
        assert _one_line(second.stderr) == (
            f"dsac study: another dsac study (pid {proc.pid}) is running in {out}; allowed: "
            "wait for it to end, or stop it")
        assert _alive(tree) == tree  # the refusal stopped nothing
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        # at once: the rerun waits for the last job of the killed study, unlocks, runs
        rerun = subprocess.Popen([sys.executable, "-m", "dsac", "study", str(study), "--out",
                                  str(out), "--cores", "1", "--", "results/sweeps/t.nc"],
                                 cwd=ROOT, env=_env(), stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True, start_new_session=True,
                                 preexec_fn=_default_signals)
        t0 = time.monotonic()
        while _alive(tree) and time.monotonic() - t0 < 10:
            time.sleep(0.05)
        gone = time.monotonic() - t0
        assert _alive(tree) == [], [_cmdline(p) for p in _alive(tree)]
        assert _left(proc.pid, out, but=rerun.pid) == []
        stdout, stderr = rerun.communicate(timeout=300)
    finally:
        _kill_all(proc)
        if rerun is not None and rerun.poll() is None:
            _kill_all(rerun)
    assert rerun.returncode == 0, stderr[-3000:]
    assert (f"dsac study: Snakemake's lock in {out} was left by dsac study pid {proc.pid}, "
            "which has ended (killed?): unlocked\n") in stderr
    assert "LockException" not in stderr and "--unlock" not in stderr
    assert "results/sweeps/t.nc: A 2 x l_s 2" in stdout
    text = shard_log.read_text()
    assert "has ended: stopping" in text and "stopped by SIGTERM" in text, text
    assert not (out / "results" / "sweeps" / "slow" / "shard~0.nc").exists()
    assert not list((out / "results").rglob("*.tmp"))
    print(f"snakemake and its job were gone {gone:.2f} s after kill -9 of dsac study")


@pytest.mark.slow
def test_ctrl_c_of_dsac_study_stops_its_jobs_and_releases_the_lock(tmp_path):
    """SIGINT to dsac study alone (not its process group): Snakemake and its job get it too
    (Snakemake alone would wait for the job to finish), the lock is released, exit 130."""
    out = tmp_path / "run"
    proc, job, shard_log = _start_long(tmp_path, out)
    try:
        tree = [proc.pid, *_descendants(proc.pid)]
        os.kill(proc.pid, signal.SIGINT)
        assert proc.wait(timeout=60) == 130
        t0 = time.monotonic()
        while _alive(tree) and time.monotonic() - t0 < 10:
            time.sleep(0.05)
        assert _alive(tree) == [], [_cmdline(p) for p in _alive(tree)]
    finally:
        _kill_all(proc)
    assert (tmp_path / "first.log").read_text().endswith("dsac: interrupted\n")
    assert "stopped by SIGINT" in shard_log.read_text()
    assert not (out / ".snakemake" / "locks").exists()
    assert not list((out / "results").rglob("*.tmp"))


# ------------------------------------------------------------------------------------------
# a lock left by a killed dsac study (dsac.study.folder.release_stale_lock)
# ------------------------------------------------------------------------------------------
def _ended_owner() -> Owner:
    """The owner record of a process that has ended (its real pid and start time)."""
    p = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        for _ in range(100):
            if _stat(p.pid) is not None:
                break
            time.sleep(0.01)
        me = Owner.me()
        owner = Owner(p.pid, _stat(p.pid)[19], me.host)
    finally:
        p.kill()
        p.wait()
    return owner


def _locked(folder: Path) -> Path:
    locks = folder / ".snakemake" / "locks"
    locks.mkdir(parents=True)
    (locks / "0.input.lock").write_text("results/sweeps/t.nc\n")
    return locks


def test_a_lock_is_removed_only_when_its_dsac_study_has_ended(tmp_path, monkeypatch):
    from dsac.study import folder as F

    said: list[str] = []
    ended = _ended_owner()
    assert ended.alive() is False and Owner.me().alive() is True
    assert Owner(os.getpid(), "1", Owner.me().host).alive() is False  # the pid reused
    assert Owner(os.getpid(), "1", "another-host").alive() is None
    for i, previous in enumerate((None, Owner.me(), Owner(ended.pid, ended.start, "elsewhere"))):
        locks = _locked(tmp_path / f"kept{i}")
        assert not F.release_stale_lock(locks.parents[1], previous, said.append)
        assert (locks / "0.input.lock").is_file() and said == []
    # a job of the ended study still runs (it carries the study's token): waited for, then
    # one line naming it
    monkeypatch.setattr(F, "LINGER_S", 0.3)
    locks = _locked(tmp_path / "lingering")
    job = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"],
                           env={**os.environ, OWNER_ENV: ended.token})
    try:
        for _ in range(100):
            if F.processes_of(ended):
                break
            time.sleep(0.01)
        with pytest.raises(F.Busy) as e:
            F.release_stale_lock(locks.parents[1], ended, said.append)
        assert e.value.pid == job.pid and (locks / "0.input.lock").is_file()
    finally:
        job.kill()
        job.wait()
    assert F.release_stale_lock(locks.parents[1], ended, said.append)
    assert not locks.exists()
    assert said == [f"Snakemake's lock in {locks.parents[1]} was left by dsac study pid "
                    f"{ended.pid}, which has ended (killed?): unlocked"]
