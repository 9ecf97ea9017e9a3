"""``dsac animate``: the GIF of the climbing robot from the command line (listed in
:data:`dsac.cli.COMMANDS`; matplotlib and Pillow are imported when it runs)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .args import Command, Progress, UsageError, emit, integer, library, model_from_args, request


def cmd_animate(a: argparse.Namespace) -> int:
    # the frame count (MAX_FRAMES, the real count) and the memory of the GIF, before any work
    from ..plots.animate import animation_problem

    why = animation_problem(a.leaps, a.frames_per_leap, a.dpi,
                            ("--leaps", "--frames-per-leap", "--dpi"))
    if why:
        raise UsageError(f"dsac animate: {why}")
    model = model_from_args(a)
    if not str(a.out).endswith(".gif"):
        raise UsageError(f"dsac animate: --out = {a.out!r} must end in .gif")
    folder = Path(a.out).parent
    if not folder.is_dir():
        raise UsageError(f"dsac animate: --out = {a.out!r}: no directory {str(folder)!r}")
    from ..plots.animate import animate_model, frame_count

    try:
        with Progress(a, frame_count(a.leaps, a.frames_per_leap), "animate frames") as progress:
            info = animate_model(model, a.out, n_leaps=a.leaps, n_transient=a.transient,
                                 fps=a.fps, frames_per_leap=a.frames_per_leap, dpi=a.dpi,
                                 progress=progress)
    except RuntimeError as e:  # no gait at these parameters: a user-level outcome
        raise UsageError(f"dsac animate: {e}") from None
    except OSError as e:  # e.g. the folder is not writable
        raise UsageError(f"dsac animate: --out = {a.out!r}: "
                         f"{e.strerror or type(e).__name__}") from None
    emit(info.to_dict(), a.json, request(a, model))
    return 0


def _animate_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.plots.animate:animate_model")
    p.add_argument("--out", default="climb.gif", help="output GIF file (default climb.gif)")
    p.add_argument("--leaps", type=integer("leaps", 1, 1000), default=d("n_leaps"),
                   help="leaps shown (default %(default)s, at most 1000)")
    p.add_argument("--transient", type=integer("transient", 0, 1_000_000),
                   default=d("n_transient"),
                   help="leaps dropped first to reach the gait (default %(default)s)")
    p.add_argument("--fps", type=integer("fps", 1, 60), default=d("fps"),
                   help="frames per second (default %(default)s, 1 to 60)")
    p.add_argument("--frames-per-leap", dest="frames_per_leap",
                   type=integer("frames-per-leap", 2, 1000), default=d("frames_per_leap"),
                   help="frames per leap (default %(default)s, 2 to 1000)")
    p.add_argument("--dpi", type=integer("dpi", 20, 1000), default=d("dpi"),
                   help="frame resolution (default %(default)s, 20 to 1000)")


ANIMATE = Command("animate", "GIF of the robot climbing between the walls", _animate_flags,
                  cmd_animate)


__all__ = ["ANIMATE", "cmd_animate"]
