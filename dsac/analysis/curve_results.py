"""The results of a bifurcation curve's continuation (:mod:`.curves`): :class:`Curve` and its
codimension-2 :class:`SpecialPoint` s."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np

from ..params import FLAGS
from ..results import Result
from .curve_tests import SPECIAL_KINDS

#: where a curve ends (:attr:`Curve.status`): the points asked for; a parameter bound; back at
#: its first point; the fixed point is lost (a leap fails, the period changes); the flags of the
#: gait change; the corrector fails at the smallest step; no start found; the start itself
END_STATUSES: tuple[str, ...] = ("max_points", "bound", "closed", "gait_lost", "flag_changed",
                                 "not_converged", "no_start", "start")

#: what a flag that is not one of :data:`dsac.params.FLAGS` (``friction``) gets as a bit
_EXTRA_FLAGS = ("friction",)
#: the special kinds as CF flag meanings (words: no colon)
_CF_SPECIAL = {"1:1": "resonance_1_1", "1:2": "resonance_1_2", "1:3": "resonance_1_3",
               "1:4": "resonance_1_4", "fold_flip": "fold_flip", "pd_ns": "pd_ns",
               "fold_ns": "fold_ns"}
_LONG = {"pd": "period doubling", "fold": "fold", "ns": "Neimark-Sacker"}


def _pairs(mult: np.ndarray) -> list:
    """Complex multipliers as ``[re, im]`` pairs (any leading shape)."""
    m = np.asarray(mult, dtype=complex)
    return np.stack([m.real, m.imag], axis=-1).tolist()


@dataclass(frozen=True)
class SpecialPoint(Result):
    """A codimension-2 point located on a :class:`Curve`.

    Attributes
    ----------
    kind : str
        One of :data:`dsac.analysis.curve_tests.SPECIAL_KINDS` [names]: "1:1", "1:2", "1:3",
        "1:4" (strong resonances: NS angle 0, 180, 120, 90 degrees), "fold_flip" (multipliers
        +1 and -1), "pd_ns" (-1 and a complex pair on the unit circle: where a PD curve meets an
        NS curve), "fold_ns" (+1 and such a pair).
    values : ndarray, shape (2,)
        The two parameters there [the units of each, :attr:`Curve.units`].
    z : ndarray
        The fixed point of ``P^k`` there [rad, 1, rad for theta, theta', tau].
    multipliers : ndarray of complex
        The eigenvalues of the Jacobian of ``P^k`` there [1], largest modulus first.
    ns_angle : float
        The NS angle theta of the pair ``exp(+-i theta)`` [rad]; NaN off an NS curve.
    index : int
        It lies between the curve's points ``index`` and ``index + 1`` [1].
    """

    kind: str
    values: np.ndarray
    z: np.ndarray
    multipliers: np.ndarray
    ns_angle: float
    index: int

    def moved(self, index: int) -> SpecialPoint:
        """The same point with another ``index`` (curves joined end to end)."""
        return replace(self, index=int(index))

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        d["multipliers"] = _pairs(self.multipliers)
        return d


@dataclass(frozen=True)
class Curve(Result):
    """A codimension-1 bifurcation curve of a fixed point of ``P^k`` in two parameters.

    Attributes
    ----------
    kind : str
        "pd" (a multiplier -1), "fold" (+1) or "ns" (a complex pair on the unit circle) [names].
    period : int
        k of ``P^k`` [1].
    params : tuple of 2 str
        The parameters' names [names] (e.g. ("A", "omega")).
    units : tuple of 2 str
        Their units [UDUNITS strings] (e.g. ("rad", "rad s-1")).
    values : ndarray, shape (n, 2)
        The parameters at each point, in order along the curve [the units of each].
    z : ndarray, shape (n, state_dim)
        The fixed point of ``P^k`` at each point [rad, 1, rad for theta, theta', tau].
    multipliers : ndarray of complex, shape (n, state_dim)
        The eigenvalues of the exact Jacobian of ``P^k`` [1], largest modulus first.
    ns_angle : ndarray, shape (n,)
        The NS angle [rad] (in [0, pi]); NaN off an NS curve and where the pair is real.
    climb : ndarray, shape (n,)
        The climb per leap of the orbit [d_wall] (NaN for a map without one).
    point_flags : tuple of tuples of str
        The flags the orbit's leaps raise at each point [names] (:data:`dsac.params.FLAGS`,
        and "friction" when it needs more than :data:`dsac.params.MU_MAX`).
    admissible : ndarray of bool, shape (n,)
        Whether the gait is physical there [1] (:func:`dsac.analysis.forces.admissibility`).
    residual : ndarray, shape (n,)
        max |H| of the augmented system at each point [the state's units; the condition's 1].
    status : str
        Where the curve ends [names] (:attr:`statuses`, that is
        :data:`END_STATUSES`): "max_points", "bound", "closed",
        "gait_lost", "flag_changed", "not_converged", or "no_start" (no point: the
        bifurcation was not found from the start).
    status_first : str
        The same at the first point [names]: "start" when it was traced one way from the start.
    special : tuple of SpecialPoint
        The codimension-2 points located along it, in order [results].
    state : tuple of str
        The names of z's components [names].
    """

    kind: str
    period: int
    params: tuple
    units: tuple
    values: np.ndarray
    z: np.ndarray
    multipliers: np.ndarray
    ns_angle: np.ndarray
    climb: np.ndarray
    point_flags: tuple
    admissible: np.ndarray
    residual: np.ndarray
    status: str
    status_first: str
    special: tuple
    state: tuple = ()

    statuses: ClassVar[tuple[str, ...]] = END_STATUSES

    @classmethod
    def empty(cls, kind: str, period: int, params, units, dim: int, status: str,
              state: tuple = ()) -> Curve:
        """A curve of no points ending with ``status``."""
        e = np.empty(0)
        return cls(kind, int(period), tuple(params), tuple(units), np.empty((0, 2)),
                   np.empty((0, dim)), np.empty((0, dim), complex), e, e.copy(), (),
                   np.empty(0, bool), e.copy(), status, "start", (), tuple(state))

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        d["multipliers"] = _pairs(self.multipliers)
        d["point_flags"] = [list(f) for f in self.point_flags]
        d["special"] = [sp.to_dict() for sp in self.special]
        return d

    def to_xarray(self):
        """An :class:`xarray.Dataset`: dimension ``point`` (the curve) with the two parameters,
        the state, the multipliers (``multiplier`` dimension, real and imaginary parts),
        ns_angle, climb, admissible and the flags (a CF flag mask); dimension ``special`` with
        the codimension-2 points (kind as a CF flag: the index in
        :data:`~dsac.analysis.curve_tests.SPECIAL_KINDS`, the parameters, multipliers, index).
        Written with ``to_netcdf``, it passes the CF checker (``dsac check-cf``)."""
        import xarray as xr

        from ..params import MODEL_PARAMS, PHYSICAL_PARAMS

        table = {**PHYSICAL_PARAMS, **MODEL_PARAMS}
        names = FLAGS + _EXTRA_FLAGS
        bits = np.array([sum(1 << names.index(f) for f in fl if f in names)
                         for fl in self.point_flags], dtype=np.int32)
        state = self.state or tuple(f"x{i}" for i in range(self.z.shape[1]))
        data: dict[str, Any] = {}
        for j, (name, unit) in enumerate(zip(self.params, self.units, strict=True)):
            long = table[name].meaning if name in table else f"parameter {name}"
            data[name] = ("point", self.values[:, j], {"units": unit, "long_name": long})
        for j, name in enumerate(state):
            data[name] = ("point", self.z[:, j], {"units": "rad" if name in ("theta", "tau")
                                                   else "1",
                                                   "long_name": f"fixed point of P^k: {name}"})
        m = np.asarray(self.multipliers, dtype=complex)
        data["multiplier_real"] = (("point", "multiplier"), m.real,
                                   {"units": "1", "long_name": "multiplier, real part"})
        data["multiplier_imag"] = (("point", "multiplier"), m.imag,
                                   {"units": "1", "long_name": "multiplier, imaginary part"})
        data["ns_angle"] = ("point", self.ns_angle, {"units": "rad",
                                                     "long_name": "Neimark-Sacker angle"})
        # UDUNITS has no d_wall: a length in its units is "1" with the unit named (as the io
        # layer's files write it)
        data["climb"] = ("point", self.climb, {"units": "1", "length_unit": "d_wall",
                                               "long_name": "climb per leap"})
        data["admissible"] = ("point", self.admissible.astype(np.int8),
                              {"units": "1", "long_name": "the gait is admissible",
                               "flag_values": np.array([0, 1], np.int8),
                               "flag_meanings": "inadmissible admissible"})
        data["flags"] = ("point", bits, {"long_name": "flags raised by the orbit's leaps",
                                         "flag_masks": np.array([1 << i for i in
                                                                 range(len(names))], np.int32),
                                         "flag_meanings": " ".join(names)})
        data["residual"] = ("point", self.residual, {"units": "1",
                                                     "long_name": "residual of the augmented "
                                                                  "system"})
        sp = self.special
        codes = np.array([SPECIAL_KINDS.index(s.kind) for s in sp], dtype=np.int8)
        data["special_kind"] = ("special", codes, {
            "long_name": "codimension-2 point", "flag_values": np.arange(len(SPECIAL_KINDS),
                                                                         dtype=np.int8),
            "flag_meanings": " ".join(_CF_SPECIAL[k] for k in SPECIAL_KINDS)})
        data["special_index"] = ("special", np.array([s.index for s in sp], dtype=np.int64),
                                 {"long_name": "curve point before it"})
        for j, (name, unit) in enumerate(zip(self.params, self.units, strict=True)):
            data[f"special_{name}"] = ("special", np.array([s.values[j] for s in sp], float),
                                       {"units": unit, "long_name": f"{name} at the point"})
        sm = np.array([s.multipliers for s in sp], dtype=complex).reshape(
            len(sp), np.shape(self.multipliers)[-1])  # a curve without one: (0, state_dim)
        data["special_multiplier_real"] = (("special", "special_multiplier"), sm.real,
                                           {"units": "1", "long_name": "multiplier at the "
                                                                       "point, real part"})
        data["special_multiplier_imag"] = (("special", "special_multiplier"), sm.imag,
                                           {"units": "1", "long_name": "multiplier at the "
                                                                       "point, imaginary part"})
        attrs = {"Conventions": "CF-1.8", "kind": self.kind,
                 "long_kind": _LONG.get(self.kind, self.kind),
                 "period": int(self.period), "status": self.status,
                 "status_first": self.status_first, "params": " ".join(self.params)}
        return xr.Dataset(data, attrs=attrs)


__all__ = ["Curve", "SpecialPoint"]
