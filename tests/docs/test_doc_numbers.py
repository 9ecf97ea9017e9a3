"""Every marked number of docs/REPRODUCTION.md is the workflow's: a number followed by a marker
``<!--@FILE|col=value,col=value|COLUMN-->`` must equal, at the precision it is written with,
COLUMN of the one row of FILE whose columns match (or a number in that cell's text);
``<!--@FILE#count|col=value,...-->`` the number of matching rows (``col^=text``: the column
starts with text; ``col<number``, ``col>number``: compares);
``<!--@FILE#max|col=value,...|COLUMN-->`` (or ``#min``) the largest (smallest) COLUMN of the
matching rows. FILE names a CSV of tests/data/reproduction/ (``readings``, ``search``,
``neimark_sacker``, ``resonance_1to2``; ``torus``, ``basin``, ``maps``: summaries of the
NetCDF files, :func:`torus_summary`, :func:`basin_summary`, :func:`maps_summary`; gzipped):
the workflow's own outputs, checked in, and
:func:`test_the_copy_is_what_the_code_writes` proves the copy is what the code writes for the
default reading (tests/docs/test_doc_numbers_routes.py does so for the other copies). COLUMN may
end in ``*100`` (a percentage) or be ``abs(...)``. A marker that names no row, or several,
fails. In a table row the marker's bars are written ``\\|`` (GitHub
would split the cell at a bare one). A block between ``<!--@matrix search-->`` and
``<!--@end-->`` must be :func:`dsac.reproduction.search.search_matrix` of search.csv.

After ``make paper`` (or ``snakemake readings``, the rules reproduction_ns,
reproduction_resonance, reproduction_analogue, reproduction_basin, reproduction_maps and
results/presets/paper_fit/sweeps/{omega_bif,ls_bif}.nc), refresh the copies with
``.venv/bin/python tests/docs/test_doc_numbers.py results/reproduction``.
"""

from __future__ import annotations

import csv
import gzip
import io
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "reproduction"
DOCS = (ROOT / "docs" / "REPRODUCTION.md",)
#: a number (sign, digits, decimals, exponent) right before a marker
MARK = re.compile(r"([−+-]?\d[\d,]*(?:\.\d+)?(?:[eE][−+-]?\d+)?)\s*(?:%\s*)?"
                  r"(?:\*\*)?<!--@(\w+)(#count|#max|#min)?\\?\|([^|>\\]*)(?:\\?\|([^>]*?))?-->")
NUMBER = re.compile(r"[−+-]?\d+(?:\.\d+)?(?:e[−+-]?\d+)?")


def _rows(name: str) -> list[dict]:
    with gzip.open(DATA / f"{name}.csv.gz", "rt", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _holds(r: dict, cond: str) -> bool:
    if "=" not in cond and ("<" in cond or ">" in cond):  # col<number, col>number
        k, op, v = re.split(r"([<>])", cond, maxsplit=1)
        cell = r.get(k.strip(), "")
        if not _is_number(cell):
            return False
        return _num(cell) < _num(v) if op == "<" else _num(cell) > _num(v)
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
        if count == "#count":
            if _num(written) != len(sel):
                bad.append(f"{m.group(0)}: {len(sel)} rows match")
            continue
        if count:
            got = _extreme(sel, column or "value", max if count == "#max" else min)
            if got is None or not matches(written, repr(got), "value"):
                bad.append(f"{m.group(0)}: the data say {got!r}")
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


def _extreme(rows: list[dict], column: str, pick) -> float | None:
    """max or min over ``rows`` of ``column`` (scaled, abs as :func:`matches`), None if none."""
    col = column_of(column)
    vals = [_num(r[col]) for r in rows if _is_number(r.get(col, ""))]
    vals = [v for v in vals if not math.isnan(v)]
    vals = [abs(v) if column.strip().startswith("abs(") else v for v in vals]
    scale = 100.0 if column.strip().endswith("*100") else 1.0
    return pick(vals) * scale if vals else None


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
    writes (every column, as rule reproduction_table writes them): the copy cannot drift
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
    for name in ("readings", "search", "neimark_sacker", "resonance_1to2", "resonance_curves"):
        src = results / f"{name}.csv"
        if src.exists():
            _write_gz(DATA / f"{name}.csv.gz", src.read_bytes())
    for name, summary in (("torus", torus_summary), ("basin", basin_summary),
                          ("maps", maps_summary)):
        if (results / f"{name}.nc").exists():
            _write_gz(DATA / f"{name}.csv.gz", summary(results / f"{name}.nc").encode())
    for sweep in PRESET_SWEEPS:  # the preset's Fig. 4 and Fig. 8 sweeps
        nc = results.parent / "presets" / "paper_fit" / "sweeps" / f"{sweep}.nc"
        if nc.exists():
            _write_gz(DATA / f"paper_fit_{sweep}.csv.gz", sweep_summary(nc).encode())


#: the preset sweeps whose figures docs/REPRODUCTION.md §7 describes
PRESET_SWEEPS = ("omega_bif", "ls_bif")


def sweep_summary(nc: Path) -> str:
    """A 1-D sweep's NetCDF as rows (what, value): the range of the swept parameter over the
    cells whose orbit has period 2, whose orbit ran in full, whose orbit was ``blocked``, the
    leaps before the failure there (min, max), one blocked cell's value and leaps, and the
    resolved sweep (``sweep_config``, JSON) a test reruns that cell with."""
    import xarray as xr

    with xr.open_dataset(nc) as ds:
        (p,) = [d for d in ds["orbit_n_ok"].dims]
        v, n = ds[p].values, ds["orbit_n_ok"].values
        names = ds["orbit_status"].attrs["flag_meanings"].split()
        blocked = ds["orbit_status"].values == names.index("blocked")
        rows = []
        for what, sel in (("period 2", ds["period"].values == 2), ("full orbit", n == n.max()),
                          ("blocked", blocked)):
            rows += [[f"{what} {p} min", float(v[sel].min())],
                     [f"{what} {p} max", float(v[sel].max())]]
        rows += [["blocked leaps min", int(n[blocked].min())],
                 ["blocked leaps max", int(n[blocked].max())]]
        k = int(np.flatnonzero(blocked)[0])
        rows += [[f"blocked cell {p}", float(v[k])], ["blocked cell leaps", int(n[k])],
                 ["sweep_config", ds.attrs["sweep_config"]]]
    return _csv(("what", "value"), rows)


def _csv(header: tuple[str, ...], rows: list[list]) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow([f"{v:.6g}" if isinstance(v, float | np.floating) else str(v) for v in row])
    return out.getvalue()


def basin_summary(nc: Path) -> str:
    """results/reproduction/basin.nc as rows (blocked_depth, what, value): the percentage of
    the window per outcome, the leaps to converge (min, median, max over the converged
    cells), and two sample cells per depth (``cell i j``: theta_dot index i, theta index j;
    value the outcome's name) for a test to recompute."""
    import xarray as xr

    rows = []
    with xr.open_dataset(nc) as ds:
        names = ds["outcome"].attrs["flag_meanings"].split()
        for b, bd in enumerate(ds["blocked_depth"].values):
            o, n = ds["outcome"].values[b], ds["n_leaps"].values[b]
            for code, name in enumerate(names):
                rows.append([float(bd), f"percent {name}", float((o == code).mean() * 100)])
            conv = n[o == 0]
            td = ds["theta_dot"].values
            cols = [td[o[:, j] == 0] for j in range(o.shape[1])]
            for name, j in (("first", 0), ("last", -1)):  # the band's middle at each edge
                if cols[j].size:
                    rows.append([float(bd), f"gait theta_dot mid at theta {name}",
                                 float((cols[j].min() + cols[j].max()) / 2)])
            widths = [c.max() - c.min() for c in cols if c.size]
            if widths:
                rows.append([float(bd), "gait theta_dot width median", float(np.median(widths))])
            for what, f in (("min", np.min), ("median", np.median), ("max", np.max)):
                rows.append([float(bd), f"leaps {what}", float(f(conv))])
            for code in sorted(set(np.unique(o)) & {0, 3, 4})[:2]:
                i, j = (int(k[0]) for k in np.nonzero(o == code))
                rows.append([float(bd), f"cell {i} {j}", names[code]])
    return _csv(("blocked_depth", "what", "value"), rows)


def maps_summary(nc: Path) -> str:
    """results/reproduction/maps.nc as rows (what, value): the counts and quantiles §4 quotes
    (over the stable-P1 cells of the paper release), and one sample cell (``cell A omega``)
    for a test to recompute."""
    import xarray as xr

    with xr.open_dataset(nc) as ds:
        r, cv = ds["regime"].values, ds["contact_vs_paper"].values
        f, top = ds["friction_demand"].values, ds["max_lambda_n"].values
        lr = ds["lambda_n_release"].values
        cvn = ds["contact_vs_paper"].attrs["flag_meanings"].split()
        s = r == 1
        fin = f[s][np.isfinite(f[s])]
        rows = [["stable_p1 cells", int(s.sum())]]
        rows += [[f"stable_p1 cells {n}", int((s & (cv == k)).sum())] for k, n in enumerate(cvn)]
        rows += [["friction p10", float(np.percentile(fin, 10))],
                 ["friction p90", float(np.percentile(fin, 90))],
                 ["friction below 1 cells", int((fin < 1).sum())],
                 ["pulled stable_p1 cells", int((top[s] >= 0).sum())],
                 ["lambda_n_release median same_stable", float(np.median(lr[cv == 0]))],
                 ["lambda_n_release median paper_only_stable", float(np.median(lr[cv == 2]))]]
        A, W = ds["A"].values, ds["omega"].values
        low = np.argwhere(s & (f < 1))
        rows += [[f"friction below 1 {k} {q.__name__}", float(q(v[low[:, c]]))]
                 for k, v, c in (("A", A, 0), ("omega", W, 1)) for q in (np.min, np.max)]
        for j, w in enumerate(W):  # the largest A stable with both releases, per omega
            both = A[cv[:, j] == 0]
            rows.append([f"same_stable max A at omega {w:.6g}",
                         float(both.max()) if both.size else math.nan])
        i, j = np.argwhere(s & np.isfinite(f))[len(fin) // 2]
        a, w = float(ds["A"].values[i]), float(ds["omega"].values[j])
        rows += [[f"cell {a:.6g} {w:.6g} regime", int(r[i, j])],
                 [f"cell {a:.6g} {w:.6g} friction", float(f[i, j])]]
    return _csv(("what", "value"), rows)


def _write_gz(path: Path, data: bytes) -> None:
    buf = io.BytesIO()
    with gzip.GzipFile(fileobj=buf, mode="wb", mtime=0) as g:
        g.write(data)
    path.write_bytes(buf.getvalue())


#: torus.nc's per-omega variables the summary keeps (the map points and spectra are not quoted)
TORUS_VARS = ("period", "orbit_status", "orbit_n_ok", "p1_theta", "p1_theta_dot",
              "max_lambda_n", "pulled_stances", "friction_demand", "flags")


def torus_summary(nc: Path) -> str:
    """One CSV row per omega of results/reproduction/torus.nc: its scalar variables, the
    P1's first multiplier (``p1_modulus``, ``p1_angle``) and the run lengths (attributes
    ``n_transient``, ``n_keep``, ``n_forces``), numbers to 6 significant digits."""
    import xarray as xr

    with xr.open_dataset(nc) as ds:
        cols = ("omega", *TORUS_VARS, "p1_modulus", "p1_angle", "n_transient", "n_keep",
                "n_forces")
        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        w.writerow(cols)
        for i, om in enumerate(ds["omega"].values):
            row = [float(om)] + [ds[v].values[i] for v in TORUS_VARS]
            row += [ds["p1_modulus"].values[i, 0], ds["p1_angle"].values[i, 0]]
            row += [int(ds.attrs[k]) for k in ("n_transient", "n_keep", "n_forces")]
            w.writerow([f"{v:.6g}" if isinstance(v, float | np.floating) else str(v)
                        for v in row])
        return out.getvalue()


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
    assert b.kind == "fold" and b.value == pytest.approx(24.36, abs=0.015)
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
