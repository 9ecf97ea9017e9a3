"""Shared fixtures of the DSAC test suite.

* ``leaps_csv`` / ``leap_rows``: the 60 independent one-leap vectors of ``tests/data/leaps.csv``
  (where they come from: ``tests/data/README.md``). The file is part of the repository: when it
  is missing, collection fails; no test that needs it is ever skipped.
* ``leap_row``: a test taking this argument is parametrized over every CSV row (the first row
  of each case is also in the ``nojit`` subset).
* ``model_of_row`` / ``reference_kwargs_of_row``: a :class:`dsac.Model` / the keyword arguments
  of :func:`dsac.reference.reference_leap` for a CSV row.
* ``leap_tally``: a counter of the statuses drawn by property-based tests, printed in the
  terminal summary (so a run reports which fraction of its random draws were ``ok`` leaps);
  keys in parentheses are notes (e.g. draws that hit a known bug), not statuses.
* ``example_study``: the README's own study (``config/examples/arm_and_mass.yaml``) run once per
  session by its command, in a folder ``docs_cwd`` whose ``config`` links to the repository's;
  ``tests/study/test_study.py`` and ``tests/docs/test_docs.py`` read it.
"""

from __future__ import annotations

import collections
import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import support

#: The Table I gait of docs/MODEL.md §10 (period-1 fixed point, default reading, release "paper").
GAIT = (-0.387448, 0.371349)
#: The gait to four digits: docs/MODEL.md §10's one-leap check and the README start there.
GAIT_4 = (round(GAIT[0], 4), round(GAIT[1], 4))
PARAM_COLUMNS = ("A", "gamma", "l_s", "m_s", "L_s", "J_Ls")
READING_COLUMNS = ("leg", "body", "phase_sign", "wall_gap")

_TALLY_KEY = pytest.StashKey[dict]()


#: The independent one-leap vectors (tests/data/README.md), inside the repository.
LEAPS_CSV = Path(__file__).resolve().parent / "data" / "leaps.csv"


def _read_rows() -> list[dict]:
    with LEAPS_CSV.open(newline="") as f:  # a missing file is an error, never a skip
        rows = list(csv.DictReader(f))
    out = []
    for i, row in enumerate(rows):
        r = dict(row)
        r["index"] = i
        for k in (*PARAM_COLUMNS, "wall_gap", "theta0", "theta_dot0", "theta1", "theta_dot1",
                  "climb", "flight_time"):
            r[k] = float(row[k])
        r["phase_sign"] = int(row["phase_sign"])
        out.append(r)
    return out


_ROWS = _read_rows()


def pytest_configure(config):
    """The compile notice (dsac/kernels/cache.py) is said, once, at a process's first kernel
    compilation when a command asks for it. In the test process that first compilation depends
    on which test runs first (a cold cache in CI), and in-process command tests assert their
    stderr: decide it here, for this process, as a library's (tests/cli/test_compile_notice.py
    tests the notice in its own processes)."""
    from dsac.kernels import cache

    cache._CompileNotice.said = True


def pytest_generate_tests(metafunc):
    if "leap_row" not in metafunc.fixturenames:
        return
    params, seen = [], set()
    for r in _ROWS:
        marks = []
        if r["case"] not in seen:  # the first row of each case runs without the JIT too
            seen.add(r["case"])
            marks.append(pytest.mark.nojit)
        params.append(pytest.param(r, marks=marks, id=f"{r['index']:02d}-{r['case']}"))
    metafunc.parametrize("leap_row", params)


@pytest.fixture(scope="session")
def leaps_csv() -> Path:
    """Path of ``tests/data/leaps.csv``."""
    return LEAPS_CSV


@pytest.fixture(scope="session")
def leap_rows(leaps_csv) -> list[dict]:
    """All CSV rows, numbers converted (``index`` is the row number)."""
    return _ROWS


def _model_of_row(row, **options):
    from dsac import Model, Options, Params, Reading

    params = Params(**{k: row[k] for k in PARAM_COLUMNS})
    reading = Reading(leg=row["leg"], body=row["body"], phase_sign=row["phase_sign"],
                      wall_gap=row["wall_gap"], release=options.pop("release", "paper"))
    return Model(params, reading, Options(**options))


def _reference_kwargs_of_row(row) -> dict:
    kw = {k: row[k] for k in PARAM_COLUMNS}
    kw.update({k: row[k] for k in READING_COLUMNS})
    return kw


@pytest.fixture(scope="session")
def model_of_row():
    """``model_of_row(row, release=..., **options)`` -> :class:`dsac.Model` of a CSV row."""
    return _model_of_row


@pytest.fixture(scope="session")
def reference_kwargs_of_row():
    """``reference_kwargs_of_row(row)`` -> parameters and reading for ``reference_leap``."""
    return _reference_kwargs_of_row


@pytest.fixture(scope="session")
def gait() -> tuple[float, float]:
    """``GAIT``, the Table I gait (theta, theta') in (rad, rad per unit time)."""
    return GAIT


@pytest.fixture(scope="session")
def gait_4() -> tuple[float, float]:
    """``GAIT_4``, the gait to four digits (-0.3874, 0.3713)."""
    return GAIT_4


@pytest.fixture(scope="session")
def leap_tally(request) -> dict:
    """Counter of statuses drawn by property tests, keyed by test name."""
    return request.config.stash.setdefault(_TALLY_KEY, collections.defaultdict(collections.Counter))


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    tally = config.stash.get(_TALLY_KEY, None)
    if not tally:
        return
    terminalreporter.section("property-test draws")
    for name, counts in sorted(tally.items()):
        draws = {k: v for k, v in counts.items() if not k.startswith("(")}
        notes = {k: v for k, v in counts.items() if k.startswith("(")}
        n = sum(draws.values())
        frac = draws.get("ok", 0) / n if n else math.nan
        rest = ", ".join(f"{k} {v}" for k, v in sorted(draws.items()) if k != "ok")
        note = ", ".join(f"{k} {v}" for k, v in sorted(notes.items()))
        if n == 0:  # a tally of notes only (e.g. faults injected)
            terminalreporter.write_line(f"{name}: {note}")
            continue
        terminalreporter.write_line(f"{name}: {n} draws, ok fraction {frac:.3f}"
                                    + (f" (others: {rest})" if rest else "")
                                    + (f"; {note}" if note else ""))


def pytest_collection_modifyitems(config, items):
    """Tests marked ``slurm`` need the single-node SLURM that ``make test-slurm`` starts: an
    ordinary run (``make test``, plain ``pytest``) deselects them; a -m that names ``slurm``
    decides for itself."""
    if "slurm" in (config.option.markexpr or ""):
        return
    slurm = [item for item in items if item.get_closest_marker("slurm")]
    if slurm:
        config.hook.pytest_deselected(items=slurm)
        items[:] = [item for item in items if not item.get_closest_marker("slurm")]


ROOT = Path(__file__).resolve().parents[1]
#: the command of the README's own study, as the README gives it
EXAMPLE_STUDY = "dsac study config/examples/arm_and_mass.yaml --out runs/arm_and_mass --cores 2"


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file under ``folder``: (size, mtime in ns)."""
    if not folder.exists():
        return {}
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*") if p.is_file()}


def _doc_env() -> dict[str, str]:
    """The environment a doc's command runs in: this interpreter's ``dsac`` first on PATH."""
    bindir = str(Path(sys.executable).parent)
    return {**os.environ, "PATH": bindir + os.pathsep + os.environ.get("PATH", ""),
            "PYTHONPATH": str(ROOT)}


@pytest.fixture(scope="session")
def doc_env() -> dict[str, str]:
    """The environment a doc's command runs in (``_doc_env``)."""
    return _doc_env()


def _results_and_config() -> tuple[dict, bytes]:
    return _snapshot(ROOT / "results"), (ROOT / "config" / "config.yaml").read_bytes()


@pytest.fixture(scope="session")
def docs_cwd(tmp_path_factory) -> Path:
    """The folder the docs' commands and snippets run in: ``config`` links to the repository's."""
    cwd = tmp_path_factory.mktemp("docs_cwd")
    (cwd / "config").symlink_to(ROOT / "config")
    return cwd


@pytest.fixture(scope="session")
def example_study(docs_cwd):
    """``EXAMPLE_STUDY`` run in ``docs_cwd``: (its folder, the finished process, whose
    ``args[-1]`` is the command, a snapshot of the repository's results/ and
    config/config.yaml before, and after)."""
    before = _results_and_config()
    proc = subprocess.run(["bash", "-c", EXAMPLE_STUDY], capture_output=True, text=True,
                          env=_doc_env(), timeout=900, cwd=docs_cwd)
    return docs_cwd / "runs" / "arm_and_mass", proc, before, _results_and_config()


@pytest.fixture(scope="session")
def reliability_tally(leap_tally):
    """Bind ``support.TALLY`` (what ``support.count`` adds to) to the terminal summary's
    section of faults injected and bad inputs tried."""
    support.TALLY = leap_tally[support.RELIABILITY]


@pytest.fixture(scope="module")
def figures():
    from dsac.plots.paper import FIGURES

    return FIGURES


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    """The 'm' sweep of ``support.tiny_config`` in 2 shards, written to disk, and the same sweep
    in one piece."""
    from dsac import io
    from dsac import study as S

    d = tmp_path_factory.mktemp("shards")
    cfg = support.checked(support.tiny_config(2))
    sw = S.resolve_sweep(cfg, "m")
    paths = []
    for i in range(2):
        p = d / f"shard~{i}.nc"
        io.write_dataset(S.run_shard(sw, i), p)
        paths.append(p)
    whole = S.run_shard(sw, 0, 1)
    return sw, paths, whole, d
