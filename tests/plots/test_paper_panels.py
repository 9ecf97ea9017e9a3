"""No empty panel: the paper's figures under the preset paper_fit, where the model has no gait
at a requested point, say why and show the transient up to the failure; Figs. 4 and 8 mark the
doublings of their own data and the cells without a gait; Fig. 5b shows the sweep's own
doubling; the leg_com 0.55 torus figure carries the wall-pull warning."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from dsac import study as S
from dsac.plots import generic as G
from dsac.plots import paper as F
from dsac.plots import reproduction as P
from dsac.plots.style import paper_style

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


def _has_data(ax) -> bool:
    for line in ax.lines:
        x = np.asarray(line.get_xdata(), dtype=float)
        if x.size and np.isfinite(x).any():
            return True
    return bool(ax.collections or ax.images)


def _says_why(ax) -> bool:
    return any(t.get_text().strip() for t in ax.texts)


def _empty_panels(fig) -> list[str]:
    """The visible axes of ``fig`` with neither data nor a text (their titles, to name them)."""
    return [ax.get_title() or repr(ax) for ax in fig.axes
            if ax.axison and not _has_data(ax) and not _says_why(ax)]


@pytest.fixture(scope="module")
def preset_cases():
    """The two case sweeps under paper_fit, small: 25 (on the doubling), 30, 35 (P2), 55, 60
    rad/s (no gait: blocked) and l_s 0.9, 0.8 (P1), 0.73 (no gait)."""
    from dsac.io import decorated

    cfg = yaml.safe_load(TEST_CONFIG.read_text())
    cfg["preset"] = "paper_fit"
    om, ls = cfg["sweeps"]["omega_cases"], cfg["sweeps"]["ls_cases"]
    om["grid"] = {"omega": {"values": [25.0, 30.0, 35.0, 55.0, 60.0]}}
    om["analysis"]["classify"] = {"n_transient": 100, "n_keep": 50}
    ls["grid"] = {"l_s": {"values": [0.9, 0.8, 0.73]}}
    cfg["sweeps"] = {"omega_cases": om, "ls_cases": ls}
    cfg["figures"] = {}
    c = S.check_config(cfg, SCHEMA, F.FIGURES)
    return {n: decorated(S.run_shard(S.resolve_sweep(c, n), 0, 1)) for n in c["sweeps"]}


def test_a_case_without_a_gait_keeps_its_transient_and_why(preset_cases):
    ds = preset_cases["omega_cases"]
    names = str(ds.traj_status.attrs["flag_meanings"]).split()
    c = ds.sel(omega=55.0)
    assert names[int(c.traj_status)] == "blocked"  # the preset's orbit digs into the wall
    assert int(c.traj_n_ok) == int(c.orbit_n_ok) > 0  # the same start, the same failure
    assert int(c.traj_n) > 0 and np.isfinite(c.release_theta.values).sum() >= 2
    g = ds.sel(omega=30.0)  # a gait: on the attractor, after the transient
    assert names[int(g.traj_status)] == "ok" and int(g.traj_n_ok) == 100


@pytest.mark.parametrize("fid, role, options", [
    ("fig6_omega_55_60", "omega_cases", {"values": [55.0, 60.0], "closeup": True}),
    ("fig9_ls_cases", "ls_cases", {"values": [0.9, 0.8, 0.73], "closeup": True}),
    ("fig5b_omega_doubling", "omega_cases", {}),
])
def test_no_panel_of_the_preset_figures_is_empty(preset_cases, fid, role, options):
    with paper_style():
        fig = F.FIGURES[fid]({"cases": preset_cases[role]}, **options)
    assert not _empty_panels(fig)
    texts = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    if fid != "fig5b_omega_doubling":
        assert "blocked after" in texts and "no spectrum" in texts and "no close-up" in texts
    legend = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    if fid != "fig5b_omega_doubling":  # the transient's marks are in a legend
        assert "no gait: the transient's last leaps" in legend


def test_fig5b_shows_the_preset_s_own_doubling(preset_cases):
    ds = preset_cases["omega_cases"]
    assert F.doubling_cases(ds, "omega") == [25.0, 30.0, 35.0]
    with paper_style():
        fig = F.FIGURES["fig5b_omega_doubling"]({"cases": ds})
    labels = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert [lab.split("\n")[0] for lab in labels] == [r"$\omega = 25$ rad/s",
                                                      r"$\omega = 30$ rad/s",
                                                      r"$\omega = 35$ rad/s"]


def _bif(dim: str, vals: np.ndarray, p2: np.ndarray, p1: np.ndarray, blocked: np.ndarray):
    """A synthetic 1-D bifurcation sweep: cells with a P2 (two points), a stable P1, or a
    forward orbit blocked after 40 leaps (no kept point)."""
    n_map = 4
    th = np.full((vals.size, n_map), np.nan)
    th[p1] = -0.25
    th[p2] = np.array([0.2, -0.8, 0.2, -0.8])
    period = np.where(p1, 1, np.where(p2, 2, 0)).astype(np.int16)
    stable = np.where(p1, 1, 0).astype(np.int8)
    regime = np.where(p1, "stable_p1", np.where(p2, "unstable_p1_stable_p2",
                                                  "unstable_no_attractor"))
    status = np.where(blocked, 2, 0).astype(np.int8)
    flags = "ok no_wall blocked fall nonfinite flagged not_run no_ok_leap step_limit"
    return xr.Dataset(
        {"orbit_theta": ((dim, "map"), th), "orbit_period": (dim, period),
         "stable": (dim, stable), "regime_name": (dim, regime),
         "orbit_status": (dim, status, {"flag_meanings": flags}),
         "orbit_n_ok": (dim, np.where(blocked, 40, 2000).astype(np.int32)),
         "theta_star": (dim, np.full(vals.size, -0.25)),
         "stable_p2": (dim, p2.astype(np.int8))},
        coords={dim: vals}, attrs={"grid_dims": dim})


def test_fig8_marks_the_doubling_of_its_own_data():
    ls = np.round(np.linspace(0.6, 1.3, 211), 12)
    blocked = (ls < 0.7533) | (ls > 1.235)  # paper_fit: P2 lost both ways
    p2 = ~blocked & ((ls < 0.8) | (ls > 1.205))
    ds = _bif("l_s", ls, p2, ~blocked & ~p2, blocked)
    found = G.doublings(ds, "l_s")
    assert [w for _v, w in found] == ["decreases", "increases"]
    assert found[0][0] == pytest.approx(ls[ls < 0.8].max())  # the first P2 cell below 0.8
    with paper_style():
        fig = F.FIGURES["fig8_bifurcation_ls"]({"bif": ds})
    ax = fig.axes[0]
    marks = sorted(float(line.get_xdata()[0]) for line in ax.lines if line.get_linestyle() == ":")
    assert marks == pytest.approx(sorted(v for v, _w in found))
    labels = ax.get_legend().get_texts()
    text = " ".join(t.get_text() for t in labels)
    assert "period doubling: first period-2 cell $l_s$ = 0.7967 (as $l_s$ decreases)" in text
    assert text.count("blocked") == 1 and "after 40 leaps" in text and "no stable P2" in text
    assert "no gait at $l_s$ = 0.6–0.75, 1.237–1.3" in text  # each run of failed cells
    assert not _empty_panels(fig)


def test_fig4_says_where_and_why_its_p2_ends():
    w = np.arange(10.0, 120.5, 0.5)
    blocked = w >= 38.5
    p2 = (w > 25.0) & ~blocked
    ds = _bif("omega", w, p2, w <= 25.0, blocked)
    with paper_style():
        fig = F.FIGURES["fig4_bifurcation_omega"]({"bif": ds})
    ax = fig.axes[0]
    text = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert r"no gait at $\omega$ = 38.5–120" in text and "blocked" in text
    ticks = [line for line in ax.lines if line.get_marker() == "|"]
    assert len(ticks) == 1 and np.asarray(ticks[0].get_xdata()).min() == 38.5
    assert min(v for v, _way in G.doublings(ds, "omega")) == 25.5


def test_the_torus_figure_is_labelled_as_needing_the_wall_to_pull():
    from dsac.reproduction.analogue import analogue_dataset

    ds = analogue_dataset(omegas=(55.0,), n_transient=3000, n_keep=100, n_forces=20)
    assert float(ds.max_lambda_n[0]) > 0 and int(ds.pulled_stances[0]) > 0
    assert {"tension_landing", "tension_stance"} <= set(str(ds.flags.values[0]).split())
    assert np.isinf(float(ds.friction_demand[0]))  # the wall pulls: no friction suffices
    assert float(ds.p1_modulus[0, 0]) > 1.0  # the P1 it surrounds is unstable
    with paper_style():
        fig = P.fig_torus_analogue(ds)
    texts = [t.get_text() for t in fig.texts] + [ax.get_title("left") for ax in fig.axes]
    assert any("NOT ADMISSIBLE" in t and P.WALL_PULL in t for t in texts)
    assert all(P.WALL_PULL in ax.get_title("left") for ax in fig.axes[::2])
    assert "Not the paper's model" in fig._suptitle.get_text()
    assert not _empty_panels(fig)


def test_fig12_names_a_transient_as_such(preset_cases):
    with paper_style():
        fig = F.FIGURES["fig12_time_series"]({"cases": preset_cases["omega_cases"]},
                                             values=(30.0, 55.0), n_leaps=2)
    titles = [ax.get_title("left") for ax in fig.axes]
    assert "blocked after" not in titles[0] and "shown:" not in titles[0]
    assert "the orbit is blocked after" in titles[1] and "before the failure" in titles[1]
    assert not _empty_panels(fig)
