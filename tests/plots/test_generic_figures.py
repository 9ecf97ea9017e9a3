"""The generic figures (dsac.plots.generic) read on their own: a title naming the sweep and each
fixed parameter with its unit, visible points clear of the frame, a legend entry for every mark,
the cells without a gait or a regime marked with their status; the paper's figures stay
untitled. Data: one tiny study computed in-process (dsac.study.run_shard), A = 0.05 failing
(its first leap is blocked)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dsac import study as S
from dsac.plots import generic as G
from dsac.plots import paper as F
from dsac.plots import style

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"

STUDY = """
sweeps:
  line:
    grid: {A: {values: [0.05, 0.8, 0.85]}}
    analysis:
      orbit: {n_maps: 20, n_transient: 40}
      climb: {n: 12, n_transient: 40}
  climb_only:
    grid: {A: {values: [0.05, 0.8]}}
    release: contact
    analysis:
      climb: {n: 12, n_transient: 40}
  map:
    grid: {A: {values: [0.05, 0.8]}, l_s: {values: [0.8, 0.9]}}
    analysis:
      classify: {n_transient: 30, n_keep: 20}
  cases:
    grid: {A: {values: [0.05, 0.8]}}
    analysis:
      orbit: {n_maps: 20, n_transient: 40}
      trajectory: {n_transient: 40}
      spectrum: {n_leaps: 20, n_transient: 40}
"""


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    from dsac.io import decorated

    path = tmp_path_factory.mktemp("study") / "study.yaml"
    path.write_text(STUDY)
    cfg, _notes = S.study_config(path, SCHEMA, F.FIGURES)
    return {n: decorated(S.run_shard(S.resolve_sweep(cfg, n), 0, 1)) for n in cfg["sweeps"]}


def _draw(name, ds_by_role, **options):
    plt = style.pyplot()
    with style.paper_style():
        fig = F.FIGURES[name](ds_by_role, **options)
        fig.canvas.draw()
    plt.close(fig)
    return fig


def _title(fig) -> str:
    sup = fig._suptitle.get_text() if fig._suptitle is not None else ""
    return sup or fig.axes[0].get_title()


def _legend_labels(fig) -> list[str]:
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().texts] + \
           [t.get_text() for lg in fig.legends for t in lg.texts]


def test_unit_text_reads_cf_units():
    assert style.unit_text("1") == ""
    assert style.unit_text("rad s-1") == "rad/s"
    assert style.unit_text("m s-2") == "m/s^2"
    assert style.unit_text("rad") == "rad"


def test_log_axis_only_for_log_spaced_grids():
    assert style.is_log([1e-4, 3e-4, 1e-3, 3e-3, 1e-2])
    assert not style.is_log(np.linspace(0.1, 10, 20))
    assert not style.is_log([1e-3, 1e-1])  # two values: no spacing to read
    assert list(style.edges([0.8])) == pytest.approx([0.76, 0.84])


@pytest.mark.parametrize("name,role,sweep", [("bifurcation_diagram", "sweep", "line"),
                                             ("climb_rate", "sweep", "line"),
                                             ("climb_rate", "sweep", "climb_only"),
                                             ("regime_map", "map", "map"),
                                             ("phase_portraits", "cases", "cases")])
def test_title_names_the_sweep_each_fixed_parameter_and_the_release(name, role, sweep, sweeps):
    ds = sweeps[sweep]
    title = _title(_draw(name, {role: ds}))
    assert title.startswith(f"sweep {sweep}")
    fixed = [k for k, c in ds.coords.items() if c.ndim == 0 and "units" in c.attrs]
    assert {"l_s", "m_s", "J_Ls"} <= set(fixed) or sweep == "map"
    for k in fixed:
        unit = style.unit_text(ds[k].attrs["units"])
        assert f"{style.SYMBOL.get(k, k)} = {float(ds[k]):.4g}{' ' + unit if unit else ''}" \
            in title.replace("\n", " "), (k, title)
    assert ("model: release contact" in title.replace("\n", " ")) == (sweep == "climb_only")
    # omega (from the default gamma) is fixed in each: in rad/s
    assert r"$\omega$ = 24.99 rad/s" in title.replace("\n", " ")
    assert all(len(line) < 130 for line in title.split("\n"))  # wrapped to the width


def test_bifurcation_points_visible_clear_of_the_frame_and_every_mark_in_the_legend(sweeps):
    ds = sweeps["line"]
    fig = _draw("bifurcation_diagram", {"sweep": ds})
    ax = fig.axes[0]
    pts = [ln for ln in ax.lines if ln.get_marker() == "."]
    # "." is a circle of half the marker size: >= 1 pt across, 3 px at 200 dpi
    assert pts and all(ln.get_markersize() >= 2 for ln in pts)
    lo, hi = ax.get_xlim()
    assert lo < 0.05 and hi > 0.85
    labels = _legend_labels(fig)
    for ln in ax.lines:  # every line, marker, vline has its entry
        assert not ln.get_label().startswith("_") and ln.get_label() in labels, ln


def test_a_failed_cell_has_its_own_marker_and_status_in_the_legend(sweeps):
    for name, sweep, xs, why in (
            ("bifurcation_diagram", "line", [0.05],
             "the orbit from the P1 is blocked\nafter 0 leaps"),
            ("climb_rate", "line", [0.05], "the orbit from the P1 is blocked"),
            # under the contact release both end: the climb stores no status of its own
            ("climb_rate", "climb_only", [0.05, 0.8], "the climb's orbit ended")):
        fig = _draw(name, {"sweep": sweeps[sweep]})
        ax = fig.axes[0]
        failed = [ln for ln in ax.lines if ln.get_label().startswith("no ")]
        assert len(failed) == 1, (name, sweep)
        assert failed[0].get_marker() == "|" and failed[0].get_markersize() >= 5
        assert list(failed[0].get_xdata()) == xs
        assert why in failed[0].get_label(), failed[0].get_label()
        assert failed[0].get_label() in _legend_labels(fig)


def test_climb_legend_states_n(sweeps):
    labels = _legend_labels(_draw("climb_rate", {"sweep": sweeps["line"]}))
    assert "forward orbit, mean of N = 12 leaps after 40 transient leaps" in labels


def test_regime_map_cells_whole_boundary_unclipped_no_regime_hatched(sweeps):
    ds = sweeps["map"].copy(deep=True)
    ds["regime"].values[0, 0] = -1  # a cell that raised: no regime
    fig = _draw("regime_map", {"map": ds})
    ax = fig.axes[0]
    assert ax.get_xlim() == pytest.approx((0.75, 0.95))  # l_s across: whole cells
    assert list(ax.get_xticks()) == pytest.approx([0.8, 0.9])  # a coarse grid's own values
    assert ax.get_ylim()[0] < 0.05 and ax.get_ylim()[1] > 0.8
    labels = _legend_labels(fig)
    assert any(lab.startswith("no regime (cell status:") for lab in labels), labels
    hatched = [c for c in ax.collections if c.get_hatch()]
    assert len(hatched) == 1
    assert "unstable P1, orbit ends (no gait)" in labels  # the A = 0.05 row: blocked


def test_regime_map_boundary_points_are_not_clipped(sweeps):
    """The continuation's points on the map's first and last grid values are drawn whole."""
    import xarray as xr

    plt = style.pyplot()
    kinds = ["none", "period_doubling", "neimark_sacker", "fold"]
    dirs = ["none", "loses_stability", "gains_stability"]
    b = xr.Dataset({"boundary_kind": (("l_s", "boundary"), [[1], [1]]),
                    "boundary_direction": (("l_s", "boundary"), [[1], [1]]),
                    "boundary_value": (("l_s", "boundary"), [[0.8], [0.5]])},
                   coords={"l_s": [0.8, 0.9]}, attrs={"grid_dims": "l_s"})
    b.boundary_kind.attrs["flag_meanings"] = " ".join(kinds)
    b.boundary_direction.attrs["flag_meanings"] = " ".join(dirs)
    with style.paper_style():
        fig = G.draw_regime_map(sweeps["map"], b, "l_s", "A", title=True)
    plt.close(fig)
    line = [ln for ln in fig.axes[0].lines if ln.get_marker() == "."][0]
    assert list(line.get_xdata()) == [0.8, 0.9]
    assert not line.get_clip_on()
    with style.paper_style():  # a boundary beyond the map: cut at its frame
        fig = G.draw_regime_map(sweeps["map"], b.assign(boundary_value=b.boundary_value * 2),
                                "l_s", "A")
    plt.close(fig)
    assert [ln for ln in fig.axes[0].lines if ln.get_marker() == "."][0].get_clip_on()


def test_a_cell_that_raised_is_marked_with_the_cells_status(sweeps):
    """on_cell_error: record leaves the analyses' statuses empty (-1): the cell's is named."""
    ds = sweeps["line"].copy(deep=True)
    names = str(ds.status.attrs["flag_meanings"]).split()
    assert "exception" in names
    ds["status"].values[2] = names.index("exception")
    ds["orbit_status"].values[2] = -1
    ds["orbit_theta"].values[2, :] = np.nan
    ds["climb_per_leap"].values[2] = np.nan
    got = G.failed_cells(ds, "A")
    assert sorted(got) == ["blocked", "cell:exception"]
    assert list(got["cell:exception"][0]) == [0.85]
    labels = _legend_labels(_draw("bifurcation_diagram", {"sweep": ds}))
    assert any("A$ = 0.85: not computed (cell status exception)" in lab for lab in labels), labels


def test_log_spaced_axis_drawn_in_log(sweeps):
    ds = sweeps["line"].assign_coords(A=[1e-3, 1e-2, 1e-1])
    fig = _draw("climb_rate", {"sweep": ds})
    ax = fig.axes[0]
    assert ax.get_xscale() == "log"
    assert ax.get_xlim()[0] < 1e-3 and ax.get_xlim()[1] > 1e-1


def test_one_cell_has_room_around_it(sweeps):
    ds = sweeps["line"].isel(A=[1])
    for name in ("bifurcation_diagram", "climb_rate"):
        lo, hi = _draw(name, {"sweep": ds}).axes[0].get_xlim()
        assert lo < 0.8 < hi and hi - lo > 0.1


def test_paper_figures_have_no_title(sweeps):
    plt = style.pyplot()
    with style.paper_style():
        figs = [G.draw_bifurcation(sweeps["line"], "A"), G.draw_climb_rate(sweeps["line"], "A"),
                G.draw_regime_map(sweeps["map"], None, "l_s", "A")]
    for fig in figs:
        assert fig._suptitle is None and not fig.axes[0].get_title()
        plt.close(fig)
