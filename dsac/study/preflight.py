"""What the Snakefile checks before Snakemake reads the config: one line, not a traceback.

A profile's ``set-resources`` or ``set-threads`` for a rule the workflow does not have (a typo
such as ``sweep_shards``) Snakemake ignores without a word: :func:`profile_problem` says it.

Snakemake's own loader turns a config byte that is not UTF-8 or YAML that does not parse into a
traceback, and keeps the last of a key given twice silently; it keeps its state in
``.snakemake/`` of the working directory and fails with a traceback when that cannot be written.
:func:`workdir_problem` finds each of these first and says it in one line.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

from .schema import ConfigError, load_yaml


def workdir_problem(config_file: str | os.PathLike = "config/config.yaml") -> str | None:
    """The one-line reason the workflow cannot start in the current directory, or None:
    ``config_file`` (relative to it) unreadable as YAML (:func:`dsac.study.load_yaml`), or the
    directory not writable."""
    path = Path(config_file)
    try:
        if path.exists() or path.is_symlink():
            load_yaml(path)
    except ConfigError as err:
        return str(err)
    if not os.access(".", os.W_OK):
        why = errno.EROFS if os.statvfs(".").f_flag & os.ST_RDONLY else errno.EACCES
        return (f"dsac: error: the working directory {os.getcwd()} is not writable "
                f"({os.strerror(why)}): Snakemake keeps its state in .snakemake/ and the workflow "
                "writes results/ there")
    return None


def profile_problem(workflow) -> str | None:
    """The one-line reason a profile's per-rule settings name a rule ``workflow`` (Snakemake's
    object, once every rule is defined) does not have, or None."""
    names = {r.name for r in workflow.rules}
    settings = getattr(workflow, "resource_settings", None)
    for key, per_rule in (("set-resources", getattr(settings, "overwrite_resources", None)),
                          ("set-threads", getattr(settings, "overwrite_threads", None))):
        unknown = sorted(set(per_rule or ()) - names)
        if unknown:
            return (f"dsac: error: {key} names the rule {unknown[0]!r}, which this workflow does "
                    "not have; allowed: a rule of `snakemake --list-rules` (sweep_shard, "
                    "merge_sweep, ...)")
    return None
