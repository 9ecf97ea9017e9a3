"""A profile's resources are the ones in force: Snakemake's own parser and its dry run, for
`snakemake --profile` and `dsac study --profile`, on a copied profile with values found nowhere
else. The rules ask for what a sweep needs (dsac.study.grid.job_resources: memory from the
result size, disk from what the job writes); a profile's set-resources replaces that, its
default-resources fills in the rest. The README and the profiles agree on the numbers.

Dry runs only (nothing is computed): a few seconds each.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from dsac import study as S
from dsac.study import grid

ROOT = Path(__file__).resolve().parents[2]
PROFILES = ROOT / "profiles"
#: a study whose merged sweep holds 3.84 GB of results (8 shards of 480 MB): planned, never run
BIG = {"sweeps": {"big": {"description": "a sweep near the result size limits",
                          "grid": {"omega": {"start": 20.0, "stop": 30.0, "num": 160}},
                          "fixed": {"A": 0.8},
                          "analysis": {"orbit": {"n_maps": 1_000_000, "n_transient": 10}},
                          "shards": 8},
                  "line": {"description": "a small sweep",
                           "grid": {"A": {"start": 0.5, "stop": 1.0, "num": 4}},
                           "analysis": {"classify": {"n_transient": 20, "n_keep": 10}},
                           "shards": 2}},
       "figures": {}, "animation": {"enabled": False}}
#: the user's own requests: per rule (set-resources) and for every other rule
SET = {"sweep_shard": {"mem_mb": 4000, "runtime": 240}}
DEFAULT = {"mem_mb": 777, "runtime": 33, "slurm_account": "acct"}


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def _my_profile(tmp_path: Path, name: str = "cluster-generic", set_resources=SET) -> Path:
    """A copy of profiles/<name> (its scripts too) with the user's own resources."""
    prof = tmp_path / "myprofile"
    shutil.copytree(PROFILES / name, prof)
    cfg = yaml.safe_load((prof / "config.yaml").read_text())
    cfg["default-resources"] = dict(DEFAULT)
    if set_resources:
        cfg["set-resources"] = set_resources
    (prof / "config.yaml").write_text(yaml.safe_dump(cfg))
    return prof


def _pairs(text: str) -> dict[str, str]:
    return dict(kv.split("=", 1) for kv in text.split(", "))


def _jobs(dry_run_stdout: str) -> list[tuple[str, dict[str, str], dict[str, str]]]:
    """(rule, wildcards, resources) of every job a dry run lists."""
    out = []
    for block in re.split(r"^(?=(?:local)?rule \w+:$)", dry_run_stdout, flags=re.M):
        head = re.match(r"(?:local)?rule (\w+):$", block, flags=re.M)
        res = re.search(r"^    resources: (.*)$", block, flags=re.M)
        if not head or not res:
            continue
        wc = re.search(r"^    wildcards: (.*)$", block, flags=re.M)
        out.append((head.group(1), _pairs(wc.group(1)) if wc else {}, _pairs(res.group(1))))
    return out


def _check(jobs, sweeps: dict, set_resources=SET) -> set[str]:
    """Every job asks for what the profile says, where it says it, else its rule's estimate,
    else the profile's default; the names of the rules seen."""
    assert jobs
    seen = set()
    for rule, wc, res in jobs:
        seen.add(rule)
        assert res["slurm_account"] == "acct", (rule, res)  # default-resources reach every job
        if "sweep" in wc and rule.endswith(("sweep_shard", "merge_sweep")):
            base = rule.removeprefix("preset_")
            want = dict(grid.job_resources(sweeps[wc.get("preset")][wc["sweep"]])[base])
        else:
            want = {"mem_mb": DEFAULT["mem_mb"], "runtime": DEFAULT["runtime"]}
        want.update(set_resources.get(rule, {}))
        assert {k: int(res[k]) for k in want} == want, (rule, wc, res)
        assert res.get("disk_mb") != "50000", (rule, res)  # Snakemake's default without inputs
    return seen


def _resolved(config: dict, presets=()) -> dict:
    """{preset or None: {sweep: resolved sweep}} of a checked config."""
    out = {None: {n: S.resolve_sweep(config, n) for n in config["sweeps"]}}
    for p in presets:
        pc = dict(config, preset=p)
        S.check_config(pc, ROOT / "workflow" / "schemas" / "config.schema.yaml")
        out[p] = {n: S.resolve_sweep(pc, n) for n in config["sweeps"]}
    return out


def test_snakemake_profile_set_and_default_resources_are_in_force(tmp_path):
    """`snakemake --profile <a copy of cluster-generic>` on the paper's config, from the
    repository root: sweep_shard gets the profile's 4000 MB / 240 min (the workflow profile
    replaced them with 1000 MB / 60 min), every job the profile's default-resources where its
    rule asks for nothing itself, the rules' estimates elsewhere; no job asks for 50 GB."""
    prof = _my_profile(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--profile", str(prof), "-n",
                           "--forceall"], cwd=ROOT, env=_env(), capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    from dsac.plots.paper import FIGURES
    from dsac.reproduction.presets import PRESETS

    config = S.check_config(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()),
                            ROOT / "workflow" / "schemas" / "config.schema.yaml", FIGURES)
    presets = PRESETS if config["reproduction"]["preset_figures"] else ()
    seen = _check(_jobs(proc.stdout), _resolved(config, presets))
    assert {"sweep_shard", "merge_sweep", "reproduction_claims", "reproduction_basin"} <= seen
    assert f"Using profile {prof} for setting default command line arguments." in proc.stderr
    assert "workflow specific profile" not in proc.stderr


@pytest.mark.parametrize("name", ["cluster-generic", "local"])
def test_dsac_study_profile_set_and_default_resources_are_in_force(tmp_path, name):
    """`dsac study FILE --out DIR --profile <a copy> -- -n`: the same, and the merge of a
    sweep of 3.84 GB asks for memory in proportion (its 2,000 MB would be a third of what
    the merge needs: measured 253 MB + 3.55 x the result size)."""
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump(BIG, sort_keys=False))
    prof = _my_profile(tmp_path, name)
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "dsac", "study", str(study), "--out", str(out),
                           "--profile", str(prof), "--", "-n"], cwd=tmp_path, env=_env(),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    from dsac.plots.paper import FIGURES
    from dsac.study.studyfile import study_config

    config, _ = study_config(study, ROOT / "workflow" / "schemas" / "config.schema.yaml",
                             FIGURES)
    sweeps = _resolved(config)
    jobs = _jobs(proc.stdout)
    assert _check(jobs, sweeps) >= {"sweep_shard", "merge_sweep"}
    shard_bytes, total = grid.shard_nbytes(sweeps[None]["big"])
    # 160 cells x (10^6 maps x 3 floats + 7 bytes of scalars)
    assert (shard_bytes, total) == (480_000_160, 3_840_001_280)
    merge = next(r for rule, wc, r in jobs if rule == "merge_sweep" and wc["sweep"] == "big")
    assert int(merge["mem_mb"]) == 300 + 15361 > 253 + 3.55 * 3840  # 4 x 3,840.00128 MB, up
    assert int(merge["disk_mb"]) == 3841 + 100
    shard = next(r for rule, wc, r in jobs if rule == "sweep_shard" and wc["sweep"] == "big")
    assert int(shard["disk_mb"]) == 481 + 100 and int(shard["mem_mb"]) == 4000  # the profile's
    assert f"Using profile {prof} for setting" in proc.stderr, proc.stderr[-3000:]


def test_without_set_resources_the_rules_ask_for_their_estimate(tmp_path):
    """A profile that sets no per-rule resources: the shard job asks for the estimate from its
    result size (a 480 MB shard: 300 + 2.5 x 480 MB, above the measured 2.3 x), a small
    sweep's jobs the minimum requests."""
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump(BIG, sort_keys=False))
    prof = _my_profile(tmp_path, set_resources=None)
    proc = subprocess.run([sys.executable, "-m", "dsac", "study", str(study), "--out",
                           str(tmp_path / "run"), "--profile", str(prof), "--", "-n"],
                          cwd=tmp_path, env=_env(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = _jobs(proc.stdout)
    got = {(rule, wc.get("sweep")): (int(r["mem_mb"]), int(r["runtime"]), int(r["disk_mb"]))
           for rule, wc, r in jobs if rule in ("sweep_shard", "merge_sweep")}
    assert got == {("sweep_shard", "big"): (1501, 60, 581),
                   ("merge_sweep", "big"): (15661, 15, 3941),
                   ("sweep_shard", "line"): (1000, 60, 101),
                   ("merge_sweep", "line"): (2000, 15, 101)}


def test_job_resources_grow_with_the_result_size():
    """A sweep one cell below the limit the config check allows (4 GiB per sweep): the merge
    asks for more than the measured 253 MB + 3.55 x its results, a shard for more than the
    measured 280 MB + 2.3 x; a small sweep keeps the minimum requests."""
    sweep = S.resolve_sweep(S.check_config(
        {"sweeps": {"s": {"grid": {"omega": {"start": 20.0, "stop": 30.0, "num": 178}},
                          "fixed": {"A": 0.8}, "analysis": {"orbit": {"n_maps": 1_000_000}},
                          "shards": 9}}, "figures": {}, "animation": {"enabled": False}},
        ROOT / "workflow" / "schemas" / "config.schema.yaml"), "s")
    shard, total = grid.shard_nbytes(sweep)
    assert shard <= S.MAX_SHARD_BYTES and total <= S.MAX_SWEEP_BYTES < total + 24_000_008
    res = grid.job_resources(sweep)
    assert res["sweep_shard"]["mem_mb"] == 1501 >= 280 + 2.3 * shard / 1e6
    assert res["merge_sweep"]["mem_mb"] == 17389 >= 253 + 3.55 * total / 1e6
    assert res["merge_sweep"]["disk_mb"] == 4273 + 100 and total == 4_272_001_424
    small = dict(sweep, grid={"omega": {"values": [25.0]}}, shards=1,
                 analysis={**sweep["analysis"], "orbit": {**sweep["analysis"]["orbit"],
                                                          "n_maps": 10}})
    assert grid.job_resources(small) == {
        "sweep_shard": {"mem_mb": 1000, "runtime": 60, "disk_mb": 101},
        "merge_sweep": {"mem_mb": 2000, "runtime": 15, "disk_mb": 101}}


def test_no_workflow_profile_can_replace_a_users_profile():
    """Snakemake loads a workflow profile over any --profile, key by key: there is none (its
    set-resources replaced a user's), and nothing where Snakemake looks for one from the
    repository root (./default, ./profiles/default) or beside the Snakefile."""
    for where in ("default", "profiles/default", "workflow/profiles/default"):
        assert not (ROOT / where).exists(), where


def test_the_cluster_doc_states_the_profiles_default_resources():
    """docs/CLUSTER.md names the default-resources of the cluster profiles, and each cluster
    profile has them (cluster-generic said 10 min where the docs said 15)."""
    section = (ROOT / "docs" / "CLUSTER.md").read_text()
    m = re.search(r"default-resources` \((\d+) MB / (\d+) min", section)
    assert m, section[:2000]
    for name in ("cluster-generic", "slurm"):
        res = yaml.safe_load((PROFILES / name / "config.yaml").read_text())["default-resources"]
        assert (res["mem_mb"], res["runtime"]) == (int(m.group(1)), int(m.group(2))), name
    assert "set-resources" in section and "job_resources" in section
