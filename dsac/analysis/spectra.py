"""Power spectra of the leg angle on the attractor (the paper's Figs. 5, 6 and 9).

theta(t) is sampled uniformly in time (not at the Poincaré section) by
:meth:`dsac.Model.trajectory` after a transient, and its power spectral density estimated with
``scipy.signal.welch`` and a Hamming window, as in the paper. Frequencies are in units of the
drive frequency omega (one leap lasts half a drive period, so the leap frequency is 2).

Which theta: the paper's phase plots include the flip (its Fig. 2), and its spectra gain "a
frequency with half of the fundamental" at the first period doubling. That holds for theta in
the flipped frame (default ``frame="flipped"``): period 1 -> lines 2, 4, ...; period 2 adds 1.
In the real frame a period-1 gait already repeats only every two leaps (fundamental 1, odd
harmonics, theta(t + pi) = -theta(t)) and a period-2 orbit adds even harmonics, no
subharmonic (see :func:`power_spectrum`).

>>> import numpy as np
>>> t = np.arange(4096) * (2 * np.pi / 64)
>>> s = signal_spectrum(np.sin(t) + 0.3 * np.sin(0.5 * t), 2 * np.pi / 64)
>>> [round(f, 2) for f in s.peaks[:2]]
[1.0, 0.5]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..params import SETTINGS, STATUSES, ParameterError, setting
from ..results import Result
from .fixed_points import attractor_start
from .maps import TWO_PI, iterate_map, status_name

#: the fewest samples of theta(t) a spectrum is estimated from (Welch: 5 frequency bins);
#: fewer end with status "too_few_samples" and empty arrays. Under the paper release a leap
#: lasts half a drive period: 2 leaps at 8 samples per drive period give 8 samples.
MIN_SAMPLES = 8
#: the fewest samples per drive period: the Nyquist frequency (half of it, in drive units)
#: lies above the leap frequency 2 (the lower end of the setting's range in the table)
MIN_SAMPLES_PER_DRIVE_PERIOD = SETTINGS["spectrum"]["samples_per_drive_period"].lo
#: the statuses of a :class:`PowerSpectrum`: a leap's, or too few samples for a spectrum
SPECTRUM_STATUSES = (*STATUSES, "too_few_samples")

_SPECTRUM_DOC = """freq : ndarray
        Frequencies [1], in units of the drive frequency (1 is omega / 2 pi).
    psd : ndarray
        The one-sided power spectral density [{unit} per unit of freq]: its integral over
        ``freq`` is the signal's variance [{unit}].
    nperseg : int
        Samples per Welch segment [1].
    peaks : tuple of float
        Frequencies of the strongest peaks [1], strongest first."""


@dataclass(frozen=True)
class SignalSpectrum(Result):
    __doc__ = f"""The Welch spectrum of a sampled signal, :func:`signal_spectrum`.

    Attributes
    ----------
    {_SPECTRUM_DOC.format(unit="the signal's unit squared")}
    """

    freq: np.ndarray
    psd: np.ndarray
    nperseg: int
    peaks: tuple[float, ...]

    def to_xarray(self):
        """The spectrum as an ``xarray.Dataset`` over the dimension ``freq``."""
        return self._xarray({"freq": ("freq",), "psd": ("freq",)})


@dataclass(frozen=True)
class PowerSpectrum(SignalSpectrum):
    __doc__ = f"""The spectrum of the leg angle theta(t) on the attractor, :func:`power_spectrum`.

    Attributes
    ----------
    {_SPECTRUM_DOC.format(unit="rad^2")}
    theta : ndarray
        The sampled signal [rad].
    t : ndarray
        Its sample times [1] (tau = omega t, from the first sample).
    dt : float
        The sample step [1] (tau).
    n_leaps : int
        Leaps sampled [1] (fewer than asked when the orbit ended).
    status : str
        How the orbit ended [names] (:data:`SPECTRUM_STATUSES`: a leap status, or
        "too_few_samples" with empty arrays).
    release_theta : ndarray
        The real-frame Poincaré points' theta [rad].
    frame : str
        The frame of theta [names]: "flipped" or "real".
    """

    theta: np.ndarray
    t: np.ndarray
    dt: float
    n_leaps: int
    status: str
    release_theta: np.ndarray
    frame: str

    statuses: ClassVar[tuple[str, ...]] = SPECTRUM_STATUSES


def find_peaks_in_spectrum(freq, psd, n: int = 5, rel_height: float = 1e-3,
                           min_freq: float | None = None) -> list[float]:
    """Frequencies of the ``n`` strongest local maxima of ``psd`` (strongest first).

    Only maxima at least ``rel_height`` times the largest value count; each frequency is
    refined by a parabola through the log-PSD at the peak bin and its neighbours. The DC bin
    (and anything below ``min_freq``, default one frequency bin) is ignored.
    """
    from scipy.signal import find_peaks  # scipy.signal takes ~0.7 s to import: only when used

    f = np.asarray(freq, dtype=float)
    p = np.asarray(psd, dtype=float)
    if f.size < 3 or not np.any(p > 0):
        return []
    df = float(f[1] - f[0])
    lo = df * 0.999 if min_freq is None else float(min_freq)
    p_work = np.where(f >= lo, p, 0.0)
    top = float(np.max(p_work))
    if not top > 0:
        return []
    idx, _props = find_peaks(p_work, height=rel_height * top)
    idx = sorted(idx, key=lambda i: -p_work[i])[: int(n)]
    out = []
    for i in idx:
        fi = f[i]
        if 0 < i < f.size - 1 and p[i - 1] > 0 and p[i + 1] > 0:
            a, b, c = np.log(p[i - 1]), np.log(p[i]), np.log(p[i + 1])
            den = a - 2 * b + c
            if den < 0:
                fi = f[i] + 0.5 * (a - c) / den * df
        out.append(float(fi))
    return out


def signal_spectrum(x, dt: float, nperseg: int | None = None, n_peaks: int = 5,
                    rel_height: float = 1e-3, drive_period: float = TWO_PI) -> SignalSpectrum:
    """Welch PSD (Hamming window, 50 % overlap) of a uniformly sampled signal.

    ``dt`` is the sample step and ``drive_period`` the drive period in the same time unit
    (2 pi in tau); ``freq`` comes out in units of the drive frequency, ``psd`` in the signal's
    unit squared per unit of ``freq`` (one-sided: its integral is the signal's variance).
    Default ``nperseg``: 32 drive periods (resolution 1/32 of the drive frequency), or the whole
    signal if shorter.
    """
    from scipy.signal import welch

    dt = setting("Model.trajectory", "dt", dt)  # a sampling step, as the trajectory's
    n_peaks = setting("spectrum", "n_peaks", n_peaks)
    x = np.asarray(x, dtype=float)
    if x.size < MIN_SAMPLES:
        raise ValueError(f"signal has {x.size} samples; need at least {MIN_SAMPLES}")
    if not np.all(np.isfinite(x)):
        raise ValueError("signal has non-finite samples")
    if nperseg is None:
        nperseg = int(round(32 * drive_period / dt))
    nperseg = int(min(max(nperseg, 8), x.size))
    fs = drive_period / dt  # samples per drive period: freq comes out in drive units
    freq, psd = welch(x, fs=fs, window="hamming", nperseg=nperseg, detrend="constant",
                              scaling="density")
    return SignalSpectrum(freq, psd, nperseg,
                          tuple(find_peaks_in_spectrum(freq, psd, n_peaks, rel_height)))


def power_spectrum(model, z0=None, n_leaps: int = 200, n_transient: int = 200,
                   samples_per_drive_period: int = 64, nperseg: int | None = None,
                   n_peaks: int = 5, rel_height: float = 1e-3,
                   frame: str = "flipped", *, jacobian: str = "exact") -> PowerSpectrum:
    """PSD of the leg angle theta(t) on the attractor (docs/MODEL.md §8).

    ``frame="flipped"`` (default) analyses theta in the flipped frame of docs/MODEL.md §5, the
    paper's: every leap is right-to-left, theta jumps sign at each impact, a period-1 gait
    repeats every leap (line at the leap frequency, 2 in drive units) and a period-2 orbit of
    the map adds the half-frequency line at 1, period 4 the line at 1/2 (the paper's Figs. 5,
    9). ``frame="real"``: the unflipped angle; a period-1 gait then has its fundamental at 1
    (two leaps per drive period, odd harmonics only) and a period-2 orbit adds even harmonics,
    no subharmonic; the first subharmonic (1/2) appears only at period 4.

    From ``z0`` (default: the period-1 point, nudged off it when unstable, see
    :func:`dsac.analysis.fixed_points.attractor_start`), ``n_transient`` leaps are dropped, then
    ``n_leaps`` leaps are sampled every ``2 pi / samples_per_drive_period`` (tau units).
    Returns a :class:`PowerSpectrum`: ``freq`` (drive-frequency units: 1 is omega / 2 pi),
    ``psd`` (rad^2 per unit of ``freq``, a one-sided density: its integral over ``freq`` is the
    variance of theta, rad^2), ``peaks`` (strongest first), ``theta`` (the sampled signal,
    rad), ``t`` (tau, rad), ``dt`` (tau), ``n_leaps`` (sampled; fewer if the orbit ended),
    ``status`` (final leap status; "too_few_samples" when the orbit ran but gave fewer than
    :data:`MIN_SAMPLES` samples: the arrays are empty), ``release_theta`` (real-frame
    Poincaré points).
    """
    spp = setting("spectrum", "samples_per_drive_period", samples_per_drive_period)
    n_leaps = setting("spectrum", "n_leaps", n_leaps)
    n_transient = setting("spectrum", "n_transient", n_transient)
    n_peaks = setting("spectrum", "n_peaks", n_peaks)
    if frame not in ("flipped", "real"):
        raise ParameterError(f"frame = {frame!r} is not allowed; choose 'flipped' or 'real'")
    z, _p1 = attractor_start(model, z0, jacobian=jacobian)
    status = "ok"
    if int(n_transient) > 0:
        states, _c, st, n_ok = iterate_map(model, z, int(n_transient))
        if n_ok < int(n_transient):
            return _empty(status_name(st), TWO_PI / spp, frame)
        z = states[-1]
    dt = TWO_PI / spp
    tau = float(z[2]) if z.size > 2 else 0.0
    tr = model.trajectory(float(z[0]), float(z[1]), tau, int(n_leaps), dt=dt, frame=frame)
    n_done = len(tr.climb)
    status = tr.status  # the first failed of the n_leaps leaps sampled
    theta = np.asarray(tr.theta, dtype=float)
    theta = theta[np.isfinite(theta)]
    if theta.size < MIN_SAMPLES:  # no spectrum: never "ok" with empty arrays
        return _empty(status if status != "ok" else "too_few_samples", dt, frame)
    s = signal_spectrum(theta, dt, nperseg, n_peaks, rel_height)
    return PowerSpectrum(s.freq, s.psd, s.nperseg, s.peaks, theta, np.arange(theta.size) * dt,
                         dt, n_done, status, np.asarray(tr.release_theta), frame)


def resample_psd(f: np.ndarray, p: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """A PSD ``p`` on frequencies ``f`` put on the uniform axis ``grid`` (a sweep stores every
    cell's spectrum on one axis): the maximum of the native bins that fall into each grid bin
    (so a narrow line keeps its height), linear interpolation where the native axis is
    coarser."""
    out = np.interp(grid, f, p, left=np.nan, right=np.nan)
    if grid.size < 2:
        return out
    h = grid[1] - grid[0]
    idx = np.floor((f - grid[0]) / h + 0.5).astype(np.int64)
    ok = (idx >= 0) & (idx < grid.size)
    if np.any(ok):
        best = np.full(grid.size, -np.inf)
        np.maximum.at(best, idx[ok], p[ok])
        hit = np.isfinite(best)
        out[hit] = best[hit]
    return out


def _empty(status: str, dt: float, frame: str) -> PowerSpectrum:
    e = np.array([])
    return PowerSpectrum(e, e, 0, (), e, e, dt, 0, status, e, frame)


__all__ = ["MIN_SAMPLES", "MIN_SAMPLES_PER_DRIVE_PERIOD", "SPECTRUM_STATUSES", "SignalSpectrum",
           "PowerSpectrum", "power_spectrum", "signal_spectrum",
           "find_peaks_in_spectrum", "resample_psd"]
