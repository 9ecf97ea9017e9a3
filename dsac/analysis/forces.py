"""The wall's force on the robot along a gait: the friction coefficient a periodic orbit needs,
and the force at the paper's release (docs/MODEL.md §3, §6).

The stance is sampled by :meth:`dsac.Model.stance_profile` (the RK steps plus uniform points,
quintic Hermite between steps) and the force at one state by :meth:`dsac.Model.wall_force`.
"""

from __future__ import annotations

import math

import numpy as np

from .maps import TWO_PI


def friction_demand(model, orbit) -> tuple[float, float]:
    """(friction coefficient needed, largest lambda_n) over the stances of a periodic orbit.

    The demand is max |lambda_t| / |lambda_n| over every stance (docs/MODEL.md §3). Where
    lambda_n reaches 0 or above (the wall would have to pull: ``tension_landing`` /
    ``tension_stance``) no friction coefficient suffices and the demand is +inf. (NaN, NaN)
    when a leap of the orbit fails.
    """
    need, top = 0.0, -math.inf
    for z in np.atleast_2d(orbit):
        pr = model.stance_profile(z)
        if pr["status"] != "ok" or pr["lambda_n"].size == 0:
            return math.nan, math.nan
        lam, lt = pr["lambda_n"], pr["lambda_t"]
        top = max(top, float(np.max(lam)))
        if np.any(lam >= 0.0):
            need = math.inf
        else:
            need = max(need, float(np.max(np.abs(lt) / np.abs(lam))))
    return need, top


def release_force(model, z) -> tuple[float, float]:
    """(lambda_n, lambda_t) at the paper's release tau = 2 pi of a stance ending in ``z``."""
    return model.wall_force(TWO_PI, float(z[0]), float(z[1]))


__all__ = ["friction_demand", "release_force"]
