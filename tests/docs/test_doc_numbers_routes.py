"""The numbers of docs/REPRODUCTION.md §4 (but for the friction of the claim check's Fig. 3
cells), §6's analogue, §7's figure paragraph, §8 and §9 and of README.md's "What this model
reproduces of the paper" are the workflow's (tests/docs/test_doc_numbers.py's markers, against
neimark_sacker.csv, resonance_1to2.csv, the summaries of torus.nc, basin.nc, maps.nc and of
the preset's omega_bif and ls_bif sweeps), and no decimal number can be added to those spans
unchecked: each must carry a marker, ``<!--=key-->`` (a number a test here recomputes),
``<!--input-->`` (a value the run is given, not one it finds) or ``<!--timing-->`` (a
measured run time, exempt: it changes with the machine), or sit between ``<!--inputs-->``
and ``<!--/inputs-->`` (a list of the values a run is given); fenced code blocks (what a
command prints) are not data. The copies in tests/data/reproduction/ are proved to be what
the code writes by recomputing a point of each, cheaply."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

# the marker checker of tests/docs/test_doc_numbers.py (tests is no package: load it by path)
_SPEC = importlib.util.spec_from_file_location(
    "_doc_numbers", Path(__file__).with_name("test_doc_numbers.py"))
DN = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(DN)
ROOT, _rows, _select, check = DN.ROOT, DN._rows, DN._select, DN.check

REPRO = ROOT / "docs" / "REPRODUCTION.md"
README = ROOT / "README.md"
#: (doc, first line of a span, the text the span stops before): the guarded spans
SPANS = (
    (REPRO, "## 4. Past the paper", "It is a stated choice, not a measured one"),
    (REPRO, "**Release eq. (2) against eq. (3) across Fig. 3**", "## 5. How the checks"),
    (REPRO, "* **Fig. 6's quasi-periodic motion at ω = 55**", "* **No setup** reproduces"),
    (REPRO, "**`make paper` draws every paper figure twice**", "The preset's Fig. 3 also shows"),
    (REPRO, "## 8. Neimark–Sacker bifurcations", "## 9. What remains"),
    (REPRO, "## 9. What remains irreproducible", None),
    (README, "## What this model reproduces of the paper", None),
)
#: a decimal number, not part of a word, a version or a path
DECIMAL = re.compile(r"(?<![\w.])[−+-]?\d+\.\d+(?:e[−+-]?\d+)?(?![\w.]*\d)")
#: what may follow a number: a data marker, a stated input, a timing
TAG = re.compile(r"\s*(?:%\s*)?(?:\*\*)?(?:<!--@|<!--=|<!--input-->|<!--timing-->)")


def span(doc, start: str, stop: str | None) -> str:
    text = doc.read_text(encoding="utf-8")
    i = text.index(start)
    return text[i:text.index(stop, i)] if stop else text[i:]


def unmarked(text: str) -> list[str]:
    """The decimal numbers of ``text`` (outside markers and code spans) with no tag after."""
    blank = lambda m: " " * len(m.group(0))  # noqa: E731  (keeps the offsets)
    bare = re.sub(r"<!--inputs-->.*?<!--/inputs-->", blank, text, flags=re.S)
    bare = re.sub(r"<!--.*?-->", blank, bare)
    bare = re.sub(r"```.*?```", blank, bare, flags=re.S)  # transcripts of commands
    bare = re.sub(r"`[^`]*`", blank, bare)
    out = []
    for m in DECIMAL.finditer(bare):
        if not TAG.match(text, m.end()):
            line = text.count("\n", 0, m.start())
            out.append(f"{m.group(0)} (line {line + 1} of the span)")
    return out


@pytest.mark.parametrize("doc,start,stop", SPANS, ids=lambda v: str(v)[:24])
def test_every_decimal_number_of_the_guarded_spans_is_marked(doc, start, stop):
    assert unmarked(span(doc, start, stop)) == []


@pytest.mark.parametrize("doc,start,stop", SPANS, ids=lambda v: str(v)[:24])
def test_the_marked_numbers_of_the_guarded_spans_are_the_data(doc, start, stop):
    text = span(doc, start, stop)
    assert re.search(r"<!--@", text), "the span lost its markers"
    assert check(text) == []


def test_an_unmarked_number_is_caught():
    assert unmarked("at 42.31 rad/s") == ["42.31 (line 1 of the span)"]
    assert unmarked("at 42.31<!--@neimark_sacker|x=1|ns_value--> and 0.005<!--input-->") == []
    assert unmarked("47 s<!--timing--> in `dsac 0.1.0`, 2 × 5") == []
    assert unmarked("(\\|λ\\| 0.996<!--@t\\|a=1\\|b-->)") == []
    assert unmarked("<!--inputs-->A from 0.3 to 1.5<!--/inputs-->, 1.2") == [
        "1.2 (line 1 of the span)"]


def test_max_and_min_markers_read_the_matching_rows():
    rows = _rows("resonance_1to2")
    top = max(float(r["p2_ns_angle_deg"]) for r in rows)
    assert check(f"{top:.1f}<!--@resonance_1to2#max||p2_ns_angle_deg-->") == []
    assert len(check(f"{top + 1:.1f}<!--@resonance_1to2#max||p2_ns_angle_deg-->")) == 1
    low = min(abs(float(r["d_A"])) for r in rows if r["J_Bs"] == "0" and r["d_A"] != "nan")
    assert check(f"{low:.2e}<!--@resonance_1to2#min|J_Bs=0|abs(d_A)-->") == []


def test_the_resonance_copy_is_what_the_code_writes():
    """The copy's 1:2 point at 25 rad/s is the one :func:`solve_1to2` computes now."""
    from dsac.reproduction import resonance as RS

    (row,) = _select(_rows("resonance_1to2"), "omega=25,J_Bs=0")
    r = RS.solve_1to2(25.0)
    assert r["status"] == row["status"] == "ok"
    for k in ("leg_com", "A", "theta", "theta_dot", "iterations"):  # as write_table writes them
        assert row[k] == (f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k])), k
    assert row["p1_flags"] == " ".join(r["flags"])


def test_the_neimark_sacker_copy_is_what_the_code_writes():
    """The copy's boundary at leg_com 0.55 along omega (A = 0.8): the P1 the code finds has its
    complex pair inside the circle 0.01 rad/s below it and outside 0.01 above, at its angle."""
    from dsac.analysis import preferred_p1
    from dsac.reproduction.neimark import family

    (row,) = _select(_rows("neimark_sacker"), "param=omega,orbit=P1,fixed_leg_com=0.55,"
                                              "fixed_J_Bs=0,ns_direction=loses_stability")
    v = float(row["ns_value"])
    make = family("omega", {"A": 0.8, "l_s": 0.8, "leg_com": 0.55, "J_Bs": 0.0})
    mods = []
    for w in (v - 0.01, v + 0.01):
        lam = np.asarray(preferred_p1(make(w)).multipliers)
        pair = lam[np.abs(lam.imag) > 1e-9]
        mods.append(float(np.abs(pair).max()))
        angle = float(np.degrees(np.abs(np.angle(pair[0]))))
        assert angle == pytest.approx(float(row["ns_angle_deg"]), abs=0.05)
    assert mods[0] < 1.0 < mods[1]


def test_the_torus_copy_is_what_the_code_writes():
    """The copy's P1 at 47 and 55 rad/s (leg_com 0.55) is the one the analogue's setup has, and
    its run lengths are the module's."""
    from dsac.analysis import preferred_p1
    from dsac.reproduction import analogue as AN

    rows = _rows("torus")
    assert [float(r["omega"]) for r in rows] == list(AN.ANALOGUE_OMEGAS)
    for r in rows:
        assert (int(r["n_transient"]), int(r["n_keep"]), int(r["n_forces"])) == (
            AN.N_TRANSIENT, AN.N_KEEP, AN.N_FORCES)
        fp = preferred_p1(AN.ANALOGUE.model(A=0.8, omega=float(r["omega"])))
        assert float(r["p1_theta"]) == pytest.approx(fp.z[0], abs=1e-5)
        lam = np.asarray(fp.multipliers)[:2]
        assert float(r["p1_modulus"]) == pytest.approx(float(np.abs(lam[0])), abs=1e-5)
        assert r["friction_demand"] == "inf" and float(r["max_lambda_n"]) > 0


def test_the_basin_copy_is_what_the_code_writes():
    """Two sample cells of the basin summary (one converging, one not, at blocked_depth 0.1)
    have the outcome :func:`dsac.analysis.basin` gives them now, on the workflow's grid."""
    from dsac.analysis import TABLE_I_GAIT, basin, preferred_p1
    from dsac.params import Reading
    from dsac.reproduction.setups import Setup
    from dsac.reproduction.workflow import WORKFLOW_DEFAULTS

    cfg = WORKFLOW_DEFAULTS["basin"]
    th = np.linspace(*cfg["theta"], int(cfg["n_theta"]))
    td = np.linspace(*cfg["theta_dot"], int(cfg["n_theta_dot"]))
    m = Setup(Reading().label(), Reading()).model(blocked_depth=0.1)
    fp = preferred_p1(m, [TABLE_I_GAIT])
    cells = _select(_rows("basin"), "blocked_depth=0.1,what^=cell")
    assert {r["value"] for r in cells} == {"gait", "blocked"}
    for r in cells:
        i, j = (int(k) for k in r["what"].split()[1:])
        ds = basin(m, fp, th[j:j + 1], td[i:i + 1], int(cfg["n_max"]), int(cfg["chunk"]),
                   float(cfg["radius"]))
        names = ds["outcome"].attrs["flag_meanings"].split()
        assert names[int(ds["outcome"].values.ravel()[0])] == r["value"]


def test_the_maps_copy_is_what_the_code_writes():
    """The maps summary's sample cell has the regime and friction demand
    :func:`dsac.reproduction.maps.stability_maps` gives it now."""
    from dsac.reproduction.maps import stability_maps

    (reg,) = [r for r in _select(_rows("maps"), "what^=cell") if r["what"].endswith("regime")]
    a, w = (float(x) for x in reg["what"].split()[1:3])
    (fr,) = _select(_rows("maps"), f"what={reg['what'].removesuffix('regime')}friction")
    ds = stability_maps([a], [w])
    assert int(ds["regime"].values[0, 0]) == int(reg["value"])
    assert f"{float(ds['friction_demand'].values[0, 0]):.6g}" == fr["value"]


def _calc_marks(text: str) -> list[tuple[str, str]]:
    """The (number, key) pairs ``NUMBER<!--=key-->`` of ``text``: numbers a test recomputes."""
    return re.findall(r"([−+-]?\d+(?:\.\d+)?)<!--=([^>]*?)-->", text)


def test_the_preset_p2_past_fig4_is_the_computed_one():
    """docs/REPRODUCTION.md §7: the preset's stable P2, followed in omega from 35 rad/s, has
    the moduli the doc quotes and is lost to ``blocked`` at 49.0 rad/s, its nearest point
    about 0.6 rad from the P1 in theta."""
    from dsac.analysis import classify, follow, preferred_p1
    from dsac.reproduction import get_preset

    fit = get_preset("paper_fit")
    a = classify(fit.model(omega=35.0), n_transient=1500, n_keep=200)
    assert a.period == 2
    c = follow(lambda w: fit.model(omega=w), 35.0, 50.0, a.attractor.z, 30, 1e-2, period=2)
    (end,) = c.boundaries
    assert end.kind == "lost" and end.leap_status == "blocked"
    mod = {v: float(np.abs(p.multipliers).max()) for v, p in zip(c.values, c.points,
                                                                  strict=True)
           if v in (38.5, 40.0, 45.0)}
    p1 = preferred_p1(fit.model(omega=35.0))
    got = {"p2 end": end.value, "p2 distance from p1":
           float(np.min(np.abs(a.attractor.orbit[:, 0] - p1.z[0])))}
    got.update({f"p2 modulus at {w:g}": mod[w] for w in (38.5, 40.0, 45.0)})
    marks = _calc_marks(REPRO.read_text(encoding="utf-8"))
    assert {k for _n, k in marks} == set(got)
    for written, key in marks:
        assert DN.matches(written, repr(got[key]), "value"), (written, key, got[key])


def test_the_preset_sweep_copies_are_what_the_code_writes():
    """Each preset sweep summary's blocked cell, rerun alone from the copy's resolved sweep,
    is blocked after the same number of leaps."""
    import json

    from dsac.study.shard import run_shard

    for sweep in DN.PRESET_SWEEPS:
        rows = {r["what"]: r["value"] for r in _rows(f"paper_fit_{sweep}")}
        cfg = json.loads(rows["sweep_config"])
        (p,) = cfg["grid"]
        v = float(rows[f"blocked cell {p}"])
        cfg["grid"] = {p: {"start": v, "stop": v, "num": 1}}
        ds = run_shard(cfg, 0, 1)
        assert int(ds["orbit_n_ok"].values[0]) == int(rows["blocked cell leaps"])
