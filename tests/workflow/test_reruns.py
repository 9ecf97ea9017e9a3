"""Reruns of the workflow: SIGKILLed mid-sweep, unlocked and rerun, it recomputes only the
unfinished shards and merges byte-identically to an uninterrupted run (--cores 1 against
--cores 2), with no partial ``.nc`` under its final name at any poll; a foreign shard (made
from another sweep config) is removed by the merge and a rerun recomputes it; files dated in
the future and a clock set back (faketime where installed) do not fail every run.

The tests run Snakemake and are marked ``slow``.
"""

from __future__ import annotations

import base64
import contextlib
import copy
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import (
    KILL_CONFIG,
    SMALL,
    TARGET,
)
from support import assert_ok as _ok
from support import count as _count
from support import run_smk as _run_smk
from support import same_bytes as _same_bytes
from support import smk as _smk
from support import smk_cmd as _smk_cmd
from support import smk_env as _smk_env
from support import write_config as _write_config

from dsac import io as dio
from dsac import study as S
from dsac.io import open_results

pytestmark = pytest.mark.usefixtures("reliability_tally")

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def _incomplete(wd: Path) -> set[str]:
    """Outputs Snakemake marks as started but not finished (.snakemake/incomplete/<b64>)."""
    d = wd / ".snakemake" / "incomplete"
    out = set()
    for f in d.glob("*") if d.is_dir() else []:
        with contextlib.suppress(ValueError):
            out.add(base64.b64decode(f.name).decode())
    return out


def _final_nc_files(wd: Path) -> list[Path]:
    res = wd / "results"
    return [p for p in res.rglob("*.nc") if not p.name.startswith(".")] if res.is_dir() else []


def _assert_complete(paths) -> None:
    """Each file under a final name opens (no partial file is ever visible)."""
    for p in paths:
        try:
            dio.read_dataset(p)
        except dio.UnreadableFileError as e:
            if p.exists():  # not merely replaced meanwhile
                raise AssertionError(f"partial file under its final name: {e}") from None


@pytest.mark.slow
def test_sigkill_mid_sweep_rerun_completes_identically(tmp_path):
    """Start the workflow (2 cores) in its own process group, poll (every file under a final
    name must open), SIGKILL the whole group once two shards are finished and others are not,
    unlock, rerun: only the unfinished shards (missing, or marked incomplete by Snakemake)
    are recomputed, finished shards keep their mtime, no temporary is left, and the merge is
    byte-identical to an uninterrupted run with --cores 1 (and to the in-process sweep)."""
    ref = _write_config(tmp_path / "ref", KILL_CONFIG)
    wd = _write_config(tmp_path / "kill", KILL_CONFIG)
    shard_dir = wd / "results" / "sweeps" / "slow"
    shards = [shard_dir / f"shard~{i}.nc" for i in range(6)]
    # the reference runs alongside on the second core's idle moments: start it first
    t0 = time.perf_counter()
    proc = subprocess.Popen(_smk_cmd(wd, "--cores", "2", TARGET), cwd=wd, env=_smk_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    polls, killed_at = 0, None
    try:
        while time.perf_counter() - t0 < 120:
            polls += 1
            present = [p for p in shards if p.exists()]
            _assert_complete(_final_nc_files(wd))
            marked = _incomplete(wd)
            finished = [p for p in present if str(p.relative_to(wd)) not in marked]
            if len(finished) >= 2 and len(present) < len(shards):
                os.killpg(proc.pid, signal.SIGKILL)
                killed_at = time.perf_counter() - t0
                break
            if proc.poll() is not None:
                break
            time.sleep(0.05)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert killed_at is not None, "the run ended before it could be interrupted"
    _count("SIGKILLs of a running workflow")
    time.sleep(0.2)
    _assert_complete(_final_nc_files(wd))
    assert not (wd / TARGET).exists()
    marked = _incomplete(wd)
    done = {p: p.stat().st_mtime_ns for p in shards
            if p.exists() and str(p.relative_to(wd)) not in marked}
    unfinished = {p for p in shards if p not in done}
    assert done and unfinished, (done, unfinished)
    lost = len(unfinished)

    # the uninterrupted reference, one core
    _run_smk(ref, "--cores", "1", TARGET)

    # rerun: Snakemake's lock survives a SIGKILL; --unlock is its documented remedy
    _run_smk(wd, "--unlock")
    plan = _run_smk(wd, "--cores", "2", "-n", TARGET).stdout
    planned = {ln.split("output:")[1].strip() for ln in plan.splitlines()
               if "output:" in ln and "shard~" in ln}
    assert planned == {str(p.relative_to(wd)) for p in unfinished}, (planned, unfinished)
    _run_smk(wd, "--cores", "2", TARGET)
    for p, mtime in done.items():
        assert p.stat().st_mtime_ns == mtime, f"{p} was recomputed"
    leftovers = [p for p in (wd / "results").rglob("*") if p.name.endswith(".tmp")]
    assert not leftovers, leftovers

    a = open_results(ref / TARGET, decorate=False)
    b = open_results(wd / TARGET, decorate=False)
    _same_bytes(a, b, "interrupted (2 cores) vs uninterrupted (1 core)")
    for k in S.MERGE_KEYS:
        assert a.attrs[k] == b.attrs[k]
    sw = S.resolve_sweep(S.check_config(copy.deepcopy(KILL_CONFIG), SCHEMA), "slow")
    whole = S.run_shard(sw, 0, 1)
    _same_bytes(a, whole, "Snakemake vs in-process")
    _count("shards lost to the kill, recomputed", lost)
    _count("cells lost (after the rerun)", 0)
    print(f"killed after {killed_at:.1f} s and {polls} polls; {len(done)} shards kept, "
          f"{lost} recomputed")


@pytest.mark.slow
def test_a_foreign_shard_is_recomputed_by_a_rerun(tmp_path):
    """A shard made by another sweep config put in place of one of ours (copied in, or left
    from before a config change Snakemake has no record of): the merge removes it and fails
    with one line naming it; the next run recomputes it and merges the same bytes as before.
    A config change Snakemake does know of reruns the shards (the sweep is a rule param)."""
    from dsac.io import open_results

    wd = _write_config(tmp_path / "wf", SMALL)
    target = "results/sweeps/small.nc"
    _ok(_smk(wd, "--cores", "2", target))
    good = (wd / target).read_bytes()
    other = copy.deepcopy(SMALL)
    other["sweeps"]["small"]["analysis"]["classify"]["n_keep"] = 21
    wo = _write_config(tmp_path / "other", other)
    _ok(_smk(wo, "--cores", "2", target))
    shard = wd / "results" / "sweeps" / "small" / "shard~1.nc"
    shard.write_bytes((wo / "results" / "sweeps" / "small" / "shard~1.nc").read_bytes())

    failed = _smk(wd, "--cores", "2", target)
    assert failed.returncode != 0
    log = (wd / "results" / "logs" / "merge_sweep" / "small.log").read_text()
    lines = [ln for ln in log.splitlines() if "shard~1.nc" in ln]
    assert len(lines) == 1 and "sweep_fingerprint" in lines[0] and "removed it" in lines[0], log
    assert "Traceback" not in log and not shard.exists()

    # temporaries of killed writers whose files no job writes again: swept when a run starts
    import socket

    host = socket.gethostname()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    res = wd / "results"
    stale = [res / "figures" / f".fig7_climb_rate.{ext}.{host}.{dead.pid}.tmp"
             for ext in ("png", "pdf")]
    stale += [res / "figures" / f".climb.gif.{host}.{dead.pid}.tmp",
              res / "sweeps" / f".gone.nc.{host}.{dead.pid}.tmp",
              res / "reproduction" / f".maps.nc.{host}.{dead.pid}.tmp"]
    kept = [res / "figures" / f".x.png.{host}.{os.getpid()}.tmp",
            res / "figures" / ".x.png.another-host.1.tmp"]
    for f in stale + kept:
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_bytes(b"half a file")

    _ok(_smk(wd, "--cores", "2", target))  # the rerun heals it
    assert (wd / target).read_bytes() == good
    assert not [f for f in stale if f.exists()] and all(f.exists() for f in kept)
    assert open_results(wd / target).attrs["sweep_name"] == "small"

    # a config change Snakemake knows of: the shards rerun ("params changed"), no refusal
    _write_config(wd, other)
    plan = _ok(_smk(wd, "--cores", "2", "-n", target)).stdout
    assert plan.count("rule sweep_shard:") == 2, plan[-2000:]


@pytest.mark.slow
def test_files_dated_in_the_future_do_not_fail_every_run(tmp_path):
    """A shard dated a day ahead (a node's clock ahead, a clock since set back, a touch) and the
    merged file touched back to 1990: Snakemake reruns the merge, touches its output (to the
    present) and would refuse it as older than the shard, on every run until the clock caught
    up. The workflow sets such times to the present when it starts: the run completes with the
    same bytes; so does a rerun under a clock set a year back (faketime, where installed)."""
    wd = _write_config(tmp_path / "wf", SMALL)
    target = wd / "results" / "sweeps" / "small.nc"
    _ok(_smk(wd, "--cores", "2", str(target.relative_to(wd))))
    good = target.read_bytes()
    shard = wd / "results" / "sweeps" / "small" / "shard~1.nc"
    os.utime(shard, (time.time() + 86400,) * 2)
    os.utime(target, (631152000,) * 2)
    proc = _ok(_smk(wd, "--cores", "2", "results/sweeps/small.nc"))
    assert "were dated in the future" in proc.stderr
    assert target.read_bytes() == good and shard.stat().st_mtime <= time.time() + 5
    plan = _ok(_smk(wd, "--cores", "2", "-n", "results/sweeps/small.nc")).stdout
    assert "Nothing to be done" in plan
    # under libfaketime a timed subprocess wait sleeps a negative delay (EINVAL): the SLURM
    # executor plugin makes one at import (scontrol show config) wherever scontrol exists, so
    # the set-back clock is tried where it does not (make test runs before make test-slurm)
    if (subprocess.run(["which", "faketime"], capture_output=True).returncode == 0
            and shutil.which("scontrol") is None):
        (wd / "results" / "sweeps" / "small" / "shard~0.nc").unlink()
        env = dict(_smk_env(), FAKETIME_DONT_FAKE_MONOTONIC="1")
        proc = subprocess.run(["faketime", "-f", "-365d", *_smk_cmd(wd, "--cores", "2",
                                                                     "results/sweeps/small.nc")],
                              cwd=wd, env=env, capture_output=True, text=True, timeout=300)
        _ok(proc)
        assert target.read_bytes() == good
