"""The Snakemake workflow end to end on the tiny `.test` config (Snakemake in a subprocess, 2
cores), its datasets and figures; 1 shard against 4, byte for byte; the cluster-generic
executor with a local submit command; the config check and the linter.

Marked slow (``make test-fast`` skips them) but part of ``make test``.
"""

from __future__ import annotations

import copy
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from dsac import sweep as S
from dsac.results import open_results

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
SNAKEFILE = ROOT / "workflow" / "Snakefile"


def snakemake(workdir: Path, *args: str, profile: str = "local", timeout: float = 600):
    """Run Snakemake on the repository's workflow in ``workdir`` (its own config/ there)."""
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(SNAKEFILE),
           "--directory", str(workdir), "--profile", str(ROOT / "profiles" / profile), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=workdir)


def make_workdir(path: Path, config: dict | None = None) -> Path:
    (path / "config").mkdir(parents=True, exist_ok=True)
    cfg = config if config is not None else yaml.safe_load(TEST_CONFIG.read_text())
    (path / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path


def ok(proc) -> None:
    assert proc.returncode == 0, proc.stdout[-3000:] + "\n" + proc.stderr[-5000:]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The whole workflow on the .test config, then the report."""
    wd = make_workdir(tmp_path_factory.mktemp("wf"))
    ok(snakemake(wd, "--cores", "2"))
    ok(snakemake(wd, "--report", "results/report.html"))
    return wd


@pytest.fixture(scope="module")
def test_config():
    return yaml.safe_load(TEST_CONFIG.read_text())


def test_merged_datasets_have_the_grid_dims_and_attributes(run, test_config):
    from dsac.figures import FIGURES

    cfg = S.check_config(copy.deepcopy(test_config), ROOT / "workflow/schemas/config.schema.yaml",
                         FIGURES)
    import dsac

    for name in cfg["sweeps"]:
        sw = S.resolve_sweep(cfg, name)
        coords = S.grid_coords(sw)
        ds = open_results(run / "results" / "sweeps" / f"{name}.nc")
        for dim, vals in coords.items():
            assert ds.sizes[dim] == len(vals), (name, dim)
            assert ds[dim].values.tolist() == vals.tolist(), (name, dim)
        assert ds.attrs["grid_dims"] == " ".join(coords)
        assert ds.attrs["release_rule"] == "paper"
        assert ds.attrs["dsac_version"] == dsac.__version__
        assert ds.attrs["shard_count"] == sw["shards"]
        assert "rtol" in ds.attrs["tolerances"] and "wall_gap" in ds.attrs["model_reading"]
        assert json.loads(ds.attrs["sweep_config"])["name"] == name
        assert "status" in ds and int(ds.status.max()) == 0, name  # no analysis raised
        for v in ds.data_vars:
            if v.endswith("_name") or v in ("multipliers", "multipliers_p2"):
                continue  # added by open_results
            assert ds[v].attrs.get("units") is not None and ds[v].attrs.get("long_name"), (name, v)
    bif = open_results(run / "results" / "sweeps" / "omega_bif.nc")
    for v in ("theta_star", "theta_dot_star", "multipliers", "stable", "period", "regime",
              "climb_rate", "orbit_theta", "orbit_theta_dot", "status"):
        assert v in bif, v
    assert bif.orbit_theta.dims == ("omega", "map")


def test_every_figure_file_exists_and_is_not_empty(run, test_config):
    figs = run / "results" / "figures"
    for fid in test_config["figures"]:
        for ext in ("png", "pdf"):
            f = figs / f"{fid}.{ext}"
            assert f.is_file() and f.stat().st_size > 1000, f
    gif = figs / test_config["animation"].get("filename", "climb.gif")
    assert gif.is_file() and gif.stat().st_size > 1000
    report = run / "results" / "report.html"
    assert report.is_file() and report.stat().st_size > 10000
    leftovers = [p for p in (run / "results").rglob("*") if ".tmp" in p.name]
    assert not leftovers, leftovers


def test_expensive_rules_have_logs_and_benchmarks(run, test_config):
    res = run / "results"
    for name in test_config["sweeps"]:
        n = test_config["sweeps"][name].get("shards", 1)
        for i in range(n):
            assert (res / "logs" / "sweep_shard" / name / f"shard~{i}.log").is_file()
            bench = res / "benchmarks" / "sweep_shard" / name / f"shard~{i}.tsv"
            header, row = bench.read_text().splitlines()[:2]
            assert "max_rss" in header
            rss = float(row.split("\t")[header.split("\t").index("max_rss")])
            assert rss < 1024, (name, i, rss)  # MB: a shard job stays far below 1 GiB
        assert (res / "benchmarks" / "merge_sweep" / f"{name}.tsv").is_file()
    for fid in test_config["figures"]:
        assert (res / "benchmarks" / "plot_figure" / f"{fid}.tsv").is_file()


def test_one_shard_equals_four_shards_byte_for_byte(run, test_config, tmp_path):
    cfg = copy.deepcopy(test_config)
    assert cfg["sweeps"]["stability_map"]["shards"] == 4
    cfg["sweeps"]["stability_map"]["shards"] = 1
    cfg["sweeps"]["omega_cases"]["shards"] = 1
    wd = make_workdir(tmp_path / "one", cfg)
    ok(snakemake(wd, "--cores", "1", "results/sweeps/stability_map.nc",
                 "results/sweeps/omega_cases.nc"))
    for name in ("stability_map", "omega_cases"):
        a = open_results(run / "results" / "sweeps" / f"{name}.nc", decorate=False)
        b = open_results(wd / "results" / "sweeps" / f"{name}.nc", decorate=False)
        assert a.attrs["shard_count"] != b.attrs["shard_count"]
        assert sorted(a.data_vars) == sorted(b.data_vars)
        for v in list(a.data_vars) + list(a.coords):
            assert a[v].dtype == b[v].dtype, (name, v)
            assert a[v].values.tobytes() == b[v].values.tobytes(), (name, v)
        for k in S.MERGE_KEYS:
            assert a.attrs[k] == b.attrs[k], (name, k)


def test_cluster_generic_profile_submits_every_job(run, test_config, tmp_path):
    wd = make_workdir(tmp_path / "cluster")
    proc = snakemake(wd, "results/sweeps/stability_map.nc", profile="cluster-generic")
    ok(proc)
    log = proc.stdout + proc.stderr
    submitted = re.findall(r"Submitted job (\d+) with external jobid '(\d+)'", log)
    # each of the 4 shards and the merge is its own submitted job (its own process)
    assert len(submitted) == 5, log[-3000:]
    assert len({jid for _j, jid in submitted}) == 5
    out = wd / "results" / "logs" / "cluster"
    assert len(list(out.glob("*.out"))) == 5
    a = open_results(run / "results" / "sweeps" / "stability_map.nc", decorate=False)
    b = open_results(wd / "results" / "sweeps" / "stability_map.nc", decorate=False)
    for v in a.data_vars:
        assert a[v].values.tobytes() == b[v].values.tobytes(), v


def test_a_bad_config_stops_before_any_job_with_one_line(tmp_path, test_config):
    cfg = copy.deepcopy(test_config)
    cfg["sweeps"]["stability_map"]["grid"]["A"]["num"] = -3
    wd = make_workdir(tmp_path / "bad", cfg)
    proc = snakemake(wd, "--cores", "1")
    assert proc.returncode != 0
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()
             and not ln.startswith("Using ")]  # Snakemake's note on the profiles in use
    assert lines == ["config error: sweeps.stability_map.grid.A.num = -3; allowed: >= 1"], proc.stderr
    assert not (wd / "results").exists()
    cfg = copy.deepcopy(test_config)
    cfg["sweeps"]["omega_bif"]["grid"]["omega"]["stop"] = 20000.0
    wd = make_workdir(tmp_path / "bad2", cfg)
    proc = snakemake(wd, "-n")
    assert proc.returncode != 0
    assert "config error: sweeps.omega_bif.grid.omega (max) = 20000; allowed: (0, 10000]" in proc.stderr


def test_lint_is_clean():
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--lint"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    if not (ROOT / "workflow" / "envs" / "dsac.yaml").is_file():
        # the rules name their software environment only once that file exists
        lints = set(re.findall(r"^    \* (.+?):$", out, flags=re.M))
        assert lints <= {"Specify a conda environment or container for each rule."}, out
        pytest.xfail("workflow/envs/dsac.yaml is not there yet: only the conda lint remains")
    assert proc.returncode == 0, out
    assert "Lints for" not in out


def test_the_submit_script_is_executable():
    script = ROOT / "profiles" / "cluster-generic" / "submit.sh"
    assert os.access(script, os.X_OK)
    assert shutil.which("bash")
