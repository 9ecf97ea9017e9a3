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
    assert d["theta"] == pytest.approx(lib.theta.tolist(), abs=1e-12)
    assert d["climb"] == pytest.approx(lib.climb.tolist(), abs=1e-12)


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
    assert d["boundaries"][0]["value"] == pytest.approx(lib.boundaries[0].value, abs=1e-12)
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


# --------------------------------------------------------------------------------------------
# the JSON and the terminal: one name per quantity, the request echoed, flags named as typed,
# contradictory or empty requests refused, progress and the compile notice on a terminal
# --------------------------------------------------------------------------------------------
def test_one_name_for_the_climb_per_leap(capsys):
    """The mean climb per leap (d_wall) is climb_per_leap in every command's JSON (orbit:
    the mean of its kept leaps; classify: on the attractor; climb: over N leaps; fixed-point
    and continue: on the orbit of the point); climb_speed is the same in m/s."""
    from dsac.analysis import climb_rate

    rc, d, _ = _run(capsys, "orbit", "--maps", "40", "--json")
    assert rc == 0 and d["climb_per_leap"] == pytest.approx(np.mean(d["climb"]), abs=1e-12)
    assert d["climb_per_leap"] == pytest.approx(0.7731746805, abs=1e-9)
    rc, d, _ = _run(capsys, "classify", "--A", "1.03", "--json")
    assert rc == 0 and d["climb_per_leap"] == pytest.approx(0.9704, abs=1e-4)  # the P2 orbit
    assert d["p2"]["climb_per_leap"] == pytest.approx(d["climb_per_leap"], abs=1e-12)
    rc, d, _ = _run(capsys, "climb", "--omega", "30", "--json")
    lib = climb_rate(Model().replace(omega=30.0))
    assert rc == 0 and d["climb_per_leap"] == lib.climb_per_leap
    assert d["climb_speed"] == lib.climb_speed == pytest.approx(
        d["climb_per_leap"] * 0.045 * 30.0 / d["leap_time"], rel=1e-12)
    rc, d, _ = _run(capsys, "continue", "--param", "A", "--from", "0.8", "--to", "0.9",
                    "--steps", "2", "--json")
    assert rc == 0 and d["points"][0]["climb_per_leap"] == pytest.approx(0.7731746805, abs=1e-9)
    for old in ("climb_rate", "per_leap", "climb_mean", "attractor_climb", "per_second"):
        assert f'"{old}"' not in json.dumps(d)  # as a key


@pytest.mark.parametrize(("argv", "settings"), [
    (["fixed-point", "--jacobian", "forward", "--step", "1e-6"],
     {"jacobian": "forward", "step": 1e-6, "period": 1, "guess": None, "all": False}),
    (["orbit", "--maps", "5", "--jacobian", "central"],
     {"jacobian": "central", "maps": 5, "transient": 500, "start": None, "points": False}),
    (["classify", "--keep", "50"], {"jacobian": "exact", "keep": 50, "max_period": 64}),
    (["continue", "--param", "A", "--from", "0.8", "--to", "0.85", "--steps", "2"],
     {"jacobian": "exact", "param": "A", "start": 0.8, "stop": 0.85, "steps": 2}),
    (["climb", "--n", "7"], {"jacobian": "exact", "n": 7, "transient": 200}),
    (["spectrum", "--leaps", "40", "--frame", "real"],
     {"jacobian": "exact", "leaps": 40, "frame": "real", "samples": 64}),
])
def test_every_command_echoes_its_request(capsys, argv, settings):
    """--json of every analysis command echoes the parameters, reading, release rule, solver
    options, the dsac version and its own settings (the jacobian among them)."""
    rc, d, _ = _run(capsys, *argv, "--release", "paper", "--l-s", "0.75", "--json")
    assert rc == 0
    req = d["request"]
    assert req["command"] == argv[0] and req["dsac_version"] == "0.1.0"
    assert req["params"] == {**Model().params.as_dict(), "l_s": 0.75}
    assert req["release"] == "paper" and req["reading"]["leg"] == "below"
    assert req["omega"] == pytest.approx(Model().omega, rel=1e-15)
    assert req["options"]["atol"] == 1e-12 and req["physical"] is None
    assert settings.items() <= req["settings"].items(), req["settings"]


@pytest.mark.parametrize(("argv", "line"), [
    (["continue", "--param", "A", "--from", "0.3", "--to", "0.3"],
     "dsac continue: --from = --to = 0.3: nothing to follow; give two different values"),
    (["continue", "--param", "omega", "--gamma", "0.03", "--from", "20", "--to", "30"],
     "dsac continue: --param omega and --gamma 0.03 contradict each other (gamma = "
     "g/(d_wall omega^2)): the continuation varies omega from --from to --to; drop --gamma"),
    (["continue", "--param", "gamma", "--omega", "25", "--from", "0.03", "--to", "0.04"],
     "dsac continue: --param gamma and --omega 25 contradict each other (gamma = "
     "g/(d_wall omega^2)): the continuation varies gamma from --from to --to; drop --omega"),
    (["continue", "--param", "A", "--A", "0.9", "--from", "0.3", "--to", "1"],
     "dsac continue: --param A and --A 0.9 contradict each other: the continuation varies A "
     "from --from to --to; drop --A"),
    (["continue", "--param", "A", "--from", "0.8", "--to", "0.9", "--tol", "0.5"],
     "dsac continue: --tol = 0.5; allowed: below |--to - --from| = 0.1"),
    (["fixed-point", "--all", "--guess=-0.39,0.37"],
     "dsac fixed-point: --all and --guess contradict each other: --all searches from many "
     "starts, --guess starts from one; drop one"),
    (["fixed-point", "--step", "1e-6"],
     "dsac fixed-point: --step 1e-06 applies to --jacobian forward or central (finite "
     "differences); --jacobian exact has no step: drop --step or choose a difference Jacobian"),
    (["classify", "--m-s", "1"], "dsac: error: --m-s = 1 is out of range; allowed (0, 1)"),
    (["orbit", "--l-s", "0"], "dsac: error: --l-s = 0 is out of range; allowed (0, 20]"),
    (["climb", "--max-step", "0"], "dsac: error: --max-step = 0 is out of range; allowed "
     "(1e-06, 10]"),
])
def test_contradictory_or_empty_requests_and_flags_as_typed(capsys, argv, line):
    """Exit 2 and exactly this one line on stderr, before any work; nothing on stdout."""
    rc = main(argv)
    out, err = capsys.readouterr()
    assert (rc, out, err) == (2, "", line + "\n")


def _tty_run(argv: list[str], env: dict | None = None, timeout: float = 600):
    """(exit code, stdout, what reached the terminal that is stderr) of `python -m dsac`."""
    import fcntl
    import struct
    import termios

    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))  # 30 x 100
    try:
        proc = subprocess.run([sys.executable, "-m", "dsac", *argv], stdout=subprocess.PIPE,
                              stderr=slave, env={**os.environ, **(env or {})},
                              timeout=timeout, cwd=Path(__file__).resolve().parents[2])
    finally:
        os.close(slave)
    chunks = []
    os.set_blocking(master, False)
    try:
        while chunk := os.read(master, 1 << 16):
            chunks.append(chunk)
    except (BlockingIOError, OSError):  # drained (Linux: EIO once the other end is closed)
        pass
    os.close(master)
    return proc.returncode, proc.stdout.decode(), b"".join(chunks).decode(errors="replace")


def test_progress_bar_on_a_terminal_only(tmp_path):
    """continue, animate and a long orbit draw a tqdm bar on a terminal; --json or
    --no-progress: none."""
    cont = ["continue", "--param", "A", "--from", "0.8", "--to", "1.1", "--steps", "30"]
    rc, out, tty = _tty_run(cont)
    assert rc == 0 and "continue A:" in tty and "/30 [" in tty and "1 boundary" in out
    rc, out, tty = _tty_run([*cont, "--no-progress"])
    assert rc == 0 and tty == "" and "1 boundary" in out
    rc, out, tty = _tty_run([*cont, "--json"])
    assert rc == 0 and tty == "" and json.loads(out)["boundaries"][0]["kind"] == "period_doubling"
    rc, out, tty = _tty_run(["orbit", "--maps", "30000", "--transient", "100"])
    assert rc == 0 and "orbit leaps:" in tty and "/30100 [" in tty
    assert "n_kept          30000" in out
    gif = tmp_path / "a.gif"
    rc, out, tty = _tty_run(["animate", "--out", str(gif), "--leaps", "1", "--transient", "10",
                             "--frames-per-leap", "4", "--dpi", "20"])
    assert rc == 0 and "animate frames:" in tty and "/5 [" in tty and gif.stat().st_size > 100


@pytest.mark.slow
def test_cold_cache_says_it_compiles_once(tmp_path):
    """An empty numba cache: the first command says "compiling kernels (first run only, ...)"
    once on the terminal; the second, warm, says nothing."""
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    leap = ["leap", "--theta", "-0.39", "--theta-dot", "0.37", "--json"]
    rc, out, tty = _tty_run(leap, env)
    notice = "dsac: compiling kernels (first run only, usually a minute or two)"
    assert rc == 0 and tty == notice + "\r\n"
    assert json.loads(out)["status"] == "ok"
    rc, out, tty = _tty_run(leap, env)
    assert rc == 0 and tty == "" and json.loads(out)["status"] == "ok"


def test_continue_in_omega_with_own_g_and_d_wall(capsys):
    """continue --param omega with --g / --d-wall converts every omega with them: twice the g
    moves the doubling (gamma = g/(d_wall omega^2) fixed) by sqrt(2)."""
    rc, d, _ = _run(capsys, "continue", "--param", "omega", "--from", "20", "--to", "80",
                    "--steps", "20", "--json")
    base = d["boundaries"][0]["value"]
    assert rc == 0 and base == pytest.approx(65.1249, abs=1e-3)
    rc, d, _ = _run(capsys, "continue", "--param", "omega", "--from", "60", "--to", "120",
                    "--steps", "20", "--g", "1.96", "--json")
    assert rc == 0 and [b["kind"] for b in d["boundaries"]] == ["period_doubling"]
    assert d["boundaries"][0]["value"] == pytest.approx(base * 2**0.5, abs=2e-3)
    assert d["request"]["physical"]["g"] == 1.96


@pytest.mark.parametrize(("model", "n_maps", "n_transient", "chunk"), [
    (Model().replace(A=1.03), 400, 137, 100),             # period 2, the transient cut mid-chunk
    (Model().replace(release="contact", A=0.5), 50, 0, 7),  # the 3-D map (theta, theta', tau)
    (Model().replace(A=1.3), 50, 10, 4),                  # ends (blocked) after 21 leaps
    (Model().replace(omega=70), 30, 5, 1000),             # one chunk
])
def test_orbit_in_chunks_is_the_orbit_bit_for_bit(model, n_maps, n_transient, chunk):
    """dsac orbit's chunked path (a progress bar on long orbits) gives the library's orbit
    exactly: states, climbs, status, ok leaps and start."""
    from dsac.cli.analysis import orbit_in_chunks

    calls = []
    got = orbit_in_chunks(model, None, n_maps, n_transient, "exact",
                          lambda done, total: calls.append((done, total)), chunk=chunk)
    ref = orbit(model, None, n_maps=n_maps, n_transient=n_transient)
    for k in ("theta", "theta_dot", "tau", "climb", "z0"):
        assert np.array_equal(getattr(got, k), getattr(ref, k)), k
    assert (got.status, got.n_ok) == (ref.status, ref.n_ok)
    total = n_maps + n_transient
    assert calls[0] == (min(chunk, total), total) and all(t == total for _, t in calls)
    if ref.n_ok == total:
        assert calls[-1] == (total, total) and len(calls) == -(-total // chunk)
