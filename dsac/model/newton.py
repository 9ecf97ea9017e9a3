"""Newton's settings, declared once: :class:`NewtonOptions` and its defaults :data:`NEWTON`.

:meth:`dsac.Model.newton`, the analysis plumbing (:mod:`dsac.model._plumbing`) and the fixed
point searches of :mod:`dsac.analysis.fixed_points` take their defaults from :data:`NEWTON`;
the allowed ranges are :data:`dsac.params.SETTINGS` ``"newton"``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import kernels as K
from ..params import JACOBIANS, STATUSES, ParameterError, flag_names, setting
from ..results import Result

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


@dataclass(frozen=True)
class NewtonResult(Result):
    """What :meth:`dsac.Model.newton` gives (and the analysis' search over many starts): the
    last iterate, the orbit through it and how Newton ended. The fields follow the kernel's
    :data:`dsac.kernels.newton.Orbit`, in its order.

    Attributes
    ----------
    z : ndarray
        The last iterate, (theta, theta'[, tau]) at release (rad, 1[, rad]).
    period : int
        The minimal period d of the orbit through ``z`` (leaps).
    orbit : ndarray
        d x state_dim: z, P(z), ..., P^(d-1)(z) (rad, 1[, rad]).
    climbs : ndarray
        The climb of each of the orbit's d leaps (d_wall).
    jacobian : ndarray
        The Jacobian of P^d at ``z`` (1; its eigenvalues are the multipliers); NaN unless
        ``status`` is "ok".
    status : str
        How Newton ended, one of :data:`dsac.kernels.NEWTON_STATUSES` ("ok",
        "no_convergence", "leap_failed", "singular", "reached_avoid").
    leap_status : str
        The :data:`dsac.params.STATUSES` name of the leap that failed ("ok" if none did).
    iterations : int
        Newton iterations taken (1).
    residual : float
        The max norm of z - P^k(z) at the end (rad, 1).
    flags : tuple of str
        The :data:`dsac.params.FLAGS` the orbit's d leaps raise (docs/MODEL.md §7); none
        unless ``status`` is "ok".
    """

    z: np.ndarray
    period: int
    orbit: np.ndarray
    climbs: np.ndarray
    jacobian: np.ndarray
    status: str
    leap_status: str
    iterations: int
    residual: float
    flags: tuple[str, ...]


def newton_result(out: tuple) -> NewtonResult:
    """The :class:`NewtonResult` of newton_kernel's plain tuple: the fields of
    :data:`dsac.kernels.newton.Orbit`, NewtonResult's in the same order (codes -> names)."""
    z, d, orbit, climbs, jac, st, lst, it, res, fl = out
    return NewtonResult(z, int(d), orbit, climbs, jac, K.NEWTON_STATUSES[st], STATUSES[lst],
                        int(it), float(res), tuple(flag_names(fl)))


@dataclass(frozen=True)
class MapJacobian(Result):
    """``P^k(z)`` and its Jacobian at ``z``, as Newton forms it
    (:func:`dsac.analysis.map_jacobian`).

    Attributes
    ----------
    z : ndarray
        P^k(z), the release k leaps on (rad, 1[, rad]); NaN when a leap fails.
    jacobian : ndarray
        dP^k/dz at z, state_dim x state_dim (1); NaN when a leap fails, NaN columns where
        finite differences cannot be formed.
    status : str
        The :data:`dsac.params.STATUSES` name of the first leap that failed ("ok" if none).
    """

    z: np.ndarray
    jacobian: np.ndarray
    status: str


#: the defaults of every Newton solve
NEWTON = NewtonOptions()

__all__ = ["NewtonOptions", "NEWTON", "SAME_POINT", "NewtonResult", "MapJacobian",
           "jacobian_code", "newton_result"]
