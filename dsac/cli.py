"""The ``dsac`` command line: parse, validate, call the library, print.

User errors (bad numbers, out-of-range parameters, unknown options) end with exit code 2 and
one line on stderr naming the field and what is allowed; never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from typing import Any

from .params import (
    MODEL_PARAMS,
    OPTION_PARAMS,
    PHYSICAL_PARAMS,
    READINGS,
    RELEASES,
    Options,
    ParameterError,
    Params,
    Physical,
    Reading,
)


class UsageError(Exception):
    """A user error: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def _number(name: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--{name} = {text!r} is not a number") from None
        return v

    parse.__name__ = name
    return parse


def _finite(name: str) -> Callable[[str], float]:
    base = _number(name)

    def parse(text: str) -> float:
        v = base(text)
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"--{name} = {text!r} is not finite; give a finite number")
        return v

    parse.__name__ = name
    return parse


def integer(name: str, lo: int, hi: int) -> Callable[[str], int]:
    """An integer flag in [lo, hi]; a bad value is a one-line argparse error."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--{name} = {text!r} is not an integer") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"--{name} = {v}; allowed: {lo} to {hi}")
        return v

    parse.__name__ = name
    return parse


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


# --------------------------------------------------------------------------------------------
# the shared model flags, generated from the parameter tables
# --------------------------------------------------------------------------------------------
def add_model_args(p: argparse.ArgumentParser) -> None:
    """Parameter, reading and option flags shared by every simulating command."""
    g = p.add_argument_group("parameters (nondimensional, Table I defaults)")
    for spec in MODEL_PARAMS.values():
        if spec.name == "gamma":
            continue
        g.add_argument(_flag(spec.name), dest=spec.name, type=_number(spec.name), default=None,
                       metavar="X", help=f"{spec.meaning} [{spec.unit}], default {spec.default:g}, "
                       f"range {spec.range_text()}")
    grav = g.add_mutually_exclusive_group()
    gs = MODEL_PARAMS["gamma"]
    grav.add_argument("--gamma", dest="gamma", type=_number("gamma"), default=None, metavar="X",
                      help=f"{gs.meaning}, default {gs.default:g}, range {gs.range_text()}")
    om = PHYSICAL_PARAMS["omega"]
    grav.add_argument("--omega", dest="omega", type=_number("omega"), default=None, metavar="W",
                      help=f"{om.meaning} [{om.unit}]; sets gamma = g/(d_wall omega^2) with --g and "
                      f"--d-wall (footnote 1: 0.98 m/s2, 0.045 m); range {om.range_text()}")
    for name in ("g", "d_wall"):
        s = PHYSICAL_PARAMS[name]
        g.add_argument(_flag(name), dest=name, type=_number(name), default=None, metavar="X",
                       help=f"{s.meaning} [{s.unit}] for --omega, default {s.default:g}")
    r = p.add_argument_group("model reading (MODEL.md §2, §6)")
    r.add_argument("--release", choices=RELEASES, default="paper",
                   help="release rule: paper (tau = 0 mod 2 pi, eq. 3) or contact (lambda_n = 0, eq. 2)")
    r.add_argument("--leg", choices=READINGS["leg"], default="below")
    r.add_argument("--body", choices=READINGS["body"], default="folded")
    r.add_argument("--phase-sign", dest="phase_sign", type=int, choices=(1, -1), default=1)
    r.add_argument("--wall-gap", dest="wall_gap", type=_number("wall_gap"), default=1.0,
                   metavar="D", help="distance between the walls in d_wall (MODEL.md: 1; paper text: 2)")
    o = p.add_argument_group("solver options")
    for spec in OPTION_PARAMS.values():
        o.add_argument(_flag(spec.name), dest=spec.name, type=_number(spec.name), default=None,
                       metavar="X", help=f"{spec.meaning}, default {spec.default:g}, range {spec.range_text()}")
    o.add_argument("--strict", nargs="*", default=[], metavar="FLAG",
                   help="flags that end a leap (status flagged), e.g. body_crosses_wall")


def model_from_args(a: argparse.Namespace):
    """Validated :class:`dsac.Model` from parsed flags (raises ParameterError)."""
    from .model import Model

    pkw = {k: getattr(a, k) for k in MODEL_PARAMS if getattr(a, k, None) is not None}
    physical = None
    if getattr(a, "omega", None) is not None:
        base = Physical()
        physical = base.replace(omega=a.omega,
                                g=a.g if a.g is not None else base.g,
                                d_wall=a.d_wall if a.d_wall is not None else base.d_wall)
        denom = physical.d_wall * physical.omega**2
        gamma = physical.g / denom if denom > 0.0 else math.inf
        spec = MODEL_PARAMS["gamma"]
        try:
            pkw["gamma"] = spec.check(gamma)
        except ParameterError:
            raise ParameterError(
                f"--omega = {a.omega:g} gives gamma = g/(d_wall omega^2) = {gamma:g}, outside "
                f"{spec.range_text()}") from None
    elif a.g is not None or a.d_wall is not None:
        raise ParameterError("--g and --d-wall only apply together with --omega")
    okw = {k: getattr(a, k) for k in OPTION_PARAMS if getattr(a, k, None) is not None}
    okw["strict"] = tuple(a.strict or ())
    reading = Reading(leg=a.leg, body=a.body, phase_sign=a.phase_sign, wall_gap=a.wall_gap,
                      release=a.release)
    return Model(Params(**pkw), reading, Options(**okw), physical)


def _json_default(o: Any) -> Any:
    try:
        import numpy as np

        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"not JSON serialisable: {type(o)}")


def _clean(v: Any) -> Any:
    """NaN/inf are not JSON: write them as null."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    return v


def emit(result: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(_clean(result), default=_json_default))
        return
    width = max(len(k) for k in result)
    for k, v in result.items():
        if isinstance(v, float):
            v = f"{v:.12g}"
        print(f"{k:<{width}}  {v}")


# --------------------------------------------------------------------------------------------
# commands
# --------------------------------------------------------------------------------------------
def cmd_leap(a: argparse.Namespace) -> int:
    m = model_from_args(a)
    r = m.leap(a.theta, a.theta_dot, a.tau)
    emit(r.as_dict(), a.json)
    return 0


def _leap_parser(sub) -> None:
    p = sub.add_parser("leap", help="one Poincaré map (one leap) from a release state")
    p.add_argument("--theta", type=_finite("theta"), required=True, help="leg angle at release [rad]")
    p.add_argument("--theta-dot", dest="theta_dot", type=_finite("theta-dot"), required=True,
                   help="d theta / d tau at release")
    p.add_argument("--tau", type=_finite("tau"), default=0.0, help="frame phase at release [rad]")
    add_model_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_leap)


#: Sub-parser builders; other modules register theirs here (name -> builder(subparsers)).
PARSERS: list[Callable[[Any], None]] = [_leap_parser]


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(prog="dsac", description="Dynamics of DSAC, the Dynamic Single Actuated Climber.")
    p.add_argument("--version", action="version", version=f"dsac {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    _load_commands()
    for builder in PARSERS:
        builder(sub)
    return p


def _load_commands() -> None:
    """Import the modules that register more sub-commands (analysis, workflow helpers)."""
    import importlib

    for mod in ("dsac.cli_analysis", "dsac.cli_figures"):
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as e:
            if e.name != mod:
                raise


def main(argv: Sequence[str] | None = None) -> int:
    try:
        parser = build_parser()
        a = parser.parse_args(argv)
        return int(a.func(a) or 0)
    except (UsageError, ParameterError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"dsac: error: {msg}" if not msg.startswith("dsac") else f"{msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dsac: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `dsac orbit --json | head`
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


if __name__ == "__main__":  # pragma: no cover
    # `python -m dsac.cli`: run the imported module's main, whose PARSERS the sub-command
    # modules register into (this file's own copy runs as __main__)
    from dsac.cli import main as _main

    sys.exit(_main())
