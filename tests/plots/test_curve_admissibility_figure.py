"""A curve through inadmissible gaits on a figure: its inadmissible stretches in the grey,
thinner style of :data:`dsac.plots.curves.INADMISSIBLE_STYLE` (the curve's own line style),
one legend entry "not a gait" only when some stretch is inadmissible, a codimension-2 point at
an inadmissible gait hollow and its legend entry saying so (read from matplotlib's objects;
the curves file is made by hand in the format dsac.study.curves writes, written and read)."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from dsac import study as S
from dsac.analysis import Curve, SpecialPoint
from dsac.io import open_results, write_dataset
from dsac.params import MU_MAX
from dsac.plots.curves import INADMISSIBLE_LABEL, INADMISSIBLE_STYLE, draw_curves
from dsac.plots.style import pyplot
from dsac.study.curves import curves_dataset
from dsac.study.grid import base_model

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
#: a study whose curves section is only read (nothing is continued)
STUDY = {
    "model": {"params": {"A": 0.8, "l_s": 0.8}},
    "sweeps": {"plane": {
        "grid": {"A": {"values": [0.75, 0.85]}, "omega": {"values": [60.0, 70.0]}},
        "analysis": {"classify": {"n_transient": 20, "n_keep": 20}},
        "curves": {"kinds": ["pd", "ns"], "max_points": 12,
                   "seeds": {"from": [{"A": 0.80, "omega": 63.0}]}}}},
}
NOT_A_GAIT = INADMISSIBLE_LABEL.format(mu=MU_MAX)


def _curve(kind: str, vals, admissible, special=()) -> Curve:
    n = len(vals)
    z, m = np.zeros((n, 2)), np.tile(np.array([-1.0 + 0j, -0.5 + 0j]), (n, 1))
    adm = np.asarray(admissible, dtype=bool)
    flags = tuple(() if a else ("tension_stance", "friction") for a in adm)
    sp = tuple(SpecialPoint(k, np.asarray(v, float), z[0], m[0], np.nan, i)
               for k, v, i in special)
    return Curve(kind, 1, ("A", "omega"), ("rad", "rad s-1"), np.asarray(vals, float), z, m,
                 np.full(n, np.nan), np.zeros(n), flags, adm, np.zeros(n), "bound", "bound",
                 sp, ("theta", "theta_dot"))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Two curves files, written and opened: ``mixed`` (a doubling curve admissible at its
    first three points only, with a 1:2 point among its inadmissible ones and a 1:4 point
    among its admissible ones; a Neimark-Sacker curve inadmissible all along) and ``good``
    (the same curves, every point admissible)."""
    cfg = S.check_config(copy.deepcopy(STUDY), SCHEMA)
    sweep = S.resolve_curves(cfg, "plane")
    base = base_model(sweep)
    pd_vals = np.column_stack([np.linspace(0.75, 0.85, 6), np.linspace(60.0, 70.0, 6)])
    ns_vals = np.column_stack([np.full(4, 0.8), np.linspace(61.0, 69.0, 4)])
    special = (("1:4", (0.76, 61.0), 0), ("1:2", (0.82, 67.0), 3))
    out = {}
    for name, pd_adm, ns_adm in (("mixed", [1, 1, 1, 0, 0, 0], [0] * 4),
                                 ("good", [1] * 6, [1] * 4)):
        done = [("pd", "from", (0.8, 63.0), _curve("pd", pd_vals, pd_adm, special)),
                ("ns", "from", (0.8, 63.0), _curve("ns", ns_vals, ns_adm))]
        ds = curves_dataset(done, sweep, base)
        d = tmp_path_factory.mktemp(name)
        out[name] = open_results(write_dataset(ds, d / "plane.curves.nc"))
    out["pd"], out["ns"] = pd_vals, ns_vals
    return out


def _draw(ds):
    plt = pyplot()
    fig, ax = plt.subplots()
    handles = draw_curves(ax, ds, "omega", "A", kinds=("pd", "ns"))
    ax.legend(handles=handles)
    lines = {ln.get_gid(): ln for ln in ax.get_lines()}
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    plt.close(fig)
    return lines, handles, labels


def test_an_inadmissible_stretch_is_its_own_grey_line_in_the_curves_style(files):
    lines, handles, labels = _draw(files["mixed"])
    pd_vals = files["pd"]
    good, bad = lines["curve_pd"], lines["curve_pd_inadmissible"]
    # the admissible segments (points 0-2) in black, the rest (2-5) grey: each segment once
    np.testing.assert_array_equal(good.get_xdata(), pd_vals[:3, 1])
    np.testing.assert_array_equal(good.get_ydata(), pd_vals[:3, 0])
    np.testing.assert_array_equal(bad.get_xdata(), pd_vals[2:, 1])
    np.testing.assert_array_equal(bad.get_ydata(), pd_vals[2:, 0])
    assert (good.get_color(), good.get_linewidth(), good.get_linestyle()) == ("k", 1.1, "-")
    assert (bad.get_color(), bad.get_linewidth(), bad.get_linestyle()) == (
        INADMISSIBLE_STYLE["color"], INADMISSIBLE_STYLE["lw"], "-")
    # the Neimark-Sacker curve, inadmissible all along: one grey line, still dashed
    assert "curve_ns" not in lines
    ns = lines["curve_ns_inadmissible"]
    np.testing.assert_array_equal(ns.get_xdata(), files["ns"][:, 1])
    assert (ns.get_color(), ns.get_linestyle()) == (INADMISSIBLE_STYLE["color"], "--")
    # one entry for both curves' stretches, in their colour and width
    assert NOT_A_GAIT == "not a gait: needs the wall to pull or friction > μ = 10"
    assert labels.count(NOT_A_GAIT) == 1
    h = handles[labels.index(NOT_A_GAIT)]
    assert (h.get_color(), h.get_linewidth()) == (INADMISSIBLE_STYLE["color"],
                                                  INADMISSIBLE_STYLE["lw"])
    for text in ("period doubling (continued curve)", "Neimark-Sacker (continued curve)"):
        assert labels.count(text) == 1


def test_a_special_point_at_an_inadmissible_gait_is_hollow_and_said_so(files):
    lines, handles, labels = _draw(files["mixed"])
    hollow, filled = lines["special_1:2"], lines["special_1:4"]
    assert hollow.get_markerfacecolor() == "none" and hollow.get_markeredgecolor() == "tab:red"
    assert (hollow.get_xdata()[0], hollow.get_ydata()[0]) == (67.0, 0.82)
    assert filled.get_markerfacecolor() == "tab:red" and filled.get_markeredgecolor() == "k"
    assert "1:2 resonance (hollow: not a gait)" in labels and "1:4 resonance" in labels
    assert handles[labels.index("1:2 resonance (hollow: not a gait)")].get_markerfacecolor() \
        == "none"


def test_an_admissible_curve_is_one_black_line_and_no_entry_says_not_a_gait(files):
    lines, _handles, labels = _draw(files["good"])
    assert set(lines) == {"curve_pd", "curve_ns", "special_1:2", "special_1:4"}
    np.testing.assert_array_equal(lines["curve_pd"].get_xdata(), files["pd"][:, 1])
    assert not [t for t in labels if "not a gait" in t]
    assert lines["special_1:2"].get_markerfacecolor() == "tab:red"
    # a file without the admissible variable: nothing says a gait is not one
    lines, _handles, labels = _draw(files["mixed"].drop_vars("admissible"))
    assert "curve_pd_inadmissible" not in lines and NOT_A_GAIT not in labels
