"""``dsac leap``: one Poincaré map (one leap) from a release state."""

from __future__ import annotations

import argparse

from ..params import STATE
from .args import Command, emit, in_range, library, model_from_args, request


def cmd_leap(a: argparse.Namespace) -> int:
    m = model_from_args(a)
    r = m.leap(a.theta, a.theta_dot, a.tau)
    emit(r.to_dict(), a.json, request(a, m))
    return 0


def _leap_flags(p: argparse.ArgumentParser) -> None:
    for name, dest, help in (("theta", "theta", "leg angle at release [rad]"),
                             ("theta-dot", "theta_dot", "d theta / d tau at release")):
        p.add_argument(f"--{name}", dest=dest, type=in_range(STATE[dest], name), required=True,
                       help=f"{help}, range {STATE[dest].range_text()}")
    p.add_argument("--tau", type=in_range(STATE["tau"], "tau"),
                   default=library("dsac.model:Model.leap")("tau"),
                   help="frame phase at release [rad] (default %(default)s)")

LEAP = Command("leap", "one Poincaré map (one leap) from a release state", _leap_flags, cmd_leap,
               "One Poincaré map (one leap) from a release state. A leap that does not end "
               "ok (status flagged, nonfinite, a flight or stance limit, ...) is a physical "
               "result, not an error: its status and flags are printed and the exit code is 0.")


__all__ = ["LEAP", "cmd_leap"]
