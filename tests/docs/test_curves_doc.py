"""Every number of docs/CURVES.md is computed here and found in the doc's text as printed.

Each check reads the number that follows a label in the doc (its text with whitespace joined,
so a label may span a line break) and compares it with the value computed now, at the
precision written (a number with k decimals equals any value that rounds to it; an integer
exactly). The inputs the doc states (a start, a bound, a step) are read from the doc and run.
Times are benchmarks/bench_curves.py's measurement (it prints them), recorded in
benchmarks/README.md: the doc quotes that row's.
The doc's Python block runs in tests/test_docs.py; the curves are shared across checks.
"""

from __future__ import annotations

import csv
import gzip
import importlib.util
import inspect
import math
import re
from pathlib import Path

import numpy as np
import pytest
from support import difference_step_changes

from dsac import Model, Reading
from dsac.analysis import curves as core
from dsac.analysis.curve_tests import codim2_tests
from dsac.analysis.curves import continue_map
from dsac.analysis.dsac_curves import (
    DSAC_H,
    SCAN_REACH,
    SCAN_STEPS,
    DsacFamily,
    continue_curve,
)
from dsac.analysis.jacobians import map_jacobian
from dsac.params import MODEL_PARAMS, OPTION_PARAMS, PHYSICAL_PARAMS, gamma_from_omega
from dsac.reference import reference_fixed_point

ROOT = Path(__file__).resolve().parents[2]
TEXT = " ".join((ROOT / "docs" / "CURVES.md").read_text().split())
NUM = r"[−-]?\d+(?:\.\d+)?(?:e[−-]?\d+)?"


def _module(path: str):
    """A module of the repository by its path (a benchmark or test whose setup the doc quotes)."""
    spec = importlib.util.spec_from_file_location(f"_curves_doc_{Path(path).stem}", ROOT / path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


BENCH = _module("benchmarks/bench_curves.py")
KNOWN = _module("tests/analysis/test_curves_known_maps.py")
ON_DSAC = _module("tests/analysis/test_curves_dsac.py")


def written(before: str, after: str = "", text: str = TEXT) -> str:
    """The one number of ``text`` right after the plain text ``before`` (and before
    ``after``), as written."""
    hits = re.findall(re.escape(before) + f"({NUM})" + re.escape(after), text)
    assert len(hits) == 1, (before, after, hits)
    return hits[0]


def shown(before: str, after: str = "", text: str = TEXT) -> float:
    """:func:`written`'s number."""
    return float(written(before, after, text).replace("−", "-"))


def rounds_to(written: str, value: float) -> bool:
    """Whether ``value`` rounds to ``written`` (k decimals of the mantissa: within half a unit
    of the last; an integer without exponent exactly)."""
    mantissa, _e, exp = written.replace("−", "-").lower().partition("e")
    k = len(mantissa.partition(".")[2])
    if not exp and "." not in mantissa:
        return value == int(mantissa)
    tol = 0.5 * 10.0 ** (int(exp or 0) - k)
    return abs(value - float(written.replace("−", "-"))) <= tol * (1 + 1e-9)


def check(before: str, value: float, after: str = "", text: str = TEXT) -> None:
    """The doc prints ``value`` right after ``before`` (and before ``after``)."""
    w = written(before, after, text)
    assert rounds_to(w, float(value)), f"{before!r}{w}: computed {value!r}"


def _pd(model=None, **kw):
    return continue_curve(model or Model(), "pd", 1, ("A", "omega"), kw.pop("start"), **kw)


# ---------------------------------------------------------------- the method's constants

def test_the_method_constants_are_the_codes():
    check("n = ", Model().state_dim, ' for release "paper"')
    check('release "paper", ', Model(reading=Reading(release="contact")).state_dim)
    check("grows by ", core.STEP_GROW)
    check("after a corrector of at most ", core.GROW_ITER, " iterations")
    check("shrinks by ", core.STEP_SHRINK)
    check("0.7 after ", core.SHRINK_ITER, " or more")
    assert core.STEP_CUT == 0.5 and "or more, halves when" in TEXT
    check("turns by more than ~", round(math.degrees(math.acos(core.TURN_COS))), "°")
    exp = round(-math.log10(core.STEP_RANGE[0]))
    sup = str(exp).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))
    assert f"[step / 10{sup}, {core.STEP_RANGE[1]:g} step]" in TEXT
    assert SCAN_REACH == 1.0 and "as far as its start value, at least 1," in TEXT
    check("within the bounds, in ", SCAN_STEPS, " steps")
    check("DSAC uses `h = ", DSAC_H)
    check("integrator's `rtol = ", OPTION_PARAMS["rtol"].default)
    check("the estimate is ~", DSAC_H**2, " of the derivative's size")


def test_the_ns_tests_vanish_at_the_angles_shown():
    row = re.search(r"`κ − 1`, `κ \+ 1`, `κ \+ 1/2`, `κ` \| `1:1`, `1:2`, `1:3`, `1:4` "
                    rf"\(θ = ({NUM})°, ({NUM})°, ({NUM})°, ({NUM})°\)", TEXT)
    assert row
    for label, deg in zip(("1:1", "1:2", "1:3", "1:4"), row.groups(), strict=True):
        th = math.radians(float(deg))
        rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        assert abs(codim2_tests("ns", rot)[label]) < 1e-12, label


# ---------------------------------------------------------------- the closed-form maps

@pytest.fixture(scope="module")
def henon():
    """The Hénon fold and PD curves both ways (as tests/analysis/test_curves_known_maps.py)
    from the doc's b."""
    out = {"b0": shown("are followed from b = ", " to the bound"),
           "max_points": int(shown("(`max_points = ", "`: 149"))}
    for kind, a0 in (("fold", -0.1), ("pd", 0.35)):
        out[kind] = continue_map(KNOWN._henon(), kind, 1, [0.5, 0.15], [a0, out["b0"]],
                                 bounds=KNOWN.BOUNDS, step=0.05, direction="both",
                                 max_points=out["max_points"])
    return out


def test_henon_numbers(henon):
    fold, pd = henon["fold"], henon["pd"]
    for c in (fold, pd):
        check("to the bound b = ", c.values[:, 1].min(), " and, the other way")
        check("to the bound b = ", KNOWN.BOUNDS[1][0], " and, the other way")
    check("the other way, on to b = ", fold.values[:, 1].max(), " / ")
    per_way = (henon["max_points"] - 1) // 2
    check("`max_points = 300`: ", per_way, " points each way at most")
    assert fold.status == pd.status == "max_points"
    assert max(fold.status_first, pd.status_first) == "bound"
    check(" / ", pd.values[:, 1].max(), " (`max_points")
    check("each way at most; ", len(fold), " and 192 points)")
    check(" and ", len(pd), " points) within")
    a, b = fold.values.T
    check("points) within ", np.max(np.abs(a + (1 - b) ** 2 / 4)), " and 7.1e-12")
    a, b = pd.values.T
    check(" and ", np.max(np.abs(a - 3 * (1 - b) ** 2 / 4)), " of the closed forms")
    tol = shown("(`locate_tol = ", "`)")
    for kind, a0, label, where, before in (
            ("fold", -0.1, "1:1", (-1.0, -1.0), "the 1:1 point is located at (−1, −1) within "),
            ("pd", 0.35, "1:2", (3.0, -1.0), "the 1:2 point at (3, −1) within ")):
        c = continue_map(KNOWN._henon(), kind, 1, [0.5, 0.15], [a0, henon["b0"]],
                         bounds=KNOWN.BOUNDS,
                         step=0.05, direction=-1, max_points=200, locate_tol=tol)
        (sp,) = [s for s in c.special if s.kind == label]
        check(before, np.max(np.abs(sp.values - np.array(where))))


def test_delayed_logistic_numbers():
    c = continue_map(KNOWN._logistic(), "ns", 1, [0.5, 0.5], [1.9, 0.0],
                     bounds=((0.6, 3.5), (-2.0, 2.0)), step=0.05, direction="both",
                     max_points=300, locate_tol=1e-10)
    r, cc = c.values.T
    i0 = int(np.argmin(np.abs(cc)))
    check("c = 0 gives the NS at r = ", r[i0])
    check("the NS curve is followed within ", np.max(np.abs(cc - (2 / r - 1))))
    kinds = {sp.kind: sp for sp in c.special}
    check("(1, 1) within ", np.max(np.abs(kinds["1:1"].values - [3.0, -1 / 3])), " and ")
    check("within 3.7e-11 and ", np.max(np.abs(kinds["1:4"].values - [1.0, 1.0])))
    assert "the 1:1 point at (3, −1/3) and the 1:4 point at (1, 1)" in TEXT


# ---------------------------------------------------------------- the PD curve of Table I

@pytest.fixture(scope="module")
def window():
    """The PD curve between the doc's two ω bounds (as tests/analysis/test_curves_dsac.py)."""
    lo, hi = shown("at the curve's ends (ω = ", " and"), shown(" and ", " rad/s) and the same")
    return _pd(start={"A": 0.8, "omega": 65.0}, bounds={"omega": (lo, hi)}, direction="both",
               max_points=60)


def test_the_curves_accuracy(window):
    c = window
    check("On that curve, max |H| is ", np.max(c.residual))
    check("the multiplier is −1 to ", np.max(np.min(np.abs(c.multipliers + 1), axis=1)))
    z_err, mult_err = [], []
    for which in (0, -1):
        A, omega = c.values[which]
        z, _jac, eig = reference_fixed_point(c.z[which], A=A, gamma=gamma_from_omega(omega))
        z_err.append(np.max(np.abs(z - c.z[which])))
        mult_err.append(np.min(np.abs(eig + 1)))
    check("gives a multiplier within ", mult_err[0], " and ")
    check(" and ", mult_err[1], " of −1 at the curve's ends")
    check("the same fixed point to ", max(z_err), ".")
    assert (c.status_first, c.status) == ("bound", "bound")


def test_the_derivatives_error(window):
    """As tests/analysis/test_curves_dsac.py: dH/dv with h / 2 and 2 h against h."""
    halved, doubled = difference_step_changes(window)
    check("halving h changes `dH/dv` by ", halved)
    check("doubling it by ", doubled)
    bound = written("holds both below ", ")")  # the bound that test asserts
    src = (ROOT / "tests" / "analysis" / "test_curves_dsac.py").read_text()
    assert f"max(halved, doubled) < {bound}," in src
    check("the per-row boundaries (continuation along A at ω = 45, 65, 90 rad/s, bisected to ",
          ON_DSAC.ROW_TOL)
    rows = re.search(rf"A at ω = ({NUM}), ({NUM}), ({NUM}) rad/s, bisected", TEXT).groups()
    run = ON_DSAC.test_per_row_boundary_lies_on_the_curve.pytestmark[0].args[1]
    assert [float(w) for w in rows] == list(run)


def test_a_far_start_is_found_by_the_scan():
    A0, w0 = shown("(from A = ", " at ω ="), shown(" at ω = ", ", the doubling")
    fam = DsacFamily(Model(), ("A", "omega"))
    m0 = fam.at((A0, w0))
    from dsac.analysis.dsac_curves import start_point

    z = start_point(m0, 1, None)
    plain = continue_map(fam, "pd", 1, z, [A0, w0], scale=np.array([1, 1, A0, w0]),
                         h=DSAC_H, max_points=2, tol=1e-9)
    assert plain.status == "no_start"  # Newton alone does not converge from there
    far = _pd(start={"A": A0, "omega": w0}, max_points=2)
    check("the doubling being at A = ", far.values[0, 0])


@pytest.fixture(scope="module")
def bench_curve():
    return BENCH._curve(Model, BENCH.STEP)


def test_the_benchmarks_curve(bench_curve, gait):
    c = bench_curve
    assert BENCH.START == {"A": shown("The PD curve of the Table I gait from A = ", ", ω"),
                           "omega": shown(", ω = ", " (located at")}
    check("(located at A = ", _pd(start=BENCH.START, max_points=2).values[0, 0])
    check("runs through A = ", c.values[0, 0], " at ω")
    check(" at ω = ", BENCH.PLANE["omega"][0], " to A = ")
    check(" to A = ", c.values[-1, 0], " at ω = 200")
    check(" at ω = ", BENCH.PLANE["omega"][1], " in 193")
    assert c.values[[0, -1], 1] == pytest.approx(BENCH.PLANE["omega"], abs=1e-5)
    check(" in ", len(c), " points (benchmarks/bench_curves.py)")
    rows = np.array(BENCH._rows(Model, c.values[:, 1], gait))
    assert np.all(np.isfinite(rows))
    diff = float(np.max(np.abs(rows - c.values[:, 0])))
    check("equal within ", diff, " in A to the per-row search")
    check("per-row search at the same ω to ", BENCH.TOL_A)
    # benchmarks/README.md's row quotes the same run
    bench_doc = " ".join((ROOT / "benchmarks" / "README.md").read_text().split())
    lo, hi = BENCH.PLANE["omega"]
    assert f"ω {lo:g}–{hi:g} rad/s (`bench_curves.py`" in bench_doc
    check("ω 20–200 rad/s (`bench_curves.py`, measured 2026-12-24 on this VM **loaded by other "
          "jobs**, load average 6) | ", len(c), " points", text=bench_doc)
    check("the two agree to ", diff, " in A", text=bench_doc)
    check("the per-row search at the same ", len(c), " ω", text=bench_doc)
    check("ω, tol ", BENCH.TOL_A, " in A", text=bench_doc)
    check("(`continuation` along A, ", BENCH.ROW_A[0], "–1.8", text=bench_doc)
    check("–", BENCH.ROW_A[1], " rad in 24", text=bench_doc)
    check(" rad in ", BENCH.ROW_A[2], " steps", text=bench_doc)
    check("bisected to ", BENCH.TOL_A, " in A): seconds", text=bench_doc)
    assert (c.status_first, c.status) == ("bound", "bound")  # "both ends at the ω bounds"
    # the times CURVES.md quotes are that row's measurement
    ms = shown("**0.376 s, ", " ms/point**", bench_doc)
    ratio = shown("ms/point: **", "×**", bench_doc)
    check("benchmarks/README.md: ", ms, " ms per point")
    check(" ms per point, ", ratio, "× faster than the per-row search")


def test_the_whole_curve_in_the_tables_ranges():
    step = shown("(with `step=", "`: ")
    c = _pd(start={"A": 0.8, "omega": 65.0}, direction="both", max_points=5000, step=step)
    check("`: ", len(c), " points) it has no codimension-2 point")
    assert c.special == () and bool(np.all(c.admissible))
    check("A falls to ", c.values[-1, 0], " at the bound")
    check("at the bound ω = ", PHYSICAL_PARAMS["omega"].hi, " rad/s (status `bound`)")
    assert c.values[-1, 1] == pytest.approx(PHYSICAL_PARAMS["omega"].hi, abs=1e-2)
    assert c.status == "bound"
    check("A rises to ", c.values[0, 0], " at ω")
    check(" at ω = ", c.values[0, 1], ", where the gait starts to need more friction")
    assert c.status_first == "flag_changed"
    on = _pd(start={"A": 0.8, "omega": 65.0}, direction=-1, max_points=5000,
             stop_on_flags=False)
    i = int(np.argmax(~on.admissible))  # the first inadmissible point: friction above MU_MAX
    assert set(on.point_flags[i]) - set(on.point_flags[i - 1]) == {"friction"}  # above MU_MAX
    assert on.values[i - 1, 1] > c.values[0, 1] > on.values[i, 1]
    assert on.status == "bound" and "the bound A = π at" in TEXT
    assert on.values[-1, 0] == pytest.approx(MODEL_PARAMS["A"].hi, abs=1e-6)
    check("the bound A = π at ω = ", on.values[-1, 1], ".")


# ---------------------------------------------------------------- contact release, NS, 1:2

def test_contact_release_pd_curve():
    m = Model(reading=Reading(release="contact"))
    A0, w0 = shown('release "contact" the PD curve from A = ', ", ω"), shown(", ω = ", " reaches")
    c = continue_curve(m, "pd", 1, ("A", "omega"), {"A": A0, "omega": w0},
                       bounds={"A": (0.6, 1.0)}, direction="both", max_points=60)
    check(" reaches ω = ", c.values[0, 1], " at A = 1.0")
    check(" reaches ω = 13.81448 at A = ", c.values[0, 0], " and ")
    check(" and ", c.values[-1, 1], " at A = 0.6,")
    check("26.42067 at A = ", c.values[-1, 0], ", inside the brackets")
    check("along ω (tolerance ", ON_DSAC.ROW_TOL, ")")
    default = inspect.signature(continue_curve).parameters["locate_tol"].default
    check("points are located to `locate_tol = ", default, "` in the scaled arclength")


def test_the_ns_curves_1_3_point():
    lc = shown("in (ω, leg_com) through leg_com = ", " (the NS")
    ns_rows = [r for r in _reproduction("neimark_sacker") if r["param"] == "omega"
               and r["orbit"] == "P1" and r["fixed_leg_com"] == f"{lc:g}"
               and r["fixed_J_Bs"] == "0" and r["ns_direction"] == "loses_stability"]
    (ns,) = ns_rows
    check("(the NS near ", float(ns["ns_value"]), " rad/s of docs/REPRODUCTION.md")
    c = continue_curve(Model(), "ns", 1, ("omega", "leg_com"),
                       {"omega": float(ns["ns_value"]), "leg_com": lc}, direction=-1,
                       max_points=40, stop_on_flags=False)
    check("(the NS near ", c.values[0, 0], " rad/s of docs/REPRODUCTION.md")
    (r13,) = [sp for sp in c.special if sp.kind == "1:3"]
    check("passes a 1:3 resonance at ω = ", r13.values[0], ", leg_com")
    check("18.86914, leg_com = ", r13.values[1], " (an inadmissible")
    flags = set(c.point_flags[r13.index]) | set(c.point_flags[r13.index + 1])
    assert not c.admissible[r13.index] and not c.admissible[r13.index + 1]
    assert {"tension_landing", "friction"} <= flags


def _reproduction(name: str) -> list[dict]:
    with gzip.open(ROOT / "tests" / "data" / "reproduction" / f"{name}.csv.gz", "rt",
                   newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def resonances():
    """The PD curves in (leg_com, A) through the 1:2 points at ω 25 and 60 rad/s, ending where
    the flags change and through them."""
    out = {}
    for w, start in ((25.0, {"leg_com": 0.6, "A": 1.13}),
                     (60.0, {"leg_com": shown("(from leg_com ", ", A"),
                             "A": shown("(from leg_com 0.59, A ", "),")})):
        for through in (False, True):
            out[w, through] = continue_curve(Model().replace(omega=w), "pd", 1,
                                             ("leg_com", "A"), start, direction="both",
                                             stop_on_flags=not through)
    return out


def test_the_1_2_points(resonances):
    rows = {float(r["omega"]): r for r in _reproduction("resonance_1to2") if r["J_Bs"] == "0"}
    check("(ω 25 rad/s: leg_com ", float(rows[25]["audit_leg_com"]), ", A")
    check("rad/s: leg_com 0.6049, A ", float(rows[25]["audit_A"]), "; ω 60")
    check("; ω 60: ", float(rows[60]["audit_leg_com"]), ", 0.9848")
    check("; ω 60: 0.5900, ", float(rows[60]["audit_A"]), "), is")
    sp25 = [sp for sp in resonances[25.0, False].special if sp.kind == "1:2"]
    sp60 = [sp for sp in resonances[60.0, False].special if sp.kind == "1:2"]
    assert len(sp25) == len(sp60) == 1
    check("directly: at ω = 25, leg_com = ", sp25[0].values[0], ", A")
    check("leg_com = 0.6049095, A = ", sp25[0].values[1], "; at ω = 60")
    check("leg_com 0.59, A 0.98), leg_com = ", sp60[0].values[0], ", A")
    check("leg_com = 0.5899703, A = ", sp60[0].values[1], " (`dsac curve")
    for w in (25.0, 60.0):
        c = resonances[w, False]
        (sp,) = [s for s in c.special if s.kind == "1:2"]
        flags = set(c.point_flags[sp.index])
        assert not c.admissible[sp.index] and "friction" in flags
        assert ("tension_landing" in flags) == (w == 25.0)  # "at ω = 25 also tension"
    c25, c60 = resonances[25.0, False], resonances[60.0, False]
    assert (c25.status_first, c25.status) == ("flag_changed", "gait_lost")
    assert (c60.status_first, c60.status) == ("flag_changed", "flag_changed")
    check("past A = ", c25.values[-1, 1], ", leg_com")
    check("past A = 1.4039, leg_com = ", c25.values[-1, 0], " the leap is `blocked`")
    # the leap just past that end (along the last chord, 1e-6 on)
    d = c25.values[-1] - c25.values[-2]
    p = c25.values[-1] + 1e-6 * d / np.linalg.norm(d)
    m = Model().replace(omega=25.0, leg_com=float(p[0]), A=float(p[1]))
    assert map_jacobian(m, c25.z[-1], 1, "exact").status == "blocked"


def test_through_the_flags(resonances):
    t25, t60 = resonances[25.0, True], resonances[60.0, True]
    for c in (t25, t60):
        assert c.status_first == "bound"
        assert c.values[0, 0] == pytest.approx(MODEL_PARAMS["leg_com"].hi, abs=1e-5)
    check("run on to the bound leg_com = ", MODEL_PARAMS["leg_com"].hi, " and")
    check("admissible stretches (", int(t25.admissible.sum()), " of 53")
    check(" of ", len(t25), " and 17 of 50 points)")
    check(" and ", int(t60.admissible.sum()), " of 50 points)")
    check("17 of ", len(t60), " points)")
