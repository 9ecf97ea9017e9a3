"""What the Snakefile checks before Snakemake reads the config: one line, not a traceback.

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
