"""Jacobians of the Poincaré map and its powers by finite differences, and the least stable
direction of a fixed point (the eigenvector its unstable manifold leaves along)."""

from __future__ import annotations

import math

import numpy as np

from ..model import _plumbing
from ..model.newton import NEWTON, MapJacobian
from ..params import ParameterError, check_state, setting
from .maps import diff, iterate_map, power_map


def map_jacobian(model, z, period: int = 1, jacobian: str = NEWTON.jacobian,
                 step: float = NEWTON.step) -> MapJacobian:
    """``P^period(z)`` and its Jacobian ``dP^period/dz`` at ``z``, a :class:`MapJacobian`, in
    one numba call as Newton forms it (``jacobian`` "exact": the product of the exact one-leap
    Jacobians; "forward" or "central": differences with ``step``); NaNs when a leap fails,
    its ``status`` says which."""
    return _plumbing.map_jacobian(model, z, period, jacobian, step)


def jacobian(model, z, period: int = 1, method: str = "central", step: float = 1e-6,
             chain: bool = False) -> np.ndarray:
    """Jacobian ``dP^k/dz`` at ``z`` by finite differences.

    ``method`` "central" (default, error O(step^2)) or "forward" (the paper's, O(step)).
    ``chain=True`` builds it as the product of the one-leap Jacobians along the orbit
    (``J(z_{k-1}) ... J(z_0)``), which stays accurate for long unstable orbits. A perturbed
    leap that fails falls back to the one-sided difference on the other side; NaNs when both do.
    """
    if method not in ("central", "forward"):
        raise ParameterError(f"method = {method!r} is not allowed; choose 'central' or "
                             "'forward'")
    step = setting("newton", "step", step)
    period = setting("newton", "period", period)
    z = check_state(z, model.state_dim)
    if chain and period > 1:
        states, _c, _st, n_ok = iterate_map(model, z, period - 1)
        pts = [z] + [states[i] for i in range(period - 1)]
        if n_ok < period - 1:
            return np.full((z.size, z.size), math.nan)
        out = np.eye(z.size)
        for p in pts:
            out = jacobian(model, p, 1, method, step) @ out
        return out
    dim = z.size
    jac = np.empty((dim, dim))
    base = None
    if method == "forward":
        base, _c, st = power_map(model, z, period)
        if st != 0:
            return np.full((dim, dim), math.nan)
    for j in range(dim):
        dz = np.zeros(dim)
        dz[j] = step
        fp, _c, sp = power_map(model, z + dz, period)
        if method == "central":
            fm, _c, sm = power_map(model, z - dz, period)
            if sp == 0 and sm == 0:
                jac[:, j] = diff(fp, fm) / (2.0 * step)
                continue
            if base is None:
                base, _c, st = power_map(model, z, period)
                if st != 0:
                    return np.full((dim, dim), math.nan)
            if sp == 0:
                jac[:, j] = diff(fp, base) / step
            elif sm == 0:
                jac[:, j] = diff(base, fm) / step
            else:
                jac[:, j] = math.nan
        else:
            jac[:, j] = diff(fp, base) / step if sp == 0 else math.nan
    return jac


def orbit_jacobians(model, orbit: np.ndarray, method: str = "central",
                    step: float = 1e-6) -> list[np.ndarray]:
    """One-leap Jacobians at each point of an orbit (for multipliers as their product)."""
    return [jacobian(model, p, 1, method, step) for p in np.atleast_2d(orbit)]


def leap_jacobian(model, z: np.ndarray, pz: np.ndarray, step: float = 1e-7) -> np.ndarray | None:
    """One-leap Jacobian at ``z`` by forward differences against the known ``pz = P(z)`` (a
    point of an orbit), backward where the forward leap fails; None when both fail.
    Cheaper than :func:`jacobian` along an orbit: ``P(z)`` is not computed again."""
    dim = z.size
    jac = np.empty((dim, dim))
    for j in range(dim):
        dz = np.zeros(dim)
        dz[j] = step
        fp, _c, st = model.map(z + dz)
        if st != 0:
            fm, _c, st = model.map(z - dz)
            if st != 0:
                return None
            jac[:, j] = diff(pz, fm) / step
        else:
            jac[:, j] = diff(fp, pz) / step
    return jac


def multipliers(jac: np.ndarray) -> np.ndarray:
    """The eigenvalues of a map's Jacobian (complex), largest modulus first (a complex pair:
    positive imaginary part first). 2 x 2 (release "paper"): the closed form, ~5x cheaper than
    LAPACK's dgeev at this size (the call's set-up dominates: ~8 us of a ~30 us fixed-point
    solve), each root to a few ulps (the real pair from the stable quadratic formula, the
    discriminant from (a - d)^2 / 4 + b c so that it does not cancel); 3 x 3: numpy's."""
    if jac.shape != (2, 2):
        mult = np.linalg.eigvals(jac).astype(complex)
        return mult[np.argsort(-np.abs(mult), kind="stable")]
    a, b, c, d = float(jac[0, 0]), float(jac[0, 1]), float(jac[1, 0]), float(jac[1, 1])
    h = 0.5 * (a + d)
    e = 0.5 * (a - d)
    disc = e * e + b * c
    if not math.isfinite(disc):
        return np.array([complex(math.nan, 0.0)] * 2)
    if disc < 0.0:
        s = math.sqrt(-disc)
        return np.array([complex(h, s), complex(h, -s)])
    big = h + math.copysign(math.sqrt(disc), h)
    small = (a * d - b * c) / big if big != 0.0 else 0.0
    return np.array([complex(big, 0.0), complex(small, 0.0)])


def least_stable_direction(jac: np.ndarray, multiplier: complex | None = None) -> np.ndarray:
    """Unit real part of the eigenvector of ``jac`` for its largest-modulus eigenvalue (or, given
    ``multiplier``, for the eigenvalue closest to it): where an unstable point is left from."""
    w, v = np.linalg.eig(jac)
    i = int(np.argmax(np.abs(w))) if multiplier is None else int(np.argmin(np.abs(w - multiplier)))
    vec = np.real(v[:, i])
    return vec / max(float(np.linalg.norm(vec)), 1e-300)


__all__ = ["map_jacobian", "jacobian", "orbit_jacobians", "leap_jacobian", "multipliers",
           "least_stable_direction"]
