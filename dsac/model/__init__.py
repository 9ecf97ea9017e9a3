"""The public API over the numba kernels, and the one reader of their outputs: one leap, N
leaps, trajectories, the wall force along a stance. Newton's settings are declared once in
:mod:`.newton` (:class:`~.newton.NewtonOptions`); the analysis layer's own entries to the
kernels (a search over many starts, the Jacobian of P^k, a Lyapunov exponent along given points)
are :mod:`._plumbing`, not the user's.

>>> from dsac import Model
>>> m = Model()                       # Table I, docs/MODEL.md's default reading, release "paper"
>>> r = m.leap(-0.3874, 0.3713)
>>> round(r.climb, 7), r.status
(0.7731509, 'ok')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .. import kernels as K
from ..params import (
    FLAGS,
    MAX_TRAJECTORY_BYTES,
    STATE,
    STATUS,
    STATUSES,
    Options,
    ParameterError,
    Params,
    Physical,
    Reading,
    check_state,
    flag_names,
    gamma_from_omega,
    omega_from_gamma,
    pack,
    setting,
    state_value,
)
from ..results import (
    Iteration,
    LeapResult,
    Leaps,
    MapResult,
    StanceProfile,
    Trajectory,
    WallForce,
)
from .newton import NEWTON, NewtonOptions, NewtonResult, jacobian_code, newton_result


def _step(step: float) -> float:
    return setting("newton", "step", step)


def _release_state(theta: Any, theta_dot: Any, tau: Any) -> tuple[float, float, float]:
    """(theta, theta', tau) checked against the state domain :data:`dsac.params.STATE` (not
    finite: the leap's status nonfinite)."""
    return tuple(state_value(spec, x) for spec, x in  # type: ignore[return-value]
                 zip(STATE.values(), (theta, theta_dot, tau), strict=True))


@dataclass(frozen=True)
class Model:
    """One DSAC: nondimensional parameters, a model reading and solver options.

    ``Model.from_physical(Physical(...), A=...)`` builds one from footnote 1's SI set. Every
    method checks its arguments before any work: a count, tolerance or step outside its range
    (:data:`dsac.params.SETTINGS`), a state of another length than the map's or a finite one
    outside the domain :data:`dsac.params.STATE`, is a one-line ParameterError naming it.
    """

    params: Params = field(default_factory=Params)
    reading: Reading = field(default_factory=Reading)
    options: Options = field(default_factory=Options)
    physical: Physical | None = None

    def __post_init__(self) -> None:
        for name, kind in (("params", Params), ("reading", Reading), ("options", Options),
                           ("physical", Physical)):
            v = getattr(self, name)
            if not isinstance(v, kind) and not (name == "physical" and v is None):
                raise ParameterError(f"{name} = {v!r} is not allowed; give a dsac.{kind.__name__}"
                                     + (" or None" if name == "physical" else ""))
        q = K.build_table(pack(self.params, self.reading, self.options))
        object.__setattr__(self, "_q", q)

    # -- construction ---------------------------------------------------------------------
    @classmethod
    def from_physical(cls, physical: Physical, A: float = 0.8, reading: Reading | None = None,
                      options: Options | None = None) -> Model:
        """The model of a physical robot: ``physical``'s SI masses, lengths, inertias, omega, g
        and d_wall (footnote 1's set by default) made nondimensional (:meth:`Physical.to_params`:
        m_s, L_s, l_s, J_Ls, leg_com, J_Bs, gamma), with the joint amplitude ``A`` (rad) and
        the reading and options given (defaults otherwise); ``physical`` is kept for the SI
        units of the results (climb speed in m/s)."""
        if not isinstance(physical, Physical):
            raise ParameterError(f"physical = {physical!r} is not allowed; give a dsac.Physical")
        return cls(physical.to_params(A), reading or Reading(), options or Options(), physical)

    def replace(self, **kw: Any) -> Model:
        """A copy with some parameters, reading fields or options changed (by name).

        ``omega`` (rad/s) is accepted and converted to ``gamma`` with the physical set's g and
        d_wall (footnote 1's if none is attached).
        """
        pk, rk, ok = {}, {}, {}
        phys = self.physical
        for k, v in kw.items():
            if k == "omega":
                phys = (phys or Physical()).replace(omega=v)
                pk["gamma"] = gamma_from_omega(phys.omega, phys.g, phys.d_wall)
            elif k in Params.__dataclass_fields__:
                pk[k] = v
            elif k in Reading.__dataclass_fields__:
                rk[k] = v
            elif k in Options.__dataclass_fields__:
                ok[k] = v
            else:
                names = ["omega", *(f.name for c in (Params, Reading, Options) for f in fields(c))]
                raise ParameterError(f"{k} = {v!r}: not a model field; allowed: "
                                     f"{', '.join(names)}")
        # frozen, so an unchanged part is shared, not re-validated (a sweep builds a Model per cell)
        return Model(self.params.replace(**pk) if pk else self.params,
                     self.reading.replace(**rk) if rk else self.reading,
                     self.options.replace(**ok) if ok else self.options, phys)

    @property
    def q(self) -> np.ndarray:
        """The kernel parameter vector (read-only copy)."""
        return self._q.copy()  # type: ignore[attr-defined]

    @property
    def state_dim(self) -> int:
        """2 for release "paper" (theta, theta'), 3 for "contact" (theta, theta', tau)."""
        return 2 if self.reading.release == "paper" else 3

    @property
    def omega(self) -> float:
        """Drive frequency in rad/s implied by gamma and the physical set's g and d_wall."""
        phys = self.physical or Physical()
        return omega_from_gamma(self.params.gamma, phys.g, phys.d_wall)

    def describe(self) -> dict[str, Any]:
        """Everything that defines the numbers: for NetCDF attributes and JSON output."""
        d: dict[str, Any] = {}
        d.update(self.params.as_dict())
        d.update(self.reading.as_dict())
        d.update(self.options.as_dict())
        return d

    # -- one leap ------------------------------------------------------------------------
    def leap(self, theta: float, theta_dot: float, tau: float = 0.0,
             jacobian: bool = False) -> LeapResult:
        """One Poincaré map from a release at frame phase ``tau`` (docs/MODEL.md §6).

        ``jacobian=True``: the result also carries the map's exact Jacobian
        (:mod:`dsac.kernels.jacobian`), ``state_dim`` x ``state_dim``: d(theta, theta')/d(theta,
        theta') at tau = 0 for release "paper", d(theta, theta', tau)/d(theta, theta', tau) for
        "contact". The leap itself is the same, bit for bit.
        """
        args = (*_release_state(theta, theta_dot, tau), self._q)
        jac = None
        if jacobian:
            out, J = K.leap_jacobian_kernel(*args)  # type: ignore[attr-defined]
            d = self.state_dim
            jac = J[:d, :d].copy()
        else:
            out = K.leap_kernel(*args)  # type: ignore[attr-defined]
        # out: K.LEAP_KERNEL_FIELDS in order (a plain tuple: a named one costs a Python
        # constructor call per leap); status and flags are codes
        (th, thd, ta, climb, flight_time, stance_time, max_lambda_n, friction_demand, status,
         flags) = out
        return LeapResult(th, thd, ta, climb, flight_time, stance_time, max_lambda_n,
                          friction_demand, STATUSES[status], tuple(flag_names(flags)), jac)

    def map(self, z: np.ndarray) -> MapResult:
        """P(z) as an array of the map's dimension: a :class:`MapResult` (P(z), climb, status).

        For release "paper" z = (theta, theta'), tau = 0; for "contact" z = (theta, theta', tau).
        A failed leap gives NaNs with its status; a ``z`` of another length, or outside
        the state domain (:data:`dsac.params.STATE`), is a ParameterError.
        """
        z = self._state(z)
        tau = float(z[2]) if z.size > 2 else 0.0
        th, thd, ta, climb, st = K.map_kernel(float(z[0]), float(z[1]), tau, self._q)  # type: ignore
        pz = np.array([th, thd]) if self.state_dim == 2 else np.array([th, thd, ta])
        return MapResult(pz, climb, STATUSES[st])

    def leap_many(self, theta: Any, theta_dot: Any, tau: Any = 0.0,
                  jacobian: bool = False) -> Leaps:
        """One leap from each of many states in one numba call (no Python per leap).

        ``theta``, ``theta_dot`` and ``tau`` are broadcast against each other (any shapes
        numpy can broadcast); the :class:`~dsac.results.Leaps` arrays have that shape: the
        first eight of ``K.LEAP_FIELDS`` (theta ... friction_demand), ``status_codes`` (codes of
        ``STATUSES``) and ``flag_bits`` (bits of ``FLAGS``). Equal, bit for bit, to :meth:`leap`
        on each state. ``jacobian=True`` adds ``jacobian``, the shape plus (``state_dim``,
        ``state_dim``): each leap's exact Jacobian (:meth:`leap`).
        """
        try:
            th, thd, ta = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                for x in (theta, theta_dot, tau)))
        except ValueError as e:
            raise ParameterError(f"theta, theta_dot and tau cannot be broadcast together: {e}"
                                 ) from None
        for spec, x in zip(STATE.values(), (th, thd, ta), strict=True):
            bad = np.abs(x) > spec.hi  # not finite: status nonfinite
            if bad.any():
                raise ParameterError(f"{spec.name} = {float(x[bad].flat[0]):g} (at index "
                                     f"{np.argwhere(bad)[0].tolist()}) is out of range; allowed "
                                     f"{spec.range_text()}")
        shape = th.shape
        args = (np.ascontiguousarray(th).ravel(), np.ascontiguousarray(thd).ravel(),
                np.ascontiguousarray(ta).ravel(), self._q)
        if jacobian:
            vals, status, flags, jac = K.leap_many_jacobian_kernel(*args)  # type: ignore
        else:
            vals, status, flags = K.leap_many_kernel(*args)  # type: ignore[attr-defined]
        d = self.state_dim
        return Leaps(*(vals[:, i].reshape(shape) for i in range(8)), status.reshape(shape),
                     flags.reshape(shape), np.ascontiguousarray(jac[:, :d, :d]).reshape(
                         *shape, d, d) if jacobian else None)

    # -- fixed points, Jacobians, Lyapunov exponents (docs/MODEL.md §8) -------------------
    def _state(self, z: Any, name: str = "z") -> np.ndarray:
        return check_state(z, self.state_dim, name)

    def _avoid(self, avoid: Any) -> np.ndarray:
        return check_state(avoid, self.state_dim, "avoid", nonfinite=False)  # NaN: no point

    def newton(self, z: Any, period: int = 1, jacobian: str = NEWTON.jacobian,
               step: float = NEWTON.step, tol: float = NEWTON.tol,
               max_iter: int = NEWTON.max_iter, same_point: float = NEWTON.same_point,
               avoid: Any = None, avoid_tol: float = 0.0) -> NewtonResult:
        """Safeguarded Newton for a fixed point of ``P^period`` from ``z``, then the orbit's
        minimal period (the smallest divisor d of ``period`` with ``|P^d(z) - z| <=
        same_point``; none when ``same_point <= 0``), z polished on P^d -- all in one numba call
        (:func:`dsac.kernels.newton.newton_kernel`). ``avoid``, ``avoid_tol``: a known fixed point
        of P^period; an iterate within ``avoid_tol`` of it ends the search, status
        "reached_avoid". ``jacobian`` "exact" (the product of the
        exact one-leap Jacobians), "forward" or "central" (differences with ``step``). Never
        raises on a physical failure: ``status`` tells; an argument outside its range
        (:data:`dsac.params.SETTINGS` ``"newton"``) is a ParameterError. The defaults are
        :data:`~dsac.model.newton.NEWTON`'s; the result a :class:`~.newton.NewtonResult`."""
        period = setting("newton", "period", period)
        o = NewtonOptions(tol, max_iter, same_point, jacobian, step)
        avoid_tol = setting("newton", "avoid_tol", avoid_tol)
        z0 = self._state(z)
        out = K.newton_kernel(  # type: ignore[attr-defined]
            z0, period, self._q, o.code, o.step, o.tol, o.max_iter, o.same_point,
            z0 if avoid is None else self._avoid(avoid), avoid_tol)
        return newton_result(out)

    def lyapunov(self, z: Any, n: int, n_transient: int = 0, jacobian: str = "exact",
                 step: float = 1e-7) -> float:
        """Largest Lyapunov exponent (per leap) on the orbit from ``z``: ``n_transient + 1``
        leaps, then one tangent vector through the one-leap Jacobians at the next ``n`` points,
        renormalised each leap (one numba call). NaN when the orbit ends first."""
        n = setting("lyapunov", "n", n)
        n_transient = setting("lyapunov", "n_transient", n_transient)
        lam, _st = K.lyapunov_kernel(self._state(z), self._q, n, n_transient,  # type: ignore[attr-defined]
                                     jacobian_code(jacobian), _step(step))
        return float(lam)

    # -- the wall force --------------------------------------------------------------------
    def stance_profile(self, z: Any, n: int = 120) -> StanceProfile:
        """The wall force along the stance of the leap from ``z`` (docs/MODEL.md §3).

        ``z`` is (theta, theta') released at tau = 0 or (theta, theta', tau). A
        :class:`~dsac.results.StanceProfile`: ``tau`` (frame phase, from the landing),
        ``lambda_n``, ``lambda_t`` at the accepted RK steps plus ``n`` uniform points (quintic
        Hermite between steps), and the leap's ``status``; empty arrays when the leap fails.
        """
        z = np.asarray(z, dtype=float).ravel()
        z = check_state(z, 3 if z.size == 3 else 2)
        n = setting("Model.stance_profile", "n", n)
        tau0 = float(z[2]) if z.size > 2 else 0.0
        rec = np.empty((K.REC_ROWS, 4))
        r = K._leap(float(z[0]), float(z[1]), tau0, self._q, rec)  # type: ignore[attr-defined]
        nrec = int(r.n_rec)
        if r.status != STATUS["ok"] or nrec < 1:
            empty = np.array([])
            return StanceProfile(empty, empty, empty, STATUSES[r.status])
        ts = rec[:nrec, 0]
        grid = np.unique(np.concatenate([ts, np.linspace(ts[0], ts[-1], n)])) if nrec > 1 else ts
        lam, lt = K.record_forces(grid, rec, nrec, self._q)  # type: ignore[attr-defined]
        return StanceProfile(grid, lam, lt, "ok")

    def wall_force(self, tau: float, theta: float, theta_dot: float) -> WallForce:
        """The wall's force on the robot in stance at (tau, theta, theta') (docs/MODEL.md §3): a
        :class:`~dsac.results.WallForce`, ``lambda_n`` (<= 0 is compression) and ``lambda_t``.
        At tau = 2 pi and the state after a leap: the force at the paper's release."""
        theta, theta_dot, tau = _release_state(theta, theta_dot, tau)
        lam, lt = K.stance_force(tau, theta, theta_dot, self._q)  # type: ignore
        return WallForce(float(lam), float(lt))

    # -- N leaps ---------------------------------------------------------------------------
    def iterate(self, theta: float, theta_dot: float, tau: float = 0.0, n: int = 100,
                jacobian: bool = False) -> Iteration:
        """N leaps without Python in the loop: an :class:`~dsac.results.Iteration`, arrays of
        every leap output.

        ``K.LEAP_FIELDS`` plus ``status_codes`` (codes of ``STATUSES``), ``flag_bits`` (bits of
        ``FLAGS``), ``n_ok`` and ``status`` (the first failed leap's, "ok" if none). The state
        arrays hold the state *after* each leap.
        ``jacobian=True`` adds ``jacobian`` (n x ``state_dim`` x ``state_dim``): each leap's
        exact Jacobian (:meth:`leap`), NaN after the last ok leap; the Jacobian of P^k along the
        orbit is ``jacobian[k - 1] @ ... @ jacobian[0]``.
        """
        n = setting("Model.iterate", "n", n)
        args = (*_release_state(theta, theta_dot, tau), self._q, n)
        if jacobian:
            vals, status, flags, n_ok, jac = K.iterate_jacobian_kernel(*args)  # type: ignore
        else:
            vals, status, flags, n_ok = K.iterate_kernel(*args)  # type: ignore[attr-defined]
        d, n_ok = self.state_dim, int(n_ok)
        return Iteration(*(vals[:, i] for i in range(len(K.LEAP_FIELDS))), status, flags, n_ok,
                         "ok" if n_ok == n else STATUSES[int(status[n_ok])],
                         np.ascontiguousarray(jac[:, :d, :d]) if jacobian else None)

    def trajectory(self, theta: float, theta_dot: float, tau: float = 0.0, n_leaps: int = 1,
                   dt: float = 0.01, frame: str = "real") -> Trajectory:
        """The motion sampled on a uniform real-time grid ``t = k dt`` across ``n_leaps`` leaps.

        A :class:`~dsac.results.Trajectory`: the ``K.TRAJ_FIELDS``, real-frame angles and
        positions (x of tip, joint, body; y with the climb accumulated), ``lambda_n`` (NaN in
        flight), ``leap`` index, ``stance`` (1 in stance), ``theta_frame`` (the flipped frame's
        theta); ``release_t``, ``release_theta``, ``release_theta_dot``, the Poincaré points
        (real frame) at each release; ``climb``, ``sign``, ``frame`` and ``status``.

        ``frame="flipped"`` returns angles and x positions in the flipped frame of docs/MODEL.md §5
        instead (the robot always leaps from the right wall to the left; y is unchanged).
        """
        dt = setting("Model.trajectory", "dt", dt)
        n_leaps = setting("Model.trajectory", "n_leaps", n_leaps)
        if frame not in ("real", "flipped"):
            raise ParameterError(f"frame = {frame!r} is not allowed; choose 'real' or 'flipped'")
        theta, theta_dot, tau = _release_state(theta, theta_dot, tau)
        it = self.iterate(theta, theta_dot, tau, n_leaps)
        n_ok = it.n_ok
        total = float(it.t_release[n_ok - 1]) if n_ok else 0.0
        # the samples' memory is known once the leaps are: checked before it is taken
        need = (total / dt + 1.0 if n_ok else 0.0) * K.N_TRAJ_FIELDS * 8  # a float: no overflow
        if need > MAX_TRAJECTORY_BYTES:
            raise ParameterError(
                f"dt = {dt:g}: the samples of {n_ok} leaps lasting tau = {total:.4g} take "
                f"{need / 2**30:.3g} GiB; allowed: at most {MAX_TRAJECTORY_BYTES / 2**30:g} GiB "
                f"(dt >= {total * K.N_TRAJ_FIELDS * 8 / MAX_TRAJECTORY_BYTES:.3g}, "
                "or fewer n_leaps)")
        m = int(math.floor(total / dt)) + 1 if n_ok else 0
        out = np.full((max(m, 1), K.N_TRAJ_FIELDS), np.nan)
        rows = K.sample_kernel(theta, theta_dot, tau, self._q, n_ok, dt, out)  # type: ignore
        out = out[:rows]
        res = {name: out[:, i] for i, name in enumerate(K.TRAJ_FIELDS)}
        # flips so far: leap index during its flight, one more during its stance
        res["sign"] = (-1.0) ** (res["leap"] + res["stance"])
        # the Poincaré points: the map's (flipped) frame; real: every other one mirrored
        flip = (-1.0) ** np.arange(1, n_ok + 1) if frame == "real" else 1.0
        if frame == "flipped":
            for key in ("theta", "theta_dot", "phi", "tip_x", "joint_x", "body_x"):
                res[key] = res["sign"] * res[key]
        return Trajectory(**res, release_t=np.concatenate([[0.0], it.t_release[:n_ok]]),
                          release_theta=np.concatenate([[theta], flip * it.theta[:n_ok]]),
                          release_theta_dot=np.concatenate([[theta_dot],
                                                            flip * it.theta_dot[:n_ok]]),
                          climb=it.climb[:n_ok], frame=frame, status=it.status)


__all__ = ["Model", "LeapResult", "MapResult", "Leaps", "Iteration", "Trajectory",
           "StanceProfile", "NewtonResult", "Params", "Reading", "Options", "Physical",
           "STATUSES", "FLAGS"]
