"""``dsac study FILE --out DIR``: a study of one's own, the workflow run on a user's file.

The file holds only what differs from the defaults (:mod:`dsac.study.studyfile`); it is
validated as a whole before any job (one line, exit code 2, on the first problem), written with
the defaults filled in as ``DIR/config/config.yaml``, and the repository's Snakemake workflow
runs with ``--directory DIR``: results, logs and Snakemake's state go under ``DIR``, never into
the repository's ``config/`` or ``results/``. Snakemake's output passes through; the command
ends with a summary of the datasets and figures and the time it took. Options for Snakemake
go after ``--`` (``-- -n``, ``-- --forceall``, a target). Rerunning with the same file reruns
nothing that is up to date; ``snakemake --directory DIR`` works on the folder as well.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from .args import Command, Parser, UsageError, integer

#: the repository that holds the workflow (the package is installed from it, editable)
ROOT = Path(__file__).resolve().parents[2]
SNAKEFILE = ROOT / "workflow" / "Snakefile"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
#: Snakemake options that the command sets itself (after ``--`` they would point the run
#: elsewhere: another workflow, another folder or config)
OWN = ("--snakefile", "-s", "--directory", "-d", "--configfile", "--configfiles", "--config",
       "-C", "--cores", "-c", "--profile")
#: the Snakemake options after ``--`` that make a run that writes nothing
DRY = ("-n", "--dry-run", "--dryrun", "--summary", "-S", "--detailed-summary", "-D", "--lint",
       "--list", "-l", "--dag", "--rulegraph", "--filegraph")


class StudyParser(Parser):
    """The parser of ``dsac study``: what follows ``--`` is kept for Snakemake."""

    def parse_known_args(self, args=None, namespace=None):
        args = list(sys.argv[1:] if args is None else args)
        tail: list[str] = []
        if "--" in args:
            i = args.index("--")
            args, tail = args[:i], args[i + 1:]
        ns, extra = super().parse_known_args(args, namespace)
        ns.snakemake_args = tail
        return ns, extra


def _profile(text: str) -> Path:
    """``--profile``: a folder, or the name of one under the repository's ``profiles/``."""
    for p in (Path(text), ROOT / "profiles" / text):
        if (p / "config.yaml").is_file():
            return p.resolve()
    names = sorted(p.name for p in (ROOT / "profiles").iterdir() if p.is_dir())
    raise argparse.ArgumentTypeError(f"--profile = {text!r}: no profile folder (with a "
                                     f"config.yaml); allowed: a folder or one of {', '.join(names)}")


def _out_dir(text: str) -> Path:
    """``--out``: the study's folder, not the repository itself nor its config/ or results/."""
    out = Path(text).expanduser().resolve()
    for own in (ROOT, ROOT / "config", ROOT / "results", ROOT / "workflow"):
        if out == own or (own != ROOT and own in out.parents):
            raise UsageError(f"dsac study: --out = {text!r} is the repository's "
                             f"{own.relative_to(ROOT) if own != ROOT else 'root'}; allowed: a "
                             "folder of its own, e.g. runs/my (the paper's config and results "
                             "stay as they are)")
    if out.exists() and not out.is_dir():
        raise UsageError(f"dsac study: --out = {text!r} is a file; allowed: a folder")
    mine = out / "config" / "config.yaml"
    if mine.exists():
        from ..study.studyfile import MARK

        with open(mine, encoding="utf-8", errors="replace") as f:
            if not f.readline().startswith(MARK):
                raise UsageError(f"dsac study: --out = {text!r} holds a config/config.yaml that "
                                 "dsac study did not write; allowed: a new folder or one of an "
                                 "earlier dsac study")
    return out


def _check_snakemake_args(extra: list[str]) -> None:
    """The options after ``--`` are Snakemake's, and none of those this command sets."""
    for a in extra:
        name = a.split("=", 1)[0]
        if name in OWN:
            raise UsageError(f"dsac study: {name} after --: set by dsac study itself; allowed: "
                             "--out, --cores and --profile before --, other Snakemake options "
                             "after it")
    from snakemake.cli import get_argument_parser

    parser = get_argument_parser()

    def error(message: str) -> None:
        raise UsageError(f"dsac study: after --: {message} (Snakemake's options: snakemake "
                         "--help)")

    parser.error = error  # one line instead of Snakemake's usage dump
    _, unknown = parser.parse_known_args(extra)
    if unknown:
        error(f"unrecognized arguments: {' '.join(unknown)}")


def _write_config(cfg: dict, source: str, out: Path) -> Path:
    """``out/config/config.yaml``: the study file over the defaults (atomic)."""
    import yaml

    from ..io import atomic_path
    from ..study.studyfile import MARK

    path = out / "config" / "config.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = (f"{MARK} from {source}: that file over the defaults (edit it, not this; rerun:\n"
            f"# dsac study {source} --out {out}). Every section: config/README.md.\n"
            + yaml.safe_dump(cfg, sort_keys=False, allow_unicode=True))
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    return path


def summary(out: Path, cfg: dict) -> list[str]:
    """One line per dataset (its grid, its regimes when classified, the cells that raised under
    ``on_cell_error: record``) and per figure. Every dataset is read whole, its checksum
    checked: a file changed since it was written is an ``UnreadableFileError`` naming it."""
    import numpy as np

    from ..io import open_results

    lines = []
    for name in cfg["sweeps"]:
        path = out / "results" / "sweeps" / f"{name}.nc"
        if not path.is_file():
            continue
        with open_results(path) as ds:
            dims = str(ds.attrs.get("grid_dims", "")).split()
            grid = " x ".join(f"{d} {ds.sizes[d]}" for d in dims)
            line = f"  {path.relative_to(out)}: {grid}"
            if "regime_name" in ds:
                names, counts = np.unique(ds.regime_name.values, return_counts=True)
                order = np.argsort(-counts, kind="stable")
                line += "; " + ", ".join(f"{names[i]} {counts[i]}" for i in order)
            lines.append(line)
            if int(ds.attrs.get("cell_faults", 0)):  # on_cell_error: record, and cells raised
                lines.append(f"    {int(ds.attrs['cell_faults'])} cells raised an exception "
                             f"(status exception, fill values): {ds.attrs['cell_fault_reasons']}")
    for fid in cfg["figures"]:
        png = out / "results" / "figures" / f"{fid}.png"
        if png.is_file():
            lines.append(f"  {png.relative_to(out)} (+ .pdf)")
    return lines


def job_errors(out: Path, since: float, most: int = 3) -> list[str]:
    """The one-line errors (``<rule>: error: ...``) of the job logs under ``out/results/logs``
    written since ``since`` (``time.time()``), at most ``most``: why a shard failed (a cell's
    exception names the cell), said where the user looks, not only in the log file."""
    found = []
    for log in sorted((out / "results" / "logs").glob("*/**/*.log")):
        try:
            if log.stat().st_mtime < since:
                continue
            text = log.read_text(encoding="utf-8", errors="replace")
        except OSError:
            continue
        found += [ln for ln in text.splitlines() if re.match(r"[a-z_]+: error: ", ln)]
    return found[:most]


def cmd_study(a: argparse.Namespace) -> int:
    from ..io import UnreadableFileError
    from ..study import ConfigError, untrusted_files
    from ..study.studyfile import study_config

    t0 = time.monotonic()
    if not SNAKEFILE.is_file():
        raise UsageError(f"dsac study: the workflow {SNAKEFILE} is not there; allowed: dsac "
                         "installed from a clone of the repository (pip install -e .)")
    out = _out_dir(a.out)
    _check_snakemake_args(a.snakemake_args)
    from ..plots.paper import FIGURES

    try:
        cfg, notes = study_config(a.file, SCHEMA, FIGURES)
    except ConfigError as e:
        raise UsageError(f"dsac study: {e}") from None
    untrusted = untrusted_files(cfg["sweeps"], out)  # a result changed since it was written:
    if untrusted:                                     # a data failure, before any job
        more = f" (and {len(untrusted) - 1} more files)" if len(untrusted) > 1 else ""
        raise UnreadableFileError(f"{untrusted[0]}{more}")
    written = _write_config(cfg, a.file, out)
    for note in notes:
        print(f"dsac study: note: {note}", file=sys.stderr)
    print(f"dsac study: {len(cfg['sweeps'])} sweeps ({', '.join(cfg['sweeps'])}), "
          f"{len(cfg['figures'])} figures; config {written}; Snakemake runs in {out}",
          file=sys.stderr, flush=True)
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(SNAKEFILE), "--directory",
           str(out)]
    if a.profile is not None:
        cmd += ["--profile", str(a.profile)]
    if a.cores is not None or a.profile is None:
        cmd += ["--cores", str(a.cores or 1)]
    sys.stdout.flush()
    started = time.time()
    rc = subprocess.run([*cmd, *a.snakemake_args], cwd=out, env=os.environ.copy()).returncode
    took = time.monotonic() - t0
    if rc != 0:
        for line in job_errors(out, started):  # e.g. the cell whose analysis raised
            print(f"dsac study: {line}", file=sys.stderr)
        print(f"dsac study: Snakemake failed (exit code {rc}) after {took:.0f} s; its log is "
              f"above and in {out / '.snakemake' / 'log'}", file=sys.stderr)
        return 1
    if any(x.split("=", 1)[0] in DRY for x in a.snakemake_args):
        return 0
    lines = summary(out, cfg)  # before "done": a dataset changed since it was written is
    print(f"dsac study: done in {took:.1f} s; in {a.out}:")  # an OSError, exit 2, no "done"
    for line in lines:
        print(line)
    return 0


def _study_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="the study file (YAML): only what differs from "
                   "the defaults, e.g. config/examples/arm_and_mass.yaml")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="the study's folder: its config/, results/ and Snakemake's state")
    p.add_argument("--cores", type=integer("cores", 1, 4096), default=None, metavar="N",
                   help="cores for Snakemake (default: the profile's, else 1)")
    p.add_argument("--profile", type=_profile, default=None, metavar="P",
                   help="a Snakemake profile: a folder, or local, slurm, cluster-generic "
                   "(profiles/)")


class StudyCommand(Command):
    """``dsac study``: no model flags (the study file holds the model); ``--`` ends its own."""

    def add_to(self, sub) -> argparse.ArgumentParser:
        p = sub.add_parser(self.name, help=self.help,
                           usage="dsac study FILE --out DIR [--cores N] [--profile P] "
                           "[-- SNAKEMAKE OPTIONS]",
                           description="Run the workflow on a study file of one's own into its "
                           "own folder. Options after -- go to Snakemake (e.g. -- -n).")
        p.__class__ = StudyParser
        self.flags(p)
        p.set_defaults(func=self.run)
        return p


STUDY = StudyCommand("study", "run the workflow on a study file of one's own into its own folder",
                     _study_flags, cmd_study)

__all__ = ["STUDY", "cmd_study", "summary", "StudyParser"]
