"""Shared fixtures of the DSAC test suite.

* ``leaps_csv`` / ``leap_rows``: the 60 independent one-leap vectors of
  ``shared/reference/leaps.csv`` (found next to the checkout, ``<checkout>/../shared``, or under
  ``$DSAC_SHARED``); tests that need them are skipped cleanly when the file is absent.
* ``leap_row``: a test taking this argument is parametrized over every CSV row (the first row
  of each case is also in the ``nojit`` subset).
* ``model_of_row`` / ``reference_kwargs_of_row``: a :class:`dsac.Model` / the keyword arguments
  of :func:`dsac.reference.reference_leap` for a CSV row.
* ``leap_tally``: a counter of the statuses drawn by property-based tests, printed in the
  terminal summary (so a run reports which fraction of its random draws were ``ok`` leaps);
  keys in parentheses are notes (e.g. draws that hit a known bug), not statuses.
"""

from __future__ import annotations

import collections
import csv
import math
import os
from pathlib import Path

import pytest

#: The Table I gait of MODEL.md §10 (period-1 fixed point, default reading, release "paper").
GAIT = (-0.387448, 0.371349)
PARAM_COLUMNS = ("A", "gamma", "l_s", "m_s", "L_s", "J_Ls")
READING_COLUMNS = ("leg", "body", "phase_sign", "wall_gap")

_TALLY_KEY = pytest.StashKey[dict]()


def shared_dir() -> Path | None:
    """The shared directory: ``$DSAC_SHARED`` if set, else ``<checkout>/../shared``."""
    candidates = []
    if os.environ.get("DSAC_SHARED"):
        candidates.append(Path(os.environ["DSAC_SHARED"]))
    candidates.append(Path(__file__).resolve().parents[2] / "shared")
    for path in candidates:
        if (path / "reference" / "leaps.csv").is_file():
            return path
    return None


def _read_rows() -> list[dict]:
    shared = shared_dir()
    if shared is None:
        return []
    with (shared / "reference" / "leaps.csv").open(newline="") as f:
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
_NO_CSV = ("shared/reference/leaps.csv not found (looked in $DSAC_SHARED/reference and "
           "<checkout>/../shared/reference)")


def pytest_generate_tests(metafunc):
    if "leap_row" not in metafunc.fixturenames:
        return
    if not _ROWS:
        metafunc.parametrize("leap_row", [pytest.param(None, marks=pytest.mark.skip(reason=_NO_CSV),
                                                       id="no-csv")])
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
    shared = shared_dir()
    if shared is None:
        pytest.skip(_NO_CSV)
    return shared / "reference" / "leaps.csv"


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
    return GAIT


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
