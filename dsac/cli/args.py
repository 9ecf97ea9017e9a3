"""What the ``dsac`` commands share: the error type, the parser, a command's declaration, flag
types, flag defaults read from the library, the model flags (generated from the parameter
tables), the Model they give, and the output (text or JSON).

User errors (bad numbers, out-of-range parameters, unknown options) end with exit code 2 and
one line on stderr naming the field and what is allowed; never a traceback.
"""

from __future__ import annotations

import argparse
import functools
import inspect
import json
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from typing import Any

import numpy as np

from ..params import (
    D_WALL,
    JACOBIANS,
    MODEL_PARAMS,
    OPTION_PARAMS,
    PHYSICAL_PARAMS,
    READINGS,
    RELEASES,
    SETTINGS,
    Count,
    G,
    Options,
    ParameterError,
    Params,
    Physical,
    Reading,
    Spec,
    gamma_from_omega,
)


class UsageError(Exception):
    """A user error: printed as one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    """argparse with errors as :class:`UsageError` (one line, no usage dump)."""

    def error(self, message: str) -> None:  # one line, no usage dump
        raise UsageError(f"{self.prog}: {message}")


@dataclass(frozen=True)
class Command:
    """One ``dsac`` command: its name, its one-line help, the function that adds its own flags
    (the model flags and ``--json`` follow them) and the function that runs it (exit code)."""

    name: str
    help: str
    flags: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
    description: str | None = None  # ``dsac NAME --help``'s text (default: ``help``)

    def add_to(self, sub) -> argparse.ArgumentParser:
        """Add the command to the sub-parsers ``sub``."""
        p = sub.add_parser(self.name, help=self.help, description=self.description or self.help)
        self.flags(p)
        add_common_args(p)
        p.set_defaults(func=self.run)
        return p


class LibraryDefault:
    """A flag's default that is a library function's own: parameter ``parameter`` of
    ``where`` (``"module:function"``), read from the signature only when it is needed, when
    ``--help`` shows it (``%(default)s``) or :func:`resolve_library_defaults` fills it in, so
    that building the parser imports no analysis."""

    def __init__(self, where: str, parameter: str) -> None:
        self.where = where
        self.parameter = parameter

    @functools.cached_property
    def value(self) -> Any:
        module, _, name = self.where.partition(":")
        obj: Any = import_module(module)
        for part in name.split("."):
            obj = getattr(obj, part)
        return inspect.signature(obj).parameters[self.parameter].default

    def __str__(self) -> str:
        v = self.value
        return f"{v:g}" if isinstance(v, float) else str(v)


def library(where: str) -> Callable[[str], LibraryDefault]:
    """``library("dsac.analysis.orbits:orbit")("n_maps")``: that parameter's default."""
    return functools.partial(LibraryDefault, where)


def resolve_library_defaults(a: argparse.Namespace) -> argparse.Namespace:
    """The parsed flags with every flag left at a :class:`LibraryDefault` set to its value
    (their names kept in ``a.library_defaulted``: :func:`given` tells them apart)."""
    left = set()
    for k, v in list(vars(a).items()):
        if isinstance(v, LibraryDefault):
            setattr(a, k, v.value)
            left.add(k)
    a.library_defaulted = frozenset(left)
    return a


def given(a: argparse.Namespace, dest: str) -> bool:
    """Whether a flag with a :class:`LibraryDefault` was typed (not left at its default)."""
    return dest not in getattr(a, "library_defaulted", frozenset())


def number(name: str) -> Callable[[str], float]:
    """A float flag; a bad value is a one-line argparse error naming the flag as typed."""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag(name)} = {text!r} is not a number") from None
        return v

    parse.__name__ = name
    return parse


def _narrowed(base: Callable[[str], float], name: str, ok: Callable[[float], bool],
              why: str) -> Callable[[str], float]:
    """``base``'s flag, its value also passing ``ok`` (else ``--name = 'text' why``)."""

    def parse(text: str) -> float:
        v = base(text)
        if not ok(v):
            raise argparse.ArgumentTypeError(f"{flag(name)} = {text!r} {why}")
        return v

    parse.__name__ = name
    return parse


def finite(name: str) -> Callable[[str], float]:
    """A finite float flag."""
    return _narrowed(number(name), name, math.isfinite, "is not finite; give a finite number")


def positive(name: str) -> Callable[[str], float]:
    """A finite float flag > 0."""
    return _narrowed(finite(name), name, lambda v: v > 0, "must be > 0")


def integer(name: str, lo: int, hi: int) -> Callable[[str], int]:
    """An integer flag in [lo, hi]; a bad value is a one-line argparse error."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag(name)} = {text!r} is not an integer") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{flag(name)} = {v}; allowed: {lo} to {hi}")
        return v

    parse.__name__ = name
    return parse


def setting(section: str, name: str, typed: str | None = None) -> Callable[[str], Any]:
    """The type of a flag that sets the analysis setting ``name`` of ``section``: its range is
    the library's, read from :data:`dsac.params.SETTINGS` (``typed``: the flag's own name)."""
    spec = SETTINGS[section][name]
    typed = typed or name
    if isinstance(spec, Count):
        return integer(typed, spec.lo, spec.hi)
    return in_range(spec, typed)


def in_range(spec: Spec, typed: str) -> Callable[[str], float]:
    """A finite float flag inside ``spec``'s range (a :class:`dsac.params.Spec`)."""
    lo_ok = (lambda v: v > spec.lo) if spec.lo_open else (lambda v: v >= spec.lo)
    hi_ok = (lambda v: v < spec.hi) if spec.hi_open else (lambda v: v <= spec.hi)
    return _narrowed(finite(typed), typed, lambda v: lo_ok(v) and hi_ok(v),
                     f"is out of range; allowed {spec.range_text()}")


def flag(name: str) -> str:
    """``--name-with-dashes`` of a parameter name."""
    return "--" + name.replace("_", "-")


# --------------------------------------------------------------------------------------------
# the shared model flags, generated from the parameter tables
# --------------------------------------------------------------------------------------------
class _Presets:
    """The preset names (``dsac.reproduction.presets.PRESETS``, their one declaration) as the
    choices of ``--preset``, read only when ``--preset`` is given or ``--help`` lists them, so
    that building the parser imports no analysis."""

    def _names(self) -> list[str]:
        from ..reproduction.presets import PRESETS

        return list(PRESETS)

    def __iter__(self):
        return iter(self._names())

    def __contains__(self, name: object) -> bool:
        return name in self._names()


def add_preset_arg(p: argparse.ArgumentParser) -> None:
    """``--preset NAME``: a named fit of the reproduction study (docs/REPRODUCTION.md §7)."""
    p.add_argument("--preset", choices=_Presets(), default=None, metavar="NAME",
                   help="a named fit of the reproduction study (docs/REPRODUCTION.md §7): "
                   "%(choices)s. The paper's values map through the preset's scales: --omega W "
                   "is the paper's omega (the model runs at omega_scale x W: gamma / "
                   "omega_scale^2, and so is --gamma and the default gamma); --A is the paper's "
                   "A; --leg-com, --J-Bs and --release default to the preset's; with its l_s "
                   "mode l_fixed, --l-s without --L-s keeps the body length (L_s = "
                   "l_s0 L_s0 / l_s = (4/3)/l_s)")


def add_model_args(p: argparse.ArgumentParser) -> None:
    """Parameter, reading and option flags shared by every simulating command."""
    add_preset_arg(p)
    g = p.add_argument_group("parameters (nondimensional, Table I defaults)")
    for spec in MODEL_PARAMS.values():
        if spec.name == "gamma":
            continue
        g.add_argument(flag(spec.name), dest=spec.name, type=number(spec.name), default=None,
                       metavar="X", help=f"{spec.meaning} [{spec.unit}], default {spec.default:g}, "
                       f"range {spec.range_text()}")
    grav = g.add_mutually_exclusive_group()
    gs = MODEL_PARAMS["gamma"]
    grav.add_argument("--gamma", dest="gamma", type=number("gamma"), default=None, metavar="X",
                      help=f"{gs.meaning}, default {gs.default:g}, range {gs.range_text()}")
    om = PHYSICAL_PARAMS["omega"]
    grav.add_argument("--omega", dest="omega", type=number("omega"), default=None, metavar="W",
                      help=f"{om.meaning} [{om.unit}]; sets gamma = g/(d_wall omega^2) with --g "
                      f"and --d-wall (footnote 1: {G:g} m/s2, {D_WALL:g} m); "
                      f"range {om.range_text()}")
    for name in ("g", "d_wall"):
        s = PHYSICAL_PARAMS[name]
        g.add_argument(flag(name), dest=name, type=number(name), default=None, metavar="X",
                       help=f"{s.meaning} [{s.unit}] for --omega, default {s.default:g}")
    r = p.add_argument_group("model reading (docs/MODEL.md §2, §6)")
    reading = Reading()  # the defaults
    r.add_argument("--release", choices=RELEASES, default=None,
                   help="release rule: paper (tau = 0 mod 2 pi, eq. 3) or contact (lambda_n = "
                   f"0, eq. 2); default {reading.release} (a --preset's own)")
    r.add_argument("--leg", choices=READINGS["leg"], default=reading.leg)
    r.add_argument("--body", choices=READINGS["body"], default=reading.body)
    r.add_argument("--phase-sign", dest="phase_sign", type=int, choices=READINGS["phase_sign"],
                   default=reading.phase_sign)
    r.add_argument("--wall-gap", dest="wall_gap", type=number("wall_gap"), default=reading.wall_gap,
                   metavar="D",
                   help="distance between the walls in d_wall (docs/MODEL.md: 1; paper text: 2)")
    o = p.add_argument_group("solver options")
    for spec in OPTION_PARAMS.values():
        o.add_argument(flag(spec.name), dest=spec.name, type=number(spec.name), default=None,
                       metavar="X",
                       help=f"{spec.meaning}, default {spec.default:g}, range {spec.range_text()}")
    o.add_argument("--strict", nargs="*", default=[], metavar="FLAG",
                   help="flags that end a leap (status flagged), e.g. body_crosses_wall")


#: what a model flag's value is checked as (the parameter tables' names), for the messages
_CHECKED_NAMES = (*MODEL_PARAMS, *OPTION_PARAMS, *PHYSICAL_PARAMS, "wall_gap", "strict")


def as_flag_error(e: ParameterError) -> ParameterError:
    """The library's ``m_s = 1 is out of range ...`` as the flag typed: ``--m-s = 1 ...``."""
    msg = str(e)
    name, sep, rest = msg.partition(" = ")
    if sep and name in _CHECKED_NAMES:
        return ParameterError(f"{flag(name)} = {rest}")
    return e


def model_from_args(a: argparse.Namespace):
    """Validated :class:`dsac.Model` from parsed flags (raises ParameterError naming the flag
    as typed)."""
    try:
        return _model_from_args(a)
    except ParameterError as e:
        raise as_flag_error(e) from None


def _model_from_args(a: argparse.Namespace):
    from ..model import Model

    pkw = {k: getattr(a, k) for k in MODEL_PARAMS if getattr(a, k, None) is not None}
    physical = None
    if getattr(a, "omega", None) is not None:
        base = Physical()
        physical = base.replace(omega=a.omega,
                                g=a.g if a.g is not None else base.g,
                                d_wall=a.d_wall if a.d_wall is not None else base.d_wall)
        # +inf (out of gamma's range below) where d_wall omega^2 underflows to 0
        gamma = gamma_from_omega(physical.omega, physical.g, physical.d_wall)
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
    preset = preset_of(a)
    release = a.release or (preset.setup.reading.release if preset else Reading().release)
    reading = Reading(leg=a.leg, body=a.body, phase_sign=a.phase_sign, wall_gap=a.wall_gap,
                      release=release)
    if preset is None:
        params = Params(**pkw)
    else:  # the paper's values through the preset's scales (dsac.reproduction.presets)
        params, physical = preset.params(pkw), preset.physical(physical)
    # the physical set echoes the model it runs (--leg-com, --l-s, ... included), not Table I's
    phys = physical.matching(params) if physical is not None else None
    return Model(params, reading, Options(**okw), phys)


def preset_of(a: argparse.Namespace):
    """The :class:`dsac.reproduction.Preset` of ``--preset``, or None."""
    name = getattr(a, "preset", None)
    if name is None:
        return None
    from ..reproduction.presets import get_preset

    return get_preset(name, "--preset")


def continuation_family(a: argparse.Namespace, model):
    """What ``dsac continue`` follows: ``model``, or under ``--preset`` the family that maps
    the paper's gamma and (l_s mode ``l_fixed``) l_s at the body length, as the flags do."""
    preset = preset_of(a)
    if preset is None:
        return model
    from ..reproduction.presets import PresetFamily

    keep_L = getattr(a, "L_s", None) is not None
    return PresetFamily(model, preset, None if keep_L else preset.body_length(model.params))


#: the flags of the model (parameters, reading, release, solver options): the rest of a
#: command's flags are its own settings (:func:`request`)
MODEL_DESTS = frozenset((*MODEL_PARAMS, *OPTION_PARAMS, "omega", "g", "d_wall", "release", "leg",
                         "body", "phase_sign", "wall_gap", "strict", "preset"))


def request(a: argparse.Namespace, model) -> dict[str, Any]:
    """What a command computed with, echoed in its ``--json`` output (key ``request``): the
    command, the dsac version, every parameter (omega in rad/s too), the reading, the release
    rule, the solver options and the command's own settings (jacobian, counts, start, ...)."""
    from .. import __version__

    own = {k: v for k, v in sorted(vars(a).items())
           if k not in MODEL_DESTS and k not in ("json", "func", "command", "library_defaulted",
                                                  "no_progress")}
    return {"command": getattr(a, "command", None), "dsac_version": __version__,
            "params": model.params.as_dict(), "omega": float(model.omega),
            "physical": model.physical.as_dict() if model.physical is not None else None,
            "reading": {k: getattr(model.reading, k) for k in ("leg", "body", "phase_sign",
                                                               "wall_gap")},
            "release": model.reading.release, "options": model.options.as_dict(),
            "settings": own} | ({"preset": a.preset} if getattr(a, "preset", None) else {})


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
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


def emit(result: dict[str, Any], as_json: bool, echo: dict[str, Any] | None = None) -> None:
    """Print ``result``: one JSON object (NaN and inf as null; ``echo``, the :func:`request`,
    under the key ``request``), or aligned ``key  value`` rows ("-" for a value that is not
    there: None or NaN)."""
    if as_json:
        out = result if echo is None else {**result, "request": echo}
        print(json.dumps(_clean(out), default=_json_default))
        return
    width = max(len(k) for k in result)
    for k, v in result.items():
        if v is None or (isinstance(v, float) and math.isnan(v)):
            v = "-"
        elif isinstance(v, float):
            v = f"{v:.12g}"
        print(f"{k:<{width}}  {v}")


def add_common_args(p: argparse.ArgumentParser) -> None:
    """The model flags, ``--json`` and ``--no-progress``: the last flags of every command."""
    add_model_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (with the request "
                   "it answers: parameters, reading, release, settings, dsac version)")
    p.add_argument("--no-progress", dest="no_progress", action="store_true",
                   help="no progress bar (there is none with --json or when stderr is not a "
                   "terminal either)")


class Progress:
    """A tqdm bar on stderr for a long computation, or nothing (stderr not a terminal,
    ``--json``, ``--no-progress``); ``progress(done, total)`` is the library's callback."""

    def __init__(self, a: argparse.Namespace, total: int, desc: str) -> None:
        self.bar = None
        self.done = 0
        if getattr(a, "json", False) or getattr(a, "no_progress", False) or not _tty():
            return
        from tqdm import tqdm  # a dependency, imported only when a bar is shown

        self.bar = tqdm(total=total, desc=desc, file=sys.stderr, leave=False)

    def __call__(self, done: int, total: int) -> None:
        if self.bar is not None:
            self.bar.update(done - self.done)
            self.done = done

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.close()


def _tty() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):  # no stderr, or a closed one
        return False


def add_jacobian_arg(p: argparse.ArgumentParser, d: Callable[[str], LibraryDefault]) -> None:
    """``--jacobian exact|forward|central``: how Newton's Jacobians, the multipliers and the
    Lyapunov exponents are formed; the default is the analysis function's own (``d``:
    :func:`library` of it)."""
    p.add_argument("--jacobian", choices=JACOBIANS, default=d("jacobian"),
                   help="Jacobians of the map (Newton, multipliers, Lyapunov): exact, forward "
                   "(finite differences, the paper's) or central (default %(default)s)")


def at_most(command: str, flags: tuple[str, str], values: tuple[int, int], most: int,
            unit: str, hint: str = "") -> None:
    """A :class:`UsageError` unless the product of two count flags is at most ``most``."""
    n = values[0] * values[1]
    if n > most:
        raise UsageError(f"dsac {command}: {flags[0]} {values[0]} x {flags[1]} {values[1]} = {n} "
                         f"{unit}; allowed: at most {most}" + (f" ({hint})" if hint else ""))


__all__ = ["UsageError", "Parser", "Command", "LibraryDefault", "library",
           "resolve_library_defaults", "given", "as_flag_error",
           "MODEL_DESTS", "request", "Progress", "number", "finite", "positive", "integer",
           "setting", "in_range", "flag",
           "add_model_args", "add_preset_arg", "preset_of", "continuation_family",
           "add_jacobian_arg", "add_common_args", "model_from_args", "emit", "at_most"]
