"""``dsac check-cf FILE...``: the CF checker on result files, offline (:func:`dsac.io.cf.cf_check`
with the empty tables the package ships; plain ``cfchecks`` downloads them)."""

from __future__ import annotations

import argparse
import json

from .args import Command, UsageError


def cmd_check_cf(a: argparse.Namespace) -> int:
    from ..io.cf import CFCheckerError, cf_check

    reports = []
    for path in a.files:
        try:
            reports.append(cf_check(path))
        except CFCheckerError as e:
            raise UsageError(f"dsac check-cf: {e}") from None
    if a.json:
        print(json.dumps([r.to_dict() for r in reports]))
    else:
        for r in reports:
            n_e, n_w = len(r.errors), len(r.warnings)
            print(f"{r.path}: {r.conventions or 'CF'}, {n_e} error{'s' * (n_e != 1)}, "
                  f"{n_w} warning{'s' * (n_w != 1)}")
            for line in (*r.errors, *r.warnings):
                print(f"  {line}")
    return 0 if all(r.ok for r in reports) else 1


def _check_cf_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help="NetCDF files to check")
    p.add_argument("--json", action="store_true",
                   help="print one JSON list: per file its path, CF version, errors, warnings")


class CheckCFCommand(Command):
    """No model flags: the files say how they were made."""

    def add_to(self, sub) -> argparse.ArgumentParser:
        p = sub.add_parser(self.name, help=self.help, description=self.description)
        self.flags(p)
        p.set_defaults(func=self.run)
        return p


CHECK_CF = CheckCFCommand(
    "check-cf", "the CF checker on result files, offline (exit 1 when it finds an error)",
    _check_cf_flags, cmd_check_cf,
    description="Run the CF checker (cfchecks, package cfchecker) on NetCDF files with the "
    "empty standard-name, area and region tables dsac ships (plain cfchecks downloads them). "
    "Prints per file its CF version and the number of errors and warnings, then each finding. "
    "Exit 0: no error; 1: an error was found; 2: a file is missing or the checker cannot run.")

__all__ = ["CHECK_CF", "cmd_check_cf"]
