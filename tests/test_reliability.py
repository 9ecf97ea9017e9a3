"""Bad input, faults and reproducibility, end to end.

1. Bad configuration: 34 distinct bad configs, each one line naming key, value and what is
   allowed, from the same function the workflow calls on load (dsac.study.check_config,
   in-process); six of them also through the real ``snakemake`` CLI, which stops before any
   job (no ``results/``).
2. Bad CLI input: every ``dsac`` command (leap, fixed-point, orbit, classify, continue, climb,
   spectrum, animate) rejects non-numeric, NaN, inf, out-of-range values and unknown options
   with exit code 2 and one stderr line (118 cases); hypothesis fuzzes the flags of all eight.
3. Physical failure is data: a grid half in the failing region (no_wall, blocked, fall, tension
   flagged, crossing walls) completes with statuses per cell; a cell whose model or analysis
   raises is a status only where the sweep asks (``on_cell_error: record``; by default the
   shard fails, tests/study/test_cell_faults.py); random admissible cells never raise.
4. Interruption: the workflow SIGKILLed mid-sweep, unlocked and rerun, recomputes only the
   unfinished shards and merges byte-identically to an uninterrupted run; no partial ``.nc``
   under its final name at any poll; stale temporaries are removed.
5. Integrity: truncated, empty, garbage and bit-flipped shards are one-line errors naming the
   file (merge, open_results, the merge rule); random bit flips are detected or harmless,
   never a silently different number; shards that disagree in metadata or variables, or hold
   cells without status, are refused naming the shard (beyond tests/study/test_sweep.py's cases).
6. Determinism: byte-identical data variables across repeated runs, 1, 3 and 7 shards
   (in-process) and --cores 1 against --cores 2 (Snakemake, in the interruption test).
7. Invariants (hypothesis): a random admissible leap is ok with finite outputs and docs/MODEL.md
   §9's flight and impact momentum laws, or a non-ok status; never an exception or NaN with ok.

What was tried and injected is counted in the terminal summary ("reliability: faults injected
and bad inputs tried").
"""

from __future__ import annotations

import base64
import collections
import contextlib
import copy
import dataclasses
import io
import json
import math
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsac import Model, Params, Reading
from dsac import io as dio
from dsac import kernels as K
from dsac import study as S
from dsac.cli import main
from dsac.io import open_results
from dsac.params import (
    MODEL_PARAMS,
    OPTION_PARAMS,
    Q_A,
    Q_A0,
    Q_B0,
    Q_GAMMA,
    Q_J,
    Q_JB,
    Q_L,
    Q_LB,
    Q_MB,
    Q_MJ,
    Q_R,
    Q_S,
    Q_WALL_GAP,
    STATUSES,
)

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
TWO_PI = 2.0 * math.pi

#: faults injected and bad inputs tried, by kind: printed in the terminal summary (conftest's
#: leap_tally section, as notes in parentheses)
TALLY: collections.Counter = collections.Counter()


@pytest.fixture(scope="session", autouse=True)
def _tally(leap_tally):
    global TALLY
    TALLY = leap_tally["reliability: faults injected and bad inputs tried"]


def _count(kind: str, n: int = 1) -> None:
    TALLY[f"({kind})"] += n


def _one_line(msg: str) -> str:
    assert msg and "\n" not in msg.strip(), repr(msg)
    assert "Traceback" not in msg
    return msg.strip()


# ============================================================================================
# 1. bad configuration
# ============================================================================================
def _base_config() -> dict:
    return yaml.safe_load(TEST_CONFIG.read_text())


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
    assert S.check_config(cfg, SCHEMA, figure_names)["model"]["options"]["blocked_depth"] == math.inf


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
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def _smk_cmd(workdir: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "workflow" / "Snakefile"),
            "--directory", str(workdir), "--profile", str(ROOT / "profiles" / "local"), *args]


def _write_config(workdir: Path, cfg: dict) -> Path:
    (workdir / "config").mkdir(parents=True, exist_ok=True)
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return workdir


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


# ============================================================================================
# 2. bad CLI input
# ============================================================================================
def _run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:  # --help / --version only
            code = e.code if isinstance(e.code, int) else 0
    return code, out.getvalue(), err.getvalue()


@pytest.fixture
def gif(tmp_path) -> str:
    return str(tmp_path / "x.gif")


#: the cheapest valid invocation of every command (the fuzz appends its flags to these)
def _cheap(command: str, gif: str = "x.gif") -> list[str]:
    return {
        "leap": ["leap", "--theta", "-0.39", "--theta-dot", "0.37"],
        "fixed-point": ["fixed-point", "--guess=-0.39,0.37", "--max-iter", "2"],
        "orbit": ["orbit", "--maps", "2", "--transient", "1"],
        "classify": ["classify", "--transient", "1", "--keep", "2", "--max-period", "1"],
        "continue": ["continue", "--param", "A", "--from", "0.8", "--to", "0.81", "--steps", "1",
                     "--guess=-0.39,0.37"],
        "climb": ["climb", "--n", "1", "--transient", "0"],
        "spectrum": ["spectrum", "--leaps", "2", "--transient", "0", "--samples", "8"],
        "animate": ["animate", "--leaps", "1", "--transient", "0", "--frames-per-leap", "2",
                    "--dpi", "20", "--out", gif],
    }[command]


COMMANDS = ("leap", "fixed-point", "orbit", "classify", "continue", "climb", "spectrum", "animate")
#: bad values of the shared model flags: (flag, value, word the message must contain)
BAD_SHARED = [
    ("--A", "abc", "A"),                      # non-numeric
    ("--gamma", "nan", "gamma"),              # NaN
    ("--l-s", "inf", "l_s"),                  # inf
    ("--m-s", "1", "m_s"),                    # out of range (m_s < 1)
    ("--A", "0", "A"),                        # out of range (A > 0)
    ("--omega", "0.1", "omega"),              # gamma = g/(d_wall omega^2) out of range
    ("--wall-gap", "-1", "wall_gap"),         # out of range
    ("--rtol", "1e-300", "rtol"),             # out of range
    ("--wobble", "1", "wobble"),              # unknown option
    ("--release", "often", "release"),        # bad choice
]
#: bad values of each command's own flags
BAD_OWN = {
    "leap": [["--theta", "x"], ["--theta-dot", "nan"], ["--tau", "-inf"]],
    "fixed-point": [["--period", "0"], ["--period", "100000000"], ["--max-iter", "1e9"],
                    ["--step", "inf"], ["--tol", "-1"], ["--guess=1,nan"], ["--jacobian", "x"]],
    "orbit": [["--maps", "1000000000000"], ["--transient", "-1"], ["--start=1"],
              ["--maps", "2.5"]],
    "classify": [["--keep", "1"], ["--max-period", "100000"], ["--transient", "x"]],
    "continue": [["--param", "omega", "--from", "0.1"], ["--to", "4"], ["--steps", "0"],
                 ["--tol", "nan"], ["--param", "Z"], ["--period", "99999"]],
    "climb": [["--n", "0"], ["--n", "10000000"], ["--start=nan,0.3"]],
    "spectrum": [["--samples", "3"], ["--leaps", "100000", "--samples", "4096"],
                 ["--frame", "wrong"], ["--peaks", "0"]],
    "animate": [["--leaps", "0"], ["--leaps", "100000000"], ["--fps", "61"], ["--dpi", "5"],
                ["--frames-per-leap", "x"], ["--leaps", "1000", "--frames-per-leap", "1000"],
                ["--out", "x.png"], ["--out", "/nonexistent-dsac-dir/x.gif"]],
}


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_rejects_bad_values_exit_2_one_line(command, gif):
    """For each command: the shared flags' bad values (non-numeric, NaN, inf, out of range,
    unknown option, bad choice) and the command's own; exit 2, one stderr line naming the
    flag, nothing on stdout, no traceback, and no output file written."""
    cases = [([flag, value], word) for flag, value, word in BAD_SHARED]
    cases += [(extra, extra[0].split("=")[0].lstrip("-")) for extra in BAD_OWN[command]]
    for extra, word in cases:
        argv = [*_cheap(command, gif), *extra, "--json"]
        code, out, err = _run_cli(argv)
        _count("bad CLI inputs (table)")
        assert code == 2, (argv, code, out, err)
        assert out == "", argv
        msg = _one_line(err)
        assert msg.startswith("dsac"), msg
        assert word.replace("-", "_") in msg.replace("-", "_"), (argv, msg)
    assert not Path(gif).exists()


#: the shared model flags and a cheap valid value near the default for each
_NEAR_DEFAULT = {f"--{n.replace('_', '-')}": s.default
                 for n, s in {**MODEL_PARAMS, **OPTION_PARAMS}.items()}
_NEAR_DEFAULT.update({"--omega": 25.0, "--g": 0.98, "--d-wall": 0.045, "--wall-gap": 1.0})
_JUNK = st.one_of(
    st.text(max_size=8),
    st.sampled_from(["nan", "-nan", "inf", "-inf", "1e400", "-0", "0x10", "1_0", "", " ", "1,5",
                     "--json", "NaN", "Infinity", "1e-400", "abc", "3.2", "-1", "0", "1e308"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
#: the commands' own integer flags: small valid values or far too large (never slow)
_INTS = st.one_of(st.integers(-3, 3).map(str), st.integers(10**7, 10**20).map(str), _JUNK)
_OWN_FLAGS = {
    "leap": {"--theta": _JUNK, "--theta-dot": _JUNK, "--tau": _JUNK},
    "fixed-point": {"--period": _INTS, "--max-iter": _INTS, "--step": _JUNK, "--tol": _JUNK,
                    "--jacobian": _JUNK, "--guess": _JUNK},
    "orbit": {"--maps": _INTS, "--transient": _INTS, "--start": _JUNK},
    "classify": {"--transient": _INTS, "--keep": _INTS, "--max-period": _INTS},
    "continue": {"--steps": st.one_of(st.just("1"), st.integers(10**6, 10**9).map(str), _JUNK),
                 "--tol": _JUNK, "--period": st.one_of(st.just("1"), _JUNK),
                 "--from": st.one_of(st.floats(0.75, 0.85).map(str), _JUNK),
                 "--to": st.one_of(st.floats(0.75, 0.85).map(str), _JUNK),
                 "--param": st.one_of(st.just("A"), _JUNK), "--jacobian": _JUNK},
    "climb": {"--n": _INTS, "--transient": _INTS, "--start": _JUNK},
    "spectrum": {"--leaps": _INTS, "--transient": _INTS, "--samples": _INTS, "--peaks": _INTS,
                 "--frame": _JUNK},
    "animate": {"--leaps": st.one_of(st.just("1"), _INTS), "--transient": _INTS,
                "--fps": _INTS, "--frames-per-leap": st.one_of(st.just("2"), _INTS),
                "--dpi": st.one_of(st.just("20"), _INTS)},
}


def _shared_value(flag: str):
    base = _NEAR_DEFAULT.get(flag)
    valid = (st.floats(0.8, 1.25).map(lambda f, b=base: repr(b * f)) if base else st.nothing())
    if flag == "--phase-sign":
        valid = st.sampled_from(["1", "-1"])
    elif flag in ("--release", "--leg", "--body"):
        valid = st.sampled_from(["paper", "contact", "below", "above", "folded", "straight"])
    elif flag == "--strict":
        valid = st.sampled_from(["body_crosses_wall", "tension_landing", "tip_into_wall"])
    return st.one_of(valid, _JUNK)


_SHARED_FLAGS = [*sorted(_NEAR_DEFAULT), "--phase-sign", "--release", "--leg", "--body", "--strict"]


@st.composite
def _command_lines(draw):
    command = draw(st.sampled_from(COMMANDS))
    own = _OWN_FLAGS[command]
    flags = draw(st.lists(st.sampled_from([*_SHARED_FLAGS, *own]), min_size=1, max_size=4))
    extra = []
    for flag in flags:
        value = draw(own[flag] if flag in own else _shared_value(flag))
        extra += [f"{flag}={value}"] if draw(st.booleans()) else [flag, value]
    return command, extra


@settings(max_examples=160, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_command_lines())
def test_fuzz_flags_of_every_command(tmp_path_factory, line):
    """Random flag values (junk strings, NaN, inf, huge or negative counts, valid values near
    the defaults) on any command: exit 0 or 1 with one JSON object on stdout, or exit 2 with
    one line on stderr; never an exception out of dsac.cli.main, never a traceback."""
    command, extra = line
    gif = str(tmp_path_factory.mktemp("fuzz") / "x.gif")
    argv = [*_cheap(command, gif), *extra, "--json"]
    code, out, err = _run_cli(argv)
    _count(f"fuzzed command lines (exit {code})")
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err, (argv, err)
    if code == 2:
        assert out == "", argv
        assert _one_line(err).startswith("dsac"), (argv, err)
    else:
        json.loads(out)


# ============================================================================================
# 3. physical failure is data
# ============================================================================================
#: L_s x A at Table I otherwise; the stance limit and strict tension flags make falls and
#: tension ends; found by a scan: half the cells or more fail (no_wall, blocked, fall, flagged)
HALF_FAILING = {
    "grid": {"L_s": {"values": [0.2, 0.5, 1.0, 1.67]},
             "A": {"values": [0.05, 0.3, 0.8, 1.0, 1.2]}},
    "options": {"stance_limit": 1.7, "strict": ["tension_landing", "tension_stance"]},
    "analysis": {"orbit": {"n_maps": 6, "n_transient": 30},
                 "classify": {"n_transient": 30, "n_keep": 20},
                 "climb": {"n": 5, "n_transient": 10}},
    "shards": 2,
}


def _resolved(sweep: dict, name: str = "h") -> dict:
    cfg = S.check_config({"sweeps": {name: copy.deepcopy(sweep)}}, SCHEMA)
    return S.resolve_sweep(cfg, name)


def test_grid_half_in_the_failing_region_completes_with_statuses(tmp_path):
    """Every cell gets a status, and the statuses are the physical outcomes: the orbit of
    each cell ends ok or no_wall / blocked / fall / flagged (tension), attractors carry the
    wall-crossing flags; no analysis raised (status ok everywhere, cells_failed 0); the two
    shards merge; a failed orbit holds fill values after its last ok leap."""
    sw = _resolved(HALF_FAILING)
    paths = [dio.write_dataset(S.run_shard(sw, i), tmp_path / f"shard~{i}.nc") for i in range(2)]
    ds = S.merge_shards(paths, sw)
    names = ds.orbit_status.attrs["flag_meanings"].split()
    counts = collections.Counter(names[v] for v in ds.orbit_status.values.ravel())
    _count("failing-region cells (physical failures recorded)",
           sum(n for k, n in counts.items() if k != "ok"))
    assert set(counts) >= {"ok", "no_wall", "blocked", "fall", "flagged"}, counts
    assert sum(n for k, n in counts.items() if k != "ok") >= ds.orbit_status.size / 2, counts
    assert np.all(ds.status.values == 0) and ds.attrs["cells_failed"] == 0
    flags = np.bitwise_or.reduce(ds.attractor_flags.values[ds.attractor_flags.values >= 0])
    assert flags & 4, "body_crosses_wall seen on some attractor"
    for idx in np.ndindex(ds.orbit_status.shape):
        n_ok = int(ds.orbit_n_ok.values[idx])
        row = ds.orbit_theta.values[idx]
        assert n_ok >= 0
        if names[ds.orbit_status.values[idx]] != "ok":
            assert n_ok < 30 + 6 and np.isnan(row[max(0, n_ok - 30):]).all(), (idx, n_ok, row)
        else:
            assert np.isfinite(row).all()
    # the failing cells are data, not gaps: every variable has a value or its fill
    assert set(np.unique(ds.regime.values)) <= set(range(len(ds.regime.attrs["flag_meanings"]
                                                              .split())))


def test_cells_that_raise_are_recorded_when_the_sweep_asks(monkeypatch):
    """One cell whose model cannot be built (any exception, not only ParameterError) and one
    whose analysis raises, under ``on_cell_error: record``: the shard completes, those two
    cells have status exception, the others ok (by default the shard fails:
    tests/study/test_cell_faults.py)."""
    sw = _resolved({"grid": {"A": {"values": [0.7, 0.8, 0.9]}, "omega": {"values": [20.0, 25.0]}},
                    "analysis": {"climb": {"n": 3, "n_transient": 3}}})
    from dsac.study import cells, shard

    real_cell_model, real_climb = S.cell_model, cells.REGISTRY["climb"].compute

    def cell_model(base, cell, l_body=None):
        if cell == {"A": 0.7, "omega": 25.0}:
            raise ZeroDivisionError("synthetic failure building the model")
        return real_cell_model(base, cell, l_body)

    def climb(model, cfg, dim, out):
        if model.params.A == 0.9 and abs(model.omega - 20.0) < 1e-9:
            raise MemoryError("synthetic failure inside the analysis")
        return real_climb(model, cfg, dim, out)

    monkeypatch.setattr(shard, "cell_model", cell_model)
    monkeypatch.setitem(cells.REGISTRY, "climb",
                        dataclasses.replace(cells.REGISTRY["climb"], compute=climb))
    lines = []
    ds = S.run_shard({**sw, "on_cell_error": "record"}, 0, 1, log=lines.append)
    _count("exceptions injected into shard cells", 2)
    st_ = ds.status.values
    exc = S.CELL_STATUSES.index("exception")
    assert st_.tolist() == [[0, exc], [0, 0], [exc, 0]]
    assert ds.attrs["cells_failed"] == 2 == ds.attrs["cell_faults"]
    assert np.isnan(ds.climb_per_leap.values[0, 1]) and np.isnan(ds.climb_per_leap.values[2, 0])
    assert np.isfinite(ds.climb_per_leap.values[1]).all()
    assert any("ZeroDivisionError" in ln for ln in lines)
    assert any("MemoryError" in ln for ln in lines)


def _param_strategy(name: str):
    spec = MODEL_PARAMS[name]
    hi = min(spec.hi, {"gamma": 5.0, "l_s": 5.0, "L_s": 10.0, "J_Ls": 1.0}.get(name, spec.hi))
    return st.floats(spec.lo, hi, exclude_min=spec.lo_open, exclude_max=spec.hi_open,
                     allow_nan=False)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(A=_param_strategy("A"), gamma=_param_strategy("gamma"), l_s=_param_strategy("l_s"),
       m_s=_param_strategy("m_s"), L_s=_param_strategy("L_s"), J_Ls=_param_strategy("J_Ls"),
       reading=st.fixed_dictionaries({"leg": st.sampled_from(["below", "above"]),
                                      "body": st.sampled_from(["folded", "straight"]),
                                      "phase_sign": st.sampled_from([1, -1]),
                                      "wall_gap": st.sampled_from([1.0, 2.0])}),
       release=st.sampled_from(["paper", "contact"]))
def test_random_admissible_cells_never_raise(A, gamma, l_s, m_s, L_s, J_Ls, reading, release):
    """Any admissible parameter point (hypothesis; gamma, l_s, L_s and J_Ls below 5, 5, 10
    and 1 to keep it fast) through every analysis of a sweep cell: a result with status 0/1,
    never an exception out of the shard; and no exception inside an analysis either (status 1
    only for numerical ends the analyses report), but for the known ZeroDivisionError of
    Model.omega when d_wall * gamma underflows (test_tiny_admissible_gamma_*)."""
    sw = {"name": "r", "grid": {"A": {"values": [A]}}, "fixed": {"gamma": gamma, "l_s": l_s,
          "m_s": m_s, "L_s": L_s, "J_Ls": J_Ls}, "reading": reading, "release": release,
          "options": {}, "physical": {}, "shards": 1,
          "analysis": {"classify": {"n_transient": 10, "n_keep": 8, "max_period": 8},
                       "orbit": {"n_maps": 4, "n_transient": 10},
                       "climb": {"n": 3, "n_transient": 5},
                       "spectrum": {**S.ANALYSIS_DEFAULTS["spectrum"], "n_leaps": 4,
                                    "n_transient": 5, "n_freq": 17},
                       "trajectory": {"n_leaps": 1, "n_transient": 5, "dt": 0.2}}}
    lines: list[str] = []
    ds = S.run_shard(sw, 0, 1, log=lines.append)
    _count("random admissible sweep cells")
    assert int(ds.status.values[0]) in (0, 1)
    errors = [e for ln in lines if ln.startswith("cell ") for e in ln.split("}: ", 1)[1]
              .split("; ")]
    for e in errors:
        if "ZeroDivisionError" in e and 0.045 * gamma == 0.0:
            _count("cells hit by the known Model.omega underflow (status 1)")
            continue
        assert e in _NUMERICAL_ENDS, (e, A, gamma, l_s, m_s, L_s, J_Ls, reading, release)


#: what an analysis reports as a numerical end of a cell (dsac.analysis.classify's messages)
_NUMERICAL_ENDS = ("classify: non-finite state on the forward orbit",
                   "classify: Lyapunov estimate not finite")


def test_tiny_admissible_gamma_model_omega():
    """gamma = 5e-324 is in (0, 100]: omega is inf, not a ZeroDivisionError (d_wall gamma
    once underflowed to 0)."""
    assert Model(Params(gamma=5e-324)).omega == math.inf


def test_tiny_admissible_gamma_cli_climb():
    """`dsac climb --gamma 5e-324` ends without a traceback (omega = inf in the m/s rate)."""
    code, _out, err = _run_cli(["climb", "--gamma", "5e-324", "--n", "1", "--transient", "0",
                                "--json"])
    assert code in (0, 1, 2) and "Traceback" not in err


# ============================================================================================
# 5. integrity
# ============================================================================================
SMALL = {
    "grid": {"A": {"values": [0.7, 0.8, 0.9]}, "omega": {"values": [20.0, 30.0]}},
    "analysis": {"orbit": {"n_maps": 5, "n_transient": 20}, "climb": {"n": 5, "n_transient": 10}},
    "shards": 3,
}


@pytest.fixture(scope="module")
def small_shards(tmp_path_factory):
    d = tmp_path_factory.mktemp("small")
    sw = _resolved(SMALL, "small")
    paths = [dio.write_dataset(S.run_shard(sw, i), d / f"shard~{i}.nc") for i in range(3)]
    return sw, paths


def _flip_coordinate_byte(data: bytes, values: np.ndarray) -> bytes:
    pos = data.find(values.astype("<f8").tobytes())
    assert pos >= 0
    b = bytearray(data)
    b[pos + 3] ^= 0x10
    return bytes(b)


def _corruptions(good: bytes, coord: np.ndarray) -> dict[str, bytes]:
    rng = random.Random(6)
    mid = len(good) // 2
    return {
        "truncated-half": good[:mid],
        "truncated-header": good[:64],
        "empty": b"",
        "garbage": bytes(rng.getrandbits(8) for _ in range(4096)),
        "text": b"this is not NetCDF\n",
        "coordinate-bit-flip": _flip_coordinate_byte(good, coord),  # caught by Fletcher-32
    }


def test_corrupted_shards_are_one_line_errors_naming_the_file(small_shards, tmp_path):
    """Truncated, empty, garbage, text, and one flipped bit in a coordinate (Fletcher-32):
    merge_shards raises MergeError, open_results on the file raises
    UnreadableFileError and open_shards on the directory MergeError; one line naming the file."""
    sw, paths = small_shards
    good = paths[1].read_bytes()
    with open_results(paths[1], decorate=False) as ds:
        coord = ds.omega.values
    for name, data in _corruptions(good, coord).items():
        d = tmp_path / name
        d.mkdir()
        for i, p in enumerate(paths):
            (d / p.name).write_bytes(data if i == 1 else p.read_bytes())
        bad = d / paths[1].name
        _count("corrupted shard files")
        with pytest.raises(S.MergeError) as e:
            S.merge_shards([d / p.name for p in paths], sw)
        msg = _one_line(str(e.value))
        assert str(bad) in msg and "truncated or corrupted" in msg, (name, msg)
        with pytest.raises(dio.UnreadableFileError) as e:
            open_results(bad)
        assert str(bad) in _one_line(str(e.value)), name
        assert isinstance(e.value, OSError)
        with pytest.raises(S.MergeError) as e:
            S.open_shards(d)
        assert str(bad) in _one_line(str(e.value)), name
    # a directory under a shard's name, a missing shard file
    d = tmp_path / "dir"
    d.mkdir()
    (d / "shard~0.nc").mkdir()
    with pytest.raises(S.MergeError, match="shard~0.nc: not a file"):
        S.merge_shards([d / "shard~0.nc", *paths[1:]], sw)
    with pytest.raises(S.MergeError, match="shard~9.nc: no such file"):
        S.merge_shards([*paths, d / "shard~9.nc"], sw)


def test_random_bit_flips_are_detected_or_harmless(small_shards, tmp_path):
    """150 random single-bit flips anywhere in a shard: each read either fails with one line
    naming the file or returns exactly the data written, never a silently different number.
    (Fletcher-32 alone let 2 in 300 through, flips in HDF5's chunk index: the content
    checksum attribute catches those.)"""
    _sw, paths = small_shards
    good = paths[0].read_bytes()
    ref = dio.read_dataset(paths[0])
    rng = random.Random(61)
    bad = tmp_path / "shard~0.nc"
    detected = 0
    for _ in range(150):
        b = bytearray(good)
        b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
        bad.write_bytes(bytes(b))
        _count("bit flips injected")
        try:
            got = dio.read_dataset(bad)
        except dio.UnreadableFileError as e:
            assert str(bad) in _one_line(str(e))
            detected += 1
            continue
        _same_bytes(ref, got, "undetected flip")
        assert got.attrs == ref.attrs
    _count("bit flips detected (the rest hit unused bytes)", detected)
    assert detected > 0


def test_a_rewritten_value_fails_the_content_checksum(small_shards, tmp_path):
    """A value changed in place through the NetCDF library (valid HDF5, Fletcher-32 redone):
    the content checksum written with the file catches it, and so does the file whose
    checksum was deleted too (tests/io/test_checksums.py)."""
    import netCDF4

    _sw, paths = small_shards
    bad = tmp_path / "shard~0.nc"
    bad.write_bytes(paths[0].read_bytes())
    with netCDF4.Dataset(bad, "a") as nc:
        nc["climb_per_leap"][0, 0] = nc["climb_per_leap"][0, 0] + 1e-9
    with pytest.raises(dio.UnreadableFileError, match=r"shard~0\.nc: contents differ from the "
                                                     "checksum"):
        dio.read_dataset(bad)
    with netCDF4.Dataset(bad, "a") as nc:
        nc.groups[dio.FILE_GROUP].delncattr(dio.CHECKSUM_ATTR)
    with pytest.raises(dio.UnreadableFileError, match=r"shard~0\.nc: the checksum written "
                                                     "with it is missing"):
        dio.read_dataset(bad)


def _edited(path: Path, out: Path, edit) -> Path:
    ds = dio.read_dataset(path)
    edit(ds)
    return dio.write_dataset(ds, out)


@pytest.mark.parametrize(("edit", "needle"), [
    (lambda ds: ds.attrs.update(physical_set='{"d_wall":0.05,"g":0.98}'), "physical_set"),
    (lambda ds: ds.attrs.update(sweep_name="other"), "sweep_name"),
    (lambda ds: ds.attrs.update(grid_dims="omega A"), "grid_dims"),
    (lambda ds: ds.attrs.pop("tolerances"), "global attribute 'tolerances' missing"),
    (lambda ds: ds.__delitem__("climb_per_leap"), "variables climb_per_leap"),
    (lambda ds: ds["status"].values.__setitem__((0, 0), -1), "1 cells hold no status"),
    (lambda ds: ds.__setitem__("omega", ds.omega + 1.0), "coordinate 'omega' differs"),
    (lambda ds: ds.__setitem__("A", ds.A + 0.05), "not on the grid"),
], ids=["physical-set", "sweep-name", "grid-dims", "attr-missing", "variable-missing",
        "cell-without-status", "inner-coordinate", "outer-coordinate"])
def test_merge_refuses_a_bad_shard_and_names_it(small_shards, tmp_path, edit, needle):
    """Beyond tests/study/test_sweep.py (missing, duplicated, reading/release/tolerances/version,
    fingerprint): the physical set, sweep name, grid dims, a missing attribute, a missing
    variable, a cell without status, coordinates off the grid."""
    sw, paths = small_shards
    bad = _edited(paths[1], tmp_path / "shard~1.nc", edit)
    _count("inconsistent shards")
    for against in (sw, None):  # with the config (the workflow) and shards among themselves
        if against is None and needle in ("not on the grid",):
            continue  # without the config, a shard's own grid is the reference
        with pytest.raises(S.MergeError) as e:
            S.merge_shards([paths[0], bad, paths[2]], against)
        msg = _one_line(str(e.value))
        assert needle in msg and str(bad) in msg, msg


def test_merge_refuses_shards_that_disagree_on_variables(small_shards, tmp_path):
    """Two shards of the same sweep where one lost a variable: named, also without the config."""
    _sw, paths = small_shards
    bad = _edited(paths[2], tmp_path / "shard~2.nc", lambda ds: ds.__delitem__("orbit_climb"))
    with pytest.raises(S.MergeError, match=r"shard~2\.nc: variables orbit_climb differ from"):
        S.merge_shards([paths[0], paths[1], bad])


def test_stale_temporaries_are_removed_live_ones_kept(small_shards, tmp_path):
    """A killed writer's temporary (same host, dead pid) is removed when the file is written
    again; a live writer's, another host's, and other files' temporaries are kept."""
    import socket

    sw, paths = small_shards
    ds = dio.read_dataset(paths[0])
    target = tmp_path / "shard~0.nc"
    host = socket.gethostname()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".shard~0.nc.{host}.{dead.pid}.tmp"
    live = tmp_path / f".shard~0.nc.{host}.{os.getppid()}.tmp"
    other_host = tmp_path / ".shard~0.nc.elsewhere.1.tmp"
    other_file = tmp_path / f".shard~1.nc.{host}.{dead.pid}.tmp"
    for p in (stale, live, other_host, other_file):
        p.write_bytes(b"half a file")
    dio.write_dataset(ds, target)
    _count("stale temporaries planted")
    assert not stale.exists()
    assert live.exists() and other_host.exists() and other_file.exists()
    assert dio.read_dataset(target).equals(ds)


# ============================================================================================
# 6. determinism (in-process; cores 1 vs 2 through Snakemake in the interruption test)
# ============================================================================================
SEVEN = {
    "grid": {"A": {"values": [0.6, 0.7, 0.8, 0.9, 1.0, 1.05, 1.15]},
             "omega": {"values": [20.0, 40.0]}},
    "analysis": {"classify": {"n_transient": 40, "n_keep": 20},
                 "orbit": {"n_maps": 6, "n_transient": 30},
                 "climb": {"n": 5, "n_transient": 10},
                 "spectrum": {"n_leaps": 8, "n_transient": 10, "n_freq": 33},
                 "trajectory": {"n_leaps": 1, "n_transient": 10, "dt": 0.1}},
}


def _same_bytes(a, b, label: str) -> None:
    assert sorted(a.data_vars) == sorted(b.data_vars), label
    for v in list(a.data_vars) + list(a.coords):
        assert a[v].dtype == b[v].dtype, (label, v)
        assert a[v].values.tobytes() == b[v].values.tobytes(), (label, v)


def test_same_config_same_bytes_for_1_3_7_shards(tmp_path):
    """The same sweep (every analysis) in 1, 3 and 7 shards, written and merged, and the
    1-shard run repeated: byte-identical data variables and coordinates."""
    sw = _resolved(SEVEN, "seven")
    merged = {}
    for n in (1, 3, 7):
        d = tmp_path / f"n{n}"
        paths = [dio.write_dataset(S.run_shard(sw, i, n), d / f"shard~{i}.nc") for i in range(n)]
        merged[n] = S.merge_shards(paths, sw)
        assert "shard_count" not in merged[n].attrs
    again = S.run_shard(sw, 0, 1)
    _same_bytes(merged[1], again, "repeat")
    for n in (3, 7):
        _same_bytes(merged[1], merged[n], f"{n} shards")
    for k in S.MERGE_KEYS:
        assert merged[1].attrs[k] == merged[7].attrs[k]


# ============================================================================================
# 4. interruption (and cores 1 against 2)
# ============================================================================================
#: six slow-enough shards (about 1.5 s of work each on one core)
KILL_CONFIG = {
    "sweeps": {"slow": {"grid": {"A": {"start": 0.6, "stop": 1.1, "num": 6},
                                 "omega": {"start": 15.0, "stop": 60.0, "num": 60}},
                        "analysis": {"classify": {"n_transient": 300, "n_keep": 200}},
                        "shards": 6}},
    "figures": {},
    "animation": {"enabled": False},
}
TARGET = "results/sweeps/slow.nc"


def _incomplete(wd: Path) -> set[str]:
    """Outputs Snakemake marks as started but not finished (.snakemake/incomplete/<b64>)."""
    d = wd / ".snakemake" / "incomplete"
    out = set()
    for f in d.glob("*") if d.is_dir() else []:
        with contextlib.suppress(ValueError):
            out.add(base64.b64decode(f.name).decode())
    return out


def _final_nc_files(wd: Path) -> list[Path]:
    res = wd / "results"
    return [p for p in res.rglob("*.nc") if not p.name.startswith(".")] if res.is_dir() else []


def _assert_complete(paths) -> None:
    """Each file under a final name opens (no partial file is ever visible)."""
    for p in paths:
        try:
            dio.read_dataset(p)
        except dio.UnreadableFileError as e:
            if p.exists():  # not merely replaced meanwhile
                raise AssertionError(f"partial file under its final name: {e}") from None


def _run_smk(wd: Path, *args: str, timeout: float = 180) -> subprocess.CompletedProcess:
    proc = subprocess.run(_smk_cmd(wd, *args), cwd=wd, env=_smk_env(), capture_output=True,
                          text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


@pytest.mark.slow
def test_sigkill_mid_sweep_rerun_completes_identically(tmp_path):
    """Start the workflow (2 cores) in its own process group, poll (every file under a final
    name must open), SIGKILL the whole group once two shards are finished and others are not,
    unlock, rerun: only the unfinished shards (missing, or marked incomplete by Snakemake)
    are recomputed, finished shards keep their mtime, no temporary is left, and the merge is
    byte-identical to an uninterrupted run with --cores 1 (and to the in-process sweep)."""
    ref = _write_config(tmp_path / "ref", KILL_CONFIG)
    wd = _write_config(tmp_path / "kill", KILL_CONFIG)
    shard_dir = wd / "results" / "sweeps" / "slow"
    shards = [shard_dir / f"shard~{i}.nc" for i in range(6)]
    # the reference runs alongside on the second core's idle moments: start it first
    t0 = time.perf_counter()
    proc = subprocess.Popen(_smk_cmd(wd, "--cores", "2", TARGET), cwd=wd, env=_smk_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    polls, killed_at = 0, None
    try:
        while time.perf_counter() - t0 < 120:
            polls += 1
            present = [p for p in shards if p.exists()]
            _assert_complete(_final_nc_files(wd))
            marked = _incomplete(wd)
            finished = [p for p in present if str(p.relative_to(wd)) not in marked]
            if len(finished) >= 2 and len(present) < len(shards):
                os.killpg(proc.pid, signal.SIGKILL)
                killed_at = time.perf_counter() - t0
                break
            if proc.poll() is not None:
                break
            time.sleep(0.05)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert killed_at is not None, "the run ended before it could be interrupted"
    _count("SIGKILLs of a running workflow")
    time.sleep(0.2)
    _assert_complete(_final_nc_files(wd))
    assert not (wd / TARGET).exists()
    marked = _incomplete(wd)
    done = {p: p.stat().st_mtime_ns for p in shards
            if p.exists() and str(p.relative_to(wd)) not in marked}
    unfinished = {p for p in shards if p not in done}
    assert done and unfinished, (done, unfinished)
    lost = len(unfinished)

    # the uninterrupted reference, one core
    _run_smk(ref, "--cores", "1", TARGET)

    # rerun: Snakemake's lock survives a SIGKILL; --unlock is its documented remedy
    _run_smk(wd, "--unlock")
    plan = _run_smk(wd, "--cores", "2", "-n", TARGET).stdout
    planned = {ln.split("output:")[1].strip() for ln in plan.splitlines()
               if "output:" in ln and "shard~" in ln}
    assert planned == {str(p.relative_to(wd)) for p in unfinished}, (planned, unfinished)
    _run_smk(wd, "--cores", "2", TARGET)
    for p, mtime in done.items():
        assert p.stat().st_mtime_ns == mtime, f"{p} was recomputed"
    leftovers = [p for p in (wd / "results").rglob("*") if p.name.endswith(".tmp")]
    assert not leftovers, leftovers

    a = open_results(ref / TARGET, decorate=False)
    b = open_results(wd / TARGET, decorate=False)
    _same_bytes(a, b, "interrupted (2 cores) vs uninterrupted (1 core)")
    for k in S.MERGE_KEYS:
        assert a.attrs[k] == b.attrs[k]
    sw = S.resolve_sweep(S.check_config(copy.deepcopy(KILL_CONFIG), SCHEMA), "slow")
    whole = S.run_shard(sw, 0, 1)
    _same_bytes(a, whole, "Snakemake vs in-process")
    _count("shards lost to the kill, recomputed", lost)
    _count("cells lost (after the rerun)", 0)
    print(f"killed after {killed_at:.1f} s and {polls} polls; {len(done)} shards kept, "
          f"{lost} recomputed")


@pytest.mark.slow
def test_merge_rule_names_a_corrupted_shard(tmp_path):
    """Through the real workflow: a shard truncated after the run makes the merge rule fail
    with one line naming it (in the rule's log); deleting it and rerunning repairs it."""
    cfg = copy.deepcopy(KILL_CONFIG)
    cfg["sweeps"]["slow"]["grid"]["omega"]["num"] = 2
    cfg["sweeps"]["slow"]["shards"] = 2
    wd = _write_config(tmp_path / "wf", cfg)
    _run_smk(wd, "--cores", "2", TARGET)
    shard = wd / "results" / "sweeps" / "slow" / "shard~1.nc"
    data = shard.read_bytes()
    good = open_results(wd / TARGET, decorate=False)
    shard.write_bytes(data[: len(data) // 2])
    (wd / TARGET).unlink()
    _count("corrupted shard files")
    proc = subprocess.run(_smk_cmd(wd, "--cores", "1", TARGET), cwd=wd, env=_smk_env(),
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    log = (wd / "results" / "logs" / "merge_sweep" / "slow.log").read_text()
    lines = [ln for ln in log.splitlines() if ln.startswith("merge_sweep: ")]
    assert len(lines) >= 1 and "shard~1.nc" in lines[0] and "truncated or corrupted" in lines[0]
    assert "Traceback" not in log
    shard.unlink()
    _run_smk(wd, "--cores", "2", TARGET)
    _same_bytes(good, open_results(wd / TARGET, decorate=False), "repaired")


# ============================================================================================
# 7. invariants under random input
# ============================================================================================
def _e(a):
    return np.array([-math.sin(a), math.cos(a)])


def _n(a):
    return np.array([-math.cos(a), -math.sin(a)])


def _cross(u, v) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def momentum_errors(q, th0, thd0, tau) -> dict[str, float] | None:
    """Relative errors of docs/MODEL.md §9 along one flight that reaches the far wall (else None):
    H_c about the COM from the point masses with finite-difference velocities (constant, equal
    to flight_state's), the COM on the parabola of the release geometry, and H_P about the
    contact point before (free flight) and after (pinned robot) the impact.

    Positions are O(1 + flight); a link shorter than 1e-6 of that is below what differences of
    positions resolve in double precision, so the momentum laws are then not measurable from
    positions ({"unresolved": ...}: the caller counts those and checks the rest); and H_c is
    compared to the resolution of finite differences of double positions (~100 ulp / h).
    """
    tau0 = tau % TWO_PI
    st_, t_hit, th_hit, thd_plus, _climb, _flags = K.flight(tau0, th0, thd0, q)
    if st_ != K.OK:
        return None
    hc, cx0, cy0, vx0, vy0 = K.flight_state(tau0, th0, thd0, q)
    Mj, mb, L, l, Jl, s, A, g = (q[Q_MJ], q[Q_MB], q[Q_L], q[Q_LB], q[Q_J], q[Q_S], q[Q_A],
                                 q[Q_GAMMA])
    rc, Jb = q[Q_R], q[Q_JB]  # the leg's centre of mass K = P + rc (J - P); the body's inertia
    size = 1.0 + L + l + abs(vx0 * (t_hit - tau0)) + abs(vy0 * (t_hit - tau0)) \
        + 0.5 * g * (t_hit - tau0) ** 2
    if min(L, l) < 1e-6 * size:
        return {"unresolved": 1.0}

    def at(t):
        return np.array(K.flight_points(t, tau0, th0, hc, cx0, cy0, vx0, vy0, q))

    phi, phid = A * math.sin(tau0), A * math.cos(tau0)
    aL = th0 + q[Q_A0]
    aB = aL + q[Q_B0] + s * phi
    P0 = np.array([0.5 * q[Q_WALL_GAP], 0.0])
    J0 = P0 + L * _e(aL)
    B0 = J0 + l * _e(aB)
    vJ0 = L * _n(aL) * thd0
    vB0 = vJ0 + l * _n(aB) * (thd0 + s * phid)
    K0, vK0 = P0 + rc * (J0 - P0), rc * vJ0
    C0, V0 = Mj * K0 + mb * B0, Mj * vK0 + mb * vB0
    err = {"H_c": 0.0, "parabola": 0.0, "H_P": 0.0}
    for t in np.linspace(tau0, t_hit, 6):
        p = at(t)
        h = 1e-3 / max(1.0, abs(p[1]), abs(p[11]))  # step below the fastest rotation
        d = (-at(t + 2 * h) + 8 * at(t + h) - 8 * at(t - h) + at(t - 2 * h)) / (12 * h)
        P, J, B = p[4:6], p[6:8], p[8:10]
        Kp, vK = P + rc * (J - P), d[4:6] + rc * (d[6:8] - d[4:6])
        C = Mj * Kp + mb * B
        # two masses about their COM: K - C = -m'(B - K), B - C = M'(B - K), so H_c =
        # mu (B - K) x (B - K)' + J' theta' + J_B' beta' (no cancellation when m' or M' is tiny)
        r, vr = B - Kp, d[8:10] - vK
        bd = d[0] + s * A * math.cos(t)
        H = Mj * mb * _cross(r, vr) + Jl * d[0] + Jb * bd
        scale = (Mj * mb * np.linalg.norm(r) * np.linalg.norm(vr) + Jl * abs(d[0]) + Jb * abs(bd)
                 + 1e-300)
        # what finite differences of double positions resolve: ~100 ulp / h per velocity
        floor = 1e-14 / h * ((Jl + Jb) * (1.0 + abs(p[0])) + Mj * mb * np.linalg.norm(r) * size)
        err["H_c"] = max(err["H_c"], abs(H - hc) / (max(scale, abs(hc)) + 1e7 * floor))
        dt = t - tau0
        par = C0 + V0 * dt - np.array([0.0, 0.5 * g * dt * dt])
        size = 1.0 + np.abs(C0).max() + np.abs(V0).max() * abs(dt) + 0.5 * g * dt * dt
        err["parabola"] = max(err["parabola"], float(np.abs(C - par).max() / size))
    p = at(t_hit)
    P, J, B = p[4:6], p[6:8], p[8:10]
    phid = A * math.cos(t_hit)
    aL = th_hit + q[Q_A0]
    aB = aL + q[Q_B0] + s * A * math.sin(t_hit)
    VC = np.array([vx0, vy0 - g * (t_hit - tau0)])
    Kp = P + rc * (J - P)
    # the free robot: rho = B - K = (1 - rc) L e(aL) + l e(aB) turns with theta' and beta'
    vrho = (1.0 - rc) * L * _n(aL) * p[1] + l * _n(aB) * p[11]
    vK = VC - mb * vrho
    vB = VC + Mj * vrho
    before = Mj * _cross(Kp - P, vK) + mb * _cross(B - P, vB) + Jl * p[1] + Jb * p[11]
    vJp = L * _n(aL) * thd_plus
    vKp = rc * vJp
    bdp = thd_plus + s * phid
    vBp = vJp + l * _n(aB) * bdp
    after = Mj * _cross(Kp - P, vKp) + mb * _cross(B - P, vBp) + Jl * thd_plus + Jb * bdp
    scale = (Mj * np.linalg.norm(Kp - P) * (np.linalg.norm(vK) + np.linalg.norm(vKp))
             + mb * np.linalg.norm(B - P) * (np.linalg.norm(vB) + np.linalg.norm(vBp))
             + (Jl + Jb) * (abs(p[1]) + abs(thd_plus) + abs(p[11]) + abs(bdp)) + 1e-300)
    err["H_P"] = abs(before - after) / scale
    return err


#: the leg's centre of mass and the body inertia: drawn over their whole range by _PARAMS; near
#: the gait (where the J_Bs range up to 10 would dwarf every other inertia) over [0.5, 1] and
#: [0, 0.05]
_MASS_LAYOUT = ("leg_com", "J_Bs")
_PARAMS = st.fixed_dictionaries({name: st.floats(spec.lo, spec.hi, exclude_min=spec.lo_open,
                                                 exclude_max=spec.hi_open, allow_nan=False)
                                 for name, spec in MODEL_PARAMS.items()})
_READINGS = st.fixed_dictionaries({"leg": st.sampled_from(["below", "above"]),
                                   "body": st.sampled_from(["folded", "straight"]),
                                   "phase_sign": st.sampled_from([1, -1]),
                                   "wall_gap": st.one_of(st.sampled_from([1.0, 2.0]),
                                                         st.floats(0.01, 100.0)),
                                   "release": st.sampled_from(["paper", "contact"])})
_STATE = st.tuples(st.floats(-math.pi, math.pi), st.floats(-3.0, 3.0), st.floats(0.0, TWO_PI))
#: near Table I and the gait, where most leaps are ok (the full ranges mostly miss the wall)
_NEAR = st.fixed_dictionaries({name: st.floats(0.7, 1.4).map(lambda f, d=spec.default: d * f)
                               for name, spec in MODEL_PARAMS.items()
                               if name != "m_s" and name not in _MASS_LAYOUT}
                              ).map(lambda d: {**d, "m_s": 0.7, "A": min(d["A"], 3.0)})
_NEAR = st.tuples(_NEAR, st.floats(0.5, 1.0), st.floats(0.0, 0.05)).map(
    lambda t: {**t[0], "leg_com": t[1], "J_Bs": t[2]})
_NEAR_STATE = st.tuples(st.floats(-0.6, -0.2), st.floats(0.2, 0.6), st.floats(0.0, 0.5))


def _check_leap(params: dict, reading: dict, z, tally) -> str:
    m = Model(Params(**params), Reading(**reading))
    r = m.leap(*z)
    tally[r.status] += 1
    assert r.status in STATUSES
    vals = (r.theta, r.theta_dot, r.tau, r.climb, r.flight_time, r.stance_time)
    if r.status == "ok":
        assert all(math.isfinite(v) for v in vals), r
        assert not (math.isnan(r.max_lambda_n) or math.isnan(r.friction_demand)), r
        assert 0.0 < r.flight_time <= m.options.flight_limit + 1e-9, r
        assert 0.0 <= r.stance_time <= m.options.stance_limit + 1e-9, r
        assert 0.0 <= r.tau < TWO_PI
        if reading["release"] == "paper":  # released where tau = 0 (mod 2 pi)
            assert min(r.tau, TWO_PI - r.tau) < 1e-9, r
    elif r.status in ("no_wall", "blocked", "nonfinite"):
        assert math.isnan(r.theta) and math.isnan(r.theta_dot), r
    err = momentum_errors(m.q, *z)
    if r.status == "ok":
        assert err is not None
    if err is not None and "unresolved" in err:
        tally["(flights with a link below resolution)"] += 1
    elif err is not None:
        tally["(flights checked)"] += 1
        assert err["H_c"] < 1e-7, (err, params, reading, z)
        assert err["parabola"] < 1e-12, (err, params, reading, z)
        assert err["H_P"] < 1e-9, (err, params, reading, z)
    # N leaps: the first equals the single leap; ok leaps first, then one end, then not_run
    it = m.iterate(*z, n=3)
    codes = [STATUSES[c] for c in it["status"]]
    n_ok = int(it["n_ok"])
    assert codes[:n_ok] == ["ok"] * n_ok
    assert all(c == "not_run" for c in codes[n_ok + 1:]), codes
    assert codes[0] == r.status
    if r.status == "ok":
        assert (it["theta"][0], it["theta_dot"][0], it["climb"][0]) == (r.theta, r.theta_dot,
                                                                         r.climb)
    assert np.all(np.isfinite(it["theta"][:n_ok])) and np.all(np.isnan(it["theta"][n_ok:]))
    return r.status


@settings(max_examples=300, deadline=None)
@given(params=_PARAMS, reading=_READINGS, z=_STATE)
def test_random_admissible_leaps_conserve_or_have_a_status(params, reading, z, leap_tally):
    """Any admissible parameters (the full ranges of dsac/params.py), reading, release and
    state: never an exception; ok means finite outputs and the §9 momentum laws hold."""
    _check_leap(params, reading, z, leap_tally["reliability: random admissible leaps"])
    _count("random admissible leaps")


@settings(max_examples=200, deadline=None)
@given(params=_NEAR, reading=_READINGS, z=_NEAR_STATE)
def test_random_leaps_near_the_gait(params, reading, z, leap_tally):
    """The same near Table I and the gait, where most leaps are ok (so §9 is checked often)."""
    _check_leap(params, reading, z, leap_tally["reliability: random leaps near the gait"])
    _count("random leaps near the gait")


# -- bits do not depend on how the kernels were compiled ---------------------------------------
COMPILE_ORDER_SCRIPT = r"""
import sys
import numpy as np
from dsac import Model
from dsac import kernels as K
m = Model(); q = m.q
if sys.argv[1] == "callees-first":  # compile the pieces on their own before the leap kernels
    K._stance_observe(1.0, -0.3, 0.3, q)
    K._rk_step(1.0, -0.3, 0.3, 0.1, np.sin(-0.3), np.cos(-0.3), 0.1, q)
    K.flight(0.0, -0.387448, 0.371349, q)
    K.stance(1.7, 0.38, -0.37, q, np.empty((1, 4)))
    K.leap_kernel(-0.387448, 0.371349, 0.0, q)
it = m.iterate(-0.3874, 0.3713, n=50)
many = m.leap_many(np.linspace(-0.42, -0.36, 7), np.linspace(0.34, 0.40, 7))
sys.stdout.write(np.concatenate([it["theta"], it["theta_dot"], it["climb"], many["theta"],
                                 many["theta_dot"]]).tobytes().hex())
"""


@pytest.mark.slow
def test_bits_do_not_depend_on_the_compile_order(tmp_path):
    """Fresh processes give the same leaps to the bit whether the kernels were just compiled
    (empty numba cache), loaded from the cache that run wrote, or compiled piece by piece in
    another order. (With LLVM free to contract multiply-adds itself, fastmath "contract", a
    process loading the cache would get other bits than the one that wrote it, and a sweep from
    a cold cache differ from the same sweep in-process; the kernels fuse explicitly,
    dsac.kernels.intrinsics.)"""
    runs = [("direct", "shared"), ("direct", "shared"), ("callees-first", "other")]
    out = []
    for order, cache in runs:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / cache))
        env.pop("NUMBA_DISABLE_JIT", None)
        p = subprocess.run([sys.executable, "-c", COMPILE_ORDER_SCRIPT, order], env=env,
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-2000:]
        out.append(p.stdout)
    assert len(out[0]) == 16 * (3 * 50 + 2 * 7)
    assert out[1] == out[0], "loaded from the numba cache != just compiled"
    assert out[2] == out[0], "compiled in another order != compiled directly"
    _count("kernel compile paths compared (fresh, cached, other order)", 3)
