"""Every marked number of docs/REPRODUCTION.md is the workflow's: a number followed by a marker
``<!--@FILE|col=value,col=value|COLUMN-->`` must equal, at the precision it is written with,
COLUMN of the one row of FILE whose columns match (or a number in that cell's text);
``<!--@FILE#count|col=value,...-->`` the number of matching rows (``col^=text``: the column
starts with text). FILE names a CSV of tests/data/reproduction/ (``readings``, ``search``,
``neimark_sacker``; gzipped): the workflow's own outputs, checked in, and
:func:`test_the_copy_is_what_the_code_writes` proves the copy is what the code writes for the
default reading. COLUMN may end in ``*100`` (a percentage) or be ``abs(...)``. A marker that
names no row, or several, fails. A block between ``<!--@matrix search-->`` and
``<!--@end-->`` must be :func:`dsac.reproduction.search.search_matrix` of search.csv.

After ``make paper`` (or ``snakemake readings``), refresh the copies with
``.venv/bin/python tests/test_doc_numbers.py results/reproduction``.
"""

from __future__ import annotations

import csv
import gzip
import io
import math
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "reproduction"
DOCS = (ROOT / "docs" / "REPRODUCTION.md",)
#: a number (sign, digits, decimals, exponent) right before a marker
MARK = re.compile(r"([−+-]?\d[\d,]*(?:\.\d+)?(?:[eE][−+-]?\d+)?)\s*(?:%\s*)?"
                  r"(?:\*\*)?<!--@(\w+)(#count)?\|([^|>]*)(?:\|([^>]*?))?-->")
NUMBER = re.compile(r"[−+-]?\d+(?:\.\d+)?(?:e[−+-]?\d+)?")


def _rows(name: str) -> list[dict]:
    with gzip.open(DATA / f"{name}.csv.gz", "rt", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _holds(r: dict, cond: str) -> bool:
    k, _sep, v = cond.partition("=")
    if k.endswith("^"):
        return str(r.get(k[:-1].strip(), "")).startswith(v.strip())
    return r.get(k.strip()) == v.strip()


def _select(rows: list[dict], where: str) -> list[dict]:
    conds = [c for c in where.split(",") if c.strip()]
    return [r for r in rows if all(_holds(r, c) for c in conds)]


def _num(text: str) -> float:
    return float(text.replace("−", "-").replace(",", ""))


def _decimals(text: str) -> int:
    t = text.replace("−", "-").lower().split("e")[0]
    return len(t.split(".")[1]) if "." in t else 0


def matches(written: str, cell: str, column: str) -> bool:
    """The number as written equals the cell's number (or one in the cell's text) rounded to
    the written precision; ``column`` ``*100`` scales, ``abs(..)`` drops the sign."""
    want = _num(written)
    scale = 100.0 if column.endswith("*100") else 1.0
    take_abs = column.startswith("abs(")
    nd = _decimals(written)
    exp = "e" in written.lower()
    for m in [cell] if _is_number(cell) else NUMBER.findall(cell):
        v = _num(m) * scale
        v = abs(v) if take_abs else v
        if exp and math.isclose(v, want, rel_tol=0.5 * 10 ** -nd):
            return True
        if not exp and round(v, nd) == want:
            return True
    return False


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def column_of(column: str) -> str:
    c = column.strip().removesuffix("*100")
    return c[4:-1] if c.startswith("abs(") else c


def check(text: str) -> list[str]:
    """The markers of ``text`` whose number the data do not give (one line each)."""
    bad = []
    tables: dict[str, list[dict]] = {}
    for m in MARK.finditer(text):
        written, name, count, where, column = m.groups()
        rows = tables.setdefault(name, _rows(name))
        sel = _select(rows, where)
        if count:
            if _num(written) != len(sel):
                bad.append(f"{m.group(0)}: {len(sel)} rows match")
            continue
        if len(sel) != 1:
            bad.append(f"{m.group(0)}: {len(sel)} rows match, not 1")
            continue
        col = column_of(column or "value")
        if col not in sel[0]:
            bad.append(f"{m.group(0)}: no column {col!r}")
        elif not matches(written, sel[0][col], column or "value"):
            bad.append(f"{m.group(0)}: the data say {sel[0][col]!r}")
    return bad


def search_table() -> list[dict]:
    """search.csv as :func:`dsac.reproduction.search.search_table` returns it (typed)."""
    out = []
    for r in _rows("search"):
        d = dict(r)
        for k in ("leg_com", "J_Bs", "omega_scale", "pd_error"):
            d[k] = float(d[k])
        for k in ("rank", "agree", "partial", "differ", "not_reproducible", "inadmissible",
                  "claims"):
            d[k] = int(d[k])
        out.append(d)
    return out


def check_matrix(text: str) -> list[str]:
    from dsac.reproduction.search import search_matrix

    blocks = re.findall(r"<!--@matrix search-->\n(.*?)<!--@end-->", text, re.S)
    want = search_matrix(search_table()).strip()
    return [f"matrix block {i} is not search_matrix(search.csv)"
            for i, b in enumerate(blocks) if b.strip() != want]


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_marked_number_is_the_data(doc):
    text = doc.read_text(encoding="utf-8")
    assert len(MARK.findall(text)) >= 40, "the doc lost its markers"
    assert check(text) == []
    assert text.count("<!--@matrix search-->") == 1 and check_matrix(text) == []


def test_a_wrong_number_is_caught():
    """The checker fails a number the data do not give, a marker naming no row, a wrong count,
    and accepts the same numbers written right."""
    r = _select(_rows("readings"), "setup=paper_fit,claim=climb_jump")[0]
    jump = float(r["value"]) * 100
    ok = f"+{jump:.1f} %<!--@readings|setup=paper_fit,claim=climb_jump|value*100-->"
    assert check(ok) == []
    wrong = f"+{jump + 1:.1f} %<!--@readings|setup=paper_fit,claim=climb_jump|value*100-->"
    assert len(check(wrong)) == 1
    assert len(check("1.0<!--@readings|setup=nothing,claim=table1_p1|value-->")) == 1
    n = len(_rows("search"))
    assert check(f"{n}<!--@search#count|-->") == []
    assert len(check(f"{n + 1}<!--@search#count|-->")) == 1
    # a number inside a cell's text, at the precision written
    assert matches("0.7732", "stable P1 at theta=-0.3874, climb 0.7732", "ours")
    assert not matches("0.7733", "stable P1 at theta=-0.3874, climb 0.7732", "ours")


def test_the_copy_is_what_the_code_writes(default_rows, tmp_path):
    """tests/data/reproduction/readings.csv holds, for the default reading, the rows the code
    writes now (every column, as rule reproduction_table writes them): the copy cannot drift
    from the code without this test failing."""
    from dsac import reproduction as R

    R.write_csv(default_rows, tmp_path / "readings.csv")
    with open(tmp_path / "readings.csv", newline="", encoding="utf-8") as f:
        fresh = list(csv.DictReader(f))
    setup = fresh[0]["setup"]
    copy = _select(_rows("readings"), f"setup={setup}")
    assert len(copy) == len(fresh) == 15
    assert copy == fresh


@pytest.fixture(scope="module")
def default_rows():
    from dsac import reproduction as R

    (setup,) = R.setups_from_config({"readings": "default", "scales": False})
    return R.check_setup(setup)


def refresh(results: Path) -> None:
    """Copy the workflow's reproduction CSVs into tests/data/reproduction/ (gzip, no time
    stamp: the same CSV gives the same bytes)."""
    DATA.mkdir(parents=True, exist_ok=True)
    for name in ("readings", "search", "neimark_sacker"):
        src = results / f"{name}.csv"
        if src.exists():
            buf = io.BytesIO()
            with gzip.GzipFile(fileobj=buf, mode="wb", mtime=0) as g:
                g.write(src.read_bytes())
            (DATA / f"{name}.csv.gz").write_bytes(buf.getvalue())


if __name__ == "__main__":
    refresh(Path(sys.argv[1]))


def test_paper_fit_climb_jump_is_a_hysteresis_not_the_grid():
    """docs/REPRODUCTION.md §3: the preset's +39 % climb-rate jump is there at 1.0005 omega_pd
    already (a P2 far from the P1), and that P2 stays stable down to a fold at 24.36 rad/s,
    below the doubling at 25.00: P1 and P2 coexist (hysteresis)."""
    from dsac.analysis import classify, follow
    from dsac.reproduction import get_preset

    fit = get_preset("paper_fit")
    below = classify(fit.model(omega=25.0 * 0.999), n_transient=1500, n_keep=200)
    above = classify(fit.model(omega=25.0 * 1.0005), n_transient=1500, n_keep=200)
    assert below.period == 1 and below.climb_per_leap == pytest.approx(0.4988, abs=1e-3)
    assert above.period == 2 and above.climb_per_leap == pytest.approx(0.677, abs=1e-3)
    assert sorted(above.attractor.orbit[:, 0]) == pytest.approx([-0.702, 0.108], abs=2e-3)
    assert below.attractor.z[0] == pytest.approx(-0.2575, abs=1e-4)
    c = follow(lambda w: fit.model(omega=w), 25.0 * 1.0005, 24.0, above.attractor.z, 13, 1e-2,
               period=2)
    (b,) = c.boundaries
    assert b["kind"] == "fold" and b["value"] == pytest.approx(24.36, abs=0.015)
    assert all(p.stable for v, p in zip(c.values, c.points, strict=True) if v > 24.4)


def test_key_numbers_page_has_the_docs_counts():
    """The key-numbers page, rendered from the same rows (the copy of readings.csv), states the
    counts docs/REPRODUCTION.md marks: the literal model's of 15 rows, paper_fit's of 13 and
    its search rank among 560."""
    from dsac.study.report import key_numbers_rst

    rows = _rows("readings")
    text = key_numbers_rst(rows, "below/folded/s=+1/D=1/paper", [], "0.1.0", "x")
    lit = _select(rows, "setup=below/folded/s=+1/D=1/paper")
    n = {v: sum(r["verdict"] == v for r in lit) for v in ("agree", "differ")}
    assert f"{n['agree']} agree, {n['differ']} differ" in text and "(of 15 claims)" in text
    best = _select(_rows("search"), "rank=1")[0]
    assert (f"{best['agree']} agree, {best['differ']} differ, {best['not_reproducible']} not "
            f"reproducible, {best['inadmissible']} reproduced only by an inadmissible gait "
            f"(of 13 claims), l_s mode L_s_fixed; search rank 1 of "
            f"{len(_rows('search'))} scored setups") in text
    assert "the preset paper_fit is it" in text
