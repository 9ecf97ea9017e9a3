"""A fresh process's start: numba loads cached kernels without its compiler's registries
(dsac/kernels/numba_start.py), and a command imports only what it needs.

Each test runs fresh Python processes (the state under test is a process's first kernel call);
the numba cache is warmed by a first process, as a user's first command does.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numba
import pytest
from conftest import GAIT_4

from dsac.kernels.numba_start import VERIFIED_NUMBA

#: whether this numba is the one dsac/kernels/numba_start.py patches (another: numba as usual)
VERIFIED = numba.__version__ == VERIFIED_NUMBA

pytestmark = pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"),
                                reason="nothing is loaded from numba's cache without the JIT")

#: what a fresh process reports: whether the patch is in, whether numba's registries are
#: installed (arraymath is one of them), and results of a cached kernel and of a fresh compile
PROBE = f"GAIT_4 = {GAIT_4!r}\n" + r"""
import json, sys
if "unpatched" in sys.argv:
    import numba
    numba.__version__ = "0+unverified"   # numba_start then leaves numba as it is
import numpy as np
from dsac import Model
from dsac.kernels import numba_start
m = Model()
r = m.leap_many(np.array([GAIT_4[0], -0.30]), np.array([GAIT_4[1], 0.30]))
out = {"patched": numba_start.PATCHED,
       "registries_after_load": "numba.np.arraymath" in sys.modules,
       "scipy_linalg": "scipy.linalg" in sys.modules,
       "leap": [float(r.theta[0]).hex(), float(r.theta_dot[1]).hex(),
                float(r.climb[0]).hex()]}
import numba

@numba.njit  # a new compilation in the same process: it needs every registry (arrays, lists, dicts)
def fresh(x):
    d = {1: 2.0}
    return np.sum(np.sin(x)) + len([1, 2, 3]) + d[1]

out["fresh"] = float(fresh(np.arange(4.0))).hex()
out["registries_after_compile"] = "numba.np.arraymath" in sys.modules
out["leap_after_compile"] = float(m.leap(*GAIT_4).climb).hex()
print(json.dumps(out))
"""


def _probe(*flags: str) -> dict:
    r = subprocess.run([sys.executable, "-c", PROBE, *flags], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_cached_kernels_load_without_registries_then_numba_compiles_as_usual():
    _probe()  # warm the cache (a cold one compiles here)
    new, old = _probe(), _probe("unpatched")
    assert new["patched"] == VERIFIED and not old["patched"]
    assert new["registries_after_load"] != VERIFIED and old["registries_after_load"]
    assert new["registries_after_compile"] and not new["scipy_linalg"]
    for key in ("leap", "fresh", "leap_after_compile"):
        assert new[key] == old[key], key
    assert new["fresh"] == float(sum(__import__("math").sin(x) for x in range(4)) + 5.0).hex()


#: what none of these commands may import (the workflow's, the files', the figures' libraries;
#: numba's own import brings yaml and scipy's top level, not scipy.linalg)
HEAVY = frozenset({"xarray", "netCDF4", "matplotlib", "snakemake", "PIL", "pandas", "tqdm",
                   "scipy.linalg", "scipy.signal", "dsac.io.netcdf", "dsac.study", "dsac.plots",
                   "dsac.reproduction"})

#: per command, the analysis modules it may import (the rest must stay unloaded)
COMMANDS = {
    "fixed-point": ({"maps", "jacobians", "fixed_points"}, []),
    "leap": (set(), [f"--theta={GAIT_4[0]}", f"--theta-dot={GAIT_4[1]}"]),
    "classify": ({"maps", "jacobians", "fixed_points", "orbits", "regimes", "classification"},
                 []),
    "climb": ({"maps", "jacobians", "fixed_points", "orbits"}, []),
}

MODULES = r"""
import io, contextlib, json, sys
from dsac.cli import main
with contextlib.redirect_stdout(io.StringIO()) as out:
    code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted(sys.modules), "out": out.getvalue()}))
"""


@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_command_imports_only_what_it_needs(command):
    allowed, flags = COMMANDS[command]
    argv = [sys.executable, "-c", MODULES, command, *flags, "--json"]
    subprocess.run(argv, capture_output=True, timeout=600)  # warm the cache
    r = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    assert got["code"] == 0 and json.loads(got["out"])["request"]["command"] == command
    loaded = set(got["modules"])
    assert not HEAVY & {m for m in loaded for h in HEAVY if m == h or m.startswith(h + ".")}
    analysis = {m.split(".")[2] for m in loaded if m.startswith("dsac.analysis.")}
    assert analysis <= allowed, analysis - allowed
    if VERIFIED:  # every kernel came from the cache, loaded without the registries
        assert "numba.np.arraymath" not in loaded


def test_analysis_package_names_are_its_modules_names():
    """The lazy dsac.analysis re-exports each module's ``__all__``, once, and its modules."""
    import importlib

    import dsac.analysis as AN

    names = [n for m in AN.MODULES for n in importlib.import_module(f"dsac.analysis.{m}").__all__]
    assert AN.__all__ == names and len(set(names)) == len(names)
    for m in AN.MODULES:
        mod = importlib.import_module(f"dsac.analysis.{m}")
        assert getattr(AN, m) is mod
        for n in mod.__all__:
            assert getattr(AN, n) is getattr(mod, n)
    assert set(names) <= set(dir(AN))
    with pytest.raises(AttributeError):
        AN.no_such_name  # noqa: B018
    ns: dict = {}
    exec("from dsac.analysis import *", ns)
    assert {n for n in ns if not n.startswith("__")} == set(names)


def test_io_package_names_are_its_modules_names():
    import dsac.io as IO
    from dsac.io import files, netcdf, signals

    for n in IO.__all__:
        module = next(m for m in (files, signals, netcdf) if hasattr(m, n))
        assert getattr(IO, n) is getattr(module, n)
    with pytest.raises(AttributeError):
        IO.np  # noqa: B018 - netcdf's own imports are not the package's names


def test_study_package_names_are_its_modules_names():
    """The lazy dsac.study: each name from the module that defines it, its modules too."""
    import importlib
    import pathlib

    import dsac.study as S

    for name in S.__all__:
        module = importlib.import_module(f"dsac.study.{S._MODULE_OF[name]}")
        assert getattr(S, name) is getattr(module, name)
    here = pathlib.Path(S.__file__).parent
    assert set(S._MODULES) == ({p.stem for p in here.glob("*.py")} - {"__init__"}
                               | {p.parent.name for p in here.glob("*/__init__.py")})
    for m in S._MODULES:
        assert getattr(S, m) is importlib.import_module(f"dsac.study.{m}")


#: what each workflow script's imports may load (a job loads what it runs when it runs it):
#: the frame of every job is dsac.study.jobs over dsac.io.files
SCRIPT_IMPORTS = {
    "plot_figure": {"numba", "dsac.kernels", "dsac.study.config", "dsac.reproduction"},
    "sweep_shard": {"matplotlib", "dsac.plots", "dsac.study.config", "dsac.reproduction"},
    "merge_sweep": {"matplotlib", "dsac.plots", "dsac.study.config", "dsac.reproduction"},
}


@pytest.mark.parametrize("script", list(SCRIPT_IMPORTS))
def test_a_workflow_script_imports_only_what_its_job_needs(script):
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "workflow" / "scripts" / f"{script}.py"
    code = (f"import sys; src = open({str(path)!r}).read(); "
            "exec(src[: src.index('snakemake = globals()')]); print(' '.join(sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    loaded = set(r.stdout.split())
    bad = {m for m in loaded for h in SCRIPT_IMPORTS[script] if m == h or m.startswith(h + ".")}
    assert not bad, sorted(bad)


def test_the_dsac_process_exits_with_mains_code_and_all_its_output():
    """``python -m dsac`` leaves through dsac.cli.entry (no interpreter teardown once the
    streams are flushed): the whole JSON document arrives, the exit codes are main's (0, 2 for a
    usage error, 2 for a full device), and the error is one line."""
    env = {**os.environ, "PYTHONPATH": os.getcwd()}

    def run(*args: str, stdout=subprocess.PIPE) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "dsac", *args], stdout=stdout,
                              stderr=subprocess.PIPE, text=True, env=env, timeout=300)

    ok = run("orbit", "--maps", "3000", "--json")
    assert ok.returncode == 0 and ok.stderr == ""
    d = json.loads(ok.stdout)
    assert len(d["theta"]) == 3000 and d["request"]["command"] == "orbit"
    bad = run("fixed-point", "--A", "9")
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr == "dsac: error: --A = 9 is out of range; allowed (0, 3.14159]\n"
    with open("/dev/full", "w") as full:
        nospace = run("fixed-point", "--json", stdout=full)
    assert nospace.returncode == 2
    assert nospace.stderr == "dsac: error: cannot write output: No space left on device\n"
