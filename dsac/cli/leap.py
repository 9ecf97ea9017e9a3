"""``dsac leap``: one Poincaré map (one leap) from a release state."""

from __future__ import annotations

import argparse

from .args import add_common_args, emit, finite, model_from_args


def cmd_leap(a: argparse.Namespace) -> int:
    m = model_from_args(a)
    r = m.leap(a.theta, a.theta_dot, a.tau)
    emit(r.as_dict(), a.json)
    return 0


def add_leap(sub) -> None:
    p = sub.add_parser("leap", help="one Poincaré map (one leap) from a release state")
    p.add_argument("--theta", type=finite("theta"), required=True, help="leg angle at release [rad]")
    p.add_argument("--theta-dot", dest="theta_dot", type=finite("theta-dot"), required=True,
                   help="d theta / d tau at release")
    p.add_argument("--tau", type=finite("tau"), default=0.0, help="frame phase at release [rad]")
    add_common_args(p)
    p.set_defaults(func=cmd_leap)


__all__ = ["cmd_leap", "add_leap"]
