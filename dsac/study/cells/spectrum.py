"""The cell analysis spectrum -- Welch PSD of theta(tau) on the attractor, on a fixed
frequency axis."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...analysis import PowerSpectrum, power_spectrum, resample_psd
from ...params import Options
from .registry import Dim, Var, cell_analysis, defaults_of, limit


def spectrum_freqs(cfg: dict) -> np.ndarray:
    """The fixed frequency axis (units of the drive frequency) a sweep's spectra are stored on."""
    return np.linspace(0.0, float(cfg["f_max"]), int(cfg["n_freq"]))


def _spectrum_vars(cfg: dict, dim: int) -> list[Var]:
    return [
        Var("psd", ("freq",), "f8", "rad2",
            "Welch power spectral density of theta(tau) on the attractor (per unit of drive "
            "frequency)"),
        Var("peak_freq", ("peak",), "f8", "1",
            "frequencies of the largest spectral peaks, in units of the drive frequency"),
        Var("peak_power", ("peak",), "f8", "rad2", "power spectral density at the peaks"),
    ]


def _spectrum_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"freq": Dim(int(cfg["n_freq"]),
                        "frequency in units of the drive frequency omega / (2 pi)",
                        spectrum_freqs(cfg)),
            "peak": Dim(int(cfg["n_peaks"]), "rank of the spectral peak (largest first)")}


def _peaks_of(r: PowerSpectrum, n_peaks: int) -> tuple[np.ndarray, np.ndarray]:
    """The first ``n_peaks`` of ``power_spectrum``'s peak frequencies, strongest first, with
    the PSD interpolated at each (NaN where there are fewer peaks)."""
    fq = np.full(n_peaks, np.nan)
    pw = np.full(n_peaks, np.nan)
    items = [(float(pk), float(np.interp(float(pk), r.freq, r.psd))) for pk in r.peaks]
    items.sort(key=lambda t: -t[1] if math.isfinite(t[1]) else math.inf)
    for i, (a, b) in enumerate(items[:n_peaks]):
        fq[i], pw[i] = a, b
    return fq, pw


@cell_analysis("spectrum", {**defaults_of(power_spectrum, "n_leaps", "n_transient",
                                           "samples_per_drive_period", "n_peaks"),
                            "n_freq": 257, "f_max": 8.0},
               _spectrum_vars, _spectrum_dims)
def _cell_spectrum(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    r = power_spectrum(model, n_leaps=cfg["n_leaps"], n_transient=cfg["n_transient"],
                       samples_per_drive_period=cfg["samples_per_drive_period"],
                       n_peaks=cfg["n_peaks"], jacobian=cfg["jacobian"])
    limit(out, "spectrum", r.status)  # also too_few_samples: an empty spectrum is no result
    f = np.asarray(r.freq, dtype=float)
    p = np.asarray(r.psd, dtype=float)
    if f.size >= 2 and np.all(np.isfinite(p)):
        out["psd"] = resample_psd(f, p, spectrum_freqs(cfg))
    out["peak_freq"], out["peak_power"] = _peaks_of(r, cfg["n_peaks"])
