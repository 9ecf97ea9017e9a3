"""Newton's settings, declared once: :class:`NewtonOptions` and its defaults :data:`NEWTON`.

:meth:`dsac.Model.newton`, the analysis plumbing (:mod:`dsac.model._plumbing`) and the fixed
point searches of :mod:`dsac.analysis.fixed_points` take their defaults from :data:`NEWTON`;
the allowed ranges are :data:`dsac.params.SETTINGS` ``"newton"``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .. import kernels as K
from ..params import JACOBIANS, STATUSES, ParameterError, setting

#: two points of the map closer than this (max norm, tau wrapped) are the same point: an orbit
#: repeating within it has that minimal period; two searches ending within it found one point
SAME_POINT = 1e-6


def jacobian_code(jacobian: str) -> int:
    """The kernels' code of a Jacobian method (its index in :data:`dsac.params.JACOBIANS`);
    another value is a ParameterError naming ``jacobian``."""
    if not isinstance(jacobian, str) or jacobian not in JACOBIANS:
        raise ParameterError(f"jacobian = {jacobian!r} is not allowed; choose one of "
                             f"{', '.join(JACOBIANS)}")
    return JACOBIANS.index(jacobian)


@dataclass(frozen=True)
class NewtonOptions:
    """How Newton solves ``z = P^k(z)`` (docs/MODEL.md §8), each value checked on creation
    (:data:`dsac.params.SETTINGS` ``"newton"``; out of range: a one-line ParameterError).

    Attributes
    ----------
    tol : float
        Convergence when ``|z - P^k(z)|`` (max norm; rad and 1, the state's units) is below it.
    max_iter : int
        Newton iterations at most (1).
    same_point : float
        Two orbit points closer than this (max norm, tau wrapped; rad and 1) are one: the
        orbit's minimal period is the first return within it (none when 0).
    jacobian : str
        The Jacobian of P^k: "exact" (the product of the exact one-leap Jacobians),
        "forward" (the paper's) or "central" differences.
    step : float
        The finite-difference step of "forward" and "central" (rad and 1).
    """

    tol: float = 1e-11
    max_iter: int = 40
    same_point: float = SAME_POINT
    jacobian: str = "exact"
    step: float = 1e-6

    def __post_init__(self) -> None:
        for name in ("tol", "max_iter", "same_point"):
            object.__setattr__(self, name, setting("newton", name, getattr(self, name)))
        jacobian_code(self.jacobian)
        object.__setattr__(self, "step", setting("newton", "step", self.step))

    @property
    def code(self) -> int:
        """The kernels' code of :attr:`jacobian`."""
        return JACOBIANS.index(self.jacobian)


class NewtonResult(NamedTuple):
    """What :meth:`Model.newton` gives: the last iterate ``z``, the minimal ``period`` d of the
    orbit through it, the ``orbit`` (d x state_dim: z, P(z), ..., P^(d-1)(z)), the ``climbs`` of
    its d leaps, the ``jacobian`` of P^d at z (its eigenvalues are the multipliers; NaN unless
    ``status`` is "ok"), ``status`` (``K.NEWTON_STATUSES``), ``leap_status`` (the status of the
    leap that failed, "ok" if none), ``iterations``, ``residual`` (max norm of z - P^k(z)),
    ``flags`` (the flag bits raised by the orbit's d leaps, docs/MODEL.md §7; 0 unless "ok")."""

    z: np.ndarray
    period: int
    orbit: np.ndarray
    climbs: np.ndarray
    jacobian: np.ndarray
    status: str
    leap_status: str
    iterations: int
    residual: float
    flags: int


def newton_result(out: tuple) -> NewtonResult:
    """The :class:`NewtonResult` of newton_kernel's plain tuple: the fields of
    :data:`dsac.kernels.newton.Orbit`, NewtonResult's in the same order (codes -> names)."""
    z, d, orbit, climbs, jac, st, lst, it, res, fl = out
    return NewtonResult(z, int(d), orbit, climbs, jac, K.NEWTON_STATUSES[st], STATUSES[lst],
                        int(it), float(res), int(fl))


#: the defaults of every Newton solve
NEWTON = NewtonOptions()

__all__ = ["NewtonOptions", "NEWTON", "SAME_POINT", "NewtonResult", "jacobian_code",
           "newton_result"]
