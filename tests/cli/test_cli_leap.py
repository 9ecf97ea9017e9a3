"""The ``dsac leap`` command: documented JSON output, --omega, and user errors.

* ``--json`` prints one object with exactly the documented keys, equal to ``Model.leap``
  (in-process through ``dsac.cli.main`` and once through the installed console script).
* ``--omega W`` sets gamma = g/(d_wall W^2) with footnote 1's g = 0.98, d_wall = 0.045.
* Bad input (non-numeric, NaN, inf, out of range, unknown option, --gamma with --omega, bad
  choices) exits with code 2 and exactly one line on stderr, never a traceback; a fuzz of the
  parameter flags with random strings and floats only ever exits 0 or 2.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import GAIT_4
from hypothesis import given, settings
from hypothesis import strategies as st

from dsac import Model, Params, Reading
from dsac.cli import main

KEYS = ["theta", "theta_dot", "tau", "climb", "flight_time", "stance_time", "max_lambda_n",
        "friction_demand", "status", "flags"]
GAIT_ARGS = ["leap", "--theta", str(GAIT_4[0]), "--theta-dot", str(GAIT_4[1])]


def _run(argv):
    """(exit code, stdout, stderr) of dsac.cli.main(argv), SystemExit included."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:  # argparse's --help / --version
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
    return code, out.getvalue(), err.getvalue()


def _same(cli: dict, model: dict):
    """JSON values equal the library's (NaN/inf written as null); the request echoed last."""
    assert list(cli) == [*KEYS, "request"]
    for k in KEYS:
        v = model[k]
        if isinstance(v, float) and not math.isfinite(v):
            assert cli[k] is None, k
        else:
            assert cli[k] == v, k


@pytest.mark.nojit
def test_leap_json_equals_model(gait_4, capsys):
    """The JSON keys are the documented ones, values equal Model.leap, flags a list of names."""
    assert main([*GAIT_ARGS, "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    out = json.loads(captured.out)
    _same(out, Model().leap(*gait_4).to_dict())
    assert out["status"] == "ok"
    assert out["flags"] == ["body_crosses_wall", "tip_into_wall"]
    assert round(out["climb"], 7) == 0.7731509


def test_leap_json_all_options(capsys):
    """Every model flag reaches the model: a contact-release leap of another reading."""
    argv = ["leap", "--theta", "-0.2", "--theta-dot", "0.5", "--tau", "0.3", "--A", "0.9",
            "--gamma", "0.05", "--l-s", "0.7", "--m-s", "0.6", "--L-s", "1.5", "--J-Ls", "0.004",
            "--release", "contact", "--leg", "below", "--body", "straight", "--phase-sign", "-1",
            "--wall-gap", "2", "--rtol", "1e-11", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    m = Model(Params(A=0.9, gamma=0.05, l_s=0.7, m_s=0.6, L_s=1.5, J_Ls=0.004),
              Reading(body="straight", phase_sign=-1, wall_gap=2.0, release="contact"))
    m = m.replace(rtol=1e-11)
    _same(out, m.leap(-0.2, 0.5, 0.3).to_dict())


def test_leap_failed_status_is_json(capsys):
    """A leap that fails is printed with its status and nulls, exit code 0."""
    assert main([*GAIT_ARGS, "--flight-limit", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "no_wall" and out["theta"] is None and out["flight_time"] == 1.0


def test_leap_text_output(capsys):
    """Without --json: one 'key value' line per documented key."""
    assert main(GAIT_ARGS) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == KEYS


def test_omega_sets_gamma(gait_4, capsys):
    """--omega 25 gives gamma = 0.98/(0.045 * 625) (footnote 1's g and d_wall)."""
    assert main([*GAIT_ARGS, "--omega", "25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    gamma = 0.98 / (0.045 * 25.0**2)
    _same(out, Model(Params(gamma=gamma)).leap(*gait_4).to_dict())
    assert main([*GAIT_ARGS, "--omega", "20", "--g", "1.0", "--d-wall", "0.05", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    _same(out, Model(Params(gamma=1.0 / (0.05 * 400.0))).leap(*gait_4).to_dict())


def test_console_script(gait_4):
    """The installed `dsac` script (same venv as this Python) prints the same JSON."""
    exe = Path(sys.executable).with_name("dsac")
    if not exe.exists():
        pytest.skip(f"console script {exe} not installed")
    p = subprocess.run([str(exe), *GAIT_ARGS, "--json"], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    _same(json.loads(p.stdout), Model().leap(*gait_4).to_dict())
    bad = subprocess.run([str(exe), *GAIT_ARGS, "--A", "nan"], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2 and len(bad.stderr.splitlines()) == 1
    assert "Traceback" not in bad.stderr


BAD = [
    (["--A", "abc"], "--A = "), (["--A", "nan"], "--A = "), (["--gamma", "inf"], "--gamma = "),
    (["--A", "-1"], "--A = "), (["--m-s", "1.5"], "--m-s = "), (["--l-s", "0"], "--l-s = "),
    (["--J-Ls", "-0.1"], "--J-Ls = "), (["--omega", "-25"], "--omega = "),
    (["--omega", "nan"], "--omega = "), (["--rtol", "0"], "--rtol = "),
    (["--wall-gap", "-1"], "--wall-gap = "),
    (["--bogus", "1"], "bogus"), (["--gamma", "0.03", "--omega", "25"], "omega"),
    (["--phase-sign", "2"], "phase-sign"), (["--release", "often"], "release"),
    (["--leg", "sideways"], "leg"), (["--strict", "nonsense"], "strict"),
    (["--g", "1.0"], "omega"), (["--theta-dot", "x"], "theta-dot"),
]


@pytest.mark.nojit
@pytest.mark.parametrize(("extra", "word"), BAD, ids=[" ".join(b[0]) for b in BAD])
def test_bad_input_exits_2_one_line(extra, word):
    """Exit code 2, exactly one line on stderr naming the culprit, no traceback, no stdout."""
    code, out, err = _run([*GAIT_ARGS, *extra, "--json"])
    assert code == 2
    assert out == ""
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert word in err


@pytest.mark.parametrize("argv", [["leap", "--theta", "inf", "--theta-dot", "0"],
                                  ["leap", "--theta-dot", "0.3"], [], ["jump"]])
def test_bad_command_lines(argv):
    """A non-finite or missing state, no command, an unknown command: exit 2, one line."""
    code, _out, err = _run(argv)
    assert code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err


FLAGS = ["--theta", "--theta-dot", "--tau", "--A", "--gamma", "--omega", "--l-s", "--m-s",
         "--L-s", "--J-Ls", "--g", "--d-wall", "--rtol", "--atol", "--flight-limit",
         "--stance-limit", "--flight-grid", "--max-step", "--blocked-depth", "--wall-gap",
         "--phase-sign", "--release", "--leg", "--body"]
values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(-10, 10).map(str),
    st.text(max_size=12),
    st.sampled_from(["1e400", "-0", "0x10", "1_0", "nan", "-inf", "1,5", " 2 ", "", "--json"]),
)



@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(FLAGS), values, st.booleans()), min_size=1, max_size=4))
def test_fuzz_flags_never_traceback(gait_4, pairs):
    """Random flag values (strings, floats, NaN, inf, empty): exit 0 with one JSON object, or 2
    with one line on stderr; never a traceback."""
    argv = ["leap", "--theta", str(gait_4[0]), "--theta-dot", str(gait_4[1])]
    for flag, value, joined in pairs:
        argv += [f"{flag}={value}"] if joined else [flag, value]
    code, out, err = _run([*argv, "--json"])
    assert code in (0, 2), (argv, code, err)
    assert "Traceback" not in err
    if code == 0:
        res = json.loads(out)
        assert list(res) == [*KEYS, "request"]
    else:
        assert len(err.splitlines()) == 1, (argv, err)


def test_tiny_omega_is_a_user_error():
    """--omega 1e-200 should exit 2 with one line (gamma out of range), not a traceback."""
    code, _out, err = _run([*GAIT_ARGS, "--omega", "1e-200"])
    assert code == 2 and len(err.splitlines()) == 1


def test_huge_state_is_a_user_error():
    """--theta -3 --theta-dot 1e250, outside the state domain (dsac.params.STATE): exit 2, one
    line naming the flag and the domain, nothing on stdout."""
    code, out, err = _run(["leap", "--theta", "-3", "--theta-dot", "1e250", "--json"])
    assert code == 2 and out == "" and len(err.splitlines()) == 1
    assert "--theta-dot = '1e250' is out of range; allowed [-1000, 1000]" in err


def test_commands_are_the_explicit_list():
    """dsac.cli.COMMANDS is the command list, in help order (no registration on import)."""
    import argparse

    from dsac.cli import COMMANDS, build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert list(sub.choices) == ["leap", "fixed-point", "orbit", "classify", "continue", "curve",
                                 "climb", "spectrum", "animate", "study", "check-cf"]
    assert len(COMMANDS) == len(sub.choices)


def test_start_up_imports_no_analysis_or_plotting():
    """Building the parser imports neither the analysis nor the plotting (start-up time)."""
    code = ("import sys, dsac.cli; dsac.cli.build_parser(); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('matplotlib', 'PIL', 'xarray', 'tqdm') or m.startswith(('dsac.analysis', "
            "'dsac.plots', 'dsac.study', 'dsac.reproduction'))))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_json_echoes_the_request(gait_4, capsys):
    """--json echoes what was computed: command, version, every parameter (omega too), the
    reading, the release rule, the solver options and the command's own flags."""
    from dsac import __version__

    assert main([*GAIT_ARGS, "--omega", "30", "--m-s", "0.6", "--release", "contact",
                 "--wall-gap", "2", "--strict", "tip_into_wall", "--json"]) == 0
    req = json.loads(capsys.readouterr().out)["request"]
    assert req["command"] == "leap" and req["dsac_version"] == __version__ == "0.1.0"
    assert req["params"]["m_s"] == 0.6 and req["params"]["A"] == 0.8
    assert req["params"]["gamma"] == pytest.approx(0.98 / (0.045 * 900.0), rel=1e-15)
    assert req["omega"] == 30.0 and req["physical"]["omega"] == 30.0
    assert req["reading"] == {"leg": "below", "body": "folded", "phase_sign": 1, "wall_gap": 2.0}
    assert req["release"] == "contact"
    assert req["options"]["strict"] == ["tip_into_wall"] and req["options"]["rtol"] == 1e-10
    assert req["settings"] == {"theta": gait_4[0], "theta_dot": gait_4[1], "tau": 0.0}


@pytest.mark.nojit
@pytest.mark.parametrize(("argv", "line"), [
    (["--m-s", "1"], "dsac: error: --m-s = 1 is out of range; allowed (0, 1)"),
    (["--J-Ls", "-1"], "dsac: error: --J-Ls = -1 is out of range; allowed [0, 10]"),
    (["--wall-gap", "0"], "dsac: error: --wall-gap = 0 is out of range; allowed (0, 100]"),
    (["--rtol", "1"], "dsac: error: --rtol = 1 is out of range; allowed (1e-15, 0.01]"),
    (["--strict", "nope"], "dsac: error: --strict = 'nope' is not a flag; choose from "
     "['tension_landing', 'tension_stance', 'body_crosses_wall', 'joint_crosses_wall', "
     "'tip_into_wall']"),
    (["--leg-com", "x"], "dsac leap: argument --leg-com: --leg-com = 'x' is not a number"),
])
def test_errors_name_the_flag_as_typed(argv, line):
    """A bad value is one line naming the flag as typed (--m-s), not the parameter (m_s)."""
    code, out, err = _run([*GAIT_ARGS, *argv])
    assert (code, out, err) == (2, "", line + "\n")


def test_a_leap_that_does_not_end_ok_is_a_result():
    """--help says a non-ok leap is a result with exit 0; a leap into the flight limit is one."""
    code, out, _err = _run(["leap", "--help"])
    assert code == 0 and "is a physical result, not an error" in " ".join(out.split())
    code, out, _err = _run([*GAIT_ARGS, "--flight-limit", "0.5", "--json"])
    assert code == 0 and json.loads(out)["status"] == "no_wall"
