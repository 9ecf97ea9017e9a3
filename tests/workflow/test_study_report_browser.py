"""A study's report in a real browser: the README's example study (conftest's
``example_study``, computed once per session) gets its report the documented way, ``dsac
study FILE --out DIR -- --report results/report.html``, and headless chromium opens it as
tests/report_drive.js drives a reader (the front page, Figures, a figure's caption, its image).

The report is made in a copy of the study's folder (the folder is shared with other tests: a
report run there would add files and logs they read). Each figure's caption names its sweeps'
axes and fixed parameters (:func:`dsac.study.describe.sweep_summary` of the study's own
config), its image is decoded and the screenshot of the figure view is not blank.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from support import assert_rendered
from support import browse as _browse

# the example study (a minute, shared with tests/test_study.py and tests/test_docs.py, slow
# there too), its report and six chromium runs: over a minute
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
#: the study's command, as the README gives it, with Snakemake's report asked for after --
REPORT = ["dsac", "study", "config/examples/arm_and_mass.yaml", "--cores", "1", "--out"]
#: the study's figures (no figures: section: the generic figure of each sweep) and their sweeps
FIGURES = {"arm_map_regime_map": ("arm_map", "arm_boundary"),
           "mass_line_bifurcation": ("mass_line",), "mass_line_climb_rate": ("mass_line",)}


@pytest.fixture(scope="module")
def study_report(example_study, docs_cwd, doc_env, tmp_path_factory):
    """The example study's folder, copied, with its report: (the folder, its resolved config)."""
    folder, proc, _before, _after = example_study
    assert proc.returncode == 0, proc.stderr[-4000:]
    copy = tmp_path_factory.mktemp("study_report") / "arm_and_mass"
    shutil.copytree(folder, copy, symlinks=True)
    p = subprocess.run([*REPORT, str(copy), "--", "--report", "results/report.html"],
                       capture_output=True, text=True, env=doc_env, cwd=docs_cwd, timeout=600)
    assert p.returncode == 0, p.stderr[-4000:]
    assert "Report created" in p.stderr
    from dsac.plots.paper import FIGURES as REGISTRY
    from dsac.study import check_config

    cfg = yaml.safe_load((copy / "config" / "config.yaml").read_text(encoding="utf-8"))
    return copy, check_config(cfg, SCHEMA, REGISTRY)


@pytest.mark.parametrize("figure", list(FIGURES))
def test_the_study_report_in_a_browser(study_report, figure, tmp_path):
    from dsac.study import resolve_sweep
    from dsac.study.describe import sweep_summary

    folder, cfg = study_report
    assert sorted(cfg["figures"]) == sorted(FIGURES)
    steps, shot = _browse(folder / "results" / "report.html", tmp_path, f"{figure}.png")
    front = " ".join(steps["front"].split())
    assert "A DSAC study (dsac study)" in front and "paper's Sections" not in front, front
    for name in FIGURES:  # the front page lists every figure of the study
        assert f"{name}: {name}.png" in front, front
    caption = " ".join(steps["caption"].split())
    assert "DESCRIPTION" in caption.upper() and f"results/figures/{figure}.png" in caption
    for sweep in FIGURES[figure]:
        assert sweep_summary(resolve_sweep(cfg, sweep)) in caption, caption
    if figure == "arm_map_regime_map":  # the study file's own axes, as the caption prints them
        assert "A = 0.2–1.2 rad (20 values); l_s = 0.6–1.2 (20 values)" in caption
    else:
        assert "m_s = 0.3–0.75 (31 values)" in caption and "l_s = 1," in caption, caption
    assert_rendered(steps, shot)
