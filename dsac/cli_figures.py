"""``dsac animate``: the GIF of the climbing robot from the command line.

Registered into :data:`dsac.cli.PARSERS` on import (``dsac.cli`` imports this module).
"""

from __future__ import annotations

import argparse

from . import cli


def cmd_animate(a: argparse.Namespace) -> int:
    from .animate import animate_model

    model = cli.model_from_args(a)
    if a.leaps < 1 or a.fps < 1 or a.frames_per_leap < 2 or a.dpi < 20 or a.transient < 0:
        raise cli.UsageError("dsac animate: --leaps >= 1, --fps >= 1, --frames-per-leap >= 2, "
                             "--dpi >= 20 and --transient >= 0 are required")
    if not str(a.out).endswith(".gif"):
        raise cli.UsageError(f"dsac animate: --out = {a.out!r} must end in .gif")
    try:
        info = animate_model(model, a.out, n_leaps=a.leaps, n_transient=a.transient, fps=a.fps,
                             frames_per_leap=a.frames_per_leap, dpi=a.dpi)
    except RuntimeError as e:  # no gait at these parameters: a user-level outcome
        raise cli.UsageError(f"dsac animate: {e}") from None
    cli.emit(info, a.json)
    return 0


def _animate_parser(sub) -> None:
    p = sub.add_parser("animate", help="GIF of the robot climbing between the walls")
    p.add_argument("--out", default="climb.gif", help="output GIF file (default climb.gif)")
    p.add_argument("--leaps", type=int, default=6, help="leaps shown (default 6)")
    p.add_argument("--transient", type=int, default=300,
                   help="leaps dropped first to reach the gait (default 300)")
    p.add_argument("--fps", type=int, default=20, help="frames per second (default 20)")
    p.add_argument("--frames-per-leap", dest="frames_per_leap", type=int, default=24,
                   help="frames per leap (default 24)")
    p.add_argument("--dpi", type=int, default=80, help="frame resolution (default 80)")
    cli.add_model_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_animate)


if _animate_parser not in cli.PARSERS:
    cli.PARSERS.append(_animate_parser)
