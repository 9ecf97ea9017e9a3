"""Attacks on the workflow's settings and environment: a profile's per-rule request for a rule
the workflow does not have (Snakemake ignored it without a word, so the jobs asked for the
defaults), and a ``NUMBA_NUM_THREADS`` numba cannot start with (a 37-line traceback from its
import, in the command and in the workflow's parse). Each is one line and a non-zero exit,
before any work.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]


def _env(**extra: str) -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env.update(extra)
    return env


def _lines(text: str) -> list[str]:
    """What a run says beyond Snakemake's note on the profile in use."""
    return [ln for ln in text.splitlines() if ln and not ln.startswith("Using profile")]


@pytest.mark.parametrize(("key", "value"), [
    ("set-resources", {"sweep_shards": {"mem_mb": 4000}}),   # a typo of sweep_shard
    ("set-threads", {"merge_sweeps": 2}),
])
def test_a_profile_naming_a_rule_the_workflow_lacks_is_refused(tmp_path, key, value):
    """A profile whose per-rule requests name no rule of the workflow: one line naming the
    key and the rule, exit 1, no job planned; with the rule's right name the dry run goes on
    and the request is in force."""
    prof = tmp_path / "myprofile"
    shutil.copytree(ROOT / "profiles" / "local", prof)
    cfg = yaml.safe_load((prof / "config.yaml").read_text())
    (prof / "config.yaml").write_text(yaml.safe_dump({**cfg, key: value}))
    cmd = [sys.executable, "-m", "snakemake", "--profile", str(prof), "-n",
           "results/sweeps/pd_boundary.nc"]
    proc = subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
    rule = next(iter(value))
    assert proc.returncode == 1
    assert _lines(proc.stderr) == [
        f"dsac: error: {key} names the rule {rule!r}, which this workflow does not have; "
        "allowed: a rule of `snakemake --list-rules` (sweep_shard, merge_sweep, ...)"]
    assert "rule sweep_shard" not in proc.stdout
    (prof / "config.yaml").write_text(yaml.safe_dump({**cfg, key: {rule[:-1]: value[rule]}}))
    proc = subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    if key == "set-resources":
        assert "mem_mb=4000" in proc.stdout


@pytest.mark.parametrize("value", ["0", "-1", "abc", "1.5", ""])
def test_a_numba_thread_count_numba_cannot_use_is_one_line(tmp_path, value):
    """NUMBA_NUM_THREADS=0 (or below, or not an integer): `dsac classify` and the workflow's
    parse say so in one line naming the variable (the command exits 2, Snakemake 1); a
    positive count runs as without it."""
    want = (f"dsac: error: environment variable NUMBA_NUM_THREADS = {value!r}; allowed: a "
            "positive integer (numba's thread count), or unset")
    env = _env(NUMBA_NUM_THREADS=value)
    proc = subprocess.run([sys.executable, "-m", "dsac", "classify", "--json"], env=env,
                          capture_output=True, text=True, timeout=300)
    assert (proc.returncode, proc.stderr.splitlines(), proc.stdout) == (2, [want], "")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert (proc.returncode, _lines(proc.stderr)) == (1, [want])


def test_a_positive_numba_thread_count_gives_the_same_numbers():
    base = subprocess.run([sys.executable, "-m", "dsac", "classify", "--json"], env=_env(),
                          capture_output=True, text=True, timeout=300)
    one = subprocess.run([sys.executable, "-m", "dsac", "classify", "--json"],
                         env=_env(NUMBA_NUM_THREADS="1"), capture_output=True, text=True,
                         timeout=300)
    assert base.returncode == one.returncode == 0 and one.stderr == ""
    assert one.stdout == base.stdout and '"regime"' in base.stdout
