"""The generic regime map and Fig. 3 with a sweep's continued curves: a line per curve (its
data the file's), the codimension-2 points marked, the legend entries, and the per-row
boundary points left out where a curve passes through them (read from matplotlib's objects)."""

from __future__ import annotations

import copy
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from dsac import study as S
from dsac.analysis import Curve, SpecialPoint
from dsac.io import open_results, write_dataset
from dsac.plots.paper import FIGURES
from dsac.plots.style import paper_style
from dsac.study.curves import curves_dataset, run_curves
from dsac.study.grid import base_model

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
# the tiny study of tests/workflow/test_curves_workflow.py (tests is no package: by path)
_SPEC = importlib.util.spec_from_file_location(
    "_curves_workflow", ROOT / "tests" / "workflow" / "test_curves_workflow.py")
_W = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(_W)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The tiny study's map, continuation sweep and curves file, each written and opened."""
    d = tmp_path_factory.mktemp("curvefig")
    cfg = S.check_config(copy.deepcopy(_W.STUDY), SCHEMA)
    out = {}
    for name in ("plane", "rows"):
        out[name] = open_results(write_dataset(S.run_shard(S.resolve_sweep(cfg, name), 0, 1),
                                               d / f"{name}.nc"))
    curves = run_curves(S.resolve_curves(cfg, "plane"), out["rows"])
    out["curves"] = open_results(write_dataset(curves, d / "plane.curves.nc"))
    out["cfg"] = cfg
    return out


def _draw(name, data, **options):
    with paper_style():
        return FIGURES[name](data, **options)


def _labels(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_the_regime_map_draws_each_curve_in_place_of_the_rows_points(study):
    data = {"map": study["plane"], "boundary": study["rows"], "curves": study["curves"]}
    ax = _draw("regime_map", data).axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_gid() == "curve_pd"]
    c = study["curves"]
    assert len(lines) == c.sizes["curve"] == 1
    n = int(c.point_count.values[0])
    np.testing.assert_array_equal(lines[0].get_xdata(), c.omega.values[0, :n])  # omega across
    np.testing.assert_array_equal(lines[0].get_ydata(), c.A.values[0, :n])
    labels = _labels(ax)
    assert "period doubling (continued curve)" in labels
    # the three rows' doublings lie on the curve: no per-row points, no entry of theirs
    assert "period doubling (continuation)" not in labels
    assert not [ln for ln in ax.get_lines() if ln.get_marker() == "."]


def test_without_curves_the_rows_points_are_drawn(study):
    ax = _draw("regime_map", {"map": study["plane"], "boundary": study["rows"]}).axes[0]
    pts = [ln for ln in ax.get_lines() if ln.get_marker() == "."]
    assert len(pts) == 1 and len(pts[0].get_xdata()) == 3
    assert "period doubling (continuation)" in _labels(ax)
    assert "period doubling (continued curve)" not in _labels(ax)


def test_a_row_point_off_every_curve_stays_and_special_points_are_marked(study):
    """A curve file of one hand-made curve with a 1:2 point through one row's doubling only:
    the other rows' points stay (markers, no line), the 1:2 point is marked, each once in the
    legend."""
    rows = study["rows"]
    sweep = S.resolve_curves(study["cfg"], "plane")
    a = float(rows.boundary_value.values[0, 0])  # the doubling at omega = 62
    vals = np.array([[a, 61.0], [a, 62.0], [a, 63.0]])
    z = np.zeros((3, 2))
    m = np.tile(np.array([-1.0 + 0j, -0.5 + 0j]), (3, 1))
    sp = SpecialPoint("1:2", np.array([a, 62.5]), z[0], m[0], np.nan, 1)
    c = Curve("pd", 1, ("A", "omega"), ("rad", "rad s-1"), vals, z, m, np.full(3, np.nan),
              np.zeros(3), ((), (), ()), np.ones(3, bool), np.zeros(3), "bound", "bound",
              (sp,), ("theta", "theta_dot"))
    ds = curves_dataset([("pd", "from", (a, 62.0), c)], sweep, base_model(sweep))
    data = {"map": study["plane"], "boundary": rows, "curves": ds}
    ax = _draw("fig3_stability_map", data).axes[0]
    left = [ln for ln in ax.get_lines() if ln.get_marker() == "."]
    assert len(left) == 1 and left[0].get_linestyle() == "None"
    np.testing.assert_array_equal(left[0].get_xdata(), rows.omega.values[1:])
    marks = [ln for ln in ax.get_lines() if ln.get_gid() == "special_1:2"]
    assert len(marks) == 1
    assert (marks[0].get_xdata()[0], marks[0].get_ydata()[0]) == (62.5, a)
    labels = _labels(ax)
    for text in ("period doubling (continued curve)", "period doubling (continuation)",
                 "1:2 resonance"):
        assert labels.count(text) == 1, (text, labels)


def test_a_curves_role_over_another_plane_is_a_config_error():
    cfg = copy.deepcopy(_W.STUDY)
    cfg["sweeps"]["plane"]["curves"]["params"] = ["A", "l_s"]
    cfg["sweeps"]["plane"]["curves"]["seeds"] = {"from": [{"A": 0.8, "l_s": 0.8}]}
    cfg["figures"] = {"m": {"plot": "regime_map", "sweeps": {"map": "plane", "curves": "plane"}}}
    with pytest.raises(S.ConfigError) as e:
        S.check_config(cfg, SCHEMA, FIGURES)
    assert str(e.value) == ("config error: figures.m.sweeps.curves = 'plane': its curves are "
                            "over A, l_s; allowed: curves over the map's plane A, omega")
