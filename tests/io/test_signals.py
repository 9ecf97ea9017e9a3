"""Signals (dsac.io.signals, dsac.study.jobs): SIGTERM/SIGINT/SIGHUP to a command, to a
workflow job and to snakemake; a signal swallowed by a ctypes callback is raised again;
handlers nest and a job restores them; a signal waits while numba code runs, then is raised.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import SLOW
from support import default_signals as _default_signals
from support import running as _running
from support import smk_env as _smk_env
from support import start_job as _start_job
from support import write_config as _write_config

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(("sig", "code", "err"), [
    (signal.SIGINT, 130, "dsac: interrupted\n"),   # not numba's SystemError traceback, exit 1
    (signal.SIGTERM, -signal.SIGTERM, ""),          # the default: at once (no handler waits for
    (signal.SIGHUP, -signal.SIGHUP, ""),            # the compiled call to return)
])
def test_signals_to_a_running_command(tmp_path, sig, code, err):
    """SIGINT inside a compiled call (which numba reports as ``SystemError: CPUDispatcher(...)
    returned a result with an exception set``, wrapping the KeyboardInterrupt) is one line,
    exit 130. SIGTERM and SIGHUP end the command at once, output nothing."""
    # ~4 s of leaps (the most --maps allows): still inside the compiled orbit at 3 s, as
    # start-up is ~0.7 s (400,000 leaps could end before the signal)
    proc = subprocess.Popen([sys.executable, "-m", "dsac", "orbit", "--maps", "1000000",
                             "--transient", "0", "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_smk_env(),
                            preexec_fn=_default_signals)
    time.sleep(3.0)  # imports done, inside the compiled orbit
    proc.send_signal(sig)
    out, got = proc.communicate(timeout=120)
    assert proc.returncode == code and got == err and out == ""


def _signal_job(tmp_path: Path, name: str, sig: int, whom: str) -> tuple[Path, int]:
    wd = _write_config(tmp_path / name, SLOW)
    proc, child = _start_job(wd, "sweep_shard.py", "results/sweeps/slow.nc")
    try:
        os.kill(child if whom == "job" else proc.pid, sig)
        code = proc.wait(timeout=60)
        t0 = time.monotonic()
        while _running(child) and time.monotonic() - t0 < 10:
            time.sleep(0.1)
        assert not _running(child)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    return wd, code


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize(("sig", "whom", "stopped_by"), [
    (signal.SIGTERM, "job", "SIGTERM"),
    (signal.SIGINT, "job", "SIGINT"),
    (signal.SIGHUP, "job", "SIGHUP"),
    (signal.SIGHUP, "snakemake", "SIGTERM"),  # snakemake dies of it; its job follows
])
def test_signals_to_a_workflow_job(tmp_path, sig, whom, stopped_by):
    """TERM, INT or HUP to a running shard job (or HUP to snakemake, which dies of it): the job
    ends within seconds, its log's last line says by what, no temporary and no output is left,
    snakemake reports the failure. (TERM or INT to snakemake alone: Snakemake waits for its
    running jobs, by design.)"""
    wd, code = _signal_job(tmp_path, f"{whom}-{sig}", sig, whom)
    assert code != 0
    log = (wd / "results" / "logs" / "sweep_shard" / "slow" / "shard~0.log").read_text()
    assert log.splitlines()[-1] == f"sweep_shard: stopped by {stopped_by}", log
    assert "Traceback" not in log
    assert not [p for p in (wd / "results").rglob("*") if p.suffix in (".tmp", ".nc")]


def _raise_in_a_ctypes_callback(sig: int, done: list[str]) -> None:
    """Deliver ``sig`` while a ctypes callback runs (as llvmlite's object-cache notification
    does while a cached kernel loads); ``done`` records how far the code got."""
    import ctypes

    def callback() -> None:
        signal.raise_signal(sig)  # the handler runs at the next bytecode: in here
        done.append("callback")  # not reached: the exception ends the callback...

    ctypes.CFUNCTYPE(None)(callback)()
    done.append("after")  # ...and ctypes swallows it there: the caller goes on
    time.sleep(2.0)  # interruptible: a signal raised again arrives within milliseconds
    done.append("slept")


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_job_signal_swallowed_by_a_callback_is_raised_again(sig, capfd):
    """CI failure: SIGINT to a shard job landed in llvmlite's ctypes callback while a cached
    kernel loaded; Python printed "Exception ignored on calling ctypes callback" and the job
    computed on to the end (snakemake exited 0). The exception, swallowed, is raised again."""
    from dsac.io import raise_on_signals, restore_signals
    from dsac.study.jobs import Stopped

    hook = sys.unraisablehook
    before = raise_on_signals((signal.SIGTERM, signal.SIGHUP, signal.SIGINT), Stopped)
    t0, done = time.monotonic(), []
    try:
        with pytest.raises(Stopped) as e:
            _raise_in_a_ctypes_callback(sig, done)
    finally:
        restore_signals(before)
    assert done == ["after"]  # swallowed at the callback's end, raised again in the sleep
    assert e.value.signum == sig and e.value.code == 128 + sig
    assert time.monotonic() - t0 < 1.0  # raised in the 5 ms after, not after the sleep
    assert "Exception ignored" not in capfd.readouterr().err
    assert signal.getsignal(sig) is before["handlers"][sig] and sys.unraisablehook is hook


def test_signal_handlers_nest_and_a_job_restores_them(tmp_path):
    """An install inside another (a job run in-process by the CLI or a test) restores the outer
    one exactly; job() leaves the handlers and the unraisable hook as it found them."""
    from dsac.io import raise_on_signals, restore_signals
    from dsac.io.signals import _handler
    from dsac.study.jobs import Stopped, job

    hook, sigint = sys.unraisablehook, signal.getsignal(signal.SIGINT)
    sigterm = signal.getsignal(signal.SIGTERM)
    outer = raise_on_signals((signal.SIGINT,), lambda _s: KeyboardInterrupt())
    inner = raise_on_signals((signal.SIGINT, signal.SIGTERM), Stopped)
    with pytest.raises(Stopped):
        signal.raise_signal(signal.SIGINT)
        time.sleep(1.0)
    restore_signals(inner)
    assert signal.getsignal(signal.SIGINT) is _handler and sys.unraisablehook is not hook
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)
        time.sleep(1.0)
    restore_signals(outer)
    assert signal.getsignal(signal.SIGINT) is sigint and sys.unraisablehook is hook
    with job(tmp_path / "job.log", "test") as log:
        log("inside")
        assert signal.getsignal(signal.SIGTERM) is _handler
    assert signal.getsignal(signal.SIGTERM) is sigterm and sys.unraisablehook is hook


def test_a_signal_waits_while_numba_code_runs_then_is_raised():
    """Inside numba's own Python code (it boxes a compiled call's results) an exception crashed
    the process: the signal waits until that code has returned, then is raised."""
    from dsac.io import raise_on_signals, restore_signals

    numba_code = {"__name__": "numba.core.boxing_stand_in", "signal": signal, "time": time}
    exec("def boxing(sig):\n"
         "    signal.raise_signal(sig)\n"
         "    t = time.monotonic()\n"
         "    while time.monotonic() - t < 0.05:\n"  # past the 5 ms wait, once or more
         "        pass\n"
         "    return 'boxed'\n", numba_code)
    before = raise_on_signals((signal.SIGINT,), lambda _sig: KeyboardInterrupt())
    got = []
    try:
        with pytest.raises(KeyboardInterrupt):
            got.append(numba_code["boxing"](signal.SIGINT))
            time.sleep(2.0)
            got.append("slept")
    finally:
        restore_signals(before)
    assert got == ["boxed"]
