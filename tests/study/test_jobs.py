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
from support import SLOW
from support import running as _running
from support import smk_env as _smk_env
from support import start_job as _start_job
from support import write_config as _write_config

ROOT = Path(__file__).resolve().parents[2]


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
