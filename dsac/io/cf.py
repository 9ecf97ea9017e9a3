"""The CF checker (``cfchecks``, package cfchecker) on a file, offline.

``cfchecks FILE`` downloads the CF standard-name, area-type and region tables; offline it
fails with a URLError traceback. The project's files use none of those names, so
:func:`cf_check` passes the empty tables shipped in ``dsac/io/cf_tables/`` (which hides no
check of these files: tests/io/test_cf_conventions.py asserts they carry no ``standard_name``).
cfchecker loads the udunits2 C library; it runs in a subprocess so that its output and exit
are its own.
"""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

#: the empty tables the checker reads instead of downloading them
CF_TABLES = Path(__file__).resolve().parent / "cf_tables"


class CFCheckerError(RuntimeError):
    """The checker could not run (not installed, udunits2 missing, a file it cannot open)."""


@dataclass(frozen=True)
class CFReport:
    """What the CF checker said of one file.

    Attributes
    ----------
    path : str
        The file checked.
    conventions : str
        The CF version the checker checked against (the file's ``Conventions``).
    errors, warnings : tuple of str
        The checker's ``ERROR``/``FATAL`` and ``WARN`` lines, one per finding, each after the
        name of the variable it was found on (``lyapunov: ERROR: (3.1): Invalid units: ...``;
        none for a finding on the file's global attributes).
    """

    path: str
    conventions: str
    errors: tuple[str, ...] = field(default=())
    warnings: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        """No error (warnings allowed)."""
        return not self.errors

    def to_dict(self) -> dict:
        return {"path": self.path, "conventions": self.conventions, "ok": self.ok,
                "errors": list(self.errors), "warnings": list(self.warnings)}


def cf_command(path: str | Path) -> list[str]:
    """The checker's command line on ``path`` with the shipped offline tables."""
    empty = str(CF_TABLES / "empty-list.xml")
    return [sys.executable, "-c",
            "import sys; from cfchecker.cfchecks import main; sys.exit(main())",
            "-s", str(CF_TABLES / "standard-name-table.xml"), "-a", empty, "-r", empty, str(path)]


def cf_check(path: str | Path, timeout: float = 300) -> CFReport:
    """Run the CF checker on ``path`` offline; :class:`CFCheckerError` when it cannot run."""
    if not Path(path).is_file():
        raise CFCheckerError(f"{path}: no such file")
    proc = subprocess.run(cf_command(path), capture_output=True, text=True, timeout=timeout)
    out = proc.stdout + proc.stderr
    count = re.search(r"ERRORS detected: (\d+)", out)
    if count is None:  # it did not get to check: say its last line
        last = next((ln for ln in reversed(out.splitlines()) if ln.strip()), "no output")
        if "No module named 'cfchecker'" in out:
            last = "cfchecker is not installed (pip install cfchecker; it needs libudunits2)"
        raise CFCheckerError(f"{path}: the CF checker did not run: {last.strip()}")
    errors, warnings, where = [], [], ""
    for line in out.splitlines():
        var = re.match(r"Checking variable: (\S+)", line)
        if var:
            where = f"{var.group(1)}: "
        elif re.match(r"(ERROR|FATAL)\b.*?:", line) and not line.startswith("ERRORS detected"):
            errors.append(where + line)
        elif line.startswith("WARN:"):
            warnings.append(where + line)
    if int(count.group(1)) != len(errors):  # each error seen, none missed by the pattern
        raise CFCheckerError(f"{path}: the checker counted {count.group(1)} errors, "
                             f"{len(errors)} were read from its output")
    checked = re.search(r"Checking against CF Version (CF-[\d.]+)", out)
    conventions = checked.group(1) if checked else ""
    return CFReport(str(path), conventions, tuple(errors), tuple(warnings))
