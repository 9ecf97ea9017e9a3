"""`dsac study`: a study file of one's own run end to end into its own folder (the shipped
example, config/examples/arm_and_mass.yaml, over A x l_s and m_s), its figures and datasets;
the generic figures; the user's errors, each one line with exit code 2 before any job; the
regime of descending stable gaits.

The end-to-end run is marked slow (Snakemake in a subprocess, ~40 s on 2 cores)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from dsac.cli import main
from dsac.plots.paper import FIGURES
from dsac.study import generic_figures, study_config

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "config" / "examples" / "arm_and_mass.yaml"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


@pytest.fixture(scope="module")
def example_run(example_study):
    """The shipped example through the one command (conftest's ``example_study``, shared with
    tests/docs/test_docs.py)."""
    return example_study


@pytest.mark.slow
def test_example_runs_into_its_own_folder(example_run):
    out, proc, before, after = example_run
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert before == after  # the repository's results/ and config/config.yaml untouched
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("dsac study: done in ")
    assert "results/sweeps/arm_map.nc: A 20 x l_s 20; stable_p1 " in proc.stdout
    # the written config: the file over the defaults, nothing of the paper's
    cfg = yaml.safe_load((out / "config" / "config.yaml").read_text())
    assert list(cfg["sweeps"]) == ["arm_map", "arm_boundary", "mass_line"]
    assert "reproduction" not in cfg and cfg["animation"]["enabled"] is False
    assert cfg["model"]["params"]["A"] == 0.8 and cfg["model"]["release"] == "paper"
    assert sorted(cfg["figures"]) == ["arm_map_regime_map", "mass_line_bifurcation",
                                      "mass_line_climb_rate"]
    figs = sorted(p.name for p in (out / "results" / "figures").iterdir())
    assert figs == sorted(f"{f}.{x}" for f in cfg["figures"] for x in ("png", "pdf"))
    for f in cfg["figures"]:
        png = (out / "results" / "figures" / f"{f}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000
    assert not (out / "results" / "reproduction").exists()


@pytest.mark.slow
def test_example_dataset_opens_with_xarray_and_holds_the_classification(example_run):
    import xarray as xr

    from dsac import Model
    from dsac.analysis import classify
    from dsac.analysis.regimes import REGIMES

    out = example_run[0]
    with xr.open_dataset(out / "results" / "sweeps" / "arm_map.nc") as ds:
        assert list(ds.regime.dims) == ["A", "l_s"]
        np.testing.assert_allclose(ds.A.values, np.linspace(0.2, 1.2, 20))
        np.testing.assert_allclose(ds.l_s.values, np.linspace(0.6, 1.2, 20))
        reg = np.asarray(ds.regime.values).astype(int)
        assert ds.regime.attrs["flag_meanings"].split() == list(REGIMES)
    names = np.asarray(REGIMES)[reg]
    # one cell recomputed in-process: the same regime
    i, j = 10, 5
    c = classify(Model().replace(A=float(np.linspace(0.2, 1.2, 20)[i]),
                                 l_s=float(np.linspace(0.6, 1.2, 20)[j])),
                 n_transient=60, n_keep=40)
    assert names[i, j] == c.regime == "stable_p1"
    # the low-A corner slides down: its own regime, not "stable period-1"
    assert names[0, 0] == "stable_p1_descending"
    # the period-doubling line of the continuation sweep separates the map's stable P1 cells
    # (below it) from the unstable ones (above it) at l_s = 1.0
    with xr.open_dataset(out / "results" / "sweeps" / "arm_boundary.nc") as b:
        k = int(np.argmin(np.abs(b.l_s.values - 1.0)))
        kinds = np.asarray(b.boundary_kind.attrs["flag_meanings"].split())
        at = kinds[np.asarray(b.boundary_kind.values[k]).astype(int)].tolist()
        assert at == ["neimark_sacker", "period_doubling"]  # gains stability at A ~ 0.31
        a_ns, a_pd = (float(v) for v in b.boundary_value.values[k])
    assert 0.25 < a_ns < 0.35 and 0.70 < a_pd < 0.82
    col = int(np.argmin(np.abs(np.linspace(0.6, 1.2, 20) - 1.0)))
    A = np.linspace(0.2, 1.2, 20)
    assert set(names[(A > 0.35) & (A < a_pd - 0.06), col]) == {"stable_p1"}
    assert "stable_p1" not in set(names[A > a_pd + 0.06, col])
    with xr.open_dataset(out / "results" / "sweeps" / "mass_line.nc") as ds:
        rate = ds.climb_per_leap.values
        assert ds.m_s.size == 31
    assert np.all(np.diff(rate[:10]) > 0) and rate[0] > 0.3  # heavier body: faster climb


@pytest.mark.slow
def test_rerun_is_up_to_date(example_run):
    out = example_run[0]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "dsac", "study", str(EXAMPLE), "--out", str(out),
                           "--", "-n"], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr


# ------------------------------------------------------------------------------------------
# the study file over the defaults, the generic figures
# ------------------------------------------------------------------------------------------
def test_example_gets_the_generic_figures_that_fit():
    cfg, notes = study_config(EXAMPLE, SCHEMA, FIGURES)
    assert notes == []
    assert cfg["figures"] == {
        "arm_map_regime_map": {"plot": "regime_map",
                               "sweeps": {"map": "arm_map", "boundary": "arm_boundary"},
                               "options": {}},
        "mass_line_bifurcation": {"plot": "bifurcation_diagram", "sweeps": {"sweep": "mass_line"},
                                  "options": {}},
        "mass_line_climb_rate": {"plot": "climb_rate", "sweeps": {"sweep": "mass_line"},
                                 "options": {}},
    }
    assert cfg["model"]["params"]["l_s"] == 0.8 and cfg["sweeps"]["mass_line"]["fixed"] == {
        "l_s": 1.0}


def _study(tmp_path, text: str) -> Path:
    p = tmp_path / "my.yaml"
    p.write_text(text)
    return p


def test_a_sweep_without_a_fitting_figure_gets_a_note(tmp_path):
    p = _study(tmp_path, "sweeps:\n  s:\n    grid: {A: {values: [0.5, 0.8]}}\n"
                         "    analysis: {classify: true}\n")
    cfg, notes = study_config(p, SCHEMA, FIGURES)
    assert cfg["figures"] == {} and len(notes) == 1 and "sweep s (1 axis: A" in notes[0]


def test_figures_section_given_means_only_those(tmp_path):
    p = _study(tmp_path, "sweeps:\n  s:\n"
                         "    grid: {A: {values: [0.5, 0.8]}, m_s: {values: [0.6, 0.7]}}"
                         "\n    analysis: {classify: true}\nfigures: {}\n")
    cfg, _ = study_config(p, SCHEMA, FIGURES)
    assert cfg["figures"] == {}
    generic, _ = generic_figures(cfg)
    assert list(generic) == ["s_regime_map"]


def test_generic_figures_draw_any_axes(tmp_path):
    """A regime map over (m_s, A) and phase portraits at points of a 2-D sweep, drawn
    in-process from a shard computed here."""
    from dsac import study as S
    from dsac.io import decorated
    from dsac.plots.paper import draw

    p = _study(tmp_path, "sweeps:\n  s:\n"
                         "    grid: {A: {values: [0.5, 0.8]}, m_s: {values: [0.6, 0.7]}}\n"
                         "    analysis:\n      classify: {n_transient: 20, n_keep: 20}\n"
                         "      orbit: {n_maps: 20, n_transient: 50}\n"
                         "      spectrum: {n_leaps: 16, n_transient: 20}\n"
                         "      trajectory: {n_leaps: 2, n_transient: 50, dt: 0.05}\n"
                         "figures:\n  pts:\n    plot: phase_portraits\n    sweeps: {cases: s}\n"
                         "    options: {points: [{A: 0.8, m_s: 0.7}, {A: 0.5, m_s: 0.6}]}\n"
                         "  map:\n    plot: regime_map\n    sweeps: {map: s}\n"
                         "    options: {x: m_s}\n")
    cfg, _ = study_config(p, SCHEMA, FIGURES)
    ds = decorated(S.run_shard(S.resolve_sweep(cfg, "s"), 0, 1))
    for fid, fig in cfg["figures"].items():
        png = tmp_path / f"{fid}.png"
        f = draw(fid, {"cases" if fid == "pts" else "map": ds}, fig["options"], plot=fig["plot"],
                 png=png)
        assert png.stat().st_size > 5000
        if fid == "map":
            ax = f.axes[0]
            assert ax.get_xlabel() == r"$m_s = m/(m+M)$" and ax.get_ylabel() == r"$A$ (rad)"
            assert ax.get_xlim() == pytest.approx((0.55, 0.75))  # whole cells
        else:
            texts = [t.get_text() for t in f.axes[0].texts]
            assert texts[0].startswith(r"$A = 0.8$ rad, $m_s$ = 0.7")


# ------------------------------------------------------------------------------------------
# the user's errors: one line, exit code 2, nothing run or written
# ------------------------------------------------------------------------------------------
GOOD_SWEEP = "    grid: {A: {start: 0.3, stop: 1.0, num: 3}, l_s: {values: [0.7, 0.9]}}\n" \
             "    analysis: {classify: true}\n"


@pytest.mark.parametrize("text, message", [
    ("sweeps:\n  s:\n" + GOOD_SWEEP + "    shard: 2\n",
     "config error: sweeps.s.shard: unknown key; allowed: analysis, curves, description, fixed, "
     "grid, jacobian, on_cell_error, options, reading, release, shards"),
    ("sweep:\n  s:\n" + GOOD_SWEEP,
     "config error: sweep: unknown key; allowed: animation, figures, model, preset, reproduction, "
     "sweeps"),
    ("sweeps:\n  s:\n" + GOOD_SWEEP
     + "figures:\n  f3: {plot: fig3_stability_map, sweeps: {map: s}}\n",
     "config error: figures.f3.sweeps.map = 's': the sweep's grid is over A, l_s; allowed: a "
     "grid over A or omega"),
    ("sweeps:\n  s:\n" + GOOD_SWEEP + "figures:\n  m: {plot: regime_map, sweeps: {map: s}, "
     "options: {x: omega}}\n",
     "config error: figures.m.options.x = 'omega'; allowed: an axis of sweep s: A, l_s"),
    ("sweeps:\n  s:\n" + GOOD_SWEEP + "  b:\n    grid: {omega: {values: [20, 30]}}\n"
     "    analysis: {continuation: {param: A, start: 0.5, stop: 1.2}}\n"
     "figures:\n  m: {plot: regime_map, sweeps: {map: s, boundary: b}}\n",
     "config error: figures.m.sweeps.boundary = 'b': its grid is over omega and its continuation "
     "follows A; allowed: a grid over one of A, l_s with the continuation along the other (the "
     "map's plane)"),
    ("sweeps:\n  s:\n    grid: {A: {values: [0.5, 0.8], start: 0.1, stop: 1.0, num: 3}}\n"
     "    analysis: {classify: true}\n",
     "config error: sweeps.s.grid.A = {\"values\": [0.5, 0.8], \"start\": 0.1, \"stop\": 1.0, "
     "\"num\": 3}; allowed: either values or start, stop and num, not both"),
    ("model: {params: {A: 0.8}}\n",
     "config error: {path}: sweeps is missing or empty; allowed: at least one sweep "
     "(config/README.md, section sweeps)"),
    ("", "config error: {path} is empty; allowed: a mapping with at least a sweeps section"),
])
def test_user_errors_are_one_line_before_any_job(tmp_path, capsys, text, message):
    p = _study(tmp_path, text)
    out = tmp_path / "run"
    rc = main(["study", str(p), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err == f"dsac study: {message.replace('{path}', str(p))}\n"
    assert not out.exists()  # nothing written, no Snakemake started


@pytest.mark.parametrize("argv, message", [
    (["--out", str(ROOT)], "--out = '{root}' is the repository's root; allowed: a folder of "
     "its own, e.g. runs/my (the paper's config and results stay as they are)"),
    (["--out", str(ROOT / "results" / "x")], "--out = '{root}/results/x' is the repository's "
     "results; allowed: a folder of its own, e.g. runs/my (the paper's config and results stay "
     "as they are)"),
    (["--out", "{tmp}/run", "--", "--configfile", "x.yaml"], "--configfile after --: set by dsac "
     "study itself; allowed: --out, --cores and --profile before --, other Snakemake options "
     "after it"),
    (["--out", "{tmp}/run", "--", "--no-such-option"], "after --: unrecognized arguments: "
     "--no-such-option (Snakemake's options: snakemake --help)"),
])
def test_bad_flags_are_one_line(tmp_path, capsys, argv, message):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    rc = main(["study", str(EXAMPLE), *argv])
    err = capsys.readouterr().err
    assert rc == 2
    assert err == f"dsac study: {message.replace('{root}', str(ROOT))}\n"
    assert not (tmp_path / "run").exists()


def test_a_folder_with_a_foreign_config_is_refused(tmp_path, capsys):
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text("sweeps: {}\n")
    rc = main(["study", str(EXAMPLE), "--out", str(tmp_path)])
    assert rc == 2 and "holds a config/config.yaml that dsac study did not write" in \
        capsys.readouterr().err
    assert (tmp_path / "config" / "config.yaml").read_text() == "sweeps: {}\n"


def test_profile_must_exist(tmp_path, capsys):
    rc = main(["study", str(EXAMPLE), "--out", str(tmp_path / "r"), "--profile", "nowhere"])
    err = capsys.readouterr().err
    assert rc == 2 and "--profile = 'nowhere': no profile folder" in err
    assert "cluster-generic, local, slurm" in err


# ------------------------------------------------------------------------------------------
# regimes: climbing and descending stable period-1 gaits
# ------------------------------------------------------------------------------------------
def test_descending_stable_gait_is_its_own_regime(capsys):
    from dsac.analysis.regimes import REGIME_CODE, REGIME_LABEL, REGIMES

    assert REGIMES[:8] == ("no_fixed_point", "stable_p1", "unstable_p1_stable_p2", "stable_pk",
                           "quasi_periodic", "chaotic", "failed", "unstable_no_attractor")
    assert REGIME_CODE["stable_p1_descending"] == 8
    assert REGIME_LABEL["stable_p1_descending"] == "stable period-1, descending"
    assert main(["classify", "--A", "0.1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["regime"] == "stable_p1_descending" and d["code"] == 8 and d["period"] == 1
    assert d["climb_per_leap"] == pytest.approx(-0.98727, abs=1e-4)
    assert main(["classify", "--json"]) == 0  # Table I climbs
    d = json.loads(capsys.readouterr().out)
    assert d["regime"] == "stable_p1" and d["climb_per_leap"] > 0.7


def test_a_long_line_gets_phase_portraits_at_six_of_its_values(tmp_path):
    p = _study(tmp_path, "sweeps:\n  w:\n    grid: {omega: {start: 10, stop: 100, num: 10}}\n"
                         "    analysis: {orbit: true, spectrum: true, trajectory: true}\n")
    cfg, notes = study_config(p, SCHEMA, FIGURES)
    assert notes == [] and sorted(cfg["figures"]) == ["w_bifurcation", "w_phase_portraits"]
    pts = cfg["figures"]["w_phase_portraits"]["options"]["points"]
    np.testing.assert_allclose(pts, [10.0, 30.0, 50.0, 60.0, 80.0, 100.0])  # evenly spread


def test_dry_run_with_a_profile_writes_nothing(tmp_path, capfd):
    out = tmp_path / "run"
    rc = main(["study", str(EXAMPLE), "--out", str(out), "--profile", "local", "--", "-n"])
    cap = capfd.readouterr()
    assert rc == 0, cap.err[-3000:]
    assert "This was a dry-run" in cap.out + cap.err
    assert "sweep_shard                       4" in cap.out + cap.err  # arm_map 2, the others 1
    assert not out.exists()  # not even the config (tests/study/test_study_folder.py: nowhere)


@pytest.mark.slow
def test_study_json_summary_and_stale_files(example_run, tmp_path):
    """``--json``: the summary as one JSON object on stdout (Snakemake's output on stderr); a
    sweep dropped from the study file leaves its .nc, which the summary lists as stale. Run on
    a copy of the example's folder (times kept: Snakemake has nothing to do)."""
    import json
    import shutil
    import subprocess
    import sys

    out = tmp_path / "copy"
    shutil.copytree(example_run[0], out, symlinks=True)
    shutil.copy2(out / "results" / "sweeps" / "mass_line.nc", out / "results" / "sweeps" / "old.nc")
    proc = subprocess.run([sys.executable, "-m", "dsac", "study", str(EXAMPLE), "--out", str(out),
                           "--json"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    done = json.loads(proc.stdout)  # stdout is the JSON object alone
    assert done["folder"] == str(out) and done["seconds"] > 0
    by_path = {d["path"]: d for d in done["datasets"]}
    assert list(by_path) == ["results/sweeps/arm_map.nc", "results/sweeps/arm_boundary.nc",
                             "results/sweeps/mass_line.nc"]
    arm = by_path["results/sweeps/arm_map.nc"]
    assert arm["dims"] == {"A": 20, "l_s": 20} and sum(arm["regimes"].values()) == 400
    assert done["stale"] == ["results/sweeps/old.nc"]
    assert "results/figures/arm_map_regime_map.png" in done["figures"]
    from dsac.cli.study import summary_lines

    lines = summary_lines(done)
    assert lines[-1] == ("  stale: results/sweeps/old.nc (its sweep is no longer in the study "
                         "file; not updated)")
    assert lines[0].startswith("  results/sweeps/arm_map.nc: A 20 x l_s 20; stable_p1 ")


def test_study_help_states_its_own_exit_codes(capsys):
    from dsac.cli import build_parser
    from dsac.cli.study import EXIT_CODES

    with pytest.raises(SystemExit):
        build_parser().parse_args(["study", "--help"])
    out = capsys.readouterr().out
    assert EXIT_CODES in out and "1    the workflow failed" in out and "--json" in out
