"""Bad configuration: 34 distinct bad configs, each one line naming key, value and what is
allowed, from the same function the workflow calls on load (dsac.study.check_config,
in-process); six of them also through the real ``snakemake`` CLI, which stops before any
job (no ``results/``). The cases are none of tests/study/test_sweep.py's.

What was tried is counted in the terminal summary ("reliability: faults injected and bad
inputs tried").
"""

from __future__ import annotations

import copy
import math
import subprocess
from pathlib import Path

import pytest
from support import base_config as _base_config
from support import count as _count
from support import one_line as _one_line
from support import smk_cmd as _smk_cmd
from support import smk_env
from support import write_config as _write_config

from dsac import study as S

pytestmark = pytest.mark.usefixtures("reliability_tally")

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


def _sm(c):
    return c["sweeps"]["stability_map"]


def _ob(c):
    return c["sweeps"]["omega_bif"]


#: (id, patch, key named, value shown, what is allowed): none of them is in test_sweep.py
BAD_CONFIGS = [
    ("unknown-top-key", lambda c: c.update(colour="red"), "colour", "colour", "allowed: animation"),
    ("unknown-param", lambda c: c["model"]["params"].update(B=1.0), "model.params.B", "B",
     "allowed: A, J_Bs, J_Ls"),
    ("A-string", lambda c: c["model"]["params"].update(A="0.8"), "model.params.A", "'0.8'",
     "allowed: a number"),
    ("A-bool", lambda c: c["model"]["params"].update(A=True), "model.params.A", "true",
     "allowed: a number"),
    ("A-zero", lambda c: c["model"]["params"].update(A=0.0), "model.params.A", "0.0",
     "(0, 3.14159]"),
    ("A-negative-fixed", lambda c: _ob(c)["fixed"].update(A=-0.2), "sweeps.omega_bif.fixed.A",
     "-0.2", "(0, 3.14159]"),
    ("l_s-zero", lambda c: c["model"]["params"].update(l_s=0), "model.params.l_s", "0", "(0, 20]"),
    ("l_s-negative-grid", lambda c: c["sweeps"]["ls_bif"]["grid"].update(
        l_s={"values": [-0.5, 0.8]}), "sweeps.ls_bif.grid.l_s (min)", "-0.5", "(0, 20]"),
    ("m_s-one", lambda c: c["model"]["params"].update(m_s=1.0), "model.params.m_s", "1.0",
     "(0, 1)"),
    ("m_s-zero", lambda c: c["model"]["params"].update(m_s=0.0), "model.params.m_s", "0.0",
     "(0, 1)"),
    ("J_Ls-negative", lambda c: c["model"]["params"].update(J_Ls=-1e-3), "model.params.J_Ls",
     "-0.001", "[0, 10]"),
    ("A-nan", lambda c: c["model"]["params"].update(A=math.nan), "model.params.A", "NaN",
     "a finite number"),
    ("gamma-inf", lambda c: c["model"]["params"].update(gamma=math.inf), "model.params.gamma",
     "Infinity", "a finite number"),
    ("grid-start-nan", lambda c: _sm(c)["grid"]["A"].update(start=math.nan),
     "sweeps.stability_map.grid.A.start", "NaN", "a finite number"),
    ("grid-value-inf", lambda c: _ob(c)["grid"].update(omega={"values": [20.0, math.inf]}),
     "sweeps.omega_bif.grid.omega.values[1]", "Infinity", "a finite number"),
    ("option-nan", lambda c: _sm(c).update(options={"rtol": math.nan}),
     "sweeps.stability_map.options.rtol", "NaN", "a finite number"),
    ("analysis-nan", lambda c: c["sweeps"]["omega_cases"]["analysis"]["spectrum"].update(
        f_max=math.nan), "sweeps.omega_cases.analysis.spectrum.f_max", "NaN", "a finite number"),
    ("empty-grid", lambda c: _sm(c).update(grid={}), "sweeps.stability_map.grid", "{}",
     "at least 1"),
    ("empty-values", lambda c: _sm(c)["grid"].update(A={"values": []}),
     "sweeps.stability_map.grid.A.values", "[]", "at least 1 items"),
    ("axis-values-and-linspace", lambda c: _sm(c)["grid"]["A"].update(values=[0.7]),
     "sweeps.stability_map.grid.A", "values", "not both"),
    ("axis-incomplete", lambda c: _sm(c)["grid"].update(A={"start": 0.6, "num": 3}),
     "sweeps.stability_map.grid.A", '"start": 0.6', "either an explicit"),
    ("shards-more-than-cells", lambda c: _ob(c).update(shards=6), "sweeps.omega_bif.shards", "6",
     "1 to 5"),
    ("unknown-reading-leg", lambda c: c["model"].update(reading={"leg": "sideways"}),
     "model.reading.leg", "'sideways'", "one of below, above"),
    ("bad-phase-sign", lambda c: _sm(c).update(reading={"phase_sign": 0}),
     "sweeps.stability_map.reading.phase_sign", "0", "one of 1, -1"),
    ("wall-gap-zero", lambda c: c["model"].update(reading={"wall_gap": 0.0}),
     "model.reading.wall_gap", "0.0", "(0, 100]"),
    ("unknown-figure-name", lambda c: c["figures"].update(fig99={"sweeps": {"bif": "omega_bif"}}),
     "figures.fig99.plot", "'fig99'", "one of bifurcation_diagram, climb_rate, fig12_time_series"),
    ("omega-gives-gamma-out-of-range", lambda c: _ob(c)["grid"].update(
        omega={"values": [0.1, 20.0]}), "sweeps.omega_bif.grid.omega (min)", "0.1",
     "omega >= 0.4667 rad/s"),
    ("physical-g-zero", lambda c: c["model"].update(physical={"g": 0.0}), "model.physical.g",
     "0.0", "(0, inf]"),
    ("count-too-large", lambda c: _ob(c)["analysis"]["classify"].update(n_transient=10**9),
     "sweeps.omega_bif.analysis.classify.n_transient", "1000000000", "<= 1000000"),
    ("shard-too-large", lambda c: c["sweeps"]["omega_cases"]["analysis"]["trajectory"].update(
        n_leaps=5000, dt=0.001), "sweeps.omega_cases.shards", "2", "at most 512 MiB per shard"),
    ("unknown-reproduction-key", lambda c: c.update(reproduction={"bogus": 1}),
     "reproduction.bogus", "bogus", "allowed: shards, readings"),
    ("unknown-reproduction-readings", lambda c: c.update(reproduction={"readings": "some"}),
     "reproduction.readings", "'some'", "choose all or default"),
    ("reproduction-nan", lambda c: c.update(reproduction={"basin": {"radius": math.nan}}),
     "reproduction.basin.radius", "NaN", "a finite number"),
    ("trajectory-dt-too-small", lambda c: c["sweeps"]["omega_cases"]["analysis"]["trajectory"]
     .update(dt=1e-9), "sweeps.omega_cases.analysis.trajectory.dt", "1e-09", ">= 0.0001"),
]


@pytest.fixture(scope="module")
def figure_names():
    from dsac.plots.paper import FIGURES

    return FIGURES


@pytest.mark.parametrize(("patch", "key", "value", "allowed"), [b[1:] for b in BAD_CONFIGS],
                         ids=[b[0] for b in BAD_CONFIGS])
def test_bad_config_is_one_line_naming_key_value_allowed(figure_names, patch, key, value,
                                                         allowed):
    """The workflow's validation on load (dsac.study.check_config, called by common.smk)."""
    cfg = _base_config()
    S.check_config(copy.deepcopy(cfg), SCHEMA, figure_names)  # the base is valid
    patch(cfg)
    with pytest.raises(S.ConfigError) as e:
        S.check_config(cfg, SCHEMA, figure_names)
    _count("bad configs (in-process)")
    msg = _one_line(str(e.value))
    assert msg.startswith("config error: "), msg
    assert key in msg and value in msg and allowed in msg, msg


def test_bad_configs_are_distinct():
    assert len(BAD_CONFIGS) >= 15
    assert len({b[0] for b in BAD_CONFIGS}) == len(BAD_CONFIGS)
    assert len({b[2] for b in BAD_CONFIGS}) >= 25  # different keys, not one key 30 times


def test_non_dict_config_and_inf_where_allowed(figure_names):
    """A config that is no mapping is one line; +inf stays allowed where the table says so
    (blocked_depth: "never blocked")."""
    with pytest.raises(S.ConfigError, match="allowed: a mapping"):
        S.check_config([1, 2], SCHEMA, figure_names)
    cfg = _base_config()
    cfg["model"]["options"] = {"blocked_depth": math.inf}
    checked = S.check_config(cfg, SCHEMA, figure_names)
    assert checked["model"]["options"]["blocked_depth"] == math.inf


@pytest.mark.parametrize("section", [
    {"basin": {"n_theta": -5}},                          # ValueError inside the basin job
    {"maps": {"A": {"start": 0.05, "stop": 1.25, "num": 0}}},  # an empty map, silently
    {"scales": "yes"},                                   # a string where a bool is meant
], ids=["basin-n_theta-negative", "maps-num-zero", "scales-string"])
def test_reproduction_values_are_checked_on_load(figure_names, section):
    """Bad values of the reproduction section (dsac.reproduction.WORKFLOW_DEFAULTS) stop
    the workflow on load with one line, like every other section (they once reached the jobs)."""
    cfg = _base_config()
    cfg["reproduction"] = section
    with pytest.raises(S.ConfigError):
        S.check_config(cfg, SCHEMA, figure_names)


def _smk_env() -> dict:
    return smk_env(pythonpath=False)


@pytest.mark.slow
def test_bad_configs_stop_the_real_workflow_before_any_job(tmp_path, figure_names):
    """Six bad configs through `snakemake` (a real run, not -n; side by side): exit code not
    0, exactly one line on stderr besides Snakemake's note on the profile, no results/. (The
    reproduction section's unknown key is checked by common.smk, before readings.smk reads
    the section: a traceback otherwise.)"""
    picks = ["unknown-top-key", "A-nan", "shards-more-than-cells", "unknown-figure-name",
             "omega-gives-gamma-out-of-range", "unknown-reproduction-key"]
    procs = {}
    for name in picks:
        _id, patch, key, value, allowed = next(b for b in BAD_CONFIGS if b[0] == name)
        cfg = _base_config()
        patch(cfg)
        wd = _write_config(tmp_path / name, cfg)
        procs[name] = (wd, key, value, allowed,
                       subprocess.Popen(_smk_cmd(wd, "--cores", "1"), cwd=wd, env=_smk_env(),
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    for name, (wd, key, value, allowed, proc) in procs.items():
        out, err = proc.communicate(timeout=120)
        _count("bad configs (snakemake CLI)")
        assert proc.returncode != 0, (name, out, err)
        lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("Using ")]
        assert len(lines) == 1, (name, err)
        assert lines[0].startswith("config error: ") and key in lines[0] and value in lines[0]
        assert allowed in lines[0], lines[0]
        assert not (wd / "results").exists(), name
