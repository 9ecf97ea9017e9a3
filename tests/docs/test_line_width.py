"""Lines stay within 100 characters: the Python sources by ruff's E501 (what ``make lint`` runs),
the Snakemake rules (which ruff does not read) by their length; the one exception is the
generated DOP853 step, named in pyproject.toml's per-file ignores.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MAX_WIDTH = 100
#: the folders of Python source ``make lint`` checks
SOURCES = ("dsac", "tests", "benchmarks", "workflow", "tools")
#: the only file allowed wider lines: tools/gen_rk_step.py writes it
GENERATED = ("dsac/kernels/dop853.py",)


def _ruff() -> str | None:
    """The venv's ruff (next to this Python), else one on PATH."""
    here = Path(sys.executable).parent / "ruff"
    return str(here) if here.is_file() else shutil.which("ruff")


def test_ruff_config_keeps_the_width_check_on():
    lint = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["ruff"]
    assert lint["line-length"] == MAX_WIDTH
    assert "E501" not in lint["lint"].get("ignore", [])
    wide = sorted(f for f, rules in lint["lint"].get("per-file-ignores", {}).items()
                  if "E501" in rules)
    assert wide == sorted(GENERATED)


def test_python_lines_within_width():
    ruff = _ruff()
    if ruff is None:
        pytest.skip("ruff is not installed (make .venv/.dsac-installed installs it)")
    # --ignore-noqa: a noqa comment does not hide a wide line; --no-cache: nothing written
    r = subprocess.run([ruff, "check", "--no-cache", "--ignore-noqa", "--select", "E501",
                        "--line-length", str(MAX_WIDTH), "--output-format", "concise", *SOURCES],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_snakemake_lines_within_width():
    files = [ROOT / "workflow" / "Snakefile", *sorted((ROOT / "workflow").rglob("*.smk"))]
    assert len(files) > 1 and all(f.is_file() for f in files)
    wide = [f"{f.relative_to(ROOT)}:{i}: {len(line)} characters"
            for f in files
            for i, line in enumerate(f.read_text().splitlines(), start=1)
            if len(line) > MAX_WIDTH]
    assert wide == []
