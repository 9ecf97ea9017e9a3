"""The analysis commands: JSON agrees with the library; bad values exit 2 with one line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dsac import Model
from dsac.analysis import classify, continuation, find_fixed_points, fixed_point, orbit
from dsac.cli import main


def _run(capsys, *argv) -> tuple[int, dict | str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    try:
        return rc, json.loads(out), err
    except json.JSONDecodeError:
        return rc, out, err


def test_fixed_point_json(capsys):
    rc, d, err = _run(capsys, "fixed-point", "--json")
    assert rc == 0 and err == ""
    lib = find_fixed_points(Model(), 1)[0]
    assert d["status"] == "ok" and d["period"] == 1 and d["stable"] is True
    assert d["theta"] == pytest.approx(lib.z[0], abs=1e-12)
    assert d["theta_dot"] == pytest.approx(lib.z[1], abs=1e-12)
    assert d["tau"] == 0.0
    got = np.array([complex(*m) for m in d["multipliers"]])
    assert np.max(np.abs(np.sort_complex(got) - np.sort_complex(lib.multipliers))) < 1e-12
    assert d["moduli"] == pytest.approx(list(lib.moduli), abs=1e-12)
    assert d["climb_per_leap"] == pytest.approx(lib.climb_per_leap, abs=1e-12)


def test_fixed_point_guess_negative_and_forward(capsys):
    rc, d, _ = _run(capsys, "fixed-point", "--guess=-0.70,0.43", "--jacobian", "forward",
                    "--step", "1e-7", "--json")
    assert rc == 0
    lib = fixed_point(Model(), (-0.70, 0.43), jacobian="forward", step=1e-7)
    assert d["theta"] == pytest.approx(lib.z[0], abs=1e-12)
    assert np.allclose(d["multipliers"], [[m.real, m.imag] for m in lib.multipliers],
                       rtol=0, atol=1e-12)


def test_fixed_point_period2(capsys):
    rc, d, _ = _run(capsys, "fixed-point", "--A", "1.03", "--period", "2", "--json")
    assert rc == 0 and d["period"] == 2 and d["stable"] is True
    lib = fixed_point(Model().replace(A=1.03), (d["theta"], d["theta_dot"]), 2)
    assert lib.period == 2 and np.allclose(lib.z, [d["theta"], d["theta_dot"]], atol=1e-10)
    assert len(d["orbit"]) == 2


def test_fixed_point_text_and_no_convergence(capsys):
    rc, out, _ = _run(capsys, "fixed-point")
    assert rc == 0 and "stable" in out and "-0.3874482" in out
    rc, d, _ = _run(capsys, "fixed-point", "--A", "0.02", "--guess=-0.39,0.37", "--json")
    assert rc == 1 and d["status"] == "leap_failed"


def test_orbit_json(capsys):
    rc, d, _ = _run(capsys, "orbit", "--A", "1.03", "--maps", "30", "--transient", "400", "--json")
    assert rc == 0 and d["status"] == "ok" and d["period"] == 2 and d["n_kept"] == 30
    lib = orbit(Model().replace(A=1.03), n_maps=30, n_transient=400)
    assert d["theta"] == pytest.approx(lib["theta"].tolist(), abs=1e-12)
    assert d["climb"] == pytest.approx(lib["climb"].tolist(), abs=1e-12)


def test_classify_json(capsys):
    rc, d, _ = _run(capsys, "classify", "--A", "1.03", "--json")
    lib = classify(Model().replace(A=1.03))
    assert rc == 0 and d["regime"] == lib.regime == "unstable_p1_stable_p2"
    assert d["period"] == 2 and d["code"] == lib.code
    assert d["p2"]["theta"] == pytest.approx(lib.p2.z[0], abs=1e-10)
    rc, out, _ = _run(capsys, "classify")
    assert rc == 0 and "stable_p1" in out


def test_continue_json(capsys):
    rc, d, _ = _run(capsys, "continue", "--param", "A", "--from", "0.95", "--to", "1.05",
                    "--steps", "10", "--json")
    assert rc == 0
    lib = continuation(Model(), "A", 0.95, 1.05, n_steps=10)
    assert [b["kind"] for b in d["boundaries"]] == ["period_doubling"]
    assert d["boundaries"][0]["value"] == pytest.approx(lib.boundaries[0]["value"], abs=1e-12)
    assert d["boundaries"][0]["value"] == pytest.approx(1.0053, abs=1e-3)
    assert len(d["points"]) == 11


def test_continue_text_omega(capsys):
    rc, out, _ = _run(capsys, "continue", "--param", "omega", "--from", "30", "--to", "40",
                      "--steps", "5", "--A", "0.9")
    assert rc == 0
    line = [ln for ln in out.splitlines() if ln.startswith("omega =")]
    assert len(line) == 1 and "period_doubling" in line[0]
    assert float(line[0].split()[2]) == pytest.approx(33.59, abs=0.02)


def test_climb_and_spectrum_json(capsys):
    rc, d, _ = _run(capsys, "climb", "--json")
    assert rc == 0 and d["climb_per_leap"] == pytest.approx(0.7731746805, abs=1e-9)
    rc, d, _ = _run(capsys, "spectrum", "--leaps", "60", "--json")
    assert rc == 0 and d["peaks"][0] == pytest.approx(2.0, abs=0.02)
    assert len(d["freq"]) == len(d["psd"])


BAD = [
    ["fixed-point", "--period", "0"],
    ["fixed-point", "--period", "two"],
    ["fixed-point", "--guess=a,b"],
    ["fixed-point", "--guess=1"],
    ["fixed-point", "--guess", "-0.7,0.4"],  # needs the = form
    ["fixed-point", "--guess=0.1,0.2,0.3"],  # tau given for the 2-D map
    ["fixed-point", "--step", "0"],
    ["fixed-point", "--jacobian", "backward"],
    ["fixed-point", "--A", "5"],
    ["fixed-point", "--gamma", "nan"],
    ["orbit", "--maps", "0"],
    ["orbit", "--transient", "-1"],
    ["classify", "--keep", "x"],
    ["continue", "--param", "Q", "--from", "1", "--to", "2"],
    ["continue", "--param", "A", "--from", "0.9", "--to", "0"],
    ["continue", "--param", "A", "--from", "0.9"],
    ["continue", "--param", "A", "--from", "inf", "--to", "1"],
    ["continue", "--param", "A", "--from", "0.9", "--to", "1", "--steps", "0"],
]


@pytest.mark.parametrize("argv", BAD, ids=[" ".join(a) for a in BAD])
def test_bad_values_exit_2_with_one_line(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("dsac")


def _console_script() -> list[str]:
    exe = Path(sys.executable).with_name("dsac")
    if exe.exists():
        return [str(exe)]
    return [sys.executable, "-m", "dsac.cli"]


def test_console_script_subprocess():
    env = dict(os.environ, COLUMNS="200")
    ok = subprocess.run(_console_script() + ["fixed-point", "--json"], capture_output=True,
                        text=True, env=env, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["status"] == "ok"
    assert ok.stderr == ""  # no progress bar or warning when not a tty
    bad = subprocess.run(_console_script() + ["continue", "--param", "A", "--from", "x",
                                              "--to", "1"], capture_output=True, text=True,
                         env=env, timeout=120)
    assert bad.returncode == 2 and bad.stdout == ""
    assert len(bad.stderr.strip().splitlines()) == 1 and "Traceback" not in bad.stderr
