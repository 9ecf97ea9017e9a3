"""The Snakemake workflow end to end on the tiny `.test` config (Snakemake in a subprocess, 2
cores), its datasets and figures; 1 shard against 4, byte for byte; the cluster-generic
executor with a local submit command; the profiles (a cluster profile's values are the ones in
force, tests/workflow/test_profiles.py the per-rule resources); captions that rerun nothing; the
config check, the schema against the Python defaults and config/README.md; the linter; the
report opened in headless chromium.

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
from support import assert_rendered
from support import browse as _browse

from dsac import study as S
from dsac.io import open_results

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
SNAKEFILE = ROOT / "workflow" / "Snakefile"


def snakemake(workdir: Path, *args: str, profile: str = "local", timeout: float = 600):
    """Run Snakemake on the repository's workflow in ``workdir`` (its own config/ there)."""
    env = _env()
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
    from dsac.plots.paper import FIGURES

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
        assert "shard_count" not in ds.attrs
        assert "shards" not in json.loads(ds.attrs["sweep_config"])
        assert "rtol" in ds.attrs["tolerances"] and "wall_gap" in ds.attrs["model_reading"]
        assert json.loads(ds.attrs["sweep_config"])["name"] == name
        assert "status" in ds and int(ds.status.max()) == 0, name  # no analysis raised
        for v in ds.data_vars:
            if v.endswith("_name"):
                continue  # added by open_results
            assert ds[v].attrs.get("units") is not None and ds[v].attrs.get("long_name"), (name, v)
    bif = open_results(run / "results" / "sweeps" / "omega_bif.nc")
    for v in ("theta_star", "theta_dot_star", "multipliers_re", "stable", "period", "regime",
              "climb_per_leap", "orbit_theta", "orbit_theta_dot", "status"):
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
        assert (run / "results" / "sweeps" / f"{name}.nc").read_bytes() == (
            wd / "results" / "sweeps" / f"{name}.nc").read_bytes(), name  # the whole file
        assert sorted(a.data_vars) == sorted(b.data_vars)
        for v in list(a.data_vars) + list(a.coords):
            assert a[v].dtype == b[v].dtype, (name, v)
            assert a[v].values.tobytes() == b[v].values.tobytes(), (name, v)
        for k in S.MERGE_KEYS:
            assert a.attrs[k] == b.attrs[k], (name, k)


def test_cluster_generic_profile_submits_every_job(run, test_config, tmp_path):
    """The cluster-generic profile with its sbatch line replaced by a local stand-in
    (tests/local_submit.sh runs the job script in the background) and Snakemake's marker files
    in place of status.sh; on a real SLURM: tests/workflow/test_slurm.py (make test-slurm)."""
    prof = tmp_path / "local-batch"
    prof.mkdir()
    cfg = _profile("cluster-generic")
    del cfg["cluster-generic-status-cmd"], cfg["cluster-generic-cancel-cmd"]
    cfg.update({"cluster-generic-submit-cmd": str(ROOT / "tests" / "local_submit.sh"),
                "seconds-between-status-checks": 2})
    (prof / "config.yaml").write_text(yaml.safe_dump(cfg))
    wd = make_workdir(tmp_path / "cluster")
    proc = snakemake(wd, "results/sweeps/stability_map.nc", profile=str(prof))
    ok(proc)
    log = proc.stdout + proc.stderr
    submitted = re.findall(r"Submitted job (\d+) with external jobid '(\d+)'", log)
    # each of the 4 shards is its own submitted job (its own process); the merge, a local rule,
    # runs on the submit host
    assert len(submitted) == 4, log[-3000:]
    assert len({jid for _j, jid in submitted}) == 4
    assert re.search(r"^localrule merge_sweep:", log, flags=re.M), log[-3000:]
    out = wd / "results" / "logs" / "cluster"
    assert len(list(out.glob("*.out"))) == 4
    a = open_results(run / "results" / "sweeps" / "stability_map.nc", decorate=False)
    b = open_results(wd / "results" / "sweeps" / "stability_map.nc", decorate=False)
    for v in a.data_vars:
        assert a[v].values.tobytes() == b[v].values.tobytes(), v


# --------------------------------------------------------------------------------------------
# profiles. Snakemake (9.27) loads a *workflow profile* on every run, on top of any --profile:
# the first existing of ./default, ./profiles/default (both relative to the current directory)
# and <directory of the Snakefile>/profiles/default; a key it sets replaces that key of the
# --profile as a whole. The workflow has none (tests/workflow/test_profiles.py).
# --------------------------------------------------------------------------------------------
PROFILES = ROOT / "profiles"
CLUSTER_PROFILES = ("cluster-generic", "slurm")

#: Snakemake's own command-line parser on the arguments of a user's run, from the repository
#: root; prints the settings in force (resources as plain {name: value}) as JSON
_SETTINGS = r"""
import json, sys
from snakemake.cli import parse_args

_, args = parse_args(sys.argv[1:])

def plain(v):
    if isinstance(v, dict) or type(v).__name__ == "Resources":  # a Mapping of Resource
        return {k: plain(x) for k, x in v.items()
                if not (hasattr(x, "is_evaluable") and x.is_evaluable())}
    return getattr(v, "raw", v)

print(json.dumps({k: plain(v) for k, v in vars(args).items()}, default=str))
"""


def settings_in_force(*args: str) -> tuple[dict, str]:
    """(every setting Snakemake parsed, its note on the profiles in use) for `snakemake *args`
    run from the repository root."""
    proc = subprocess.run([sys.executable, "-c", _SETTINGS, *args], cwd=ROOT, env=_env(),
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    note = next((ln for ln in proc.stderr.splitlines() if ln.startswith("Using ")), "")
    return json.loads(proc.stdout), note


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def _profile(name: str) -> dict:
    return yaml.safe_load((PROFILES / name / "config.yaml").read_text())


def _arg(key: str) -> str:
    return key.replace("-", "_")


def _no_executor(name: str) -> tuple[str, ...]:
    """Parse a profile whose executor plugin may not be installed (slurm): the executor from
    the command line (it wins over the profile's), everything else from the profile."""
    return ("--executor", "dryrun") if _profile(name).get("executor") == "slurm" else ()


@pytest.mark.parametrize("name", CLUSTER_PROFILES)
def test_a_cluster_profiles_values_are_the_ones_in_force(name):
    """Every value of profiles/<cluster> is in force as written, no value of profiles/local
    leaks into it (a key the cluster profile leaves out keeps Snakemake's own default), and
    no workflow profile adds to it."""
    got, note = settings_in_force("--profile", f"profiles/{name}", *_no_executor(name))
    assert note == f"Using profile profiles/{name} for setting default command line arguments."
    mine = _profile(name)
    for key, value in mine.items():
        if key == "executor" and _no_executor(name):
            continue
        if key == "default-resources":
            assert {k: got[_arg(key)][k] for k in value} == value, (name, key, got[_arg(key)])
        elif key.startswith("cluster-generic-") and key.endswith("-cmd"):  # scripts: resolved
            assert got[_arg(key)].endswith(value), (name, key, got[_arg(key)])
        else:
            assert got[_arg(key)] == value, (name, key, got[_arg(key)])
    bare, _ = settings_in_force("--workflow-profile", "none")  # Snakemake's own defaults
    for key, value in _profile("local").items():
        if key not in mine:
            assert got[_arg(key)] == bare[_arg(key)], (name, key, got[_arg(key)], value)
    assert got["set_resources"] == {}, name  # per rule: the rules' own resources


def test_the_local_profile_is_used_only_when_asked_for():
    got, note = settings_in_force("--profile", "profiles/local")
    assert note == "Using profile profiles/local for setting default command line arguments."
    for key, value in _profile("local").items():
        if key == "default-resources":
            assert {k: got[_arg(key)][k] for k in value} == value
        else:
            assert got[_arg(key)] == value, key
    # without --profile: no profile at all, every local key at Snakemake's default
    got, note = settings_in_force()
    assert note == "", note
    bare, _ = settings_in_force("--workflow-profile", "none")
    for key in _profile("local"):
        assert got[_arg(key)] == bare[_arg(key)], key
    assert got["cores"] is None and got["rerun_incomplete"] is False


def test_no_workflow_profile_is_found_from_the_repository_root():
    """A key of a workflow profile replaces the --profile's key as a whole: there is none, and
    none where Snakemake looks for one from the repository root (a root Snakefile would make it
    look in ./profiles/default, which profiles/ must not hold)."""
    assert not (ROOT / "workflow" / "profiles").exists()
    assert not (ROOT / "Snakefile").exists()
    assert not (PROFILES / "default").exists()
    assert not (ROOT / "default").exists()


def test_a_cluster_run_gets_the_cluster_resources(tmp_path):
    """The DAG of the real config, dry-run from the repository root as a user starts it, under
    a cluster profile with values found nowhere else: every job gets its resources, except
    where its rule sets its own (the sweeps' jobs: tests/workflow/test_profiles.py); never the local
    profile's."""
    prof = tmp_path / "mycluster"
    prof.mkdir()
    cfg = _profile("cluster-generic")
    cfg.update({"cluster-generic-submit-cmd": "true", "latency-wait": 77,
                "default-resources": {"mem_mb": 777, "runtime": 33}})
    (prof / "config.yaml").write_text(yaml.safe_dump(cfg))
    got, _ = settings_in_force("--profile", str(prof))
    assert got["latency_wait"] == 77 and got["default_resources"]["runtime"] == 33
    # --forceall: the whole DAG, whatever a `make paper` already left in results/
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--profile", str(prof), "-n",
                           "--forceall"],
                          cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
    ok(proc)
    assert f"Using profile {prof} for setting default command line arguments." in proc.stderr
    jobs = re.findall(r"^rule (\w+):\n(?:    .*\n)*?    resources: (.*)$", proc.stdout, flags=re.M)
    assert jobs, proc.stdout[-3000:]
    own = ("sweep_shard", "merge_sweep", "preset_sweep_shard", "preset_merge_sweep")
    seen = set()
    for rule, res in jobs:
        r = dict(kv.split("=", 1) for kv in res.split(", "))
        if rule not in own:
            assert (int(r["mem_mb"]), int(r["runtime"])) == (777, 33), (rule, res)
        seen.add(rule)
    assert {"sweep_shard", "reproduction_claims", "reproduction_basin"} <= seen, seen


def test_editing_a_caption_reruns_no_job(run, tmp_path):
    """Captions are report(caption=...) only, no params entry: the finished .test run, under a
    copy of the workflow whose captions all changed, has nothing to do. Control (the dry-run
    does compare params): with the caption text as a params entry, as plot_figure had it,
    every plot job is planned again."""

    def dry_run(edit_rules=None) -> str:
        copy_dir = tmp_path / f"wf{len(list(tmp_path.iterdir()))}" / "workflow"
        shutil.copytree(ROOT / "workflow", copy_dir, ignore=shutil.ignore_patterns("__pycache__"))
        for cap in (copy_dir / "report").glob("*.rst"):
            cap.write_text(cap.read_text() + "\nEdited.\n")
        if edit_rules:
            smk = copy_dir / "rules" / "figures.smk"
            smk.write_text(edit_rules(smk.read_text()))
        # the code trigger is left out: the copy's script paths differ from the run's
        proc = subprocess.run([sys.executable, "-m", "snakemake", "--snakefile",
                               str(copy_dir / "Snakefile"), "--directory", str(run), "-n",
                               "--rerun-triggers", "mtime", "params", "input", "software-env"],
                              cwd=run, env=_env(), capture_output=True, text=True, timeout=300)
        ok(proc)
        return proc.stdout + proc.stderr

    out = dry_run()
    assert "Nothing to be done" in out, out[-3000:]
    caption_param = (
        "            figure=config[\"figures\"][_fid],\n"
        "            caption=lambda wc: (REPORT_DIR / f\"{wc.figure}.rst\").read_text(),\n")
    out = dry_run(lambda t: t.replace("            figure=config[\"figures\"][_fid],\n",
                                      caption_param))
    assert re.search(r"^plot_fig2_cycle\s+1$", out, flags=re.M), out[-3000:]


def test_merge_and_plot_rules_are_local_rules():
    text = {p.name: p.read_text() for p in (ROOT / "workflow" / "rules").glob("*.smk")}
    for smk, rule in (("merge.smk", "rule merge_sweep:"), ("figures.smk", "rule:"),
                      ("figures.smk", "rule animate_climb:"),
                      ("readings.smk", "rule reproduction_table:")):
        body = text[smk].split(rule, 1)[1].split("\nrule", 1)[0]
        assert "localrule: True" in body, (smk, rule)
    assert "caption" not in text["figures.smk"].split("params:", 1)[1].split("log:", 1)[0]


# --------------------------------------------------------------------------------------------
# config: the schema is the authority, config/README.md describes it
# --------------------------------------------------------------------------------------------
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def test_the_schema_fills_the_reproduction_defaults_of_python():
    from dsac.plots.paper import FIGURES
    from dsac.reproduction import WORKFLOW_DEFAULTS, workflow_config

    cfg = S.check_config({"sweeps": {}}, SCHEMA, FIGURES)
    assert cfg["reproduction"] == WORKFLOW_DEFAULTS
    for path in (ROOT / "config" / "config.yaml", TEST_CONFIG):
        raw = yaml.safe_load(path.read_text())
        filled = S.check_config(copy.deepcopy(raw), SCHEMA, FIGURES)["reproduction"]
        assert filled == workflow_config(raw.get("reproduction")), path


def test_config_readme_describes_every_section_and_key():
    readme = (ROOT / "config" / "README.md").read_text()
    schema = yaml.safe_load(SCHEMA.read_text())
    named = {w for code in re.findall(r"`([^`]+)`", readme) for w in re.split(r"[.\s{}:,]+", code)}
    missing = []

    def walk(node, path):
        for name, sub in node.get("properties", {}).items():
            if name not in named:
                missing.append(f"{path}{name}")
            walk(sub, f"{path}{name}.")
        for sub in node.get("patternProperties", {}).values():
            walk(sub, f"{path}<name>.")
        if "$ref" in node:
            walk(schema["$defs"][node["$ref"].split("/")[-1]], path)

    walk(schema, "")
    for name, sub in schema["$defs"].items():
        walk(sub, f"$defs.{name}.")
    assert not missing, missing
    for section in schema["properties"]:
        assert re.search(rf"^## `{section}`", readme, flags=re.M), section
    # every default in the tables is the schema's
    rows = re.findall(r"^\| `([\w<>.]+)` \| ([^|]+?) \|", readme, flags=re.M)
    assert len(rows) > 80, len(rows)
    for path, cell in rows:
        want = _schema_default(schema, path)
        got = None if cell == "—" else yaml.safe_load(cell.strip("`"))
        if isinstance(got, str) and re.fullmatch(r"[-+.\deE]+", got):
            got = float(got)  # YAML 1.1 reads 1e-10 as text
        assert got == want, (path, cell, want)


def _schema_default(schema: dict, path: str):
    """The default of a dotted key path (``<name>``: any entry of a named section or grid)."""

    def deref(node):
        return schema["$defs"][node["$ref"].split("/")[-1]] if "$ref" in node else node

    node = schema
    for part in path.split("."):
        node = deref(node)
        if part.startswith("<"):
            named = node.get("patternProperties") or node["properties"]
            node = next(iter(named.values()))
        else:
            node = node["properties"][part]
    return node.get("default", deref(node).get("default"))


def test_a_bad_config_stops_before_any_job_with_one_line(tmp_path, test_config):
    cfg = copy.deepcopy(test_config)
    cfg["sweeps"]["stability_map"]["grid"]["A"]["num"] = -3
    wd = make_workdir(tmp_path / "bad", cfg)
    proc = snakemake(wd, "--cores", "1")
    assert proc.returncode != 0
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()
             and not ln.startswith("Using ")]  # Snakemake's note on the profiles in use
    assert lines == ["config error: sweeps.stability_map.grid.A.num = -3; allowed: >= 1"], \
        proc.stderr
    assert not (wd / "results").exists()
    cfg = copy.deepcopy(test_config)
    cfg["sweeps"]["omega_bif"]["grid"]["omega"]["stop"] = 20000.0
    wd = make_workdir(tmp_path / "bad2", cfg)
    proc = snakemake(wd, "-n")
    assert proc.returncode != 0
    assert ("config error: sweeps.omega_bif.grid.omega (max) = 20000; allowed: (0, 10000]"
            in proc.stderr)


def test_lint_is_clean():
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--lint"], cwd=ROOT, env=_env(),
                          capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "Lints for" not in out


def test_the_cluster_scripts_are_executable():
    for script in (PROFILES / "cluster-generic" / "status.sh",
                   PROFILES / "cluster-generic" / "cancel.sh", ROOT / "tests" / "local_submit.sh"):
        assert os.access(script, os.X_OK), script
    assert shutil.which("bash")


def test_the_report_in_a_browser(run, test_config, tmp_path):
    """results/report.html in headless chromium: the front page shows the key-numbers table;
    Figures lists every configured figure; the first one's caption names its sweeps' axes and
    fixed parameters as this config has them (dsac.study.describe), its image is decoded and the
    screenshot of the figure view is not blank."""
    from dsac.plots.paper import FIGURES

    steps, shot = _browse(run / "results" / "report.html", tmp_path, "fig3_stability_map.png")
    front = steps["front"]
    assert "Key numbers" in front and "Table I gait (θ, θ′) at release" in front, front[:2000]
    assert re.search(r"θ = -0\.38\d+ rad", front), front[:2000]
    cfg = S.check_config(copy.deepcopy(test_config), ROOT / "workflow/schemas/config.schema.yaml",
                         FIGURES)
    caption = steps["caption"]
    assert "DESCRIPTION" in caption.upper() and "fig3_stability_map" in caption
    from dsac.study.describe import sweep_summary

    for name in ("stability_map", "pd_boundary"):
        assert sweep_summary(S.resolve_sweep(cfg, name)) in " ".join(caption.split()), caption
    assert "A = 0.6, 0.8, 1, 1.2 rad; omega = 15, 37.5, 60 rad/s" in caption
    assert_rendered(steps, shot)
