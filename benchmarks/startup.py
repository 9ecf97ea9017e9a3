"""Start-up of a fresh process: ``dsac`` commands and the workflow scripts' imports, this code
against the code before (``--baseline REV``, default ``baseline.BEFORE_NEWTON``), warm caches.

Run: ``.venv/bin/python benchmarks/startup.py [--baseline REV] [--repeat 11]``.

Each command runs ``--repeat`` times per side in fresh processes, the two sides interleaved in
ABBA order (the VM's drift cancels); a row gives the median wall time and the median process
time of the child (user + system, which a second busy process on the machine inflates less).
The rows ``script:NAME`` time a workflow script's imports (everything before the ``snakemake``
object is read), the part of a Snakemake job that is start-up. Python writes no bytecode under
``PYTHONDONTWRITEBYTECODE``; then each side's modules compile from source in every process, so
this script gives both sides a bytecode cache of their own (``PYTHONPYCACHEPREFIX``).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from baseline import ROOT, baseline_env, default_rev

COMMANDS = {
    "fixed-point": ["-m", "dsac", "fixed-point", "--json"],
    "leap": ["-m", "dsac", "leap", "--theta=-0.3874", "--theta-dot=0.3713", "--json"],
    "classify": ["-m", "dsac", "classify", "--json"],
    "climb": ["-m", "dsac", "climb", "--json"],
}
SCRIPTS = ("sweep_shard", "merge_sweep", "plot_figure")


def script_args(tree: Path, name: str) -> list[str]:
    path = tree / "workflow" / "scripts" / f"{name}.py"
    return ["-c", f"src = open({str(path)!r}).read(); "
            "exec(src[: src.index('snakemake = globals()')])"]


def run(args: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall and child process time (s) of ``python ARGS``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True,
                       cwd=tempfile.gettempdir())
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit(f"python {' '.join(args)} failed: {p.stderr[-400:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=None, help="git revision of the code before "
                    "(default: baseline.BEFORE_NEWTON, Newton in Python)")
    ap.add_argument("--repeat", type=int, default=11, help="runs per side and row (11)")
    ap.add_argument("--only", nargs="*", default=None, help="rows to run (default: all)")
    a = ap.parse_args()
    rev = a.baseline or default_rev()
    new_env = dict(os.environ, PYTHONPATH=str(ROOT))
    new_env.pop("NUMBA_CACHE_DIR", None)
    old_env = baseline_env(rev)
    old_tree = Path(old_env["PYTHONPATH"])
    for env, tag in ((new_env, "new"), (old_env, "old")):
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(Path(tempfile.gettempdir()) / f"dsac-startup-{tag}")
    rows = {name: (args, args) for name, args in COMMANDS.items()}
    rows.update({f"script:{s}": (script_args(ROOT, s), script_args(old_tree, s))
                 for s in SCRIPTS})
    if a.only:
        rows = {k: v for k, v in rows.items() if k in a.only}
    load = os.getloadavg()
    print(f"# this code vs {rev[:12]}; {a.repeat} fresh processes per side, ABBA; load average "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(f"{'':24s}{'wall new':>10s}{'wall old':>10s}{'ratio':>7s}"
          f"{'cpu new':>10s}{'cpu old':>10s}{'ratio':>7s}")
    for name, (new_args, old_args) in rows.items():
        for args, env in ((new_args, new_env), (old_args, old_env)):
            run(args, env)  # warm: the numba cache (a cold one compiles here), the bytecode
        res: dict[str, list[tuple[float, float]]] = {"new": [], "old": []}
        for i in range(a.repeat):
            order = ("new", "old") if i % 2 == 0 else ("old", "new")
            for side in order:
                args, env = (new_args, new_env) if side == "new" else (old_args, old_env)
                res[side].append(run(args, env))
        w = {s: statistics.median(t[0] for t in v) for s, v in res.items()}
        c = {s: statistics.median(t[1] for t in v) for s, v in res.items()}
        print(f"{name:24s}{w['new']:10.3f}{w['old']:10.3f}{w['new'] / w['old']:7.2f}"
              f"{c['new']:10.3f}{c['old']:10.3f}{c['new'] / c['old']:7.2f}", flush=True)
    load = os.getloadavg()
    print(f"# load average at the end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


if __name__ == "__main__":
    main()
