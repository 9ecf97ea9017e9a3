"""Spectra from too few samples are refused (CLI, library, a sweep's config at load), the
smallest allowed settings give a real spectrum, and a sweep cell with an empty spectrum is
not ok.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import cli_capsys as _cli
from support import only_line as _one_line
from support import run_sweep as _run_sweep
from support import sweep_config as _config
from support import sweep_config_error as _config_error

from dsac import Model
from dsac import study as S

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def test_spectrum_too_few_samples_is_a_usage_error(capsys):
    """`dsac spectrum --leaps 2 --samples 4` (unchecked: ok with empty arrays) is exit 2, one
    line naming --samples and its minimum 8."""
    code, out, err = _cli(capsys, "spectrum", "--leaps", "2", "--samples", "4", "--json")
    assert code == 2 and out == ""
    msg = _one_line(err)
    assert "--samples" in msg and "allowed: 8 to 4096" in msg
    from dsac.analysis.spectra import MIN_SAMPLES_PER_DRIVE_PERIOD
    from dsac.cli.analysis import MIN_SPECTRUM_SAMPLES_PER_PERIOD

    assert MIN_SPECTRUM_SAMPLES_PER_PERIOD == MIN_SAMPLES_PER_DRIVE_PERIOD


def test_spectrum_at_the_smallest_flags_is_a_spectrum(capsys):
    import json

    code, out, _ = _cli(capsys, "spectrum", "--leaps", "2", "--samples", "8", "--transient",
                        "0", "--json")
    d = json.loads(out)
    assert code == 0 and d["status"] == "ok"
    assert len(d["freq"]) >= 5 and all(p is not None and p >= 0 for p in d["psd"])


def test_library_spectrum_of_too_few_samples_per_period_is_refused():
    """Below the CLI's and the schema's 8 samples per drive period the library refuses too
    (one range, dsac.params.SETTINGS), before any leap."""
    from dsac.analysis import power_spectrum

    with pytest.raises(ValueError, match=r"samples_per_drive_period = 4 is out of range; "
                       r"allowed an integer in \[8, 4096\]"):
        power_spectrum(Model(), n_leaps=2, n_transient=0, samples_per_drive_period=4)


SPECTRUM_MIN = {"n_leaps": 2, "n_transient": 0, "samples_per_drive_period": 8, "n_freq": 2,
                "f_max": 4.0, "n_peaks": 1}


def test_sweep_spectrum_minima_give_a_real_spectrum():
    """The schema's minima (n_leaps 2, samples_per_drive_period 8, n_freq 2; f_max at most the
    Nyquist frequency 4) store a finite spectrum with status ok (they stored all-NaN spectra
    with status ok at samples_per_drive_period 4)."""
    ds, _ = _run_sweep({"grid": {"A": {"values": [0.8]}},
                        "analysis": {"spectrum": dict(SPECTRUM_MIN)}})
    assert int(ds.status.values[0]) == 0
    psd = ds.psd.values[0]
    assert psd.shape == (2,) and np.all(np.isfinite(psd)) and psd.max() > 0


@pytest.mark.parametrize("change, key, allowed", [
    ({"samples_per_drive_period": 4}, "spectrum.samples_per_drive_period = 4", ">= 8"),
    ({"f_max": 8.0}, "spectrum.f_max = 8.0", "samples_per_drive_period / 2 = 4"),
])
def test_sweep_spectrum_below_the_minima_is_refused_at_load(change, key, allowed):
    sw = {"grid": {"A": {"values": [0.8]}}, "analysis": {"spectrum": {**SPECTRUM_MIN, **change}}}
    msg = _config_error(_config(sw))
    assert f"sweeps.s.analysis.{key}" in msg and allowed in msg


def test_sweep_cell_with_an_empty_spectrum_is_not_ok(monkeypatch):
    """A spectrum that still ends empty (here: fewer samples than a spectrum needs, the need
    raised past the minima's samples, since the library refuses settings below the schema's
    minima) gives the cell status too_few_samples, counted as failed."""
    from dsac.analysis import spectra
    from dsac.study.cells import analyse_cell

    monkeypatch.setattr(spectra, "MIN_SAMPLES", 10**6)
    res = analyse_cell(Model(), {"spectrum": dict(SPECTRUM_MIN)}, 2)
    assert S.CELL_STATUSES[res["status"]] == "too_few_samples"
    assert res["_limits"] == [("too_few_samples",
                               "spectrum: too few samples for a spectrum (too_few_samples)")]
