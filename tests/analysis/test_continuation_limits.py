"""Continuation under hostile input: no hang, no silent wrong science.

* The bisection below the float spacing (``--tol 1e-17``; a sweep's
  ``continuation.tol: 1.0e-300``) is refused, and a bracket that cannot shrink stops.
* Continuation along gamma on an omega grid, or of a fixed parameter, is refused at load; a
  flag that sets the continued parameter contradicts ``--param``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import signal
from pathlib import Path

import numpy as np
import pytest
from support import cli_capsys as _cli
from support import only_line as _one_line
from support import sweep_config as _config
from support import sweep_config_error as _config_error

from dsac import Model
from dsac import study as S
from dsac.analysis import bifurcations as B
from dsac.analysis.fixed_points import failed_fixed_point

ROOT = Path(__file__).resolve().parents[2]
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


def test_continue_at_the_tol_floor_ends(gait, capsys):
    """At the floor itself the bisection ends (the bracket 0.2 wide halves ~37 times)."""
    with deadline(300):
        code, out, _ = _cli(capsys, "continue", "--param", "A", "--from", "0.8", "--to", "1.2",
                            "--steps", "2", "--tol", "1.2e-12", f"--guess={gait[0]},{gait[1]}",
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
