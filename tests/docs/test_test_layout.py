"""The suite's own layout (tests/README.md): every test file sits in the folder of the part it
tests, and no two test files share a basename (a traceback, a ``-k`` or a doc that names a
file by its basename names one file)."""

from __future__ import annotations

import collections
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
#: the folders of tests/README.md, one per part of the package
FOLDERS = {"kernels", "model", "analysis", "io", "reproduction", "plots", "study", "cli",
           "workflow", "properties", "docs"}


def test_every_test_file_is_in_a_part_folder():
    files = sorted(TESTS.rglob("test_*.py"))
    assert len(files) > 60
    outside = [str(p.relative_to(TESTS)) for p in files
               if p.parent.parent != TESTS or p.parent.name not in FOLDERS]
    assert outside == []


def test_test_file_basenames_are_unique():
    names = collections.Counter(p.name for p in TESTS.rglob("test_*.py"))
    assert {n: k for n, k in names.items() if k > 1} == {}
