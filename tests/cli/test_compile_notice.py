"""A cold numba cache says so: one line on stderr when a ``dsac`` command or a workflow job
compiles the kernels, terminal or not (dsac/kernels/cache.py, :func:`dsac.io.compile_notice`);
a warm cache says nothing, and neither does a library process.

One cold compile of the smallest command that compiles (``dsac leap``) warms a cache of the
module's own; the job and the library then compile one kernel only (the cache without
``leap_kernel``'s files: its callees load from the cache, so it compiles in seconds).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core import caching

from dsac.io import files
from dsac.kernels import cache

pytestmark = pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"),
                                reason="nothing is compiled without the JIT")

#: the cache folder's name under NUMBA_CACHE_DIR (numba's, for the kernels' directory)
SUBDIR = caching._CacheLocator.get_suitable_cache_subpath(str(cache.HERE / "leap.py"))

#: a workflow job (the frame of every workflow/scripts/*.py) that runs one leap
JOB = """
import sys
from dsac import Model
from dsac.study.jobs import job
with job(sys.argv[1], "probe") as log:
    log(f"probe: {Model().leap(float(sys.argv[2]), float(sys.argv[3])).status}")
"""
#: the same leap in a plain Python process (a user's script)
LIBRARY = """
import sys
from dsac import Model
print(Model().leap(float(sys.argv[1]), float(sys.argv[2])).status)
"""


def _env(numba_dir: Path) -> dict[str, str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(numba_dir))
    env.pop(files.COMPILE_NOTICE_ENV, None)  # what a user's shell has: not set
    return env


def _leap(numba_dir: Path, gait, err: Path) -> dict:
    """``dsac leap --json`` at the gait, stderr into the file ``err`` (not a terminal)."""
    argv = [sys.executable, "-m", "dsac", "leap", "--theta", str(gait[0]), "--theta-dot",
            str(gait[1]), "--json"]
    with err.open("w") as f:
        p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=f, text=True,
                           env=_env(numba_dir), timeout=900)
    assert p.returncode == 0, err.read_text()
    return json.loads(p.stdout)


@pytest.fixture(scope="module")
def warm(tmp_path_factory, gait):
    """A cache warmed by one cold ``dsac leap`` and what that run wrote on stderr."""
    root = tmp_path_factory.mktemp("notice")
    err = root / "cold.err"
    assert _leap(root / "numba", gait, err)["status"] == "ok"
    return root / "numba", err.read_text()


@pytest.fixture
def one_kernel_cold(warm, tmp_path) -> Path:
    """A copy of the warm cache without ``leap_kernel``'s files: a leap compiles it alone."""
    shutil.copytree(warm[0], tmp_path / "numba")
    gone = list((tmp_path / "numba" / SUBDIR).glob("leap.leap_kernel-*"))
    assert gone
    for f in gone:
        f.unlink()
    return tmp_path / "numba"


def test_the_agreed_variable():
    assert files.COMPILE_NOTICE_ENV == cache.NOTICE_ENV


def test_a_cold_command_says_it_once_a_warm_one_nothing(warm, gait, tmp_path):
    numba_dir, cold = warm
    assert cold == cache.NOTICE + "\n"
    assert cache.NOTICE.startswith("dsac: compiling kernels (first run only")
    err = tmp_path / "warm.err"
    assert _leap(numba_dir, gait, err)["status"] == "ok"
    assert err.read_text() == ""


def test_a_workflow_job_says_it_in_its_log_once(one_kernel_cold, gait, tmp_path):
    """A job's stderr is its log (:func:`dsac.study.jobs.job`): the line is there, once, before
    the job's own; the warm run's log has the job's line alone."""
    logs = []
    for run in ("cold", "warm"):
        log = tmp_path / f"{run}.log"
        p = subprocess.run([sys.executable, "-c", JOB, str(log), *map(str, gait)],
                           capture_output=True, text=True, env=_env(one_kernel_cold),
                           timeout=900)
        assert p.returncode == 0 and p.stderr == "" and p.stdout == "", p.stderr
        logs.append(log.read_text())
    assert logs == [f"{cache.NOTICE}\nprobe: ok\n", "probe: ok\n"]


def test_a_library_process_says_nothing(one_kernel_cold, gait):
    """A user's script that compiles gets no line it did not ask for."""
    p = subprocess.run([sys.executable, "-c", LIBRARY, *map(str, gait)], capture_output=True,
                       text=True, env=_env(one_kernel_cold), timeout=900)
    assert p.returncode == 0 and p.stdout == "ok\n" and p.stderr == ""
    assert any((one_kernel_cold / SUBDIR).glob("leap.leap_kernel-*.nbi"))  # it did compile
