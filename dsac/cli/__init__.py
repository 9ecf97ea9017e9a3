"""The ``dsac`` command line: parse, validate, call the library, print.

The commands, in the order ``dsac --help`` lists them, are :data:`COMMANDS`; each module holds
its commands' parsers and functions and imports the library lazily (start-up stays fast):

* :mod:`.leap`     -- ``leap``
* :mod:`.analysis` -- ``fixed-point``, ``orbit``, ``classify``, ``continue``, ``climb``,
  ``spectrum``
* :mod:`.curve`    -- ``curve`` (a bifurcation curve in two parameters)
* :mod:`.figures`  -- ``animate``
* :mod:`.study`    -- ``study`` (the workflow on a study file of one's own)
* :mod:`.checkcf`  -- ``check-cf`` (the CF checker on result files, offline)
* :mod:`.args`     -- what they share: flag types, the model flags, ``model_from_args``, ``emit``
* :mod:`.__main__` -- ``python -m dsac.cli``, the same command

Exit codes (:data:`EXIT_CODES`, the epilog of every ``--help``): 0 on success, 1 when the
computation failed physically or numerically (the output says why), 2 on a user error (bad
numbers, out-of-range parameters, unknown options: one line on stderr naming the field and
what is allowed; never a traceback) and when the output cannot be written (a full disk,
``> /dev/full``, a folder that cannot be written: ``dsac: error: cannot write output: No space
left on device``, one line), 130 on Ctrl-C (also inside a compiled call, which numba reports as
a SystemError), 141 on a closed pipe. SIGTERM and SIGHUP keep their default: the command ends at
once (a Python handler would wait for the compiled call it interrupts to return; every file is
written atomically, so no partial output is left under its final name).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Sequence

from ..io import in_chain, raise_on_signals, restore_signals
from ..params import ParameterError
from . import analysis, checkcf, curve, figures, leap, study
from .args import Command, Parser, UsageError, compile_notice, resolve_library_defaults

#: the commands (:class:`dsac.cli.args.Command`: name, help, flags, run), in help order
COMMANDS: tuple[Command, ...] = (
    leap.LEAP,
    analysis.FIXED_POINT,
    analysis.ORBIT,
    analysis.CLASSIFY,
    analysis.CONTINUE,
    curve.CURVE,
    analysis.CLIMB,
    analysis.SPECTRUM,
    figures.ANIMATE,
    study.STUDY,
    checkcf.CHECK_CF,
)


#: what the exit code says (printed at the end of ``dsac --help`` and ``dsac COMMAND --help``)
EXIT_CODES = """exit codes:
  0    the computation succeeded (leap: the leap was computed; its status is the result)
  1    the computation failed physically or numerically, the output says why: no fixed
       point (fixed-point; continue at --from), an orbit that ends in a failed leap (orbit,
       climb, spectrum), too few samples for a spectrum, classify's regime "failed" (every
       other regime is an answer), a CF error in a file (check-cf)
  2    usage error: a bad flag or value (one line on stderr naming it and what is allowed),
       or a file that cannot be read or written, e.g. a result changed since it was written
       (one line naming it)
  130  interrupted (Ctrl-C);  141  the output pipe was closed"""


class _Version(argparse.Action):
    """``--version``: the installed version, read only when asked (importlib.metadata is slow)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="show program's version number and exit"):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from .. import __version__

        print(f"dsac {__version__}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="dsac", description="Dynamics of DSAC, the Dynamic Single Actuated Climber.",
               epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action=_Version)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for command in COMMANDS:
        command.add_to(sub)
    for parser in sub.choices.values():
        if parser.epilog is None:
            parser.epilog = EXIT_CODES
            parser.formatter_class = argparse.RawDescriptionHelpFormatter
    return p


def _say(line: str) -> None:
    """One line on stderr (if even stderr cannot be written, nothing more can be said)."""
    try:
        print(line, file=sys.stderr)
    except (OSError, AttributeError):
        pass


class OutputError(OSError):
    """Writing the command's output (stdout) failed: a full disk, ``> /dev/full``, ..."""


class _Output:
    """stdout during a command: a failed write or flush is an :class:`OutputError` (so that it
    is told apart from an OSError of a file the command writes); text stdout cannot encode (a
    file name that is not UTF-8) is written with backslash escapes, as on stderr."""

    def __init__(self, f) -> None:
        self._f = f
        self.failed: OutputError | None = None  # argparse's --help/--version swallow OSError

    def _do(self, fn, *args):
        try:
            return fn(*args)
        except BrokenPipeError:
            raise
        except OSError as e:
            self.failed = OutputError(e.errno, e.strerror or str(e))
            raise self.failed from None

    def write(self, text: str):
        try:
            return self._do(self._f.write, text)
        except UnicodeEncodeError:  # e.g. a file name that is not UTF-8 (surrogate-escaped)
            enc = getattr(self._f, "encoding", None) or "utf-8"
            return self._do(self._f.write, text.encode(enc, "backslashreplace").decode(enc))

    def flush(self) -> None:
        return self._do(self._f.flush)

    def __getattr__(self, name: str):
        return getattr(self._f, name)


def _drop_stdout() -> None:
    """Point stdout at /dev/null: what it still buffers cannot fail again at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # no real stdout (e.g. redirected in-process)
        pass


def main(argv: Sequence[str] | None = None) -> int:
    real = sys.stdout
    # SIGINT as KeyboardInterrupt, where it can propagate (not inside numba's own code)
    handlers = raise_on_signals((signal.SIGINT,), lambda _signum: KeyboardInterrupt())
    try:
        if real is None:  # `dsac ... >&-`: print() would drop every line silently
            raise OutputError(9, "standard output is closed")
        sys.stdout = _Output(real)
        parser = build_parser()
        try:
            a = resolve_library_defaults(parser.parse_args(argv))
        except SystemExit:  # --help, --version: what they print must reach stdout too
            sys.stdout.flush()
            if sys.stdout.failed is not None:
                raise sys.stdout.failed from None
            raise
        with compile_notice():
            code = int(a.func(a) or 0)
        sys.stdout.flush()  # a full disk or /dev/full fails here, not in the interpreter's exit
        return code
    except (UsageError, ParameterError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        _say(f"dsac: error: {msg}" if not msg.startswith("dsac") else f"{msg}")
        return 2
    except KeyboardInterrupt:
        _say("dsac: interrupted")
        return 130
    except SystemError as e:  # Ctrl-C inside a compiled call, wrapped by numba
        if in_chain(e, KeyboardInterrupt) is None:
            raise
        _say("dsac: interrupted")
        return 130
    except BrokenPipeError:  # e.g. `dsac orbit --json | head`
        sys.stdout = real
        _drop_stdout()
        return 141
    except OutputError as e:  # e.g. `> /dev/full`, a full disk
        sys.stdout = real
        _drop_stdout()
        _say(f"dsac: error: cannot write output: {e.strerror}")
        return 2
    except OSError as e:  # a file the command reads or writes
        why = f"{e.filename}: {e.strerror}" if e.filename and e.strerror else (
            e.strerror or " ".join(str(e).split()) or type(e).__name__)
        _say(f"dsac: error: {why}")
        return 2
    finally:
        sys.stdout = real
        restore_signals(handlers)


def entry() -> None:
    """The ``dsac`` process (console script, ``python -m dsac``): :func:`main`, then, once
    standard output and error are flushed, the exit without the interpreter's teardown -- it
    finalises numba's and LLVM's objects one by one, 60-90 ms of a 0.5 s ``dsac fixed-point``.
    Nothing is left to do by then: every file is written and renamed before ``main`` returns
    (``dsac.io.atomic_path``), numba writes its cache when it compiles, and ``dsac study``'s
    Snakemake is a child process that has ended. A flush that fails, or a thread still
    running, exits the usual way."""
    code = main()
    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:  # None: `dsac ... >&-`, reported by main already
                stream.flush()
    except (OSError, ValueError):  # e.g. /dev/full: the interpreter's own exit reports it
        sys.exit(code)
    if threading.active_count() > 1:
        sys.exit(code)
    os._exit(code)


__all__ = ["COMMANDS", "EXIT_CODES", "build_parser", "entry", "main", "UsageError",
           "OutputError"]
