"""The CLI's OS errors on output: a full device (``/dev/full``) and a closed stdout are one
line and exit code 2.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from support import smk_env as _smk_env

ROOT = Path(__file__).resolve().parents[2]


def _dsac(*args: str, stdout=None, env_extra: dict | None = None) -> subprocess.CompletedProcess:
    env = _smk_env()
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "dsac", *args], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, env=env, timeout=300)


@pytest.mark.parametrize("unbuffered", ["1", ""])
@pytest.mark.parametrize("args", [
    ("fixed-point", "--json"),
    ("fixed-point",),
    ("orbit", "--json", "--maps", "20000", "--transient", "10"),   # more than a pipe buffer
    ("leap", "--theta", "-0.387", "--theta-dot", "0.371"),
    ("--version",),                                                 # argparse swallowed it
])
def test_output_to_a_full_device_is_one_line_exit_2(args, unbuffered):
    """Reproduces: ``dsac fixed-point --json > /dev/full`` (an OSError traceback unless caught)
    and --version (whose argparse action ignores the error, so it would exit 0 having written
    nothing): one line, exit 2."""
    with open("/dev/full", "w") as full:
        proc = _dsac(*args, stdout=full, env_extra={"PYTHONUNBUFFERED": unbuffered})
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == "dsac: error: cannot write output: No space left on device\n"


def test_closed_stdout_is_one_line_exit_2():
    """``dsac leap ... >&-``: print() would drop every line silently and exit 0 or 1."""
    proc = subprocess.run([sys.executable, "-m", "dsac", "fixed-point"], stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True, env=_smk_env(), timeout=120,
                          preexec_fn=lambda: os.close(1))
    assert proc.returncode == 2
    assert proc.stderr == "dsac: error: cannot write output: standard output is closed\n"
