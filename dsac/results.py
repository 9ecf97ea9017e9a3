"""The one family of result types: what every public function and method of dsac returns.

Each result is a frozen dataclass deriving from :class:`Result`, and follows these rules (the
tests in ``tests/model/test_results.py`` check every type of the family):

- its docstring has a numpydoc ``Attributes`` section naming every field, each entry with its
  units in square brackets, one per name (``[rad]``; ``[1]`` for a pure number, ``[names]`` for
  names);
- ``status`` (where there is one) is a name, a ``str`` from the tuple :attr:`Result.statuses`
  (the docstring names it); an integer code appears only inside an array, with the names its
  attribute documents;
- ``flags`` are names too (a tuple of ``str``), never a bit mask;
- :meth:`Result.to_dict` gives plain Python values (for JSON: arrays become lists, nested
  results dicts); a type a user would tabulate adds ``to_xarray()``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

import numpy as np

from .params import STATUSES

#: every result type, in the order they were defined (filled by ``Result.__init_subclass__``)
FAMILY: list[type] = []


def plain(value: Any) -> Any:
    """``value`` as plain Python: arrays and tuples as lists, numpy scalars as Python numbers,
    a complex number as ``[re, im]``, results as dicts (NaN stays a float: JSON writers decide
    how to spell it)."""
    if isinstance(value, Result):
        return value.to_dict()
    if isinstance(value, np.ndarray):
        return plain(value.tolist()) if np.iscomplexobj(value) else value.tolist()
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    return value


class Result:
    """The base of the family: :meth:`to_dict`, and :attr:`ok` where there is a ``status``.

    A subclass is declared ``@dataclass(frozen=True)``; fields listed in ``_omit_if_none``
    (optional parts, such as a Jacobian asked for) are left out of :meth:`to_dict` when None.
    """

    _omit_if_none: ClassVar[tuple[str, ...]] = ()
    #: the names ``status`` takes (a type with a ``status`` sets it)
    statuses: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        FAMILY.append(cls)

    @property
    def ok(self) -> bool:
        """True when the result's ``status`` is "ok" (or it has none)."""
        return getattr(self, "status", None) in (None, "ok")

    def to_dict(self) -> dict[str, Any]:
        """Every field by name, as plain Python values (see :func:`plain`)."""
        out = {}
        for f in fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            if v is None and f.name in self._omit_if_none:
                continue
            out[f.name] = plain(v)
        return out

    def _xarray(self, dims: dict[str, tuple[str, ...]]):
        """An ``xarray.Dataset``: the array fields named in ``dims`` as variables over those
        dimensions, the other fields that are numbers or names as attributes."""
        import xarray as xr  # ~0.3 s to import: only when a user tabulates

        data = {k: (d, getattr(self, k)) for k, d in dims.items()}
        attrs = {f.name: plain(getattr(self, f.name)) for f in fields(self)  # type: ignore
                 if f.name not in dims and isinstance(getattr(self, f.name),
                                                      (str, int, float, np.generic))}
        return xr.Dataset(data, attrs=attrs)


# --------------------------------------------------------------------------------------------
# what dsac.Model returns (the model layer's results: they need nothing but the names)
# --------------------------------------------------------------------------------------------
_LEAP_DOC = """theta, theta_dot, tau : {kind}
        The next release: leg angle [rad], d theta / d tau [1], frame phase [rad, mod 2 pi].
    climb : {kind}
        How far the tip rose from the release to the impact, Δy [d_wall] (negative: it fell).
    flight_time, stance_time : {kind}
        Durations of flight and stance [1] (time tau = omega t: a drive period is 2 pi).
    max_lambda_n, friction_demand : {kind}
        The stance's largest normal wall force [(m + M) d_wall omega^2] (> 0: the wall pulls)
        and largest |lambda_t| / |lambda_n| [1] (the friction coefficient it needs)."""


@dataclass(frozen=True)
class LeapResult(Result):
    __doc__ = f"""One Poincaré map, :meth:`dsac.Model.leap` (docs/MODEL.md §6-§7).

    Attributes
    ----------
    {_LEAP_DOC.format(kind="float")}
    status : str
        How the leap ended [names]: one of :data:`dsac.params.STATUSES`.
    flags : tuple of str
        The :data:`~dsac.params.FLAGS` the leap raised [names].
    jacobian : ndarray or None
        d(theta, theta'[, tau]) after / before, ``state_dim`` x ``state_dim`` [1 and rad]
        (``Model.leap(..., jacobian=True)``; None otherwise, NaN when the state is undefined).
    """

    theta: float
    theta_dot: float
    tau: float
    climb: float
    flight_time: float
    stance_time: float
    max_lambda_n: float
    friction_demand: float
    status: str
    flags: tuple[str, ...]
    jacobian: np.ndarray | None = field(default=None, compare=False)

    statuses: ClassVar[tuple[str, ...]] = STATUSES
    _omit_if_none: ClassVar[tuple[str, ...]] = ("jacobian",)


@dataclass(frozen=True)
class MapResult(Result):
    """P(z), :meth:`dsac.Model.map`: the map's next state as an array.

    Attributes
    ----------
    z : ndarray
        P(z), (theta [rad], theta' [1]) or, for release "contact", (theta, theta', tau [rad]);
        NaN when the leap failed.
    climb : float
        The leap's climb [d_wall].
    status : str
        How the leap ended [names]: one of :data:`dsac.params.STATUSES`.
    """

    z: np.ndarray
    climb: float
    status: str

    statuses: ClassVar[tuple[str, ...]] = STATUSES


_CODES_DOC = """status_codes : ndarray of int
        How each leap ended [names]: codes of :data:`dsac.params.STATUSES` (``STATUSES[c]``).
    flag_bits : ndarray of int
        The flags each leap raised [names]: bit i set for ``FLAGS[i]``
        (:func:`dsac.params.flag_names` gives the names)."""


@dataclass(frozen=True)
class Leaps(Result):
    __doc__ = f"""One leap from each of many states, :meth:`dsac.Model.leap_many`: arrays of the
    states' broadcast shape.

    Attributes
    ----------
    {_LEAP_DOC.format(kind="ndarray")}
    {_CODES_DOC}
    jacobian : ndarray or None
        Each leap's exact Jacobian [1 and rad], the shape plus (``state_dim``, ``state_dim``)
        (``jacobian=True``; None otherwise).
    """

    theta: np.ndarray
    theta_dot: np.ndarray
    tau: np.ndarray
    climb: np.ndarray
    flight_time: np.ndarray
    stance_time: np.ndarray
    max_lambda_n: np.ndarray
    friction_demand: np.ndarray
    status_codes: np.ndarray
    flag_bits: np.ndarray
    jacobian: np.ndarray | None = field(default=None, compare=False)

    _omit_if_none: ClassVar[tuple[str, ...]] = ("jacobian",)


@dataclass(frozen=True)
class Iteration(Result):
    __doc__ = f"""``n`` consecutive leaps, :meth:`dsac.Model.iterate`: one row per leap, the
    state *after* it (NaN after the first failed leap).

    Attributes
    ----------
    {_LEAP_DOC.format(kind="ndarray")}
    t_release, phase_release : ndarray
        Time of each release since the start [1] (tau = omega t) and the frame phase there
        [rad].
    {_CODES_DOC}
    n_ok : int
        How many leaps ended ok before the first that did not [1].
    status : str
        How the orbit ended [names]: the status of the first leap that failed, "ok" if none
        (:data:`dsac.params.STATUSES`).
    jacobian : ndarray or None
        Each leap's exact Jacobian [1 and rad], n x ``state_dim`` x ``state_dim``, NaN after the
        last ok leap (``jacobian=True``; None otherwise): the Jacobian of P^k along the orbit is
        ``jacobian[k - 1] @ ... @ jacobian[0]``.
    """

    theta: np.ndarray
    theta_dot: np.ndarray
    tau: np.ndarray
    climb: np.ndarray
    flight_time: np.ndarray
    stance_time: np.ndarray
    max_lambda_n: np.ndarray
    friction_demand: np.ndarray
    t_release: np.ndarray
    phase_release: np.ndarray
    status_codes: np.ndarray
    flag_bits: np.ndarray
    n_ok: int
    status: str
    jacobian: np.ndarray | None = field(default=None, compare=False)

    statuses: ClassVar[tuple[str, ...]] = STATUSES
    _omit_if_none: ClassVar[tuple[str, ...]] = ("jacobian",)

    def to_xarray(self):
        """The leaps as an ``xarray.Dataset`` over the dimension ``leap``."""
        names = [f.name for f in fields(self)][:12]
        return self._xarray({k: ("leap",) for k in names})


@dataclass(frozen=True)
class Trajectory(Result):
    """The motion sampled on a uniform time grid, :meth:`dsac.Model.trajectory`.

    Attributes
    ----------
    t : ndarray
        Sample times [1] (tau = omega t since the start).
    theta, theta_dot, phi : ndarray
        Leg angle [rad], d theta / d tau [1] and joint angle [rad] (real frame, or the flipped
        one with ``frame="flipped"``).
    tip_x, tip_y, joint_x, joint_y, body_x, body_y : ndarray
        Positions of the tip, the joint and the body [d_wall] (y with the climb accumulated).
    lambda_n : ndarray
        The normal wall force [(m + M) d_wall omega^2] (NaN in flight).
    leap, stance : ndarray
        Index of the leap a sample belongs to [1]; 1 in stance, 0 in flight [1].
    theta_frame : ndarray
        The leg angle in the flipped frame of the map [rad].
    release_t, release_theta, release_theta_dot : ndarray
        The Poincaré points: time [1], leg angle [rad], d theta / d tau [1] at each release
        (the start first; real frame, or flipped with ``frame="flipped"``).
    climb : ndarray
        Each sampled leap's climb [d_wall].
    sign : ndarray
        (-1)^(flips so far) at each sample [1]: real = sign x flipped for angles and x.
    frame : str
        "real" or "flipped" [names].
    status : str
        How the sampled leaps ended [names]: the status of the first that failed, "ok" if none
        (:data:`dsac.params.STATUSES`).
    """

    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    phi: np.ndarray
    tip_x: np.ndarray
    tip_y: np.ndarray
    joint_x: np.ndarray
    joint_y: np.ndarray
    body_x: np.ndarray
    body_y: np.ndarray
    lambda_n: np.ndarray
    leap: np.ndarray
    stance: np.ndarray
    theta_frame: np.ndarray
    release_t: np.ndarray
    release_theta: np.ndarray
    release_theta_dot: np.ndarray
    climb: np.ndarray
    sign: np.ndarray
    frame: str
    status: str

    statuses: ClassVar[tuple[str, ...]] = STATUSES

    def to_xarray(self):
        """The samples over the dimension ``sample``, the releases over ``release`` and the
        leaps' climbs over ``leaps``, as an ``xarray.Dataset``."""
        names = [f.name for f in fields(self)]
        dims = {k: ("sample",) for k in names[:14] + ["sign"]}
        dims.update({k: ("release",) for k in names[14:17]}, climb=("leaps",))
        return self._xarray(dims)


@dataclass(frozen=True)
class StanceProfile(Result):
    """The wall force along one stance, :meth:`dsac.Model.stance_profile` (docs/MODEL.md §3).

    Attributes
    ----------
    tau : ndarray
        Frame phase [rad] from the landing: the accepted RK steps plus uniform points.
    lambda_n, lambda_t : ndarray
        Normal and tangential wall force [(m + M) d_wall omega^2] (lambda_n <= 0: compression).
    status : str
        How the leap ended [names] (:data:`dsac.params.STATUSES`); the arrays are empty unless
        "ok".
    """

    tau: np.ndarray
    lambda_n: np.ndarray
    lambda_t: np.ndarray
    status: str

    statuses: ClassVar[tuple[str, ...]] = STATUSES


@dataclass(frozen=True)
class WallForce(Result):
    """The wall's force on the robot at one stance state, :meth:`dsac.Model.wall_force`
    (docs/MODEL.md §3).

    Attributes
    ----------
    lambda_n, lambda_t : float
        Normal and tangential wall force [(m + M) d_wall omega^2] (lambda_n <= 0: compression).
    """

    lambda_n: float
    lambda_t: float


__all__ = ["FAMILY", "Result", "plain", "LeapResult", "MapResult", "Leaps", "Iteration",
           "Trajectory", "StanceProfile", "WallForce"]
