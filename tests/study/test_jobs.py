"""No orphan: a shard job (dsac.study.jobs) ends with the Snakemake that started it (SIGKILL of
snakemake) and with the process it watches.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]


def _smk_env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _smk_cmd(workdir: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "workflow" / "Snakefile"),
            "--directory", str(workdir), "--profile", str(ROOT / "profiles" / "local"), *args]


def _write_config(workdir: Path, cfg: dict) -> Path:
    (workdir / "config").mkdir(parents=True, exist_ok=True)
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return workdir


def _children(pid: int) -> list[int]:
    out: list[int] = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):
            out += [int(c) for c in (task / "children").read_text().split()]
    return out


def _descendants(pid: int) -> list[int]:
    todo, seen = [pid], []
    while todo:
        for c in _children(todo.pop()):
            seen.append(c)
            todo.append(c)
    return seen


def _running(pid: int) -> bool:
    """The process exists and is not a zombie (a container's init may not reap orphans)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


#: one shard that runs for minutes (cells cost ~5 ms; 30 x 2000 of them)
SLOW = {
    "sweeps": {"slow": {"grid": {"A": {"start": 0.6, "stop": 1.1, "num": 30},
                                 "omega": {"start": 15.0, "stop": 60.0, "num": 2000}},
                        "analysis": {"classify": {"n_transient": 300, "n_keep": 200}}}},
    "figures": {},
    "animation": {"enabled": False},
}


def _default_signals() -> None:
    """Run in a test's child before exec: the signals a test sends get their default
    disposition there (a suite run under nohup, or in a shell's background, passes SIGHUP or
    SIGINT on ignored, and an ignored signal stays ignored across exec)."""
    for sig in (signal.SIGHUP, signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)


def _start_job(wd: Path, script: str, target: str, timeout: float = 120):
    """Start snakemake on ``target`` in its own session; return (proc, pid of the job
    running ``script``) once the job has written its first log line."""
    proc = subprocess.Popen(_smk_cmd(wd, "--cores", "1", target), cwd=wd, env=_smk_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, preexec_fn=_default_signals)
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        jobs = [p for p in _descendants(proc.pid) if script in _cmdline(p)]
        logs = list((wd / "results" / "logs").rglob("*.log")) if (wd / "results").is_dir() else []
        if jobs and any(f.stat().st_size for f in logs):
            return proc, jobs[0]
        assert proc.poll() is None, "snakemake ended before the job started"
        time.sleep(0.1)
    raise AssertionError("the job did not start")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_shard_job_ends_when_snakemake_is_killed(tmp_path):
    """SIGKILL the snakemake process (only it: its job is not in the signal's way) while a shard
    runs: the shard process ends within seconds (not orphaned, computing on), says so in its
    log, leaves no output and no temporary."""
    wd = _write_config(tmp_path / "wf", SLOW)
    proc, child = _start_job(wd, "sweep_shard.py", "results/sweeps/slow.nc")
    try:
        assert _running(child)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        t0 = time.monotonic()
        while _running(child) and time.monotonic() - t0 < 10:
            time.sleep(0.1)
        gone_after = time.monotonic() - t0
        assert not _running(child), "the shard job outlived snakemake by 10 s"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        if _running(child):
            os.kill(child, signal.SIGKILL)
    log = (wd / "results" / "logs" / "sweep_shard" / "slow" / "shard~0.log").read_text()
    assert "has ended: stopping" in log and "stopped by SIGTERM" in log, log
    assert "Traceback" not in log
    assert not (wd / "results" / "sweeps" / "slow" / "shard~0.nc").exists()
    assert not [p for p in (wd / "results").rglob("*.tmp")]
    print(f"the orphaned shard ended {gone_after:.2f} s after snakemake was killed")


def test_a_job_ends_with_the_process_it_watches(tmp_path):
    """dsac.study.jobs.job in a child of a short-lived process: when that process ends, the job
    stops (SIGTERM in its main thread: finally blocks run, exit code 143)."""
    code = (
        "import sys, time\n"
        "from dsac.study.jobs import job\n"
        "with job(sys.argv[1], 'probe') as log:\n"
        "    try:\n"
        "        time.sleep(60)\n"
        "    finally:\n"
        "        log('finally ran')\n"
    )
    log = tmp_path / "probe.log"
    # the middle process starts the job and exits after 3 s: the job's parent ends
    mid = (f"import subprocess, sys, time\n"
           f"p = subprocess.Popen([sys.executable, '-c', {code!r}, {str(log)!r}])\n"
           f"print(p.pid, flush=True)\n"
           f"time.sleep(3)\n")
    out = subprocess.run([sys.executable, "-c", mid], capture_output=True, text=True,
                         env=_smk_env(), timeout=60)
    child = int(out.stdout.split()[0])
    t0 = time.monotonic()
    while _running(child) and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert not _running(child)
    text = log.read_text()
    assert "has ended: stopping" in text and "finally ran" in text and "stopped by SIGTERM" in text
