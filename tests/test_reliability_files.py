"""Files and processes under faults: no orphan, no unrecoverable file, errors on load as one
line, the same bytes.

1. Orphans: a shard job ends with the Snakemake that started it (SIGKILL of snakemake).
3. Unrecoverable files: strings NetCDF cannot store are config errors on load and refused by
   the writer; a foreign shard (made from another sweep config) is removed by the merge and a
   rerun recomputes it.
4. Errors on load, one line: grid sizes from counts (no allocation), figure options and the
   data a figure needs, duplicate YAML keys, figure ids that collide with the reproduction's
   outputs, a bad name reported under its own name; the CLI's OS errors (``/dev/full``, an
   unwritable ``--out``), the animation's memory budget and its real frame count; a full disk
   during a NetCDF write.
6. Bytes: merged files do not depend on the shard count; the reproduction outputs hold no
   wall-clock time; stale figure temporaries are swept like the NetCDF ones.

Reproduced faults: SIGTERM/SIGINT/SIGHUP to a command, to a job and to snakemake; files dated in
the future and a clock set back (faketime where installed); 255-byte names and paths near
PATH_MAX; names and folders that are not UTF-8; a config that is a symlink, dangling, a
directory, not UTF-8, in a read-only folder; a read-only working directory; the reproduction
section's counts.

Tests that run Snakemake are marked ``slow``; the tmpfs and read-only bind mounts need root
(skipped otherwise).
"""

from __future__ import annotations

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
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


def _one_line(msg: str) -> str:
    assert msg and "\n" not in msg.strip(), repr(msg)
    assert "Traceback" not in msg
    return msg.strip()


# ============================================================================================
# running Snakemake
# ============================================================================================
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


def _smk(wd: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(_smk_cmd(wd, *args), cwd=wd, env=_smk_env(), capture_output=True,
                          text=True, timeout=timeout)


def _ok(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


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


# ============================================================================================
# 3. unrecoverable files
# ============================================================================================
def _base_config() -> dict:
    return yaml.safe_load(TEST_CONFIG.read_text())


@pytest.fixture(scope="module")
def figures():
    from dsac.plots.paper import FIGURES

    return FIGURES


def _config_error(cfg: dict, figures) -> str:
    from dsac import study as S

    with pytest.raises(S.ConfigError) as e:
        S.check_config(cfg, SCHEMA, figures)
    return _one_line(str(e.value))


@pytest.mark.parametrize(("where", "text", "allowed"), [
    (("sweeps", "ls_bif", "description"), "Fig. 8\0 sweep", "without NUL"),
    (("sweeps", "ls_bif", "description"), "lone \ud800 surrogate", "valid Unicode"),
    (("figures", "fig5_omega_15_30", "options", "label"), "x\0", "without NUL"),
])
def test_text_netcdf_cannot_store_is_a_config_error(figures, where, text, allowed):
    """A NUL (or a lone surrogate) in a sweep's description, or in any string of the config:
    a one-line config error naming the key on load (a shard written with the NUL stripped would
    never match its checksum, and delete-and-rerun would repeat that forever)."""
    cfg = _base_config()
    node = cfg
    for k in where[:-1]:
        node = node[k]
    node[where[-1]] = text
    msg = _config_error(cfg, figures)
    assert msg.startswith(f"config error: {'.'.join(where)} = ") and allowed in msg, msg


def test_write_dataset_refuses_text_netcdf_cannot_store(tmp_path):
    import numpy as np
    import xarray as xr

    from dsac import io as dio

    ds = xr.Dataset({"v": ("x", np.arange(3.0), {"units": "1", "long_name": "a\0b"})},
                    attrs={"summary": "fine"})
    target = tmp_path / "x.nc"
    with pytest.raises(ValueError, match=r"x\.nc: attribute v:long_name = 'a\\x00b'"):
        dio.write_dataset(ds, target)
    assert not list(tmp_path.iterdir())
    ds["v"].attrs["long_name"] = "ab"
    ds.attrs["summary"] = "\ud800"
    with pytest.raises(ValueError, match=r"attribute summary"):
        dio.write_dataset(ds, target)
    assert not list(tmp_path.iterdir())


#: two shards of a few cells each (seconds)
SMALL = {
    "sweeps": {"small": {"grid": {"A": {"values": [0.7, 0.9]}, "omega": {"values": [20.0, 40.0]}},
                         "analysis": {"classify": {"n_transient": 40, "n_keep": 20}},
                         "shards": 2}},
    "figures": {},
    "animation": {"enabled": False},
}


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


# ============================================================================================
# 4. errors on load, one line
# ============================================================================================
def _patched(patch) -> dict:
    cfg = _base_config()
    patch(cfg)
    return cfg


def test_huge_grid_count_is_one_line_not_a_traceback(figures):
    """Reproduces: ``grid.A.num: 1e20`` (a ValueError traceback from numpy.linspace unless
    checked): one line on load naming the field and its bound."""
    cfg = _patched(lambda c: c["sweeps"]["stability_map"]["grid"]["A"].update(num=10**20))
    msg = _config_error(cfg, figures)
    assert msg == ("config error: sweeps.stability_map.grid.A.num = 100000000000000000000; "
                   "allowed: <= 1000000"), msg
    from dsac import study as S

    with pytest.raises(S.ConfigError, match=r"num = 100000000000000000000; allowed: 1 to 1000000"):
        S.axis_values({"start": 0.1, "stop": 1.0, "num": 10**20})  # without the schema too


@pytest.mark.parametrize("grid", [
    {"A": {"start": 0.6, "stop": 1.2, "num": 10**9}},                       # 7.45 GiB of A
    {"A": {"start": 0.6, "stop": 1.2, "num": 10**6},
     "omega": {"start": 15.0, "stop": 60.0, "num": 10**6}},                  # 10^12 cells
])
def test_sweep_size_is_refused_before_any_allocation(figures, grid):
    """``num: 1e9`` allocated 7.45 GiB before any size check (MemoryError under a 6 GiB cap):
    the sizes are computed from the counts, refused with one line while Python's allocations
    stay below 50 MB."""
    import tracemalloc

    cfg = _patched(lambda c: c["sweeps"]["stability_map"].update(grid=grid))
    tracemalloc.start()
    try:
        msg = _config_error(cfg, figures)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20, peak
    assert msg.startswith("config error: sweeps.stability_map."), msg
    assert ("allowed: <= 1000000" in msg) or ("at most 512 MiB per shard" in msg), msg


@pytest.mark.parametrize(("section", "expected"), [
    ({"basin": {"n_theta": 10**20}}, "reproduction.basin.n_theta = 100000000000000000000; "
     "allowed: <= 10000"),
    ({"basin": {"n_max": 10**12}}, "reproduction.basin.n_max = 1000000000000; allowed: <= 100000"),
    ({"maps": {"A": {"num": 10**9}}}, "reproduction.maps.A.num = 1000000000; allowed: <= 1000"),
    ({"shards": 10**6}, "reproduction.shards = 1000000; allowed: <= 1000"),  # a DAG of 10^6 jobs
])
def test_reproduction_counts_are_bounded_on_load(figures, section, expected):
    """The reproduction section's counts passed the load: a linspace ValueError in the basin
    job, a map for days, a million claim jobs for Snakemake to plan."""
    cfg = _patched(lambda c: c.update(reproduction=section))
    assert _config_error(cfg, figures) == f"config error: {expected}"


def test_shard_bytes_from_counts_do_not_overflow():
    """Sizes are Python integers from the counts: 10^18 cells do not wrap around int64."""
    from dsac import study as S

    sw = _resolved({"grid": {"A": {"values": [0.6, 0.8]}}, "analysis": {"orbit": True}}, "n")
    sw["grid"] = {d: {"start": 0.5, "stop": 1.0, "num": 10**6} for d in ("A", "l_s", "m_s")}
    shard, total = S.shard_nbytes(sw)
    assert total > 10**18 * 2000 * 8 and shard == total


def _fig(c, fid):
    return c["figures"][fid]


#: (id, patch, the exact one-line error): unchecked, each would pass the load and fail in the plot
#: job after every sweep had run (TypeError, AttributeError 'regime', KeyError 'map'), or silently
FIGURE_CONFIGS = [
    ("unknown-option", lambda c: _fig(c, "fig5_omega_15_30")["options"].update(valuez=[15.0]),
     "config error: figures.fig5_omega_15_30.options.valuez: unknown option; allowed: values, "
     "closeup, f_max"),
    ("option-of-a-figure-without-options", lambda c: _fig(c, "fig3_stability_map").update(
        options={"values": [1]}), "config error: figures.fig3_stability_map.options.values: "
     "unknown option; allowed: none (fig3_stability_map takes no options)"),
    ("map-without-classify", lambda c: _fig(c, "fig3_stability_map")["sweeps"].update(
        map="ls_bif"), "config error: figures.fig3_stability_map.sweeps.map = 'ls_bif': the sweep "
     "runs no classify analysis; allowed: a sweep with classify (fig3_stability_map reads their "
     "variables)"),
    ("bifurcation-without-orbit", lambda c: _fig(c, "fig4_bifurcation_omega")["sweeps"].update(
        bif="pd_boundary"), "config error: figures.fig4_bifurcation_omega.sweeps.bif = "
     "'pd_boundary': the sweep runs no orbit analysis; allowed: a sweep with orbit "
     "(fig4_bifurcation_omega reads their variables)"),
    ("bifurcation-over-the-wrong-axis", lambda c: _fig(c, "fig4_bifurcation_omega")["sweeps"]
     .update(bif="ls_bif"), "config error: figures.fig4_bifurcation_omega.sweeps.bif = 'ls_bif': "
     "the sweep's grid is over l_s; allowed: a grid over omega"),
    ("climb-on-a-2d-map", lambda c: _fig(c, "fig7_climb_rate")["sweeps"].update(
        bif="stability_map"), "config error: figures.fig7_climb_rate.sweeps.bif = "
     "'stability_map': the sweep runs no climb analysis; allowed: a sweep with climb "
     "(fig7_climb_rate reads their variables)"),
    ("map-over-one-axis", lambda c: c["sweeps"]["stability_map"]["grid"].pop("omega"),
     "config error: figures.fig3_stability_map.sweeps.map = 'stability_map': the sweep's grid is "
     "over A; allowed: a grid over 2 parameters of A, omega"),
    ("time-series-over-l_s", lambda c: _fig(c, "fig12_time_series")["sweeps"].update(
        cases="ls_cases"), "config error: figures.fig12_time_series.sweeps.cases = 'ls_cases': "
     "the sweep's grid is over l_s; allowed: a grid over omega or gamma"),
    ("unknown-role", lambda c: _fig(c, "fig3_stability_map").update(
        sweeps={"mapp": "stability_map"}), "config error: figures.fig3_stability_map.sweeps.mapp: "
     "unknown role; allowed: map, boundary (the datasets fig3_stability_map reads)"),
    ("missing-role", lambda c: _fig(c, "fig3_stability_map").update(
        sweeps={"boundary": "pd_boundary"}), "config error: figures.fig3_stability_map.sweeps.map "
     "is missing; it is required (fig3_stability_map reads a sweep as 'map')"),
    ("id-collides-with-reproduction", lambda c: c["figures"].update(
        reproduction_basin={"plot": "fig7_climb_rate", "sweeps": {"bif": "omega_bif"}}),
     "config error: figures.reproduction_basin: the name is taken by an output of the "
     "reproduction study (results/figures/reproduction_basin.png); allowed: a name other than "
     "reproduction_readings, reproduction_basin, reproduction_friction_map, "
     "reproduction_contact_map"),
    ("bad-sweep-name-sorted-last", lambda c: c["sweeps"].update({"zz-top": c["sweeps"]["ls_bif"]}),
     "config error: sweeps.zz-top: the name is not allowed; allowed: names matching "
     "^[a-z][a-z0-9_]*$"),
    ("bad-figure-name-sorted-last", lambda c: c["figures"].update(
        {"zz-top": c["figures"]["fig7_climb_rate"]}), "config error: figures.zz-top: the name is "
     "not allowed; allowed: names matching ^[a-z][a-z0-9_]*$"),
    ("bad-name-among-several", lambda c: c["sweeps"].update(
        {k: c["sweeps"]["ls_bif"] for k in ("b_ok", "Cbad", "d_ok")}),
     "config error: sweeps.Cbad: the name is not allowed; allowed: names matching "
     "^[a-z][a-z0-9_]*$"),
]


@pytest.mark.parametrize(("patch", "expected"), [f[1:] for f in FIGURE_CONFIGS],
                         ids=[f[0] for f in FIGURE_CONFIGS])
def test_figure_configs_are_checked_on_load(figures, patch, expected):
    from dsac import study as S

    S.check_config(_base_config(), SCHEMA, figures)  # the base is valid
    assert _config_error(_patched(patch), figures) == expected


def test_every_figure_declares_what_it_reads(figures):
    """Each registered figure says per role what it reads; the real config satisfies it."""
    from dsac import study as S

    for name, fn in figures.items():
        assert fn.needs, name
        for need in fn.needs.values():
            assert set(need.analyses) <= set(S.ANALYSES), name
    S.check_config(S.load_yaml(ROOT / "config" / "config.yaml"), SCHEMA, figures)


@pytest.mark.parametrize(("text", "line", "key", "first"), [
    ("sweeps:\n  a:\n    shards: 1\n    shards: 2\n", 4, "'shards'", 3),
    ("figures: {}\nanimation: {}\nfigures: {f: 1}\n", 3, "'figures'", 1),
    ('{"sweeps": {}, "sweeps": {"a": 1}}', 1, "'sweeps'", 1),
])
def test_duplicate_yaml_keys_are_an_error_naming_key_and_lines(tmp_path, text, line, key, first):
    """PyYAML, and Snakemake's loader, keep the last of a key given twice, silently."""
    from dsac import study as S

    path = tmp_path / "config.yaml"
    path.write_text(text)
    with pytest.raises(S.ConfigError) as e:
        S.load_yaml(path)
    assert _one_line(str(e.value)) == (f"config error: {path} line {line}: duplicate key {key} "
                                       f"(also on line {first}); allowed: each key once in a "
                                       "mapping")
    merge = tmp_path / "merge.yaml"  # a YAML merge key overriding is no duplicate
    merge.write_text("base: &b {x: 1}\nm:\n  <<: *b\n  x: 2\n")
    assert S.load_yaml(merge)["m"] == {"x": 2}


@pytest.mark.slow
def test_load_errors_stop_the_real_workflow_before_any_job(tmp_path):
    """Through `snakemake` (side by side): a duplicate key in config/config.yaml, a NUL in a
    description, num 1e20, an unknown figure option, a figure bound to a sweep without its
    data, a figure id that collides: exit code not 0, one line on stderr (besides
    Snakemake's notes on profiles and config files), no results/."""
    base = TEST_CONFIG.read_text()
    cases = {
        "duplicate-key": (base.replace("  ls_bif:\n", "  ls_bif:\n    shards: 1\n    shards: 1\n"),
                          "duplicate key 'shards'"),
    }
    for name, patch, expected in [
            ("nul", lambda c: c["sweeps"]["ls_bif"].update(description="a\0b"), "without NUL"),
            ("num-1e20", lambda c: c["sweeps"]["stability_map"]["grid"]["A"].update(num=10**20),
             "grid.A.num = 100000000000000000000; allowed: <= 1000000"),
            *[(f[0], f[1], f[2]) for f in FIGURE_CONFIGS if f[0] in (
                "unknown-option", "bifurcation-without-orbit", "id-collides-with-reproduction",
                "bad-sweep-name-sorted-last")]]:
        cases[name] = (yaml.safe_dump(_patched(patch), sort_keys=False), expected)
    procs = {}
    for name, (text, expected) in cases.items():
        wd = tmp_path / name
        (wd / "config").mkdir(parents=True)
        (wd / "config" / "config.yaml").write_text(text)
        procs[name] = (wd, expected, subprocess.Popen(
            _smk_cmd(wd, "--cores", "1"), cwd=wd, env=_smk_env(), stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True))
    for name, (wd, expected, proc) in procs.items():
        _out, err = proc.communicate(timeout=180)
        assert proc.returncode != 0, (name, err)
        lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("Using ")]
        assert len(lines) == 1 and lines[0].startswith("config error: "), (name, err)
        assert expected in lines[0], (name, lines[0])
        assert not (wd / "results").exists(), name


def _dsac(*args: str, stdout=None, env_extra: dict | None = None) -> subprocess.CompletedProcess:
    env = _smk_env()
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "dsac", *args], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, env=env, timeout=300)


@pytest.mark.parametrize("unbuffered", ["1", ""])
@pytest.mark.parametrize("args", [
    ("fixed-point", "--json"),
    ("fixed-point",),
    ("orbit", "--json", "--maps", "20000", "--transient", "10"),   # more than a pipe buffer
    ("leap", "--theta", "-0.387", "--theta-dot", "0.371"),
    ("--version",),                                                 # argparse swallowed it
])
def test_output_to_a_full_device_is_one_line_exit_2(args, unbuffered):
    """Reproduces: ``dsac fixed-point --json > /dev/full`` (an OSError traceback unless caught)
    and --version (whose argparse action ignores the error, so it would exit 0 having written
    nothing): one line, exit 2."""
    with open("/dev/full", "w") as full:
        proc = _dsac(*args, stdout=full, env_extra={"PYTHONUNBUFFERED": unbuffered})
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == "dsac: error: cannot write output: No space left on device\n"


def test_closed_stdout_is_one_line_exit_2():
    """``dsac leap ... >&-``: print() would drop every line silently and exit 0 or 1."""
    proc = subprocess.run([sys.executable, "-m", "dsac", "fixed-point"], stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True, env=_smk_env(), timeout=120,
                          preexec_fn=lambda: os.close(1))
    assert proc.returncode == 2
    assert proc.stderr == "dsac: error: cannot write output: standard output is closed\n"


def _cli(argv: list[str]) -> tuple[int, str, str]:
    import io

    from dsac.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


ANIM = ["animate", "--transient", "0"]


@pytest.mark.parametrize(("flags", "expected"), [
    (["--leaps", "2", "--frames-per-leap", "60", "--dpi", "1000"],
     "dsac animate: 121 frames of 3400 x 4200 pixels (--dpi 1000) would hold 3.43 GiB until the "
     "GIF is written; allowed: at most 2 GiB (fewer --leaps or --frames-per-leap, or a lower "
     "--dpi)"),
    (["--leaps", "1000", "--frames-per-leap", "5"],
     "dsac animate: --leaps 1000 x --frames-per-leap 5 + 1 = 5001 frames; allowed: at most 5000"),
    (["--leaps", "1000", "--frames-per-leap", "1000"],
     "dsac animate: --leaps 1000 x --frames-per-leap 1000 + 1 = 1000001 frames; allowed: at most "
     "5000"),
])
def test_animation_budget_is_checked_before_any_work(tmp_path, flags, expected):
    """Reproduces: ``--dpi 1000`` with 120 frames (unchecked, a MemoryError after 98 s: the
    5,000 frames allowed at dpi 1000 need ~286 GB); 1000 leaps x 5 frames (5,001 frames, past
    the limit): the real count and the memory are checked first, one line, exit 2, in well
    under a second."""
    t0 = time.perf_counter()
    code, out, err = _cli(ANIM + flags + ["--out", str(tmp_path / "x.gif")])
    assert time.perf_counter() - t0 < 2.0
    assert code == 2 and out == "" and _one_line(err) == expected
    assert not list(tmp_path.iterdir())


def test_frame_count_is_the_real_count():
    from dsac import Model, Params
    from dsac.plots import animate as A

    tr = A.frames(Model(Params(A=0.8)), n_leaps=2, n_transient=20, frames_per_leap=5)
    assert len(tr.t) <= A.frame_count(2, 5) == 11
    assert A.animation_problem(1, A.MAX_FRAMES - 1, 20) is None  # exactly MAX_FRAMES frames
    assert "5001 frames" in A.animation_problem(1, A.MAX_FRAMES, 20)
    with pytest.raises(ValueError, match="5001 frames"):  # the library checks too
        A.animate_model(Model(Params(A=0.8)), "never.gif", n_leaps=1000, frames_per_leap=5)


def test_animation_budget_is_a_config_error_on_load(figures):
    cfg = _patched(lambda c: c["animation"].update(dpi=1000, frames_per_leap=60))
    assert _config_error(cfg, figures) == (
        "config error: animation: 121 frames of 3400 x 4200 pixels (animation.dpi 1000) would "
        "hold 3.43 GiB until the GIF is written; allowed: at most 2 GiB (fewer animation.n_leaps "
        "or animation.frames_per_leap, or a lower animation.dpi)")


@pytest.mark.parametrize(("out", "expected"), [
    ("/nonexistent-dsac/x.gif", "no directory '/nonexistent-dsac'"),
    ("/proc/x.gif", "/proc/x.gif"),                          # a folder nothing can be written in
    ("{tmp}/sub", "must end in .gif"),
])
def test_animate_out_errors_are_one_line(tmp_path, out, expected):
    code, _out, err = _cli(ANIM + ["--leaps", "1", "--frames-per-leap", "2", "--dpi", "20",
                                   "--out", out.format(tmp=tmp_path)])
    assert code == 2 and expected in _one_line(err), err


@pytest.fixture
def tiny_disk(tmp_path):
    """A 2 MB tmpfs (needs root); skipped where it cannot be mounted."""
    d = tmp_path / "tiny"
    d.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(d)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs: {r.stderr.strip()}")
    try:
        yield d
    finally:
        subprocess.run(["umount", "-l", str(d)], check=False)


def _big_dataset():
    import numpy as np
    import xarray as xr

    return xr.Dataset({"v": ("x", np.random.default_rng(0).random(600_000), {"units": "1"})})


def test_full_disk_during_a_netcdf_write_is_one_line_naming_the_file(tiny_disk):
    """A full disk (netCDF4's opaque ``RuntimeError: NetCDF: HDF error``) is an OSError naming
    the file and "no space left", nothing left behind; in a workflow job, one log line."""
    from dsac import io as dio
    from dsac import study as S
    from dsac.study import jobs  # noqa: F401 - S.jobs

    target = tiny_disk / "sweeps" / "x.nc"
    with pytest.raises(OSError) as e:
        dio.write_dataset(_big_dataset(), target)
    assert e.value.errno == 28 and e.value.filename == str(target)
    assert S.jobs._os_error_text(e.value) == f"{target}: cannot write, no space left on device"
    assert not list(target.parent.iterdir())  # no temporary, no half file
    log = tiny_disk.parent / "job.log"
    with pytest.raises(SystemExit) as ex, S.jobs.job(log, "sweep_shard"):
        dio.write_dataset(_big_dataset(), target)
    assert ex.value.code == 1
    assert log.read_text() == (f"sweep_shard: error: {target}: cannot write, no space left on "
                               "device\n")


def test_full_disk_for_figures_names_the_file(tiny_disk):
    import numpy as np

    from dsac.plots.style import paper_style, save

    with paper_style() as plt:
        fig, ax = plt.subplots(figsize=(20, 20))
        ax.imshow(np.random.default_rng(1).random((1500, 1500)))
        with pytest.raises(OSError) as e:
            save(fig, tiny_disk / "f.png", tiny_disk / "f.pdf")
        plt.close(fig)
    assert e.value.errno == 28 and e.value.filename == str(tiny_disk / "f.png")
    assert not list(tiny_disk.iterdir())


def test_netcdf_library_error_is_an_oserror_naming_the_file(tmp_path, monkeypatch):
    """Without a real full disk: netCDF4's RuntimeError is an OSError naming the file, with the
    library's words when the disk is not full, "no space left" when it is."""
    import xarray as xr

    from dsac import io as dio

    def hdf_error(self, path, *a, **k):
        Path(path).write_bytes(b"half")
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", hdf_error)
    with pytest.raises(OSError, match=r"cannot write \(NetCDF: HDF error\)") as e:
        dio.write_dataset(_big_dataset(), tmp_path / "x.nc")
    assert e.value.filename == str(tmp_path / "x.nc") and not list(tmp_path.iterdir())
    monkeypatch.setattr(dio.netcdf, "_disk_full", lambda folder: True)  # where write_dataset looks
    with pytest.raises(OSError, match="no space left on device") as e:
        dio.write_dataset(_big_dataset(), tmp_path / "x.nc")
    assert e.value.errno == 28 and not list(tmp_path.iterdir())


# ============================================================================================
# 6. the same bytes
# ============================================================================================
def _resolved(sweep: dict, name: str) -> dict:
    from dsac import study as S

    cfg = S.check_config({"sweeps": {name: copy.deepcopy(sweep)}, "figures": {},
                          "animation": {"enabled": False}}, SCHEMA)
    return S.resolve_sweep(cfg, name)


def test_merged_file_bytes_do_not_depend_on_the_shard_count(tmp_path):
    """One sweep in 1, 2 and 3 shards, merged and written: the same file, byte for byte (the
    merged file held shard_count and sweep_config.shards). The shards keep their own
    shard_index / shard_count; the fingerprint the merge checks ignores the count."""
    from dsac import io as dio
    from dsac import study as S

    sweep = {"grid": {"A": {"values": [0.6, 0.75, 0.9]}, "omega": {"values": [20.0, 40.0]}},
             "analysis": {"classify": {"n_transient": 40, "n_keep": 20},
                          "orbit": {"n_maps": 4, "n_transient": 10}}}
    files, prints = {}, set()
    for n in (1, 2, 3):
        sw = _resolved(dict(sweep, shards=n), "bytes")
        prints.add(S.sweep_fingerprint(sw))
        d = tmp_path / f"n{n}"
        paths = [dio.write_dataset(S.run_shard(sw, i), d / f"shard~{i}.nc") for i in range(n)]
        assert dio.read_dataset(paths[-1]).attrs["shard_count"] == n
        files[n] = dio.write_dataset(S.merge_shards(paths, sw), d / "merged.nc").read_bytes()
    assert len(prints) == 1
    assert files[1] == files[2] == files[3]


def test_reproduction_outputs_hold_no_wall_clock_time(tmp_path):
    """basin.nc and maps.nc carried a ``seconds`` attribute, readings.csv and the claims JSON a
    ``seconds`` column, readings.md a Timings section: two clean runs differed. Computed twice,
    the same bytes (the times go to the rule's log and benchmark file)."""
    from dsac import io as dio
    from dsac import reproduction as R

    blobs: dict[str, list[bytes]] = {}
    setup = R.setups_from_config(R.workflow_config({"readings": "default", "scales": False}))[0]
    for k in range(2):
        d = tmp_path / f"run{k}"
        d.mkdir()
        basin = R.basin_from_config({"n_theta": 4, "n_theta_dot": 3, "blocked_depths": [0.1]})
        maps = R.maps_from_config({"A": {"num": 2}, "omega": {"num": 2}})
        assert "seconds" not in basin.attrs and "seconds" not in maps.attrs
        rows = R.check_setup(setup)
        assert not any("seconds" in r for r in rows)
        R.write_csv(rows, d / "readings.csv")
        files = {"basin.nc": dio.write_dataset(basin, d / "basin.nc").read_bytes(),
                 "maps.nc": dio.write_dataset(maps, d / "maps.nc").read_bytes(),
                 "claims.json": R.dumps(rows).encode(),
                 "readings.csv": (d / "readings.csv").read_bytes(),
                 "readings.md": R.markdown(rows).encode()}
        for name, b in files.items():
            blobs.setdefault(name, []).append(b)
    for name, (a, b) in blobs.items():
        assert a == b, name
    assert b"seconds" not in blobs["readings.csv"][0] and b"Timings" not in blobs["readings.md"][0]


_KILLED_WRITER = """
import sys, time
from pathlib import Path
from types import SimpleNamespace
kind, out = sys.argv[1], sys.argv[2:]

def stall(self, fp, *args, **kw):  # half a file, then the kill comes
    Path(fp).write_bytes(b"half a file")
    print("writing", flush=True)
    time.sleep(120)

if kind == "figure":
    from matplotlib.figure import Figure
    from dsac.plots.style import save
    Figure.savefig = stall
    save(Figure(), *out)
else:
    import numpy as np
    from PIL import Image
    from dsac.plots.animate import render_gif
    Image.Image.save = stall
    t = np.linspace(0.0, 1.0, 3)
    tr = {k: np.zeros(3) for k in ("tip_x", "tip_y", "joint_x", "joint_y", "body_x", "body_y",
                                    "stance")}
    render_gif(SimpleNamespace(**tr, t=t), out[0], dpi=20)
"""


def _kill_mid_write(kind: str, *out: Path) -> int:
    proc = subprocess.Popen([sys.executable, "-c", _KILLED_WRITER, kind, *map(str, out)],
                            stdout=subprocess.PIPE, text=True, env=_smk_env())
    assert proc.stdout.readline().strip() == "writing"
    proc.kill()
    proc.wait()
    return proc.pid


@pytest.mark.parametrize("kind", ["figure", "gif"])
def test_a_figure_or_gif_killed_mid_write_leaves_a_temporary_the_next_write_removes(
        tmp_path, kind):
    """SIGKILL mid-plot left ``.<name>.<host>.<pid>.tmp`` beside the figure: the next write of
    the figure (or GIF) removes it, and so does the workflow's sweep when it starts, for
    temporaries no job writes again (``remove_stale_temporaries_under``)."""
    import socket

    import numpy as np

    from dsac import io as dio

    host = socket.gethostname()
    if kind == "figure":
        out = (tmp_path / "figures" / "f.png", tmp_path / "figures" / "f.pdf")
    else:
        out = (tmp_path / "figures" / "climb.gif",)
    pid = _kill_mid_write(kind, *out)
    stale = out[0].with_name(f".{out[0].name}.{host}.{pid}.tmp")
    assert stale.exists() and not out[0].exists()
    if kind == "figure":
        from matplotlib.figure import Figure

        from dsac.plots.style import save

        save(Figure(figsize=(1, 1)), *out)
    else:
        from types import SimpleNamespace

        from dsac.plots.animate import render_gif

        t = np.linspace(0.0, 1.0, 3)
        tr = {k: np.zeros(3) for k in ("tip_x", "tip_y", "joint_x", "joint_y", "body_x",
                                        "body_y", "stance")}
        render_gif(SimpleNamespace(**tr, t=t), out[0], dpi=20)
    assert not stale.exists() and out[0].stat().st_size > 100
    assert sorted(p.name for p in out[0].parent.iterdir()) == sorted(p.name for p in out)

    # a temporary whose file is never written again: the sweep of a folder removes it
    pid = _kill_mid_write(kind, *[p.with_name("other" + p.suffix) for p in out])
    orphan = out[0].with_name(f".other{out[0].suffix}.{host}.{pid}.tmp")
    live = out[0].with_name(f".x.png.{host}.{os.getppid()}.tmp")
    elsewhere = out[0].with_name(".x.png.another-host.1.tmp")
    for keep in (live, elsewhere):
        keep.write_bytes(b"kept")
    assert orphan.exists()
    assert dio.remove_stale_temporaries_under(tmp_path) == [orphan]
    assert live.exists() and elsewhere.exists()


# ============================================================================================
# reproduced faults: signals, clocks, long and non-UTF-8 names, symlinked and read-only configs
# ============================================================================================
@pytest.mark.parametrize(("sig", "code", "err"), [
    (signal.SIGINT, 130, "dsac: interrupted\n"),   # not numba's SystemError traceback, exit 1
    (signal.SIGTERM, -signal.SIGTERM, ""),          # the default: at once (no handler waits for
    (signal.SIGHUP, -signal.SIGHUP, ""),            # the compiled call to return)
])
def test_signals_to_a_running_command(tmp_path, sig, code, err):
    """SIGINT inside a compiled call (which numba reports as ``SystemError: CPUDispatcher(...)
    returned a result with an exception set``, wrapping the KeyboardInterrupt) is one line,
    exit 130. SIGTERM and SIGHUP end the command at once, output nothing."""
    # ~4 s of leaps (the most --maps allows): still inside the compiled orbit at 3 s, as
    # start-up is ~0.7 s (400,000 leaps could end before the signal)
    proc = subprocess.Popen([sys.executable, "-m", "dsac", "orbit", "--maps", "1000000",
                             "--transient", "0", "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_smk_env(),
                            preexec_fn=_default_signals)
    time.sleep(3.0)  # imports done, inside the compiled orbit
    proc.send_signal(sig)
    out, got = proc.communicate(timeout=120)
    assert proc.returncode == code and got == err and out == ""


def _signal_job(tmp_path: Path, name: str, sig: int, whom: str) -> tuple[Path, int]:
    wd = _write_config(tmp_path / name, SLOW)
    proc, child = _start_job(wd, "sweep_shard.py", "results/sweeps/slow.nc")
    try:
        os.kill(child if whom == "job" else proc.pid, sig)
        code = proc.wait(timeout=60)
        t0 = time.monotonic()
        while _running(child) and time.monotonic() - t0 < 10:
            time.sleep(0.1)
        assert not _running(child)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    return wd, code


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize(("sig", "whom", "stopped_by"), [
    (signal.SIGTERM, "job", "SIGTERM"),
    (signal.SIGINT, "job", "SIGINT"),
    (signal.SIGHUP, "job", "SIGHUP"),
    (signal.SIGHUP, "snakemake", "SIGTERM"),  # snakemake dies of it; its job follows
])
def test_signals_to_a_workflow_job(tmp_path, sig, whom, stopped_by):
    """TERM, INT or HUP to a running shard job (or HUP to snakemake, which dies of it): the job
    ends within seconds, its log's last line says by what, no temporary and no output is left,
    snakemake reports the failure. (TERM or INT to snakemake alone: Snakemake waits for its
    running jobs, by design.)"""
    wd, code = _signal_job(tmp_path, f"{whom}-{sig}", sig, whom)
    assert code != 0
    log = (wd / "results" / "logs" / "sweep_shard" / "slow" / "shard~0.log").read_text()
    assert log.splitlines()[-1] == f"sweep_shard: stopped by {stopped_by}", log
    assert "Traceback" not in log
    assert not [p for p in (wd / "results").rglob("*") if p.suffix in (".tmp", ".nc")]


def _raise_in_a_ctypes_callback(sig: int, done: list[str]) -> None:
    """Deliver ``sig`` while a ctypes callback runs (as llvmlite's object-cache notification
    does while a cached kernel loads); ``done`` records how far the code got."""
    import ctypes

    def callback() -> None:
        signal.raise_signal(sig)  # the handler runs at the next bytecode: in here
        done.append("callback")  # not reached: the exception ends the callback...

    ctypes.CFUNCTYPE(None)(callback)()
    done.append("after")  # ...and ctypes swallows it there: the caller goes on
    time.sleep(2.0)  # interruptible: a signal raised again arrives within milliseconds
    done.append("slept")


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_job_signal_swallowed_by_a_callback_is_raised_again(sig, capfd):
    """CI failure: SIGINT to a shard job landed in llvmlite's ctypes callback while a cached
    kernel loaded; Python printed "Exception ignored on calling ctypes callback" and the job
    computed on to the end (snakemake exited 0). The exception, swallowed, is raised again."""
    from dsac.io import raise_on_signals, restore_signals
    from dsac.study.jobs import Stopped

    hook = sys.unraisablehook
    before = raise_on_signals((signal.SIGTERM, signal.SIGHUP, signal.SIGINT), Stopped)
    t0, done = time.monotonic(), []
    try:
        with pytest.raises(Stopped) as e:
            _raise_in_a_ctypes_callback(sig, done)
    finally:
        restore_signals(before)
    assert done == ["after"]  # swallowed at the callback's end, raised again in the sleep
    assert e.value.signum == sig and e.value.code == 128 + sig
    assert time.monotonic() - t0 < 1.0  # raised in the 5 ms after, not after the sleep
    assert "Exception ignored" not in capfd.readouterr().err
    assert signal.getsignal(sig) is before["handlers"][sig] and sys.unraisablehook is hook


def test_signal_handlers_nest_and_a_job_restores_them(tmp_path):
    """An install inside another (a job run in-process by the CLI or a test) restores the outer
    one exactly; job() leaves the handlers and the unraisable hook as it found them."""
    from dsac.io import raise_on_signals, restore_signals
    from dsac.io.signals import _handler
    from dsac.study.jobs import Stopped, job

    hook, sigint = sys.unraisablehook, signal.getsignal(signal.SIGINT)
    sigterm = signal.getsignal(signal.SIGTERM)
    outer = raise_on_signals((signal.SIGINT,), lambda _s: KeyboardInterrupt())
    inner = raise_on_signals((signal.SIGINT, signal.SIGTERM), Stopped)
    with pytest.raises(Stopped):
        signal.raise_signal(signal.SIGINT)
        time.sleep(1.0)
    restore_signals(inner)
    assert signal.getsignal(signal.SIGINT) is _handler and sys.unraisablehook is not hook
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)
        time.sleep(1.0)
    restore_signals(outer)
    assert signal.getsignal(signal.SIGINT) is sigint and sys.unraisablehook is hook
    with job(tmp_path / "job.log", "test") as log:
        log("inside")
        assert signal.getsignal(signal.SIGTERM) is _handler
    assert signal.getsignal(signal.SIGTERM) is sigterm and sys.unraisablehook is hook


def test_a_signal_waits_while_numba_code_runs_then_is_raised():
    """Inside numba's own Python code (it boxes a compiled call's results) an exception crashed
    the process: the signal waits until that code has returned, then is raised."""
    from dsac.io import raise_on_signals, restore_signals

    numba_code = {"__name__": "numba.core.boxing_stand_in", "signal": signal, "time": time}
    exec("def boxing(sig):\n"
         "    signal.raise_signal(sig)\n"
         "    t = time.monotonic()\n"
         "    while time.monotonic() - t < 0.05:\n"  # past the 5 ms wait, once or more
         "        pass\n"
         "    return 'boxed'\n", numba_code)
    before = raise_on_signals((signal.SIGINT,), lambda _sig: KeyboardInterrupt())
    got = []
    try:
        with pytest.raises(KeyboardInterrupt):
            got.append(numba_code["boxing"](signal.SIGINT))
            time.sleep(2.0)
            got.append("slept")
    finally:
        restore_signals(before)
    assert got == ["boxed"]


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


def _tiny_ds():
    import numpy as np
    import xarray as xr

    return xr.Dataset({"v": ("x", np.arange(3.0), {"units": "1"})})


@pytest.mark.parametrize("n", [200, 240, 252])
def test_a_255_byte_file_name_has_a_temporary_too(tmp_path, n):
    """A final name of up to 255 bytes has a temporary (``.<name>.<host>.<pid>.tmp`` in full
    would be longer: ENAMETOOLONG): a long name's temporary is its head and a digest; a killed
    writer's is removed by the next write like any other."""
    import socket

    from dsac import io as dio

    target = tmp_path / ("b" * n + ".nc")
    assert len(target.name) == n + 3 <= 255
    dio.write_dataset(_tiny_ds(), target)
    assert dio.read_dataset(target).v.values.tolist() == [0.0, 1.0, 2.0]
    tmp = dio._temporary_name(target)
    assert len(os.fsencode(tmp.name)) <= 255
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp.with_name(tmp.name.replace(f".{os.getpid()}.tmp", f".{dead.pid}.tmp"))
    assert socket.gethostname() in stale.name
    stale.write_bytes(b"half")
    dio.write_dataset(_tiny_ds(), target)
    assert not stale.exists() and sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_a_long_animation_out_and_a_path_near_path_max(tmp_path):
    name = "a" * 251 + ".gif"
    code, out, err = _cli(ANIM + ["--leaps", "1", "--frames-per-leap", "2", "--dpi", "20",
                                  "--out", str(tmp_path / name), "--json"])
    assert code == 0 and err == "" and (tmp_path / name).stat().st_size > 100, err
    from dsac import io as dio

    deep = tmp_path
    while len(str(deep)) < 3800:
        deep = deep / ("c" * 200)
    target = deep / ("d" * (4095 - len(str(deep)) - 1 - 3 - 40) + ".nc")  # 4055 bytes
    dio.write_dataset(_tiny_ds(), target)
    assert dio.read_dataset(target).sizes["x"] == 3


def test_names_that_cannot_be_files_are_config_errors(figures):
    cfg = _patched(lambda c: c["sweeps"].update({"s" + "x" * 250: c["sweeps"]["ls_bif"]}))
    assert "the name is 251 bytes long; allowed: at most 200" in _config_error(cfg, figures)
    cfg = _patched(lambda c: c["animation"].update(filename="a" * 300 + ".gif"))
    assert "animation.filename" in _config_error(cfg, figures)


def test_non_utf8_out_path_and_folders(tmp_path):
    """``--out`` with bytes that are not UTF-8: the GIF is written under those bytes, and the
    text output (stdout strict UTF-8) shows them escaped, not a UnicodeEncodeError traceback
    after the file was written. NetCDF (netCDF4 encodes paths as UTF-8) writes and reads in a
    folder, and under a name, that are not UTF-8."""
    from dsac import io as dio

    out = os.fsdecode(bytes(tmp_path) + b"/\xff\xfe.gif")
    proc = subprocess.run([sys.executable, "-m", "dsac", *ANIM, "--leaps", "1",
                           "--frames-per-leap", "2", "--dpi", "20", "--out", out],
                          capture_output=True, env=dict(_smk_env(),
                                                        PYTHONIOENCODING="utf-8:strict"),
                          timeout=120)
    assert proc.returncode == 0 and proc.stderr == b"", proc.stderr[-500:]
    assert b"\\udcff\\udcfe.gif" in proc.stdout
    assert os.path.getsize(os.fsencode(out)) > 100
    folder = Path(os.fsdecode(bytes(tmp_path) + b"/dir\xff"))
    folder.mkdir()
    for name in ("a.nc", os.fsdecode(b"b\xfe.nc")):
        p = dio.write_dataset(_tiny_ds(), folder / name)
        assert dio.read_dataset(p).v.values.tolist() == [0.0, 1.0, 2.0]
    assert sorted(os.listdir(os.fsencode(folder))) == [b"a.nc", b"b\xfe.nc"]


def test_config_files_that_are_not_utf8_or_not_files(tmp_path):
    from dsac import study as S

    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(b"sweeps:\n  a:\n    description: \"caf\xe9\"\n")
    with pytest.raises(S.ConfigError) as e:
        S.load_yaml(bad)
    assert str(e.value) == (f"config error: {bad} line 3: byte 0xe9 is not UTF-8; allowed: a "
                            "file in UTF-8")
    link = tmp_path / "link.yaml"
    os.symlink(tmp_path / "nowhere.yaml", link)
    with pytest.raises(S.ConfigError, match=r"a link to .*nowhere.yaml\): No such file"):
        S.load_yaml(link)
    with pytest.raises(S.ConfigError, match="Is a directory"):
        S.load_yaml(tmp_path)


@pytest.fixture
def bind_ro():
    """``mount --bind -o ro DIR DIR`` (needs root); skipped where it cannot be done."""
    mounted = []

    def mount(d: Path) -> None:
        r = subprocess.run(["mount", "--bind", "-o", "ro", str(d), str(d)], capture_output=True,
                           text=True)
        if r.returncode != 0:
            pytest.skip(f"cannot bind-mount read-only: {r.stderr.strip()}")
        mounted.append(d)

    yield mount
    for d in reversed(mounted):
        subprocess.run(["umount", "-l", str(d)], check=False)


@pytest.mark.slow
def test_config_symlinked_or_read_only_through_snakemake(tmp_path, bind_ro):
    """A config that is a symlink, or in a folder mounted read-only, loads (a dry run plans the
    jobs); a dangling link, a directory, a byte that is not UTF-8, and a working directory
    mounted read-only are one line each (Snakemake: a two-line WorkflowError, tracebacks)."""
    src = _write_config(tmp_path / "src", SMALL) / "config" / "config.yaml"
    ok = {}
    wd = tmp_path / "symlink"
    (wd / "config").mkdir(parents=True)
    os.symlink(src, wd / "config" / "config.yaml")
    ok["symlink"] = wd
    wd = _write_config(tmp_path / "roconf", SMALL)
    bind_ro(wd / "config")
    ok["read-only config"] = wd
    for name, wd in ok.items():
        plan = _ok(_smk(wd, "--cores", "1", "-n", "results/sweeps/small.nc")).stdout
        assert plan.count("rule sweep_shard:") == 2, (name, plan[-1500:])
    bad = {}
    wd = tmp_path / "dangling"
    (wd / "config").mkdir(parents=True)
    os.symlink(tmp_path / "nowhere.yaml", wd / "config" / "config.yaml")
    bad["dangling"] = (wd, "(a link to ")
    wd = tmp_path / "dir"
    (wd / "config" / "config.yaml").mkdir(parents=True)
    bad["directory"] = (wd, "Is a directory")
    wd = tmp_path / "latin1"
    (wd / "config").mkdir(parents=True)
    (wd / "config" / "config.yaml").write_bytes(src.read_bytes().replace(
        b"small:\n", b"small:\n    description: \"caf\xe9\"\n"))
    bad["latin-1"] = (wd, "byte 0xe9 is not UTF-8")
    wd = _write_config(tmp_path / "rowd", SMALL)
    bind_ro(wd)
    bad["read-only workdir"] = (wd, "is not writable (Read-only file system)")
    for name, (wd, expected) in bad.items():
        proc = _smk(wd, "--cores", "1", "-n")
        lines = [ln for ln in proc.stderr.splitlines() if ln.strip() and not ln.startswith("Using ")]
        assert proc.returncode != 0 and len(lines) == 1 and expected in lines[0], (name, lines)


@pytest.mark.slow
def test_the_workflow_in_a_folder_that_is_not_utf8(tmp_path):
    """netCDF4 encodes paths as UTF-8: every shard job failed (UnicodeEncodeError) in a working
    directory whose name is not UTF-8. It completes (Snakemake's own logging prints encoding
    errors there; they are not ours)."""
    from dsac.io import read_dataset

    wd = _write_config(Path(os.fsdecode(bytes(tmp_path) + b"/run\xff\xfe")), SMALL)
    _ok(_smk(wd, "--cores", "2", "results/sweeps/small.nc"))
    assert read_dataset(wd / "results" / "sweeps" / "small.nc").attrs["sweep_name"] == "small"
