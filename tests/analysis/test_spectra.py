"""Welch spectra (dsac.analysis.spectra): synthetic signals with known lines, then the real gait.

Frequencies are in units of the drive frequency; one leap is half a drive period, so the leap
frequency is 2. In the flipped frame (the paper's) a period-1 gait has its line at 2 and a
period-2 orbit adds the half-frequency line at 1; in the real frame the period-1 gait is at 1.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dsac import Model
from dsac.analysis.spectra import find_peaks_in_spectrum, power_spectrum, signal_spectrum

SPP = 64
DT = 2 * math.pi / SPP


def _tau(n_periods: int) -> np.ndarray:
    return np.arange(n_periods * SPP) * DT


@pytest.mark.nojit
def test_synthetic_period1():
    t = _tau(200)
    x = np.sin(t) + 0.2 * np.sin(3 * t + 0.4)
    s = signal_spectrum(x, DT)
    assert s.peaks[0] == pytest.approx(1.0, abs=2e-3)
    assert s.peaks[1] == pytest.approx(3.0, abs=2e-3)
    assert not any(abs(f - 0.5) < 0.05 for f in s.peaks)
    assert s.freq[1] - s.freq[0] == pytest.approx(1 / 32)  # 32 drive periods a segment


@pytest.mark.nojit
def test_synthetic_period2_half_frequency_line():
    t = _tau(200)
    x = np.sin(t) + 0.3 * np.sin(0.5 * t + 1.0)
    s = signal_spectrum(x, DT)
    assert s.peaks[0] == pytest.approx(1.0, abs=2e-3)
    assert s.peaks[1] == pytest.approx(0.5, abs=2e-3)
    # the power ratio of the two lines follows the amplitudes (0.3^2)
    i1 = np.argmin(np.abs(s.freq - 1.0))
    ih = np.argmin(np.abs(s.freq - 0.5))
    assert s.psd[ih] / s.psd[i1] == pytest.approx(0.09, rel=0.05)


@pytest.mark.nojit
def test_find_peaks_filters():
    f = np.linspace(0, 10, 1001)
    p = 1e-12 + np.exp(-((f - 2) / 0.02) ** 2) + 1e-2 * np.exp(-((f - 5) / 0.02) ** 2) \
        + 1e-5 * np.exp(-((f - 7) / 0.02) ** 2)
    assert [round(x, 3) for x in find_peaks_in_spectrum(f, p)] == [2.0, 5.0]
    assert [round(x, 3) for x in find_peaks_in_spectrum(f, p, rel_height=1e-6)] == [2.0, 5.0, 7.0]
    assert len(find_peaks_in_spectrum(f, p, n=1)) == 1
    assert find_peaks_in_spectrum(f, np.zeros_like(f)) == []


def test_bad_signal():
    with pytest.raises(ValueError):
        signal_spectrum(np.ones(4), DT)
    with pytest.raises(ValueError):
        signal_spectrum(np.array([1.0, np.nan] * 10), DT)
    with pytest.raises(ValueError):
        power_spectrum(Model(), frame="sideways")


@pytest.fixture(scope="module")
def table1_flipped():
    return power_spectrum(Model())


def test_period1_gait_leap_line_dominates(table1_flipped):
    r = table1_flipped
    assert r.status == "ok" and r.n_leaps == 200 and r.frame == "flipped"
    assert r.dt == pytest.approx(DT)
    assert r.peaks[0] == pytest.approx(2.0, abs=1e-2)  # the leap frequency
    assert all(abs(f / 2 - round(f / 2)) < 1e-2 for f in r.peaks)  # its harmonics only
    f, p = r.freq, r.psd
    assert p[np.argmin(np.abs(f - 1.0))] < 1e-6 * p[np.argmin(np.abs(f - 2.0))]
    for key in ("freq", "psd", "peaks", "theta", "dt"):
        assert key in r.to_dict()


def test_period1_gait_real_frame():
    r = power_spectrum(Model(), n_leaps=100, frame="real")
    assert r.peaks[0] == pytest.approx(1.0, abs=1e-2)  # two leaps per drive period
    assert all(abs((f - 1) / 2 - round((f - 1) / 2)) < 1e-2 for f in r.peaks)  # odd lines


def test_period2_orbit_shows_half_frequency_line():
    r = power_spectrum(Model().replace(A=1.03), n_leaps=200, n_transient=400)
    assert r.status == "ok"
    assert r.peaks[0] == pytest.approx(2.0, abs=1e-2)
    assert any(abs(f - 1.0) < 1e-2 for f in r.peaks[:3])  # half the leap frequency
    f, p = r.freq, r.psd
    assert p[np.argmin(np.abs(f - 1.0))] > 1e-3 * p[np.argmin(np.abs(f - 2.0))]
