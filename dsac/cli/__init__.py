"""The ``dsac`` command line: parse, validate, call the library, print.

The commands, in the order ``dsac --help`` lists them, are :data:`COMMANDS`; each module holds
its commands' parsers and functions and imports the library lazily (start-up stays fast):

* :mod:`.leap`     -- ``leap``
* :mod:`.analysis` -- ``fixed-point``, ``orbit``, ``classify``, ``continue``, ``climb``,
  ``spectrum``
* :mod:`.figures`  -- ``animate``
* :mod:`.args`     -- what they share: flag types, the model flags, ``model_from_args``, ``emit``

Exit codes (:data:`EXIT_CODES`, the epilog of every ``--help``): 0 on success, 1 when the
computation failed physically or numerically (the output says why), 2 on a user error (bad
numbers, out-of-range parameters, unknown options: one line on stderr naming the field and
what is allowed; never a traceback), 130 on Ctrl-C, 141 on a closed pipe.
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


#: what the exit code says (printed at the end of ``dsac --help`` and ``dsac COMMAND --help``)
EXIT_CODES = """exit codes:
  0    the computation succeeded (leap: the leap was computed; its status is the result)
  1    the computation failed physically or numerically, the output says why: no fixed
       point (fixed-point; continue at --from), an orbit that ends in a failed leap (orbit,
       climb, spectrum), too few samples for a spectrum, classify's regime "failed" (every
       other regime is an answer)
  2    usage error: a bad flag or value (one line on stderr naming it and what is allowed)
  130  interrupted (Ctrl-C);  141  the output pipe was closed"""


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    p = Parser(prog="dsac", description="Dynamics of DSAC, the Dynamic Single Actuated Climber.",
               epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"dsac {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for command in COMMANDS:
        command.add_to(sub)
    for parser in sub.choices.values():
        if parser.epilog is None:
            parser.epilog = EXIT_CODES
            parser.formatter_class = argparse.RawDescriptionHelpFormatter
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


__all__ = ["COMMANDS", "EXIT_CODES", "build_parser", "main", "UsageError"]
