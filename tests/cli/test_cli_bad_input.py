"""Bad CLI input: every ``dsac`` command (leap, fixed-point, orbit, classify, continue, climb,
spectrum, animate) rejects non-numeric, NaN, inf, out-of-range values and unknown options
with exit code 2 and one stderr line (118 cases); hypothesis fuzzes the flags of all eight.

What was tried is counted in the terminal summary ("reliability: faults injected and bad
inputs tried").
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import count as _count
from support import one_line as _one_line
from support import run_cli as _run_cli

from dsac.params import (
    MODEL_PARAMS,
    OPTION_PARAMS,
)

pytestmark = pytest.mark.usefixtures("reliability_tally")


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
