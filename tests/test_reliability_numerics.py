"""The numerics under hostile input: no hang, no silent wrong science, exit codes that say
failure. Each test reproduces one input that could hang, mislead or exit 0, and asserts the
behaviour it gets.

1. Hangs: continuation bisection below the float spacing (``--tol 1e-17``; a sweep's
   ``continuation.tol: 1.0e-300``).
2. Silent wrong science: the stance step cap is the status ``step_limit`` (never ``ok`` or
   ``nonfinite``), covered by the declared range of ``max_step``, and a failed sweep cell;
   continuation along gamma on an omega grid; spectra from too few samples; a figure value
   that is not in the sweep.
3. Exit codes and outputs: a failed orbit, classification, spectrum or fixed point exits 1;
   a failed fixed point prints null / "-", not 0.0.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import signal
from pathlib import Path

import numpy as np
import pytest

from dsac import Model
from dsac import study as S
from dsac.analysis import bifurcations as B
from dsac.analysis.fixed_points import failed_fixed_point
from dsac.cli import main

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


@contextlib.contextmanager
def deadline(seconds: int):
    """Fail (instead of hanging the suite) when the block runs longer than ``seconds``."""

    def fire(signum, frame):
        raise AssertionError(f"still running after {seconds} s: a hang")

    old = signal.signal(signal.SIGALRM, fire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    capsys.readouterr()
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _config(sweep: dict, name: str = "s") -> dict:
    return {"sweeps": {name: copy.deepcopy(sweep)}}


def _config_error(config: dict) -> str:
    with pytest.raises(S.ConfigError) as e:
        S.check_config(config, SCHEMA)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


# ============================================================================================
# 1. hangs: the bisection of a continuation
# ============================================================================================
def test_continue_tol_below_float_spacing_is_a_usage_error(capsys):
    """Reproduces: `dsac continue --param A --from 0.8 --to 1.2 --steps 2 --tol 1e-17` (the
    bisection would wait for ever for a bracket narrower than the float spacing): exit 2 at
    once, one line naming --tol and the floor 1e-12 x max(1, |--from|, |--to|) = 1.2e-12."""
    with deadline(30):
        code, out, err = _cli(capsys, "continue", "--param", "A", "--from", "0.8", "--to",
                              "1.2", "--steps", "2", "--tol", "1e-17")
    assert code == 2 and out == ""
    msg = _one_line(err)
    assert "--tol" in msg and "1e-17" in msg and ">= 1.2e-12" in msg


def test_continue_at_the_tol_floor_ends(capsys):
    """At the floor itself the bisection ends (the bracket 0.2 wide halves ~37 times)."""
    with deadline(300):
        code, out, _ = _cli(capsys, "continue", "--param", "A", "--from", "0.8", "--to", "1.2",
                            "--steps", "2", "--tol", "1.2e-12", "--guess=-0.387448,0.371349",
                            "--json")
    assert code == 0
    import json

    b = json.loads(out)["boundaries"]
    pd = [x for x in b if x["kind"] == "period_doubling"]
    assert pd and pd[0]["bracket"][1] - pd[0]["bracket"][0] <= 1.2e-12
    assert pd[0]["value"] == pytest.approx(1.0053, abs=1e-3)


def test_library_continuation_refuses_tol_below_the_floor():
    with pytest.raises(ValueError, match=r"tol = 1e-300 .* allowed: >= 1.2e-12"):
        B.continuation(Model(), "A", 0.8, 1.2, n_steps=2, tol=1e-300)
    assert B.tol_floor(5.0, 60.0) == pytest.approx(6e-11)
    assert B.tol_floor(0.001, 0.002) == 1e-12


def test_bisection_stops_when_the_bracket_cannot_shrink():
    """_refine with a bracket one float wide and tol 0 (as a follow() family could ask):
    the midpoint equals an end, so it stops instead of looping for ever."""
    a, b = 1.0, math.nextafter(1.0, 2.0)
    stable = dataclasses.replace(failed_fixed_point(np.array([0.0, 0.0]), 1, "ok"), stable=True,
                                 moduli=np.array([0.999]), multipliers=np.array([-0.999 + 0j]))
    unstable = dataclasses.replace(stable, stable=False, moduli=np.array([1.001]),
                                   multipliers=np.array([-1.001 + 0j]))
    calls = []

    def solve(v, g):
        calls.append(v)
        return stable if v < b else unstable

    with deadline(10):
        out = B._refine(solve, "v", a, stable, b, unstable, 0.0)
    assert calls == [] and out.bracket == (a, b) and out.kind == "period_doubling"
    assert B._midpoint(a, b) is None and B._midpoint(1.0, 2.0) == 1.5


PD_SWEEP = {"grid": {"omega": {"values": [20.0, 30.0]}},
            "analysis": {"continuation": {"param": "A", "start": 0.3, "stop": 1.5,
                                          "n_steps": 4, "tol": 1.0e-300}}}


def test_sweep_continuation_tol_1e_300_is_refused_at_load():
    msg = _config_error(_config(PD_SWEEP))
    assert "sweeps.s.analysis.continuation.tol" in msg and "1e-300" in msg
    assert ">= 1e-12" in msg  # the schema's floor


def test_sweep_continuation_tol_below_the_relative_floor_is_refused_at_load():
    """omega from 5 to 60 rad/s: the floor is 1e-12 x 60 = 6e-11, above the schema's 1e-12."""
    sw = {"grid": {"A": {"values": [0.8]}},
          "analysis": {"continuation": {"param": "omega", "start": 5.0, "stop": 60.0,
                                        "tol": 2e-11}}}
    msg = _config_error(_config(sw))
    assert "sweeps.s.analysis.continuation.tol = 2e-11" in msg and ">= 6e-11" in msg
    sw["analysis"]["continuation"]["tol"] = 1e-10
    S.check_config(_config(sw), SCHEMA)


# ============================================================================================
# 2a. the stance step cap: a status of its own, covered by max_step's declared range
# ============================================================================================
#: a leg 1e-5 d_wall long between walls 6e-6 apart under gamma = 100: its stance swings so fast
#: that the error control cuts the steps far below max_step, and every default start of the
#: period-1 search uses up the step budget (found by a scan; ~0.04 s a leap)
STIFF = {"params": {"gamma": 100.0, "L_s": 1e-5}, "reading": {"wall_gap": 6e-6}}


def _stiff_model():
    from dsac import Params, Reading

    return Model(Params(**STIFF["params"]), Reading(**STIFF["reading"]))


def test_step_limit_is_appended_to_the_statuses():
    from dsac.params import STATUSES

    old = ("ok", "no_wall", "blocked", "fall", "nonfinite", "flagged", "not_run")
    assert STATUSES[: len(old)] == old and STATUSES[len(old)] == "step_limit"
    # the sweep's orbit-status codes keep theirs too (stored files hold "no_ok_leap" as 7)
    assert S.ORBIT_STATUSES.index("no_ok_leap") == 7
    assert S.ORBIT_STATUSES.index("step_limit") == 8
    assert S.CELL_STATUSES[:2] == ("ok", "analysis_error")
    from dsac.analysis import BASIN_OUTCOMES

    assert BASIN_OUTCOMES[-1] == "step_limit"
    assert "step_limit" in (ROOT / "docs" / "MODEL.md").read_text()


def test_leap_at_max_step_1e_5_is_ok(capsys):
    """`dsac leap --theta -0.387448 --theta-dot 0.371349 --max-step 1e-5` is ok, at the gait
    (the step budget covers the 1.59 stance: 100,000 steps of 1e-5 would cover 1.0 of it)."""
    code, out, _ = _cli(capsys, "leap", "--theta", "-0.387448", "--theta-dot", "0.371349",
                        "--max-step", "1e-5", "--json")
    import json

    d = json.loads(out)
    assert code == 0 and d["status"] == "ok"
    ref = Model().leap(-0.387448, 0.371349)
    assert d["theta"] == pytest.approx(ref.theta, abs=1e-9)
    assert d["stance_time"] == pytest.approx(ref.stance_time, abs=1e-12)


@pytest.mark.parametrize("release", ["paper", "contact"])
def test_smallest_declared_max_step_reaches_the_release(release):
    """max_step's declared range is (1e-6, 10]: the step budget max(1e5, 2 ceil(span /
    max_step)) covers a stance of steps max_step long, so the smallest max_step works (a paper
    stance of 1.59 needs 1.6e6 steps, ~0.5 s) and agrees with the default."""
    from dsac import Options, Reading
    from dsac.params import OPTION_PARAMS

    lo = OPTION_PARAMS["max_step"].lo
    m = Model(reading=Reading(release=release))
    fine = m.replace(max_step=math.nextafter(lo, 1.0))
    assert isinstance(fine.options, Options)
    a, b = m.leap(-0.387448, 0.371349), fine.leap(-0.387448, 0.371349)
    assert b.status == a.status == "ok"
    assert b.theta == pytest.approx(a.theta, abs=1e-8)


def test_step_budget_used_up_is_step_limit_never_ok_or_nonfinite(capsys):
    m = _stiff_model()
    r = m.leap(-0.387448, 0.371349)
    assert r.status == "step_limit" and math.isnan(r.theta)
    it = m.iterate(-0.387448, 0.371349, 0.0, 3)
    from dsac.params import STATUSES

    assert [STATUSES[s] for s in it.status_codes] == ["step_limit", "not_run", "not_run"]
    assert it.status == "step_limit"
    code, out, _ = _cli(capsys, "leap", "--theta", "-0.387448", "--theta-dot", "0.371349",
                        "--gamma", "100", "--L-s", "1e-5", "--wall-gap", "6e-6")
    assert "step_limit" in out


def test_classify_a_step_limit_is_failed_not_no_fixed_point():
    """Every start of the search ends at the step limit: nothing is known about the point,
    so the regime is failed (a numerical end), not no_fixed_point (a physical answer)."""
    from dsac.analysis import classify, default_guesses

    m = _stiff_model()
    c = classify(m, guesses=default_guesses(m, 1, n_grid=0), n_transient=10, n_keep=8)
    assert c.regime == "failed" and c.orbit_status == "step_limit"
    assert "step_limit" in c.message


def _run_sweep(sweep: dict) -> tuple:
    cfg = S.check_config(_config(sweep), SCHEMA)
    sw = S.resolve_sweep(cfg, "s")
    lines: list[str] = []
    return S.run_shard(sw, 0, 1, log=lines.append), lines


def test_sweep_cell_that_hits_the_step_limit_is_failed():
    """A cell whose leaps use up the step budget is counted in cells_failed with status
    step_limit (the reason in the log), never ok."""
    ds, lines = _run_sweep({"grid": {"A": {"values": [0.8]}}, "fixed": STIFF["params"],
                            "reading": STIFF["reading"],
                            "analysis": {"orbit": {"n_maps": 2, "n_transient": 1},
                                         "climb": {"n": 1, "n_transient": 0}}})
    assert int(ds.status.values[0]) == S.CELL_STATUSES.index("step_limit")
    assert ds.attrs["cells_failed"] == 1
    assert S.ORBIT_STATUSES[int(ds.orbit_status.values[0])] == "step_limit"
    assert any("orbit: a stance used up its step budget (step_limit)" in ln for ln in lines)
    assert "step_limit" in ds.status.attrs["flag_meanings"].split()


def test_sweep_at_max_step_1e_5_finds_the_table_i_gait():
    """The issue's sweep: max_step 1e-5 stored no_fixed_point at Table I with status ok and
    cells_failed 0. Now the leaps reach the release: stable_p1 at the gait."""
    ds, _ = _run_sweep({"grid": {"A": {"values": [0.8]}}, "options": {"max_step": 1e-5},
                        "analysis": {"classify": {"n_transient": 10, "n_keep": 8}}})
    from dsac.analysis import REGIMES

    assert REGIMES[int(ds.regime.values[0])] == "stable_p1"
    assert int(ds.status.values[0]) == 0 and ds.attrs["cells_failed"] == 0
    assert float(ds.theta_star.values[0]) == pytest.approx(-0.387448, abs=1e-6)


# ============================================================================================
# 2b. the continuation's parameter and the grid
# ============================================================================================
def test_sweep_continuation_along_gamma_on_an_omega_grid_is_refused_at_load():
    """param: gamma on an omega grid ignored the grid (the continuation overrode the cell's
    gamma = g/(d_wall omega^2): every cell held the same boundary). Refused at load: there is
    nothing from the cell to keep, omega and gamma are one parameter."""
    sw = {"grid": {"omega": {"values": [20.0, 30.0]}},
          "analysis": {"continuation": {"param": "gamma", "start": 0.02, "stop": 0.05}}}
    msg = _config_error(_config(sw))
    assert "sweeps.s.analysis.continuation.param = 'gamma'" in msg
    assert "the grid's omega sets gamma" in msg and "one of A, l_s, m_s, L_s, J_Ls" in msg
    sw = {"grid": {"gamma": {"values": [0.02, 0.03]}},
          "analysis": {"continuation": {"param": "omega", "start": 20.0, "stop": 30.0}}}
    assert "continuation.param = 'omega'" in _config_error(_config(sw))


def test_sweep_continuation_of_a_fixed_parameter_is_refused_at_load():
    sw = {"grid": {"omega": {"values": [20.0, 30.0]}}, "fixed": {"A": 0.9},
          "analysis": {"continuation": {"param": "A", "start": 0.3, "stop": 1.5}}}
    msg = _config_error(_config(sw))
    assert "sweeps.s.fixed.A = 0.9" in msg and "analysis.continuation varies" in msg


def test_sweep_continuation_along_a_off_grid_parameter_follows_each_cell():
    """The allowed case: A along an omega grid; each cell's omega comes from the cell (the
    period doubling moves with omega)."""
    cfg = S.check_config(_config({"grid": {"omega": {"values": [25.0, 30.0]}},
                                  "analysis": {"continuation": {"param": "A", "start": 0.85,
                                                                "stop": 1.1, "n_steps": 5,
                                                                "tol": 1e-3}}}), SCHEMA)
    ds = S.run_shard(S.resolve_sweep(cfg, "s"), 0, 1)
    v = ds.boundary_value.values[:, 0]
    assert np.all(np.isfinite(v)) and abs(v[0] - v[1]) > 1e-3


@pytest.mark.parametrize("param, other, value", [("omega", "--gamma", "0.03"),
                                                  ("gamma", "--omega", "25"),
                                                  ("A", "--A", "0.9")])
def test_continue_param_and_a_flag_that_sets_it_contradict(capsys, param, other, value):
    """`dsac continue --param omega --gamma 0.03`: one line naming both flags, exit 2."""
    start, stop = {"omega": ("20", "30"), "gamma": ("0.02", "0.03"), "A": ("0.8", "1")}[param]
    code, out, err = _cli(capsys, "continue", "--param", param, other, value, "--from", start,
                          "--to", stop)
    assert code == 2 and out == ""
    msg = _one_line(err)
    assert f"--param {param}" in msg and other in msg and "contradict" in msg


# ============================================================================================
# 2c. spectra from too few samples
# ============================================================================================
def test_spectrum_too_few_samples_is_a_usage_error(capsys):
    """`dsac spectrum --leaps 2 --samples 4` (unchecked: ok with empty arrays) is exit 2, one
    line naming --samples and its minimum 8."""
    code, out, err = _cli(capsys, "spectrum", "--leaps", "2", "--samples", "4", "--json")
    assert code == 2 and out == ""
    msg = _one_line(err)
    assert "--samples" in msg and "allowed: 8 to 4096" in msg
    from dsac.analysis.spectra import MIN_SAMPLES_PER_DRIVE_PERIOD
    from dsac.cli.analysis import MIN_SPECTRUM_SAMPLES_PER_PERIOD

    assert MIN_SPECTRUM_SAMPLES_PER_PERIOD == MIN_SAMPLES_PER_DRIVE_PERIOD


def test_spectrum_at_the_smallest_flags_is_a_spectrum(capsys):
    import json

    code, out, _ = _cli(capsys, "spectrum", "--leaps", "2", "--samples", "8", "--transient",
                        "0", "--json")
    d = json.loads(out)
    assert code == 0 and d["status"] == "ok"
    assert len(d["freq"]) >= 5 and all(p is not None and p >= 0 for p in d["psd"])


def test_library_spectrum_of_too_few_samples_per_period_is_refused():
    """Below the CLI's and the schema's 8 samples per drive period the library refuses too
    (one range, dsac.params.SETTINGS), before any leap."""
    from dsac.analysis import power_spectrum

    with pytest.raises(ValueError, match=r"samples_per_drive_period = 4 is out of range; "
                       r"allowed an integer in \[8, 4096\]"):
        power_spectrum(Model(), n_leaps=2, n_transient=0, samples_per_drive_period=4)


SPECTRUM_MIN = {"n_leaps": 2, "n_transient": 0, "samples_per_drive_period": 8, "n_freq": 2,
                "f_max": 4.0, "n_peaks": 1}


def test_sweep_spectrum_minima_give_a_real_spectrum():
    """The schema's minima (n_leaps 2, samples_per_drive_period 8, n_freq 2; f_max at most the
    Nyquist frequency 4) store a finite spectrum with status ok (they stored all-NaN spectra
    with status ok at samples_per_drive_period 4)."""
    ds, _ = _run_sweep({"grid": {"A": {"values": [0.8]}},
                        "analysis": {"spectrum": dict(SPECTRUM_MIN)}})
    assert int(ds.status.values[0]) == 0
    psd = ds.psd.values[0]
    assert psd.shape == (2,) and np.all(np.isfinite(psd)) and psd.max() > 0


@pytest.mark.parametrize("change, key, allowed", [
    ({"samples_per_drive_period": 4}, "spectrum.samples_per_drive_period = 4", ">= 8"),
    ({"f_max": 8.0}, "spectrum.f_max = 8.0", "samples_per_drive_period / 2 = 4"),
])
def test_sweep_spectrum_below_the_minima_is_refused_at_load(change, key, allowed):
    sw = {"grid": {"A": {"values": [0.8]}}, "analysis": {"spectrum": {**SPECTRUM_MIN, **change}}}
    msg = _config_error(_config(sw))
    assert f"sweeps.s.analysis.{key}" in msg and allowed in msg


def test_sweep_cell_with_an_empty_spectrum_is_not_ok(monkeypatch):
    """A spectrum that still ends empty (here: fewer samples than a spectrum needs, the need
    raised past the minima's samples, since the library refuses settings below the schema's
    minima) gives the cell status too_few_samples, counted as failed."""
    from dsac.analysis import spectra
    from dsac.study.cells import analyse_cell

    monkeypatch.setattr(spectra, "MIN_SAMPLES", 10**6)
    res = analyse_cell(Model(), {"spectrum": dict(SPECTRUM_MIN)}, 2)
    assert S.CELL_STATUSES[res["status"]] == "too_few_samples"
    assert res["_limits"] == [("too_few_samples",
                               "spectrum: too few samples for a spectrum (too_few_samples)")]


# ============================================================================================
# 2d. a figure value that is not in the sweep
# ============================================================================================
def _cases(values=(15.0, 15.3, 30.0)):
    import xarray as xr

    return xr.Dataset(coords={"omega": ("omega", np.asarray(values))},
                      attrs={"grid_dims": "omega", "sweep_name": "omega_cases"})


@pytest.mark.parametrize("fid, options", [("fig5_omega_15_30", {"values": [15.0, 16.0]}),
                                          ("fig2_cycle", {"value": 16.0}),
                                          ("fig12_time_series", {"values": [16.0]})])
def test_figure_value_not_in_the_sweep_is_an_error_not_the_nearest(fid, options):
    """A value not in the sweep is one line naming the figure, the value and the available
    values, not the nearest cell drawn in silence."""
    from dsac.plots import paper as F
    from dsac.plots.panels import FigureValueError

    role = {"fig2_cycle": "cycle"}.get(fid, "cases")
    with pytest.raises(FigureValueError) as e:
        F.draw(fid, {role: _cases()}, options)
    msg = str(e.value)
    assert "\n" not in msg
    assert msg == (f"figure {fid}: omega = 16 is not in sweep omega_cases; available: 15, "
                   "15.3, 30")


def test_figure_values_match_to_a_relative_tolerance():
    from dsac.plots.panels import VALUE_RTOL, cell, match_value

    grid = np.linspace(15.0, 15.6, 3)  # 15.3 from linspace need not be the decimal 15.3
    assert match_value(grid, 15.3) == 1 and match_value(grid, 15.3 * (1 + 1e-12)) == 1
    assert match_value(grid, 15.3 * (1 + 10 * VALUE_RTOL)) is None
    assert float(cell(_cases(), "omega", 15.3 + 1e-12).omega) == 15.3


def _shipped():
    import yaml

    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


@pytest.mark.parametrize("fid, key, value, allowed", [
    ("fig5_omega_15_30", "values", [15.0, 31.0], "values[1] = 31.0; allowed: a value of "
     "sweeps.omega_cases.grid.omega: 15, 15.3, 19, 25, 30, 35, 55, 60, 70, 100"),
    ("fig2_cycle", "value", 24.0, "value = 24.0; allowed: a value of sweeps.omega_cases.grid.omega"),
    ("fig9_ls_cases", "values", [0.9, 0.75], "values[1] = 0.75; allowed: a value of "
     "sweeps.ls_cases.grid.l_s: 1.2, 1, 0.9, 0.8, 0.73, 0.715, 0.69"),
    ("fig6_omega_55_60", "closeup", [56.0], "closeup[0] = 56.0; allowed: a value of "
     "figures.fig6_omega_55_60.options.values: 55, 60"),
])
def test_figure_value_not_in_its_sweep_is_refused_at_load(fid, key, value, allowed):
    from dsac.plots.paper import FIGURES

    cfg = _shipped()
    cfg["figures"][fid].setdefault("options", {})[key] = value
    with pytest.raises(S.ConfigError) as e:
        S.check_config(cfg, SCHEMA, FIGURES)
    assert str(e.value) == f"config error: figures.{fid}.options.{allowed}" or (
        str(e.value).startswith(f"config error: figures.{fid}.options.{allowed}"))


# ============================================================================================
# 3. exit codes and outputs
# ============================================================================================
def _json(capsys, *argv: str) -> tuple[int, dict]:
    import json

    code, out, _ = _cli(capsys, *argv, "--json")
    return code, json.loads(out)


def test_failed_orbit_exits_1_like_climb(capsys):
    """`dsac orbit` exited 0 on a failed orbit while `dsac climb` exited 1."""
    code, d = _json(capsys, "orbit", "--flight-limit", "1", "--maps", "3", "--transient", "0")
    assert code == 1 and d["status"] == "no_wall" and d["n_kept"] == 0
    assert d["climb_per_leap"] is None
    code, d = _json(capsys, "climb", "--flight-limit", "1", "--n", "3", "--transient", "0")
    assert code == 1 and d["status"] == "no_wall"
    code, d = _json(capsys, "orbit", "--maps", "3", "--transient", "0")
    assert code == 0 and d["status"] == "ok"


def test_failed_spectrum_exits_1(capsys):
    code, d = _json(capsys, "spectrum", "--flight-limit", "1", "--leaps", "2", "--transient",
                    "0", "--samples", "8")
    assert code == 1 and d["status"] == "no_wall" and d["freq"] == []


def test_failed_fixed_point_prints_null_not_zero(capsys):
    """A failed fixed-point prints null in JSON and "-" in text, never theta 0.0, theta_dot
    0.0; exit 1 (no start converges at A = 0.02: every leap is blocked)."""
    code, d = _json(capsys, "fixed-point", "--A", "0.02")
    assert code == 1 and d["status"] == "no_convergence"
    assert d["theta"] is None and d["theta_dot"] is None and d["tau"] is None
    assert d["orbit"] == [] and d["residual"] is None
    code, d = _json(capsys, "fixed-point", "--A", "0.02", "--guess=-0.39,0.37")
    assert code == 1 and d["status"] == "leap_failed" and d["leap_status"] == "blocked"
    assert d["theta"] is None and d["theta_dot"] is None
    code, out, _ = _cli(capsys, "fixed-point", "--A", "0.02")
    rows = dict(line.split(None, 1) for line in out.splitlines())
    assert code == 1 and rows["theta"] == "-" and rows["theta_dot"] == "-"
    assert rows["orbit"] == "-" and "0.0" not in (rows["theta"], rows["theta_dot"])


def test_ok_fixed_point_output_is_unchanged(capsys):
    code, d = _json(capsys, "fixed-point")
    assert code == 0 and d["theta"] == pytest.approx(-0.387448, abs=1e-6) and d["tau"] == 0.0
    assert d["leap_status"] == "ok" and len(d["orbit"]) == 1


def test_continue_without_a_fixed_point_at_from_exits_1(capsys):
    code, d = _json(capsys, "continue", "--param", "A", "--from", "0.02", "--to", "0.03",
                    "--steps", "1")
    assert code == 1 and d["points"][0]["status"] != "ok"
    assert all(p["theta"] is None for p in d["points"])


def test_exit_codes_are_documented_in_help_and_readme(capsys):
    from dsac.cli import COMMANDS, EXIT_CODES, build_parser

    assert len(COMMANDS) == 10
    for argv in ([], ["leap"], ["orbit"], ["fixed-point"], ["spectrum"]):  # study: its own
        with pytest.raises(SystemExit) as e:
            build_parser().parse_args([*argv, "--help"])
        assert e.value.code == 0
        out = capsys.readouterr().out
        assert EXIT_CODES in out, argv
    readme = (ROOT / "README.md").read_text()
    for row in ("| 0 | the computation succeeded", "| 1 | the computation failed physically or "
                "numerically", "| 2 | usage error"):
        assert row in readme
