"""The wall's force on the robot along a gait: the friction coefficient a periodic orbit needs,
and the force at the paper's release (docs/MODEL.md §3, §6).

The stance is sampled by :meth:`dsac.Model.stance_profile` (the RK steps plus uniform points,
quintic Hermite between steps) and the force at one state by :meth:`dsac.Model.wall_force`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import ADMISSIBILITY, INADMISSIBLE_FLAGS, MU_MAX
from ..results import Result, WallForce
from .maps import TWO_PI, pad


@dataclass(frozen=True)
class Admissibility(Result):
    """Whether a gait is physical, :func:`admissibility` (docs/MODEL.md §7).

    Attributes
    ----------
    admissible : bool
        No criterion failed [1].
    why : tuple of str
        The failed criteria [names]: inadmissible flag names, ``friction``, ``leap <status>``.
    flags : tuple of str
        Every flag raised [names] (:data:`dsac.params.FLAGS`), admitted ones too.
    friction_demand : float
        The largest leap-sampled |lambda_t| / |lambda_n| [1] (NaN: no leap judged).
    max_lambda_n : float
        The largest normal wall force [(m + M) d_wall omega^2] (NaN: no leap judged).
    """

    admissible: bool
    why: tuple[str, ...]
    flags: tuple[str, ...]
    friction_demand: float
    max_lambda_n: float


@dataclass(frozen=True)
class FrictionDemand(Result):
    """The friction a periodic orbit needs, :func:`friction_demand` (docs/MODEL.md §6).

    Attributes
    ----------
    friction_demand : float
        max |lambda_t| / |lambda_n| over the orbit's stances [1], each sampled at its RK steps
        plus uniform points (+inf where lambda_n >= 0: no friction coefficient suffices; NaN
        when a leap of the orbit fails).
    max_lambda_n : float
        The largest normal wall force over those samples [(m + M) d_wall omega^2] (> 0: the
        wall pulls; NaN when a leap of the orbit fails).
    """

    friction_demand: float
    max_lambda_n: float


def friction_demand(model, orbit) -> FrictionDemand:
    """The friction coefficient needed and the largest lambda_n over the stances of a periodic
    orbit, a :class:`FrictionDemand`.

    The demand is max |lambda_t| / |lambda_n| over every stance (docs/MODEL.md §3). Where
    lambda_n reaches 0 or above (the wall would have to pull: ``tension_landing`` /
    ``tension_stance``) no friction coefficient suffices and the demand is +inf. Both NaN
    when a leap of the orbit fails.
    """
    need, top = 0.0, -math.inf
    for z in np.atleast_2d(orbit):
        pr = model.stance_profile(z)
        if pr.status != "ok" or pr.lambda_n.size == 0:
            return FrictionDemand(math.nan, math.nan)
        lam, lt = pr.lambda_n, pr.lambda_t
        top = max(top, float(np.max(lam)))
        if np.any(lam >= 0.0):
            need = math.inf
        else:
            need = max(need, float(np.max(np.abs(lt) / np.abs(lam))))
    return FrictionDemand(need, top)


def release_force(model, z) -> WallForce:
    """The wall force at the paper's release tau = 2 pi of a stance ending in ``z``: a
    :class:`~dsac.results.WallForce` (``lambda_n``, ``lambda_t``)."""
    return model.wall_force(TWO_PI, float(z[0]), float(z[1]))


def admissibility(model, orbit, flags=()) -> Admissibility:
    """Whether a gait is physical (:data:`dsac.params.ADMISSIBILITY`, docs/MODEL.md §7).

    ``orbit``: the release states of the gait's leaps (a periodic orbit's points, or kept
    points of an aperiodic attractor); each is leapt once. ``flags``: flags already known for
    the gait (a classification's), added to the leaps' own. An :class:`Admissibility`:
    ``admissible`` (bool),
    ``why`` (the failed criteria: inadmissible flag names and ``friction``), ``flags`` (every
    flag raised, admitted ones too), ``friction_demand`` (the largest leap-sampled
    |lambda_t|/|lambda_n|, docs/MODEL.md §6; judged against :data:`MU_MAX` under release eq.
    (3) only) and ``max_lambda_n`` (both NaN when no leap was judged). A leap that fails
    makes the gait inadmissible (``why`` names its status).
    """
    seen = set(flags)
    need, top, why = math.nan, math.nan, []  # NaN: no leap judged (flags only)
    for z in (np.atleast_2d(orbit) if orbit is not None and np.size(orbit) else ()):
        z = pad(model, z)
        r = model.leap(float(z[0]), float(z[1]), float(z[2]) if z.size > 2 else 0.0)
        seen.update(r.flags)
        if r.status != "ok":
            why.append(f"leap {r.status}")
            continue
        need = float(r.friction_demand) if math.isnan(need) else max(need, r.friction_demand)
        top = float(r.max_lambda_n) if math.isnan(top) else max(top, r.max_lambda_n)
    why += [f for f in INADMISSIBLE_FLAGS if f in seen]
    if model.reading.release == "paper" and ADMISSIBILITY["friction"][0] and need > MU_MAX:
        why.append("friction")
    order = {f: i for i, f in enumerate(ADMISSIBILITY)}
    return Admissibility(not why, tuple(dict.fromkeys(why)),
                         tuple(sorted(seen, key=lambda f: order.get(f, len(order)))), need, top)


__all__ = ["Admissibility", "FrictionDemand", "friction_demand", "release_force", "admissibility"]
