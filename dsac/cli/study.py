"""``dsac study FILE --out DIR``: a study of one's own, the workflow run on a user's file.

The file holds only what differs from the defaults (:mod:`dsac.study.studyfile`); it is
validated as a whole before any job (one line, exit code 2, on the first problem), written with
the defaults filled in as ``DIR/config/config.yaml``, and the repository's Snakemake workflow
runs with ``--directory DIR``: results, logs and Snakemake's state go under ``DIR``, never into
the repository's ``config/`` or ``results/``. Snakemake's output passes through; the command
ends with a summary of the datasets and figures and the time it took. Options for Snakemake
go after ``--`` (``-- -n``, ``-- --forceall``, a target). Rerunning with the same file reruns
nothing that is up to date; ``snakemake --directory DIR`` works on the folder as well.

The folder (:mod:`dsac.study.folder`): ``DIR`` is new, empty or an earlier study's, never the
filesystem root, the home folder or a folder of the repository; one ``dsac study`` runs in it
at a time; another study file (another config) needs ``--replace``; Snakemake dies with the
command, and a lock a killed run left is removed by the next. A dry run (``-- -n`` and the
other options of :data:`DRY`) writes nothing: Snakemake runs in a temporary stand-in.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from contextlib import suppress
from pathlib import Path
from typing import TYPE_CHECKING

from .args import Command, Parser, UsageError, integer

if TYPE_CHECKING:
    from ..study.folder import Claim

#: the repository that holds the workflow (the package is installed from it, editable)
ROOT = Path(__file__).resolve().parents[2]
SNAKEFILE = ROOT / "workflow" / "Snakefile"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
#: Snakemake options that the command sets itself (after ``--`` they would point the run
#: elsewhere: another workflow, another folder or config)
OWN = ("--snakefile", "-s", "--directory", "-d", "--configfile", "--configfiles", "--config",
       "-C", "--cores", "-c", "--profile")
#: the Snakemake options (their dests) after ``--`` that make a run that writes nothing: it
#: runs in a temporary copy of the folder (:func:`_dry_copy`)
DRY = ("dryrun", "summary", "detailed_summary", "lint", "list_rules", "list_target_rules", "dag",
       "rulegraph", "filegraph", "d3dag", "list_changes", "list_input_changes",
       "list_params_changes", "print_compilation")
#: the repository's own top-level folders, existing or made by a build (any other folder that
#: exists there is the repository's too, except runs/ and a study folder)
REPO_DIRS = ("benchmarks", "build", "ci", "config", "dist", "docs", "dsac", "profiles",
             "results", "tests", "tools", "workflow")
#: what --replace deletes of the folder's other study
REPLACED = ("config", "results", ".snakemake")
#: what ``dsac study``'s exit code says (the epilog of ``dsac study --help``)
EXIT_CODES = """exit codes:
  0    the workflow finished; the summary follows (on stdout)
  1    the workflow failed: a job failed (Snakemake's log above; the failing job's one-line
       error, e.g. the cell whose analysis raised, repeated at the end)
  2    usage or data error, before any job: a bad study file or flag, --out refused, another
       study running in the folder, a result changed since it was written (one line)
  130  interrupted (Ctrl-C): Snakemake and its jobs are stopped, the lock released"""
#: the header line of a written config that names its study file (JSON, absolute)
FILE_LINE = "# study file: "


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
    names = ", ".join(sorted(p.name for p in (ROOT / "profiles").iterdir() if p.is_dir()))
    raise argparse.ArgumentTypeError(f"--profile = {text!r}: no profile folder (with a "
                                     f"config.yaml); allowed: a folder or one of {names}")


def _home() -> Path | None:
    try:
        return Path.home().resolve()
    except (RuntimeError, KeyError, OSError):  # no HOME and no password entry
        return None


def _repo_part(out: Path) -> str | None:
    """The repository's own folder ``out`` is or lies in ("root" for the repository itself),
    else None: a new top-level name (e.g. runs/, git-ignored) or a study folder there is not
    the repository's."""
    from ..study.folder import is_study_folder

    if out == ROOT:
        return "root"
    if ROOT not in out.parents:
        return None
    top = ROOT / out.relative_to(ROOT).parts[0]
    if top.name == "runs" or (out == top and is_study_folder(top)):
        return None
    if top.name.startswith(".") or top.name in REPO_DIRS or top.is_dir():
        return top.name
    return None


def _out_dir(text: str) -> Path:
    """``--out``: a new or empty folder, or the folder of an earlier study; never the
    filesystem root, the home folder, the repository or a folder of it, nor a folder that
    holds anything else."""
    from ..study.folder import foreign_entries, is_study_folder

    out = Path(text).expanduser().resolve()
    mine = "a folder of its own, e.g. runs/my"

    def refuse(why: str, allowed: str) -> None:
        raise UsageError(f"dsac study: --out = {text!r} {why}; allowed: {allowed}")

    if out == Path(out.anchor):
        refuse("is the filesystem root", mine)
    if out == _home():
        refuse("is your home folder", mine)
    own = _repo_part(out)
    if own is not None:
        refuse(f"is the repository's {own}", f"{mine} (the paper's config and results stay "
               "as they are)")
    if out.exists() and not out.is_dir():
        refuse("is a file", "a folder")
    if (out / "config" / "config.yaml").exists() and not is_study_folder(out):
        refuse("holds a config/config.yaml that dsac study did not write",
               "a new folder or one of an earlier dsac study")
    others = [] if is_study_folder(out) else foreign_entries(out)
    if others:
        refuse(f"holds {len(others)} other entries (e.g. {others[0]!r}) and no study",
               "a new or empty folder, or one of an earlier dsac study")
    return out


def _recorded(text: str) -> str | None:
    """The study file a config written by dsac study names (its ``# study file:`` line)."""
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        if line.startswith(FILE_LINE):
            with suppress(ValueError):
                return str(json.loads(line[len(FILE_LINE):]))
    return None


def _other_study(out: Path, cfg: dict, source: Path) -> str | None:
    """What the folder's study is when it is not this one (None: none, the same study file,
    or the same config from another file)."""
    import yaml

    try:
        text = (out / "config" / "config.yaml").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None
    was = _recorded(text)
    if was == str(source):
        return None
    try:
        old = yaml.safe_load(text)
    except yaml.YAMLError:
        old = None
    if old == yaml.safe_load(yaml.safe_dump(cfg, sort_keys=False)):
        return None
    return f"another study (from {was})" if was else "another study"


def _check_snakemake_args(extra: list[str]) -> bool:
    """The options after ``--`` are Snakemake's, and none of those this command sets. Returns
    whether they make a run that writes nothing (:data:`DRY`)."""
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
    ns, unknown = parser.parse_known_args(extra)
    if unknown:
        error(f"unrecognized arguments: {' '.join(unknown)}")
    return any(getattr(ns, d, None) not in (None, False) for d in DRY)


def _shown(p: str | Path) -> str:
    s = str(p)
    return s if s.isprintable() else ascii(s)  # a newline would end the YAML comment


def _config_text(cfg: dict, source: Path, shown: str, out: Path) -> str:
    """The study's ``config/config.yaml``: the study file over the defaults, with a header
    naming the file (read back by :func:`_other_study`)."""
    import yaml

    from ..study.studyfile import MARK

    return (f"{MARK} from {_shown(shown)}: that file over the defaults (edit it, not this; "
            f"rerun:\n# dsac study {_shown(shown)} --out {_shown(out)}). Every section: "
            f"config/README.md.\n{FILE_LINE}{json.dumps(str(source))}\n"
            + yaml.safe_dump(cfg, sort_keys=False, allow_unicode=True))


def _write_config(text: str, out: Path) -> Path:
    """``out/config/config.yaml`` (atomic)."""
    from ..io import atomic_path

    path = out / "config" / "config.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    return path


def _dry_copy(out: Path, text: str, fresh: bool, tmp: Path) -> Path:
    """A stand-in for ``out`` under ``tmp`` that a dry run may write into (Snakemake writes its
    lock and I/O cache even then): the config to run, ``results`` linked to the folder's, and
    a copy of Snakemake's records of them (``.snakemake/metadata``, ``incomplete``). ``fresh``:
    as the folder will be (--replace: empty)."""
    import shutil

    (tmp / "config").mkdir(parents=True)
    (tmp / "config" / "config.yaml").write_text(text, encoding="utf-8")
    if fresh or not out.is_dir():
        return tmp
    if (out / "results").is_dir():
        os.symlink(out / "results", tmp / "results")
    for sub in ("metadata", "incomplete"):
        if (out / ".snakemake" / sub).is_dir():
            shutil.copytree(out / ".snakemake" / sub, tmp / ".snakemake" / sub, symlinks=True)
    return tmp


def _run(cmd: list[str], cwd: Path, stdout_to_stderr: bool = False) -> int:
    """Snakemake, ending with this process (:func:`~dsac.study.folder.die_with_parent`) and
    carrying this process's :data:`~dsac.study.folder.OWNER_ENV`; ``stdout_to_stderr`` (for
    ``--json``): what it prints on stdout goes to stderr, stdout is the JSON's. Ctrl-C:
    Snakemake and its jobs get the terminal's SIGINT (else this one's, after 1 s) and 10 s to
    stop and release the lock (Snakemake alone would wait for its running jobs to finish)."""
    import signal

    from ..study.folder import OWNER_ENV, Owner, descendants, die_with_parent

    env = {**os.environ, OWNER_ENV: Owner.me().token}
    sys.stdout.flush()
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, preexec_fn=die_with_parent(),
                            stdout=sys.stderr if stdout_to_stderr else None)
    try:
        return proc.wait()
    except BaseException:
        for sig, wait in ((None, 1.0), (signal.SIGINT, 10.0), (signal.SIGKILL, None)):
            if proc.poll() is not None:
                break
            for pid in ([] if sig is None else [proc.pid, *descendants(proc.pid)]):
                with suppress(OSError):
                    os.kill(pid, sig)
            with suppress(subprocess.TimeoutExpired, KeyboardInterrupt):
                proc.wait(wait)
        raise


def summary(out: Path, cfg: dict) -> dict:
    """What the study made, as data (``dsac study --json`` prints it): per dataset its grid,
    its regime counts when classified and the cells that raised under ``on_cell_error:
    record``; the figures; the stale files (a sweep's ``.nc`` under ``results/sweeps/`` whose
    sweep the study file no longer has: not updated, left in place). Every dataset is read
    whole, its checksum checked: a file changed since it was written is an
    ``UnreadableFileError`` naming it."""
    import numpy as np

    from ..io import open_results

    datasets = []
    for name in cfg["sweeps"]:
        path = out / "results" / "sweeps" / f"{name}.nc"
        if not path.is_file():
            continue
        with open_results(path) as ds:
            dims = str(ds.attrs.get("grid_dims", "")).split()
            item = {"path": str(path.relative_to(out)),
                    "dims": {d: int(ds.sizes[d]) for d in dims}}
            if "regime_name" in ds:
                names, counts = np.unique(ds.regime_name.values, return_counts=True)
                order = np.argsort(-counts, kind="stable")
                item["regimes"] = {str(names[i]): int(counts[i]) for i in order}
            if int(ds.attrs.get("cell_faults", 0)):
                item["cell_faults"] = int(ds.attrs["cell_faults"])
                item["cell_fault_reasons"] = str(ds.attrs["cell_fault_reasons"])
            datasets.append(item)
    figures = [str((out / "results" / "figures" / f"{fid}.png").relative_to(out))
               for fid in cfg["figures"] if (out / "results" / "figures" / f"{fid}.png").is_file()]
    stale = sorted(str(p.relative_to(out)) for p in (out / "results" / "sweeps").glob("*.nc")
                   if p.stem not in cfg["sweeps"])
    return {"folder": str(out), "datasets": datasets, "figures": figures, "stale": stale}


def summary_lines(done: dict) -> list[str]:
    """:func:`summary` as the lines ``dsac study`` prints under "done"."""
    lines = []
    for d in done["datasets"]:
        line = f"  {d['path']}: " + " x ".join(f"{k} {n}" for k, n in d["dims"].items())
        if "regimes" in d:
            line += "; " + ", ".join(f"{k} {n}" for k, n in d["regimes"].items())
        lines.append(line)
        if d.get("cell_faults"):  # on_cell_error: record, and cells raised
            lines.append(f"    {d['cell_faults']} cells raised an exception "
                         f"(status exception, fill values): {d['cell_fault_reasons']}")
    lines += [f"  {f} (+ .pdf)" for f in done["figures"]]
    lines += [f"  stale: {f} (its sweep is no longer in the study file; not updated)"
              for f in done["stale"]]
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


def _take(out: Path) -> Claim:
    """Hold the folder: one line and exit code 2 when another dsac study holds it."""
    from ..study.folder import Busy, claim

    try:
        return claim(out)
    except Busy as e:
        raise UsageError(f"dsac study: another dsac study (pid {e.pid or '?'}) is running in "
                         f"{out}; allowed: wait for it to end, or stop it") from None


def _clear(out: Path, held: Claim, say) -> None:
    """Nothing else runs in the folder (one line and exit code 2 for a Snakemake working
    there); a lock left by a killed dsac study is removed (one line)."""
    from ..study.folder import Busy, release_stale_lock, running_snakemakes

    smk = running_snakemakes(out)
    if smk:
        raise UsageError(f"dsac study: a Snakemake (pid {smk[0]}) is running in {out}; "
                         "allowed: wait for it to end, or stop it")
    try:
        release_stale_lock(out, held.previous, say)
    except Busy as e:
        raise UsageError(f"dsac study: a process (pid {e.pid}) of the ended dsac study "
                         f"{held.previous.pid} still runs in {out}; allowed: wait for it to "
                         "end, or stop it") from None


def _replace(out: Path, what: str, say) -> None:
    """--replace: the folder's other study goes (its config, results and Snakemake state)."""
    import shutil

    for sub in REPLACED:
        if (out / sub).is_symlink() or (out / sub).is_file():
            (out / sub).unlink()
        elif (out / sub).is_dir():
            shutil.rmtree(out / sub)
    say(f"--replace: deleted {what} in {out} ({', '.join(f'{s}/' for s in REPLACED)})")


def cmd_study(a: argparse.Namespace) -> int:
    import tempfile

    from ..io import UnreadableFileError
    from ..study import ConfigError, untrusted_files
    from ..study.studyfile import study_config

    def say(line: str) -> None:
        print(f"dsac study: {line}", file=sys.stderr, flush=True)

    t0 = time.monotonic()
    if not SNAKEFILE.is_file():
        raise UsageError(f"dsac study: the workflow {SNAKEFILE} is not there; allowed: dsac "
                         "installed from a clone of the repository (pip install -e .)")
    out = _out_dir(a.out)
    dry = _check_snakemake_args(a.snakemake_args)
    from ..plots.paper import FIGURES

    try:
        cfg, notes = study_config(a.file, SCHEMA, FIGURES)
    except ConfigError as e:
        raise UsageError(f"dsac study: {e}") from None
    untrusted = untrusted_files(cfg["sweeps"], out)  # a result changed since it was written:
    if untrusted:                                     # a data failure, before any job
        more = f" (and {len(untrusted) - 1} more files)" if len(untrusted) > 1 else ""
        raise UnreadableFileError(f"{untrusted[0]}{more}")
    source = Path(a.file).resolve()
    text = _config_text(cfg, source, a.file, out)
    held = None if dry else _take(out)
    try:
        other = _other_study(out, cfg, source)
        if other is not None and not a.replace:
            raise UsageError(f"dsac study: --out = {a.out!r} holds {other}; allowed: that "
                             "study's file, a new folder, or --replace (deletes that study's "
                             "config/, results/ and .snakemake/ first)")
        if held is not None:
            held.write()  # from here on, another run names this one
            _clear(out, held, say)
        for note in notes:
            say(f"note: {note}")
        cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(SNAKEFILE)]
        if a.profile is not None:
            cmd += ["--profile", str(a.profile)]
        if a.cores is not None or a.profile is None:
            cmd += ["--cores", str(a.cores or 1)]
        head = (f"{len(cfg['sweeps'])} sweeps ({', '.join(cfg['sweeps'])}), "
                f"{len(cfg['figures'])} figures")
        if dry:
            say(f"{head}; dry run: nothing written (the config is "
                f"{out / 'config' / 'config.yaml'}; Snakemake runs in a temporary copy)")
            with tempfile.TemporaryDirectory(prefix="dsac-study-dry-") as tmp:
                wd = _dry_copy(out, text, other is not None, Path(tmp))
                rc = _run([*cmd, "--directory", str(wd), *a.snakemake_args], wd, a.json)
        else:
            if other is not None:
                _replace(out, other, say)
            written = _write_config(text, out)
            say(f"{head}; config {written}; Snakemake runs in {out}")
            started = time.time()
            rc = _run([*cmd, "--directory", str(out), *a.snakemake_args], out, a.json)
    finally:
        if held is not None:
            held.close()
    took = time.monotonic() - t0
    if rc != 0:
        for line in [] if dry else job_errors(out, started):  # e.g. the cell that raised
            say(line)
        log = "" if dry else f" and in {out / '.snakemake' / 'log'}"
        say(f"Snakemake failed (exit code {rc}) after {took:.0f} s; its log is above{log}")
        return 1
    if dry:
        return 0
    done = summary(out, cfg)  # before "done": a dataset changed since it was written is an
    if a.json:                # OSError, exit 2, no "done"
        print(json.dumps({**done, "seconds": round(took, 1)}))
        return 0
    print(f"dsac study: done in {took:.1f} s; in {a.out}:")
    for line in summary_lines(done):
        print(line)
    return 0


def _study_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="the study file (YAML): only what differs from "
                   "the defaults, e.g. config/examples/arm_and_mass.yaml")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="the study's folder: its config/, results/ and Snakemake's state; a new "
                   "or empty folder, or an earlier study's (not /, home, the repository or "
                   "its folders; runs/ in it is fine)")
    p.add_argument("--cores", type=integer("cores", 1, 4096), default=None, metavar="N",
                   help="cores for Snakemake (default: the profile's, else 1)")
    p.add_argument("--profile", type=_profile, default=None, metavar="P",
                   help="a Snakemake profile: a folder, or local, slurm, cluster-generic "
                   "(profiles/)")
    p.add_argument("--json", action="store_true",
                   help="print the summary (folder, datasets with their dims and regime "
                   "counts, figures, stale files, seconds) as one JSON object on stdout; "
                   "Snakemake's output goes to stderr")
    p.add_argument("--replace", action="store_true",
                   help="DIR holds another study (another study file, another config): "
                   "delete its config/, results/ and .snakemake/ first, then run this one "
                   "(without it such a folder is refused; the same file edited is not "
                   "another study: what changed reruns)")


class StudyCommand(Command):
    """``dsac study``: no model flags (the study file holds the model); ``--`` ends its own."""

    def add_to(self, sub) -> argparse.ArgumentParser:
        p = sub.add_parser(self.name, help=self.help,
                           usage="dsac study FILE --out DIR [--cores N] [--profile P] "
                           "[--replace] [--json] [-- SNAKEMAKE OPTIONS]",
                           description="Run the workflow on a study file of one's own into its "
                           "own folder. Options after -- go to Snakemake (e.g. -- -n).")
        p.__class__ = StudyParser
        p.epilog = EXIT_CODES
        p.formatter_class = argparse.RawDescriptionHelpFormatter
        self.flags(p)
        p.set_defaults(func=self.run)
        return p


STUDY = StudyCommand("study", "run the workflow on a study file of one's own into its own folder",
                     _study_flags, cmd_study)

__all__ = ["STUDY", "EXIT_CODES", "cmd_study", "summary", "summary_lines", "StudyParser"]
