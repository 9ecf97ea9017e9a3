"""The report a reader can use: the key-numbers page rendered from the reproduction study's real
claim rows (the default reading, computed here), the front page (workflow/report/workflow.rst)
as Snakemake renders it, the figures in the paper's order, LICENSE and CITATION.cff."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml
from conftest import GAIT
from docutils.core import publish_parts
from jinja2 import Environment

from dsac import Reading
from dsac import reproduction as R
from dsac.study.report import figure_order, git_commit, key_numbers_rst

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = Reading().label()  # "below/folded/s=+1/D=1/paper"


@pytest.fixture(scope="module")
def rows():
    """The claim rows of the default reading (what rule reproduction_claims writes)."""
    (setup,) = R.setups_from_config({"readings": "default", "scales": False})
    assert setup.name == DEFAULT
    return R.check_setup(setup)


def _html(rst: str) -> str:
    html = publish_parts(rst, writer="html")["html_body"]
    assert "system-message" not in html, html  # docutils found nothing to complain about
    return html


def test_key_numbers_from_the_default_reading(rows):
    """The Table I gait, the doublings along omega, A and l_s, and the verdict counts, each as
    the claim rows have them; the data files linked relative to results/."""
    text = key_numbers_rst(rows, DEFAULT, ["sweeps/omega_bif.nc", "reproduction/readings.csv"],
                           "0.1.0", "0123abc")
    by = {r["claim"]: r for r in rows}
    gait = by["table1_p1"]["data"]
    assert gait["z"] == pytest.approx([*GAIT], abs=5e-7)
    assert f"θ = {GAIT[0]} rad, θ′ = {GAIT[1]}" in text
    assert "0.929934 (stable; multipliers -0.8350+0.4093i, -0.8350-0.4093i)" in text
    assert "0.773175 d_wall" in text
    assert by["pd_omega"]["data"]["value"] == pytest.approx(65.1266, abs=1e-4)
    assert "65.1266 rad/s" in text and "1.0052 rad" in text
    assert "period doubling at l_s = 0.9453 (gains stability)" in text
    assert "none as l_s decreases from 1" in text  # l fixed: no doubling
    verdicts = [r["verdict"] for r in rows]
    assert (verdicts.count("agree"), verdicts.count("differ")) == (2, 12)
    assert by["fig3_regions"]["verdict"] == R.VERDICTS[3]  # its P2 cells are inadmissible
    assert ("2 agree, 12 differ, 0 not reproducible, 1 reproduced only by an inadmissible gait "
            "(of 15 claims), both l_s modes") in text
    assert "admissible (friction demand 3.955)" in text
    assert "(l_s mode L_s_fixed: Table I literally, the body length changes)" in text
    assert "(l_s mode l_fixed: the body length kept, the leg lengthened)" in text
    assert "dsac 0.1.0" in text and "commit ``0123abc``" in text
    html = _html(text)
    assert '<a class="reference external" href="sweeps/omega_bif.nc">' in html
    assert html.count("<tr>") == 10 + 16 + 3  # the three tables with their header rows
    # every claim is a row of the second table, with the paper's statement and ours
    for r in rows:
        assert r["verdict"] in text and str(r["paper"]).split()[0] in text


def test_key_numbers_literal_and_preset_side_by_side_and_a_reading_without_rows(rows):
    """With the preset's rows the page has a column for each, the same counts as
    docs/REPRODUCTION.md (of 15 claims for the literal model, of 13 for the preset: its one
    l_s mode), and the preset's l_s row of the other mode says so; a reading with no rows
    says so."""
    fit = [dict(r, setup="paper_fit", verdict="agree") for r in rows
           if not r["claim"].endswith("[l_fixed]")]
    text = key_numbers_rst(rows + fit, DEFAULT, [], "0.1.0", "x")
    assert "and the preset ``paper_fit``" in text
    assert "literal model (below/folded/s=+1/D=1/paper)" in text and "preset paper_fit" in text
    assert ("13 agree, 0 differ, 0 not reproducible, 0 reproduced only by an inadmissible gait "
            "(of 13 claims), l_s mode L_s_fixed") in text
    assert "- (not its l_s mode)" in text
    assert "best of" not in text  # no raw best-of-all-rows headline
    _html(text)
    text = key_numbers_rst(rows, "above/folded/s=-1/D=1/paper", [], "0.1.0", "x")
    assert "- (no rows for this reading)" in text and "- (no claim row)" in text
    _html(text)


def test_figures_sort_in_the_paper_order():
    """The report sorts the Figures category by label text: the labels give the paper's order."""
    ids = ["fig12_time_series", "fig2_cycle", "fig9b_ls_doubling", "fig5b_omega_doubling",
           "fig5_omega_15_30", "fig3_stability_map", "regime_map_A_ls"]
    assert [figure_order(f) for f in ids[:3]] == ["Fig. 12", "Fig. 02", "Fig. 09b"]
    assert sorted(ids, key=figure_order) == [
        "fig2_cycle", "fig3_stability_map", "fig5_omega_15_30", "fig5b_omega_doubling",
        "fig9b_ls_doubling", "fig12_time_series", "regime_map_A_ls"]


def _front_page(files) -> str:
    """workflow/report/workflow.rst as Snakemake renders it (its Jinja environment)."""
    env = Environment(trim_blocks=True, lstrip_blocks=True)
    src = (ROOT / "workflow" / "report" / "workflow.rst").read_text(encoding="utf-8")
    snakemake = SimpleNamespace(config={"model": {"release": "paper"}})
    return env.from_string(src).render(snakemake=snakemake, files=files, categories={})


def test_front_page_opens_with_the_key_numbers_and_lists_the_figures_in_order(tmp_path,
                                                                              monkeypatch):
    """The front page includes the key-numbers page (when the report has it) and then lists
    the figures by their paper label; rendered by docutils from the results folder."""
    figs = [SimpleNamespace(target=f"{f}.png", labels={"paper": figure_order(f), "figure": f})
            for f in ("fig12_time_series", "fig2_cycle", "fig5b_omega_doubling")]
    page = SimpleNamespace(target="key_numbers.rst", labels=None)
    text = _front_page([*figs, page])
    assert ".. include:: results/report/key_numbers.rst" in text
    order = [text.index(f"* Fig. {n}:") for n in ("02", "05b", "12")]
    assert order == sorted(order)
    assert ".. include::" not in _front_page(figs)  # no page yet: no include of a missing file
    (tmp_path / "results" / "report").mkdir(parents=True)
    (tmp_path / "results" / "report" / "key_numbers.rst").write_text(
        "**Key numbers** -- the page\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)  # Snakemake renders in the working directory of the run
    links = "\n".join(f".. _{f.target}: javascript:app.showResultInfo('{f.target}')" for f in figs)
    html = _html(text + "\n" + links + "\n")
    assert html.index("Key numbers") < html.index("Fig. 02") < html.index("Fig. 12")


def test_git_commit(tmp_path):
    """The checked-out commit (40 hex digits) in a checkout; said plainly outside one."""
    assert re.fullmatch(r"[0-9a-f]{40}", git_commit(ROOT))
    assert git_commit(tmp_path) == "not a git checkout"


def test_license_and_citation():
    """LICENSE is MIT as pyproject says; CITATION.cff (CFF 1.2.0) has the keys the format
    requires, the package's version and licence, and the paper under references."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["license"] == "MIT" and project["license-files"] == ["LICENSE"]
    lic = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert lic.startswith("MIT License\n") and "WITHOUT WARRANTY OF ANY KIND" in lic
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert {"cff-version", "message", "title", "authors"} <= set(cff)
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert cff["version"] == project["version"] and cff["license"] == "MIT"
    (paper,) = cff["references"]
    assert {"type", "title", "authors"} <= set(paper) and paper["type"] == "conference-paper"
    assert [a["family-names"] for a in paper["authors"]] == ["Degani", "Choset", "Mason"]
    assert paper["year"] == 2010 and "Local Stability and Bifurcations" in paper["title"]
