"""``dsac curve``: a bifurcation curve (period doubling, fold, Neimark-Sacker) of a gait in two
parameters, by pseudo-arclength continuation (:func:`dsac.analysis.dsac_curves.continue_curve`).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..params import MODEL_PARAMS, ParameterError
from .args import (
    Command,
    Progress,
    UsageError,
    emit,
    integer,
    library,
    model_from_args,
    request,
    setting,
)

#: the curves' parameters: the model table's and omega (rad/s), as
#: :data:`dsac.analysis.dsac_curves.CURVE_PARAMS`
CURVE_PARAM_NAMES = (*MODEL_PARAMS, "omega")


#: the library's argument names in its messages -> the flags
_FLAG_OF = (("params =", "--params ="), ("start ", "--from "), ("start =", "--from ="),
            ("bounds[", "--bounds["), ("step =", "--step ="), ("tol =", "--tol ="),
            ("locate_tol =", "--locate-tol ="))


def _as_flags(msg: str) -> str:
    for lib, flag in _FLAG_OF:
        if msg.startswith(lib):
            return flag + msg[len(lib):]
    return msg


def _pairs(text: str, flag: str, ranges: bool) -> dict[str, Any]:
    """``A=0.8,omega=65`` (``ranges``: ``A=0.5:1.2,omega=20:90``) as a dict, one-line errors."""
    out: dict[str, Any] = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in CURVE_PARAM_NAMES:
            raise UsageError(f"dsac curve: {flag} {text!r}: {item!r} is not NAME=VALUE with NAME "
                             f"one of {', '.join(CURVE_PARAM_NAMES)}")
        try:
            if ranges:
                lo, colon, hi = value.partition(":")
                if not colon:
                    raise ValueError
                out[name] = (float(lo), float(hi))
            else:
                out[name] = float(value)
        except ValueError:
            want = "LO:HI (two numbers)" if ranges else "a number"
            raise UsageError(f"dsac curve: {flag} {name}={value!r} is not {want}") from None
        vals = out[name] if ranges else (out[name],)
        if not all(math.isfinite(v) for v in vals):
            raise UsageError(f"dsac curve: {flag} {name}={value!r} is not finite")
    return out


def cmd_curve(a: argparse.Namespace) -> int:
    from ..analysis.dsac_curves import check_curve_args, check_numbers, continue_curve

    if getattr(a, "preset", None) is not None:  # its scales would map P0, P1: not done here
        raise UsageError("dsac curve: --preset is not allowed; a curve runs in the model's own "
                         "parameters (give them as flags, e.g. --gamma, --l-s)")
    params = tuple(s.strip() for s in a.params.split(","))
    start = _pairs(a.start, "--from", False)
    bounds = _pairs(a.bounds, "--bounds", True) if a.bounds else None
    model = model_from_args(a)
    direction: Any = "both" if a.direction == "both" else int(a.direction)
    try:  # every argument before any work, named as typed
        check_curve_args(model, a.kind, a.period, params, start, bounds)
        check_numbers(a.step, a.tol, a.locate_tol)
    except ParameterError as e:
        raise ParameterError(_as_flags(str(e))) from None
    with Progress(a, a.max_points, f"{a.kind} curve") as bar:
        c = continue_curve(model, a.kind, a.period, params, start, bounds=bounds,
                           max_points=a.max_points, step=a.step, tol=a.tol,
                           locate_tol=a.locate_tol, direction=direction,
                           stop_on_flags=not a.through_flags, progress=bar)
    code = 1 if c.status == "no_start" else 0
    if a.json:
        emit(c.to_dict(), True, request(a, model))
        return code
    p0, p1 = c.params
    print(f"# {c.kind} curve of period {c.period} in ({p0}, {p1}): {len(c)} points; first "
          f"point: {c.status_first}, last point: {c.status}")
    print(f"# i\t{p0}\t{p1}\t" + "\t".join(c.state) + "\tmultipliers\tns_angle\tclimb\tadmissible"
          "\tflags")
    for i in range(len(c)):
        mult = ",".join(f"{m.real:.6g}{m.imag:+.3g}j" for m in c.multipliers[i])
        ang = "-" if math.isnan(c.ns_angle[i]) else f"{c.ns_angle[i]:.6g}"
        climb = "-" if math.isnan(c.climb[i]) else f"{c.climb[i]:.6g}"
        z = "\t".join(f"{v:.10g}" for v in c.z[i])
        print(f"{i}\t{c.values[i, 0]:.10g}\t{c.values[i, 1]:.10g}\t{z}\t{mult}\t{ang}\t{climb}"
              f"\t{int(c.admissible[i])}\t{','.join(c.point_flags[i]) or '-'}")
    for sp in c.special:
        mult = ", ".join(f"{m.real:.8g}{m.imag:+.3g}j" for m in sp.multipliers)
        print(f"# special {sp.kind} after point {sp.index}: {p0} = {sp.values[0]:.10g}, "
              f"{p1} = {sp.values[1]:.10g}, multipliers [{mult}]")
    return code


def _direction(text: str) -> str:
    if text not in ("1", "+1", "-1", "both"):
        raise argparse.ArgumentTypeError(f"--direction = {text!r} is not allowed; choose +1, "
                                         "-1 or both")
    return "1" if text == "+1" else text


def _curve_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.analysis.dsac_curves:continue_curve")
    p.add_argument("--kind", required=True, choices=("pd", "fold", "ns"),
                   help="period doubling (a multiplier -1), fold (+1), Neimark-Sacker")
    p.add_argument("--period", type=setting("newton", "period"), default=1,
                   help="the gait is a fixed point of P^k (default %(default)s)")
    p.add_argument("--params", required=True, metavar="P0,P1",
                   help="the two parameters, e.g. A,omega (omega in rad/s): "
                   + ", ".join(CURVE_PARAM_NAMES))
    p.add_argument("--from", dest="start", required=True, metavar="P0=V,P1=V",
                   help="a start near the bifurcation, e.g. A=0.8,omega=65; the bifurcation is "
                   "located from it along P0")
    p.add_argument("--bounds", default=None, metavar="P=LO:HI,...",
                   help="parameter bounds (default: the parameter table's ranges)")
    p.add_argument("--max-points", dest="max_points", type=integer("max-points", 2, 100_000),
                   default=d("max_points"), help="points at most (%(default)s)")
    p.add_argument("--step", type=float, default=d("step"),
                   help="first arclength step in scaled variables (%(default)s)")
    p.add_argument("--tol", type=float, default=d("tol"),
                   help="corrector tolerance (scaled, %(default)s)")
    p.add_argument("--locate-tol", dest="locate_tol", type=float, default=d("locate_tol"),
                   help="bisection tolerance of codim-2 points and ends (%(default)s)")
    p.add_argument("--direction", type=_direction, default="1",
                   help="+1: P1 increases from the start, -1: decreases, both (default +1)")
    p.add_argument("--through-flags", dest="through_flags", action="store_true",
                   help="do not end the curve where the admissibility flags change")


CURVE = Command("curve", "continue a bifurcation curve (period doubling, fold, Neimark-Sacker) "
                "of a gait in two parameters; its codimension-2 points", _curve_flags, cmd_curve)

__all__ = ["CURVE", "CURVE_PARAM_NAMES", "cmd_curve"]
