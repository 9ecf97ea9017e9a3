"""dsac.plots (paper figures, style, animation) and `dsac animate`: every registered figure
draws from small datasets computed in-process (the workflow test draws them through Snakemake)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from dsac import study as S
from dsac.plots import paper as F
from dsac.plots import style

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
PAPER_FIGURES = ("fig2_cycle", "fig3_stability_map", "fig4_bifurcation_omega", "fig5_omega_15_30",
                 "fig6_omega_55_60", "fig7_climb_rate", "fig8_bifurcation_ls", "fig9_ls_cases",
                 "fig12_time_series")


@pytest.fixture(scope="module")
def config():
    return S.check_config(yaml.safe_load(TEST_CONFIG.read_text()), SCHEMA, F.FIGURES)


@pytest.fixture(scope="module")
def datasets(config):
    """Every sweep of the .test config, computed in one piece (no files)."""
    from dsac.io import decorated as _decorate

    out = {}
    for name in config["sweeps"]:
        sw = S.resolve_sweep(config, name)
        out[name] = _decorate(S.run_shard(sw, 0, 1))
    for name, sw in config["sweeps"].items():  # a sweep's curves: seeded by another's rows
        if sw.get("curves"):
            seeds = sw["curves"]["seeds"].get("continuation")
            out[f"{name}.curves"] = _decorate(S.run_curves(S.resolve_curves(config, name),
                                                           out.get(seeds)))
    return out


def figure_data(fid, config, datasets):
    """role -> dataset of one figure: a role that reads curves gets its sweep's curves."""
    fig = config["figures"][fid]
    needs = F.FIGURES[fig.get("plot") or fid].needs
    return {role: datasets[f"{name}.curves" if needs[role].curves else name]
            for role, name in fig["sweeps"].items()}


def test_registry_holds_every_paper_figure_with_a_caption():
    for name in PAPER_FIGURES:
        assert name in F.FIGURES, name
    for name in F.FIGURES:
        assert (ROOT / "workflow" / "report" / f"{name}.rst").is_file(), name
        assert F.FIGURES[name].__doc__, name


def test_shipped_configs_draw_every_registered_figure():
    """The paper's configs draw every paper figure; the generic ones are what a study draws
    (tests/study/test_study.py draws them through `dsac study`)."""
    from dsac.plots.generic import GENERIC

    assert set(F.PAPER) | set(GENERIC) == set(F.FIGURES) and not set(F.PAPER) & set(GENERIC)
    for path in (ROOT / "config" / "config.yaml", TEST_CONFIG):
        cfg = yaml.safe_load(path.read_text())
        plotted = {f.get("plot") or fid for fid, f in cfg["figures"].items()}
        assert plotted == set(F.PAPER), path


@pytest.mark.parametrize("fid", sorted(yaml.safe_load(TEST_CONFIG.read_text())["figures"]))
def test_each_figure_writes_png_and_pdf(fid, config, datasets, tmp_path):
    fig = config["figures"][fid]
    data = figure_data(fid, config, datasets)
    png, pdf = tmp_path / f"{fid}.png", tmp_path / f"{fid}.pdf"
    F.draw(fid, data, fig.get("options", {}), plot=fig.get("plot"), png=png, pdf=pdf)
    assert png.stat().st_size > 5000 and pdf.stat().st_size > 3000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pdf.read_bytes()[:5] == b"%PDF-"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([png.name, pdf.name])


def test_axes_are_labelled_with_units(config, datasets):
    plt = style.pyplot()
    with style.paper_style():
        for fid in ("fig3_stability_map", "fig4_bifurcation_omega", "fig7_climb_rate",
                    "fig12_time_series"):
            fig = config["figures"][fid]
            data = figure_data(fid, config, datasets)
            f = F.FIGURES[fid](data, **fig.get("options", {}))
            labelled = [ax for ax in f.axes if ax.get_xlabel() or ax.get_ylabel()]
            assert labelled, fid
            for ax in labelled:
                for text in (ax.get_xlabel(), ax.get_ylabel()):
                    if text:
                        assert "(" in text and ")" in text, (fid, text)  # a unit in brackets
            plt.close(f)


def test_stability_map_marks_the_regions(config, datasets):
    ds = datasets["stability_map"]
    names = set(np.unique(ds.regime_name.values))
    assert "stable_p1" in names
    b = datasets["pd_boundary"]
    assert "period_doubling" in set(np.unique(b.boundary_kind_name.values))


def test_save_never_leaves_a_half_written_file(tmp_path, monkeypatch):
    plt = style.pyplot()
    fig = plt.figure()
    target = tmp_path / "x.png"

    def broken(self, fname, **kw):
        Path(fname).write_bytes(b"half")
        raise RuntimeError("renderer died")

    monkeypatch.setattr(type(fig), "savefig", broken)
    with pytest.raises(RuntimeError):
        style.save(fig, png=target)
    assert list(tmp_path.iterdir()) == []
    plt.close(fig)


def test_unknown_figure_is_a_clear_error():
    with pytest.raises(KeyError, match="not registered"):
        F.draw("fig99", {})


# -- the animation --------------------------------------------------------------------------
def test_dsac_animate_cli_writes_a_gif(tmp_path, capsys):
    from PIL import Image

    from dsac.cli import main

    out = tmp_path / "climb.gif"
    rc = main(["animate", "--out", str(out), "--leaps", "1", "--transient", "20",
               "--frames-per-leap", "4", "--dpi", "30", "--json"])
    assert rc == 0
    assert '"frames"' in capsys.readouterr().out
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames >= 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["climb.gif"]


@pytest.mark.parametrize("argv", [["animate", "--leaps", "0"], ["animate", "--out", "x.png"],
                                  ["animate", "--A", "nan"], ["animate", "--fps", "many"]])
def test_dsac_animate_bad_arguments_are_one_line(argv, capsys):
    from dsac.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err and "\n" not in err and "Traceback" not in err


def _animate_climb_script():
    """The workflow script's functions (its Snakemake part runs only under Snakemake)."""
    import runpy

    return runpy.run_path(str(ROOT / "workflow" / "scripts" / "animate_climb.py"))


def test_animate_config_uses_table_i(tmp_path):
    animate_config = _animate_climb_script()["animate_config"]
    info = animate_config({"params": {"A": 0.8, "gamma": 0.03486}},
                          {"n_leaps": 1, "n_transient": 10, "frames_per_leap": 3, "dpi": 25},
                          tmp_path / "a.gif")
    assert info.frames >= 3 and info.climb > 0.5  # the Table I gait climbs ~0.77 d_wall/leap


def test_animate_climb_script_under_snakemake(tmp_path, monkeypatch):
    """The rule's script as Snakemake runs it: the GIF and a log line, nothing else."""
    import runpy
    import sys
    from types import SimpleNamespace

    monkeypatch.setattr(sys, "stderr", sys.stderr)  # the script points it at its log
    gif, log = tmp_path / "climb.gif", tmp_path / "animate.log"
    smk = SimpleNamespace(
        params=SimpleNamespace(model={"params": {"A": 0.8}, "release": "paper"},
                               animation={"n_leaps": 1, "n_transient": 5, "frames_per_leap": 2,
                                          "dpi": 20}),
        output=[str(gif)], log=[str(log)])
    runpy.run_path(str(ROOT / "workflow" / "scripts" / "animate_climb.py"),
                   init_globals={"snakemake": smk})
    assert gif.read_bytes()[:3] == b"GIF"
    assert f"wrote {gif}" in log.read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["animate.log", "climb.gif"]


def test_gif_never_leaves_a_half_written_file(tmp_path, monkeypatch):
    from PIL import Image

    from dsac import Model, Params
    from dsac.plots.animate import frames, render_gif

    tr = frames(Model(Params(A=0.8)), n_leaps=1, n_transient=5, frames_per_leap=2)

    def broken(self, fp, *args, **kw):
        Path(fp).write_bytes(b"half")
        raise RuntimeError("encoder died")

    monkeypatch.setattr(Image.Image, "save", broken)
    with pytest.raises(RuntimeError):
        render_gif(tr, tmp_path / "x.gif", dpi=20)
    assert list(tmp_path.iterdir()) == []


def test_figures_use_the_one_regime_table():
    """Colours and legend labels come from dsac.analysis.regimes, not a copy."""
    from dsac.analysis import regimes
    from dsac.plots import generic as G
    from dsac.plots import panels

    assert G.REGIME_COLOUR is regimes.REGIME_COLOUR and G.REGIME_LABEL is regimes.REGIME_LABEL
    assert panels.REGIME_LABEL is regimes.REGIME_LABEL
    for m in (F, G):
        assert not hasattr(m, "REGIME_COLOURS") and not hasattr(m, "REGIME_LABELS")
