"""The workflow on a real SLURM: the single-node cluster of ci/slurm (munged, slurmctld and
slurmd on this host; ``make test-slurm`` installs, starts and stops it). Marked ``slurm``: an
ordinary run deselects these tests (tests/conftest.py); ``pytest -m slurm`` runs them and fails
when no SLURM answers.

* the ``.test`` workflow through ``--profile profiles/slurm`` (the SLURM executor plugin) writes
  every file byte for byte as the local run does;
* a job over its memory request and one over its time request are reported failed by Snakemake
  as soon as SLURM kills them (not waited on);
* the cluster-generic profile (sbatch, status.sh, cancel.sh) runs jobs on the same SLURM and
  reports a killed job failed.

The four Snakemake runs start together (one module fixture): SLURM queues its jobs on the
node's CPUs while the local run uses the idle time, which keeps ``make test-slurm`` within CI's
time budget.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
import time
from datetime import datetime
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.slurm

ROOT = Path(__file__).resolve().parents[2]
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
SNAKEFILE = ROOT / "workflow" / "Snakefile"
PROFILES = ROOT / "profiles"
#: the SLURM plugin's settings for a cluster without an accounting database (no sacct: job
#: states from squeue, which keeps finished jobs for MinJobAge = 1 h, ci/slurm/start.sh) and
#: with a single node (status checks every 5 s instead of the plugin's 40 s)
SLURM_ARGS = ("--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks",
              "5", "--slurm-no-account")
#: the memory request of the job that allocates 2 GB; it is the whole job's (the Snakemake
#: inside the job counts too)
HOG_MB, HOG_ALLOC_MB = 500, 2000
#: seconds from SLURM ending a job to Snakemake reporting it: the plugin checks 5 s after a job
#: ended, then 10 s later each time nothing did (capped at 180 s); the kills here come within
#: ~3 min of the last change, when the interval is < 65 s
REPORT_BOUND = 90
#: seconds from the overtime job's start (limit 1 min) to SLURM's kill: limits are checked
#: every 30 s
TIMEOUT_BOUND = 60 + 30 + 10
RUN_TIMEOUT = 900

#: a workflow whose jobs exceed their requests; each would run for 10 minutes if not killed
FAILING = textwrap.dedent(f"""
    rule all:
        input: "ok.txt", "hog.txt", "overtime.txt"

    rule ok:
        output: "ok.txt"
        resources: mem_mb=500, runtime=5
        shell: "echo done > {{output}}"

    rule hog:
        output: "hog.txt"
        resources: mem_mb={HOG_MB}, runtime=15
        shell:
            "python -c 'import time; b = bytearray({HOG_ALLOC_MB} * 2**20); "
            "b[::4096] = bytes(len(b[::4096])); time.sleep(600)' && touch {{output}}"

    rule overtime:
        output: "overtime.txt"
        resources: mem_mb=500, runtime=1
        shell: "sleep 600 && touch {{output}}"
""")


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def _workdir(path: Path, config: dict | None = None) -> Path:
    (path / "config").mkdir(parents=True)
    cfg = config if config is not None else yaml.safe_load(TEST_CONFIG.read_text())
    (path / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path


class Run:
    """One Snakemake in the background: started now, waited for by ``result()``."""

    def __init__(self, workdir: Path, *args: str, snakefile: Path = SNAKEFILE):
        self.workdir = workdir
        self.log = workdir / "snakemake.out"
        self.t0 = time.monotonic()
        cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(snakefile),
               "--directory", str(workdir), *args]
        with self.log.open("w") as out:
            self.proc = subprocess.Popen(cmd, cwd=workdir, env=_env(), stdout=out,
                                         stderr=subprocess.STDOUT)
        self.seconds: float | None = None

    def result(self) -> tuple[int, str]:
        try:
            rc = self.proc.wait(timeout=max(1.0, RUN_TIMEOUT - (time.monotonic() - self.t0)))
        except subprocess.TimeoutExpired:
            self.proc.terminate()  # Snakemake cancels its SLURM jobs on SIGTERM
            self.proc.wait(timeout=60)
            raise
        if self.seconds is None:
            self.seconds = time.monotonic() - self.t0
        return rc, self.log.read_text()


def _squeue(*args: str) -> list[list[str]]:
    out = subprocess.run(["squeue", "-h", "--states=all", *args], capture_output=True,
                         text=True, check=True, timeout=30).stdout
    return [ln.split("|") for ln in out.splitlines() if ln.strip()]


@pytest.fixture(scope="module")
def cluster():
    """The node, idle; fails (does not skip) when no SLURM answers: -m slurm asked for it."""
    try:
        proc = subprocess.run(["sinfo", "-h", "-N", "-o", "%N|%t|%c|%m"], capture_output=True,
                              text=True, timeout=30, env=_env())
    except FileNotFoundError:
        pytest.fail("no sinfo: run `make test-slurm` (installs and starts SLURM)")
    assert proc.returncode == 0, ("no SLURM answers; start one with ci/slurm/start.sh or run "
                                  "`make test-slurm`: " + proc.stderr)
    node, state, cpus, mem = proc.stdout.split()[0].split("|")
    assert state == "idle", proc.stdout
    return {"node": node, "cpus": int(cpus), "mem_mb": int(mem)}


@pytest.fixture(scope="module")
def runs(cluster, tmp_path_factory):
    """The four runs, started together, finished."""
    base = tmp_path_factory.mktemp("slurm")
    failing = base / "failing"
    failing.mkdir()
    (failing / "Snakefile").write_text(FAILING)
    generic = base / "generic"
    generic.mkdir()
    (generic / "Snakefile").write_text(FAILING.replace(
        '"ok.txt", "hog.txt", "overtime.txt"', '"ok.txt", "hog.txt"'))
    started = {
        # what `snakemake --profile profiles/slurm` does on a login node
        "slurm": Run(_workdir(base / "slurm"), "--profile", str(PROFILES / "slurm"),
                     *SLURM_ARGS),
        "failing": Run(failing, "--profile", str(PROFILES / "slurm"), *SLURM_ARGS,
                       "--retries", "0", "--keep-going", snakefile=failing / "Snakefile"),
        "generic": Run(generic, "--profile", str(PROFILES / "cluster-generic"),
                       "--seconds-between-status-checks", "3", "--keep-going",
                       snakefile=generic / "Snakefile"),
        "local": Run(_workdir(base / "local"), "--profile", str(PROFILES / "local"),
                     "--cores", "2"),
    }
    try:
        while any(run.proc.poll() is None for run in started.values()):
            for run in started.values():  # each run's own time, not when it was waited for
                if run.seconds is None and run.proc.poll() is not None:
                    run.seconds = time.monotonic() - run.t0
            if time.monotonic() - min(r.t0 for r in started.values()) > RUN_TIMEOUT:
                break
            time.sleep(0.5)
        done = {name: (*run.result(), run) for name, run in started.items()}
    finally:
        for run in started.values():
            if run.proc.poll() is None:
                run.proc.terminate()
                run.proc.wait(timeout=60)
    print("\nseconds: " + ", ".join(f"{k} {r.seconds:.0f}" for k, (_, _, r) in done.items())
          + f"; load average {os.getloadavg()[0]:.1f}")
    return done


def _results(workdir: Path) -> dict[str, bytes]:
    """Every file the workflow wrote but its logs and benchmarks (times, host names)."""
    res = workdir / "results"
    return {str(p.relative_to(res)): p.read_bytes() for p in sorted(res.rglob("*"))
            if p.is_file() and p.relative_to(res).parts[0] not in ("logs", "benchmarks")}


def _ok(name: str, runs) -> str:
    rc, log, _run = runs[name]
    assert rc == 0, log[-6000:]
    return log


def _steps(log: str) -> int:
    m = re.search(r"^(\d+) of \1 steps \(100%\) done$", log, flags=re.M)
    assert m, log[-3000:]
    return int(m.group(1))


def test_the_test_workflow_on_slurm_equals_the_local_run_byte_for_byte(runs):
    slurm_log, local_log = _ok("slurm", runs), _ok("local", runs)
    a, b = _results(runs["local"][2].workdir), _results(runs["slurm"][2].workdir)
    assert sorted(a) == sorted(b)
    assert len(a) >= 50 and sum(k.endswith(".nc") for k in a) >= 18, sorted(a)  # 53, 18
    assert [k for k in a if a[k] != b[k]] == []
    assert _steps(slurm_log) == _steps(local_log) >= 34


def test_the_slurm_run_submits_the_heavy_jobs_and_runs_the_light_ones_locally(runs, cluster):
    log = _ok("slurm", runs)
    submitted = re.findall(r"^Job \d+ has been submitted with SLURM jobid (\d+) \(log: "
                           r".*/slurm_logs/rule_(\w+)/", log, flags=re.M)
    rules = sorted(rule for _id, rule in submitted)
    # every job that is not a local rule ("rule", not "localrule", in the log), once (nothing
    # resubmitted): the shards, the basin, the maps and the claim sets (14 on the .test config)
    heavy = sorted(re.findall(r"^rule (\w+):", log, flags=re.M))
    assert rules == heavy and "sweep_shard" in rules and len(rules) >= 14, (rules, heavy)
    jobs = _jobs()
    assert {jobs[jid][1] for jid, _rule in submitted} == {"COMPLETED"}
    assert {node for _jid, _s, node in _squeue("-o", "%i|%T|%N")} == {cluster["node"]}
    local = re.findall(r"^localrule (\w+):", log, flags=re.M)
    assert "merge_sweep" in local and "animate_climb" in local, local
    assert len(local) + len(rules) == _steps(log), (local, rules)


def _errors(log: str) -> dict[str, datetime]:
    """rule -> the time Snakemake printed 'Error in rule <rule>' (its timestamp line above)."""
    stamps = [(m.start(), datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y"))
              for m in re.finditer(r"^\[(\w{3} \w{3} +\d+ [\d:]{8} \d{4})\]$", log, flags=re.M)]
    return {m.group(1): max(t for pos, t in stamps if pos < m.start())
            for m in re.finditer(r"^Error in rule (\w+):", log, flags=re.M)}


def _jobs() -> dict[str, tuple[str, str, datetime | None, datetime | None]]:
    """SLURM job id -> (name, state, start, end) of every job squeue still knows."""

    def when(text: str) -> datetime | None:
        return None if text in ("N/A", "Unknown") else datetime.fromisoformat(text)

    return {jid: (name, state, when(start), when(end))
            for jid, name, state, start, end in _squeue("-o", "%i|%j|%T|%S|%e")}


def _killed_and_reported(jid: str, rule: str, errors: dict, jobs: dict) -> tuple[float, float]:
    """(seconds the job ran before SLURM ended it, seconds until Snakemake reported it)."""
    _name, _state, start, end = jobs[jid]
    return (end - start).total_seconds(), (errors[rule] - end).total_seconds()


def test_jobs_over_their_memory_or_time_request_are_reported_failed(runs):
    rc, log, run = runs["failing"]
    assert rc != 0, log[-3000:]
    assert "Exiting because a job execution failed" in log, log[-3000:]
    assert (run.workdir / "ok.txt").read_text() == "done\n"
    assert not (run.workdir / "hog.txt").exists() and not (run.workdir / "overtime.txt").exists()
    errors = _errors(log)
    assert sorted(errors) == ["hog", "overtime"], log[-3000:]
    ids = dict(re.findall(r"^Job \d+ has been submitted with SLURM jobid (\d+) \(log: "
                          r".*/slurm_logs/rule_(\w+)/", log, flags=re.M))
    jobs = _jobs()
    by_rule = {rule: jobs[jid][1] for jid, rule in ids.items()}
    # with no cgroups SLURM's memory watchdog (jobacct_gather, OverMemoryKill) cancels the job,
    # which squeue shows as FAILED; cgroups would show OUT_OF_MEMORY
    assert by_rule == {"ok": "COMPLETED", "hog": "FAILED", "overtime": "TIMEOUT"}, by_rule
    # the jobs are queued behind the other runs' jobs: times count from their own start
    timing = {rule: _killed_and_reported(jid, rule, errors, jobs) for jid, rule in ids.items()
              if rule != "ok"}
    assert timing["hog"][0] < 30, timing  # killed within seconds of its allocation
    assert 60 <= timing["overtime"][0] < TIMEOUT_BOUND, timing  # its limit is 1 min
    assert all(0 <= rep < REPORT_BOUND for _ran, rep in timing.values()), timing  # not waited on
    print(f"\nkilled after / reported after (s): {timing}")
    hog_log = next((run.workdir / ".snakemake" / "slurm_logs" / "rule_hog").rglob("*.log"))
    assert "exceeded memory limit" in hog_log.read_text()
    status = PROFILES / "cluster-generic" / "status.sh"
    for jid, rule in ids.items():  # the cluster-generic status script reads the same states
        got = subprocess.run([str(status), jid], capture_output=True, text=True, timeout=30)
        assert got.returncode == 0
        assert got.stdout == ("success\n" if rule == "ok" else "failed\n"), (rule, got)


def test_the_cluster_generic_profile_runs_on_slurm_and_reports_a_killed_job(runs):
    rc, log, run = runs["generic"]
    assert rc != 0, log[-3000:]
    ids = re.findall(r"^Submitted job \d+ with external jobid '(\d+)'", log, flags=re.M)
    assert len(ids) == 2, log[-3000:]
    assert (run.workdir / "ok.txt").read_text() == "done\n"
    assert not (run.workdir / "hog.txt").exists()
    errors = _errors(log)
    assert list(errors) == ["hog"], log[-3000:]
    jobs = _jobs()
    got = sorted((jobs[j][0].split(".")[1], jobs[j][1]) for j in ids)  # snakejob.<rule>.<n>.sh
    assert got == [("hog", "FAILED"), ("ok", "COMPLETED")], got
    hog = next(j for j in ids if ".hog." in jobs[j][0])
    ran, reported = _killed_and_reported(hog, "hog", errors, jobs)
    assert ran < 30 and 0 <= reported < 10, (ran, reported)  # status.sh every 3 s
    # sbatch's --output, from the profile's submit line
    outs = sorted(p.name for p in (run.workdir / "results" / "logs" / "slurm").glob("*.out"))
    assert len(outs) == 2 and all(re.fullmatch(r"snakejob\.\w+\.\d+\.sh-\d+\.out", o)
                                  for o in outs), outs
    hog_out = next(p for p in (run.workdir / "results" / "logs" / "slurm").glob("*hog*"))
    assert "exceeded memory limit" in hog_out.read_text()


def test_the_cancel_script_cancels_a_job(cluster, tmp_path):
    out = subprocess.run(["sbatch", "--parsable", "--time=5", "--mem=50", "-o", "/dev/null",
                          "--wrap", "sleep 300"], capture_output=True, text=True, check=True,
                         timeout=30, cwd=tmp_path).stdout.strip()
    jid = out.split(";")[0]
    cancel = PROFILES / "cluster-generic" / "cancel.sh"
    subprocess.run([str(cancel), out], check=True, timeout=30)
    status = PROFILES / "cluster-generic" / "status.sh"
    for _ in range(50):
        state = dict(_squeue("-j", jid, "-o", "%i|%T"))[jid]
        if state == "CANCELLED":
            break
        time.sleep(0.2)
    assert state == "CANCELLED"
    got = subprocess.run([str(status), out], capture_output=True, text=True, timeout=30)
    assert got.stdout == "failed\n" and "CANCELLED" in got.stderr
