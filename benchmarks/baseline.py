"""A revision of the code before, for side-by-side benchmarks: a git revision extracted once into a
cache directory and run in subprocesses (its own numba cache next to its sources).

``baseline_env(rev)`` gives the environment of a subprocess that imports that revision's
``dsac``; the default revision is :data:`BEFORE_NEWTON`, the last commit before Newton and the
Jacobians moved into numba (Newton and finite-difference Jacobians in Python), the paper's
method, against which the numba Newton's speed-ups are stated.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


#: the parent of the commit that moved Newton into numba (kernels/newton.py): Newton, its
#: forward-difference Jacobians and the Lyapunov exponent in Python, the paper's method
BEFORE_NEWTON = "200b2c0"


def default_rev() -> str:
    """:data:`BEFORE_NEWTON` as a full hash (a checkout without that history: a one-line exit)."""
    p = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", "--quiet",
                        f"{BEFORE_NEWTON}^{{commit}}"], capture_output=True, text=True)
    if p.returncode == 0:
        return p.stdout.strip()
    raise SystemExit(f"benchmarks/baseline.py: revision {BEFORE_NEWTON} (Newton in Python) is "
                     "not in this checkout; pass --baseline REV or --no-baseline")


def baseline_tree(rev: str) -> Path:
    """``rev``'s tree, extracted once under the temporary directory (reused afterwards)."""
    full = subprocess.run(["git", "-C", str(ROOT), "rev-parse", rev], capture_output=True,
                          text=True, check=True).stdout.strip()
    dest = Path(tempfile.gettempdir()) / f"dsac-baseline-{full[:12]}"
    if not (dest / "dsac" / "__init__.py").exists():
        dest.mkdir(parents=True, exist_ok=True)
        archive = subprocess.Popen(["git", "-C", str(ROOT), "archive", full],
                                   stdout=subprocess.PIPE)
        subprocess.run(["tar", "-x", "-C", str(dest)], stdin=archive.stdout, check=True)
        archive.wait()
    return dest


def baseline_env(rev: str) -> dict[str, str]:
    """Environment of a subprocess that imports ``rev``'s dsac instead of this tree's."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(baseline_tree(rev))
    env.pop("NUMBA_CACHE_DIR", None)  # its cache next to its own sources
    return env


def run_python(code_or_args: list[str], env: dict[str, str] | None = None,
               cwd: str | None = None) -> subprocess.CompletedProcess:
    """``python <args>`` in a subprocess (cwd: a neutral directory, so that ``dsac`` is the
    one PYTHONPATH names, not the current directory's)."""
    return subprocess.run([sys.executable, *code_or_args], env=env, capture_output=True,
                          text=True, cwd=cwd or tempfile.gettempdir())
