"""The closest analogue of the paper's Fig. 6 in this model family: the torus of leg_com 0.55.

With the leg's centre of mass at 0.55 L from the tip (J_Bs = 0, release eq. (3), A = 0.8, no
scale) the period-1 gait loses stability by a Neimark-Sacker bifurcation near 42.3 rad/s
(docs/REPRODUCTION.md §8): past it the attractor is an invariant curve (quasi-periodic motion)
that locks to a period-5 orbit at higher omega. :func:`analogue_dataset` computes, at each
omega, the attractor's Poincaré points after a long transient, its period (0: none to
:data:`PERIOD_TOL`), the unstable period-1 point and its multipliers, a Welch spectrum, the
flags its leaps raise and the wall's normal force over its stances. Those gaits need the wall
to pull (lambda_n >= 0 in stance: ``tension_landing`` / ``tension_stance``); the figure
(:func:`dsac.plots.reproduction.fig_torus_analogue`) says so, beside the paper's figures.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from ..analysis import detect_period, friction_demand, orbit, power_spectrum, preferred_p1
from ..analysis import resample_psd as _resample
from ..params import FLAGS, Reading
from .setups import Setup

#: the setup: the search's grid point with the torus (docs/REPRODUCTION.md §6, §8)
ANALOGUE = Setup("leg_com 0.55 torus", Reading(), 1.0, 1.0, leg_com=0.55, J_Bs=0.0,
                 note="the closest analogue of Fig. 6 (a torus of the P1, not of a P2)")
#: the invariant curve and the locked orbit (rad/s, the paper's omega; A = 0.8)
ANALOGUE_OMEGAS = (47.0, 55.0)
#: leaps dropped: the attractor is marginal (|lambda| - 1 ~ 1e-3, locking Lyapunov ~ -1e-3 per
#: leap), so a few thousand leaps are not enough to settle on it
N_TRANSIENT = 20000
N_KEEP = 2000
#: stances whose wall force is sampled (the last ones of the kept orbit)
N_FORCES = 1000
#: a kept orbit is periodic when it repeats to this (max norm)
PERIOD_TOL = 1e-6
#: the spectrum's axis (drive-frequency units) and its sampled leaps
FREQ = np.linspace(0.0, 8.0, 257)
SPECTRUM_LEAPS = 512


def _forces(model, pts: np.ndarray) -> tuple[float, int]:
    """(largest lambda_n over the stances from ``pts``, stances where lambda_n >= 0)."""
    top, pulled = -math.inf, 0
    for z in pts:
        lam = model.stance_profile(np.asarray(z, dtype=float)).lambda_n
        if lam.size:
            top = max(top, float(np.max(lam)))
            pulled += int(np.any(lam >= 0.0))
    return top, pulled


def analogue_dataset(omegas: Sequence[float] = ANALOGUE_OMEGAS, A: float = 0.8,
                     n_transient: int = N_TRANSIENT, n_keep: int = N_KEEP,
                     n_forces: int = N_FORCES, setup: Setup = ANALOGUE,
                     progress: Callable[[str], None] | None = None):
    """The attractors of ``setup`` at ``omegas`` (rad/s) and amplitude ``A`` (rad): an
    ``xarray.Dataset`` with dims ``omega``, ``map`` (kept Poincaré points, map frame),
    ``freq`` (drive-frequency units) and ``multiplier``; no wall-clock time in it."""
    import xarray as xr

    W = [float(w) for w in omegas]
    th = np.full((len(W), int(n_keep)), np.nan)
    td = np.full_like(th, np.nan)
    psd = np.full((len(W), FREQ.size), np.nan)
    mods = np.full((len(W), 2), np.nan)
    args = np.full_like(mods, np.nan)
    p1 = np.full((len(W), 2), np.nan)
    per, n_ok = np.zeros(len(W), np.int16), np.zeros(len(W), np.int32)
    top, pulled, need = np.full(len(W), np.nan), np.zeros(len(W), np.int32), np.full(len(W), np.nan)
    status, flags = [], []
    for i, w in enumerate(W):
        m = setup.model(A=A, omega=w)
        fp = preferred_p1(m)
        if fp is not None:
            p1[i] = fp.z[:2]
            lam = np.asarray(fp.multipliers)[:2]
            mods[i], args[i] = np.abs(lam), np.degrees(np.abs(np.angle(lam)))
        r = orbit(m, n_maps=int(n_keep), n_transient=int(n_transient))
        k = len(r.theta)
        th[i, :k], td[i, :k] = r.theta, r.theta_dot
        status.append(str(r.status))
        n_ok[i] = r.n_ok
        if k == 0:
            flags.append("")
            continue
        pts = np.column_stack([r.theta, r.theta_dot])
        per[i] = int(detect_period(pts, tol=PERIOD_TOL, max_period=64))
        raised: set[str] = set()
        for z in np.unique(np.round(pts[-n_forces:], 9), axis=0):
            raised.update(m.leap(float(z[0]), float(z[1]), 0.0).flags)
        flags.append(" ".join(f for f in FLAGS if f in raised))
        top[i], pulled[i] = _forces(m, pts[-n_forces:])
        kept = pts[-per[i]:] if per[i] else pts[-n_forces:]
        need[i] = friction_demand(m, kept).friction_demand
        sp = power_spectrum(m, pts[-1], n_leaps=SPECTRUM_LEAPS, n_transient=0)
        if sp.status == "ok":
            psd[i] = _resample(np.asarray(sp.freq), np.asarray(sp.psd), FREQ)
        if progress:
            progress(f"analogue omega {w:g}: {status[-1]}, period {per[i]}, max lambda_n "
                     f"{top[i]:+.4f}, {pulled[i]} of {min(n_forces, k)} stances pulled")
    ds = xr.Dataset(
        {"theta": (("omega", "map"), th, {"units": "rad", "long_name": "theta at release "
                                          "on the attractor (map frame)"}),
         "theta_dot": (("omega", "map"), td, {"units": "1", "long_name": "d theta / d tau at "
                                              "release on the attractor"}),
         "period": ("omega", per, {"units": "1", "long_name": f"period of the kept orbit to "
                                   f"{PERIOD_TOL:g} (0: none, quasi-periodic)"}),
         "orbit_status": ("omega", np.array(status, dtype=object),
                          {"long_name": "status of the orbit's last leap"}),
         "orbit_n_ok": ("omega", n_ok, {"units": "1", "long_name": "ok leaps, transient too"}),
         "p1_theta": ("omega", p1[:, 0], {"units": "rad", "long_name": "period-1 point theta"}),
         "p1_theta_dot": ("omega", p1[:, 1], {"units": "1", "long_name": "period-1 theta'"}),
         "p1_modulus": (("omega", "multiplier"), mods,
                        {"units": "1", "long_name": "moduli of the period-1 multipliers"}),
         "p1_angle": (("omega", "multiplier"), args,
                      {"units": "degree", "long_name": "|arg| of the period-1 multipliers"}),
         "psd": (("omega", "freq"), psd, {"units": "rad2", "long_name": "Welch PSD of theta "
                                          "(flipped frame) on the attractor"}),
         "max_lambda_n": ("omega", top, {"units": "1", "long_name": "largest normal wall force "
                                         "lambda_n over the sampled stances (>= 0: pulls)"}),
         "pulled_stances": ("omega", pulled, {"units": "1", "long_name": "sampled stances "
                                              "with lambda_n >= 0 somewhere"}),
         "friction_demand": ("omega", need, {"units": "1", "long_name": "max |lambda_t| / "
                                             "|lambda_n| (inf: the wall pulls)"}),
         "flags": ("omega", np.array(flags, dtype=object),
                   {"long_name": "flags raised by the attractor's leaps (docs/MODEL.md §7)"})},
        coords={"omega": ("omega", np.array(W), {"units": "rad s-1"}),
                "freq": ("freq", FREQ, {"units": "1", "long_name": "frequency / (omega/2 pi)"})},
        attrs={"title": "leg_com 0.55 torus: the closest analogue of the paper's Fig. 6",
               "setup": str(setup.describe()), "A": float(A), "n_transient": int(n_transient),
               "n_keep": int(n_keep), "n_forces": int(n_forces)})
    return ds


__all__ = ["ANALOGUE", "ANALOGUE_OMEGAS", "N_TRANSIENT", "N_KEEP", "N_FORCES", "PERIOD_TOL",
           "FREQ", "analogue_dataset"]
