"""The docs cannot go stale: every fenced block of README.md, config/README.md and docs/*.md is
classified (tests/docblocks.py: run, not run with a reason, or not code) and every runnable one
runs here, its output compared with what the doc shows.

Python blocks with ``>>>`` prompts run in-process by doctest; console blocks with ``$ `` prompts
run in bash with this interpreter's ``dsac`` first on PATH. Both run in ``docs_cwd`` (conftest),
where the README's own study has run once (``example_study``), so a snippet reads
``runs/arm_and_mass/...`` as a reader's would.
Output is compared by ``docblocks.matches``: ``...`` for any text, whitespace loose, a number to
the precision written, times masked.
"""

from __future__ import annotations

import doctest
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from docblocks import DOCS, ROOT, Checker, blocks, classify, console_steps, matches  # noqa: E402

#: the README's own study, as conftest's ``example_study`` runs it
EXAMPLE_STUDY = "dsac study config/examples/arm_and_mass.yaml --out runs/arm_and_mass --cores 2"

ALL = [b for doc in DOCS for b in blocks(doc)]
RUN = [b for b in ALL if classify(b)[0] == "run"]

@pytest.mark.nojit
def test_every_block_is_classified():
    kinds = {b.id: classify(b) for b in ALL}
    bad = {k: why for k, (kind, why) in kinds.items() if kind == "unclassified"}
    assert not bad, bad
    count = {k: sum(1 for kind, _ in kinds.values() if kind == k)
             for k in ("run", "not run", "not code")}
    # the README's own study, its snippets, the Python API and the CLI's examples run
    assert count["run"] >= 8, count
    assert all(why.strip() for kind, why in kinds.values() if kind == "not run")


@pytest.mark.nojit
def test_the_readme_shows_the_example_study_as_shipped():
    """The README's copy of config/examples/arm_and_mass.yaml is the file (descriptions aside)."""
    shown = [b for b in blocks("README.md") if b.lang == "yaml" and "arm_map:" in b.text]
    assert len(shown) == 1
    ship = yaml.safe_load((ROOT / "config" / "examples" / "arm_and_mass.yaml").read_text())
    for sweep in ship["sweeps"].values():
        sweep.pop("description", None)
    assert yaml.safe_load(shown[0].text) == ship
    assert any(f"$ {EXAMPLE_STUDY}" in b.text for b in blocks("README.md"))


@pytest.mark.slow  # the blocks read the example study (run once per session)
@pytest.mark.parametrize("block", RUN, ids=[b.id for b in RUN])
def test_block_runs_as_shown(block, example_study, doc_env, monkeypatch):
    folder, proc, _before, _after = example_study
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.args[-1] == EXAMPLE_STUDY
    monkeypatch.chdir(folder.parents[1])
    if classify(block)[1] == "doctest":
        test = doctest.DocTestParser().get_doctest(block.text, {}, block.id, block.doc, block.line)
        runner = doctest.DocTestRunner(checker=Checker())
        report = []
        runner.run(test, out=report.append)
        assert runner.failures == 0, "".join(report)
        return
    for cmd, want in console_steps(block):
        if cmd == EXAMPLE_STUDY:  # run once for the session
            got = proc.stdout
        else:
            got = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True,
                                 env=doc_env, timeout=300).stdout
        assert matches(want, got), (
            f"{block.id}: $ {cmd}\nwanted:\n{want}\ngot:\n{got}")


@pytest.mark.nojit
@pytest.mark.parametrize("want, got, same", [
    ("0.92993", "0.9299336350308827", True),
    ("0.92993", "0.92994", False),         # rounds to another last digit
    ("12", "12", True), ("12", "13", False),  # integers exactly
    ('{"a": 1.5, ...}', '{"a": 1.52, "b": [1, 2]}', True),
    ('{"a": 1.5, ...}', '{"b": 1.5}', False),
    ("done in 34.0 s; in x", "done in 51.27 s; in x", True),  # a time equals any
    ("[0.832, 0.779]", "[0.832,\n 0.779]", True), ("[0.832, 0.779]", "[0.832, 0.78]", False),
    ("-0.38...", "-0.3874482", True), ("exit 2", "exit 1", False),
])
def test_output_comparison(want, got, same):
    assert matches(want, got) is same


@pytest.mark.nojit
def test_architecture_lists_the_layers_of_the_package_docstring():
    """The layer order is stated in dsac/__init__.py (tests/docs/test_layering.py reads it there);
    docs/ARCHITECTURE.md's table of the layers follows it."""
    import re

    import dsac

    order = re.findall(r"^\d+\. :mod:`dsac\.(\w+)`", dsac.__doc__, flags=re.M)
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text()
    table = re.findall(r"^\| (\d+) \| `dsac/(\w+)", text, flags=re.M)
    assert [name for _n, name in table] == order and len(order) >= 9
    assert [int(n) for n, _name in table] == list(range(1, len(order) + 1))
