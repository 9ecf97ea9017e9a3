"""The cell analysis climb -- the average climb rate."""

from __future__ import annotations

from typing import Any

from ...analysis import climb_rate
from .registry import Var, cell_analysis, defaults_of, limit


def _climb_vars(cfg: dict, dim: int) -> list[Var]:
    return [
        Var("climb_per_leap", (), "f8", "d_wall",
            "average climb per leap (mean over N leaps after transients)",
            comment=f"dsac.analysis.climb_rate: mean climb over N = {cfg['n']} leaps after "
                    f"{cfg['n_transient']} transient leaps"),
        Var("climb_speed", (), "f8", "m s-1", "average climbing speed (physical units)"),
        Var("leap_time", (), "f8", "1", "mean duration of a leap in tau = omega t"),
        Var("climb_n", (), "i4", "1", "number of leaps averaged"),
    ]


@cell_analysis("climb", defaults_of(climb_rate, "n", "n_transient"), _climb_vars)
def _cell_climb(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    r = climb_rate(model, n=cfg["n"], n_transient=cfg["n_transient"], jacobian=cfg["jacobian"])
    limit(out, "climb", r.status)
    out["climb_per_leap"] = float(r.climb_per_leap)
    out["climb_speed"] = float(r.climb_speed)
    out["leap_time"] = float(r.leap_time)
    out["climb_n"] = int(r.n)
