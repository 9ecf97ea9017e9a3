"""The ``dsac`` command line: parse, validate, call the library, print.

The commands, in the order ``dsac --help`` lists them, are :data:`COMMANDS`; each module holds
its commands' parsers and functions and imports the library lazily (start-up stays fast):

* :mod:`.leap`     -- ``leap``
* :mod:`.analysis` -- ``fixed-point``, ``orbit``, ``classify``, ``continue``, ``climb``,
  ``spectrum``
* :mod:`.figures`  -- ``animate``
* :mod:`.args`     -- what they share: flag types, the model flags, ``model_from_args``, ``emit``

Exit codes: 0 on success, 1 when an analysis ran but found nothing (the output says why), 2 on
a user error (bad numbers, out-of-range parameters, unknown options: one line on stderr naming
the field and what is allowed; never a traceback), 130 on Ctrl-C, 141 on a closed pipe.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from ..params import ParameterError
from . import analysis, figures, leap
from .args import Command, Parser, UsageError, resolve_library_defaults

#: the commands (:class:`dsac.cli.args.Command`: name, help, flags, run), in help order
COMMANDS: tuple[Command, ...] = (
    leap.LEAP,
    analysis.FIXED_POINT,
    analysis.ORBIT,
    analysis.CLASSIFY,
    analysis.CONTINUE,
    analysis.CLIMB,
    analysis.SPECTRUM,
    figures.ANIMATE,
)


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    p = Parser(prog="dsac", description="Dynamics of DSAC, the Dynamic Single Actuated Climber.")
    p.add_argument("--version", action="version", version=f"dsac {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for command in COMMANDS:
        command.add_to(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    try:
        parser = build_parser()
        a = resolve_library_defaults(parser.parse_args(argv))
        return int(a.func(a) or 0)
    except (UsageError, ParameterError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"dsac: error: {msg}" if not msg.startswith("dsac") else f"{msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dsac: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `dsac orbit --json | head`
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


__all__ = ["COMMANDS", "build_parser", "main", "UsageError"]
