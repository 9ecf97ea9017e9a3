"""Newton's settings, declared once: :class:`NewtonOptions` and its defaults :data:`NEWTON`.

:meth:`dsac.Model.newton`, the analysis plumbing (:mod:`dsac.model._plumbing`) and the fixed
point searches of :mod:`dsac.analysis.fixed_points` take their defaults from :data:`NEWTON`;
the allowed ranges are :data:`dsac.params.SETTINGS` ``"newton"``.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..params import JACOBIANS, ParameterError, setting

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


#: the defaults of every Newton solve
NEWTON = NewtonOptions()

__all__ = ["NewtonOptions", "NEWTON", "SAME_POINT", "jacobian_code"]
