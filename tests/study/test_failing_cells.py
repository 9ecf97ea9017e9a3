"""Physical failure is data: a grid half in the failing region (no_wall, blocked, fall, tension
flagged, crossing walls) completes with statuses per cell; a cell whose model or analysis
raises is a status only where the sweep asks (``on_cell_error: record``; by default the
shard fails, tests/study/test_cell_faults.py); random admissible cells never raise.

What was tried and injected is counted in the terminal summary ("reliability: faults injected
and bad inputs tried").
"""

from __future__ import annotations

import collections
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import count as _count
from support import resolved as _resolved
from support import run_cli as _run_cli

from dsac import Model, Params
from dsac import io as dio
from dsac import study as S
from dsac.params import (
    MODEL_PARAMS,
)

pytestmark = pytest.mark.usefixtures("reliability_tally")

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


#: L_s x A at Table I otherwise; the stance limit and strict tension flags make falls and
#: tension ends; found by a scan: half the cells or more fail (no_wall, blocked, fall, flagged)
HALF_FAILING = {
    "grid": {"L_s": {"values": [0.2, 0.5, 1.0, 1.67]},
             "A": {"values": [0.05, 0.3, 0.8, 1.0, 1.2]}},
    "options": {"stance_limit": 1.7, "strict": ["tension_landing", "tension_stance"]},
    "analysis": {"orbit": {"n_maps": 6, "n_transient": 30},
                 "classify": {"n_transient": 30, "n_keep": 20},
                 "climb": {"n": 5, "n_transient": 10}},
    "shards": 2,
}


def test_grid_half_in_the_failing_region_completes_with_statuses(tmp_path):
    """Every cell gets a status, and the statuses are the physical outcomes: the orbit of
    each cell ends ok or no_wall / blocked / fall / flagged (tension), attractors carry the
    wall-crossing flags; no analysis raised (status ok everywhere, cells_failed 0); the two
    shards merge; a failed orbit holds fill values after its last ok leap."""
    sw = _resolved(HALF_FAILING)
    paths = [dio.write_dataset(S.run_shard(sw, i), tmp_path / f"shard~{i}.nc") for i in range(2)]
    ds = S.merge_shards(paths, sw)
    names = ds.orbit_status.attrs["flag_meanings"].split()
    counts = collections.Counter(names[v] for v in ds.orbit_status.values.ravel())
    _count("failing-region cells (physical failures recorded)",
           sum(n for k, n in counts.items() if k != "ok"))
    assert set(counts) >= {"ok", "no_wall", "blocked", "fall", "flagged"}, counts
    assert sum(n for k, n in counts.items() if k != "ok") >= ds.orbit_status.size / 2, counts
    assert np.all(ds.status.values == 0) and ds.attrs["cells_failed"] == 0
    flags = np.bitwise_or.reduce(ds.attractor_flags.values[ds.attractor_flags.values >= 0])
    assert flags & 4, "body_crosses_wall seen on some attractor"
    for idx in np.ndindex(ds.orbit_status.shape):
        n_ok = int(ds.orbit_n_ok.values[idx])
        row = ds.orbit_theta.values[idx]
        assert n_ok >= 0
        if names[ds.orbit_status.values[idx]] != "ok":
            assert n_ok < 30 + 6 and np.isnan(row[max(0, n_ok - 30):]).all(), (idx, n_ok, row)
        else:
            assert np.isfinite(row).all()
    # the failing cells are data, not gaps: every variable has a value or its fill
    assert set(np.unique(ds.regime.values)) <= set(range(len(ds.regime.attrs["flag_meanings"]
                                                              .split())))


def test_cells_that_raise_are_recorded_when_the_sweep_asks(monkeypatch):
    """One cell whose model cannot be built (any exception, not only ParameterError) and one
    whose analysis raises, under ``on_cell_error: record``: the shard completes, those two
    cells have status exception, the others ok (by default the shard fails:
    tests/study/test_cell_faults.py)."""
    sw = _resolved({"grid": {"A": {"values": [0.7, 0.8, 0.9]}, "omega": {"values": [20.0, 25.0]}},
                    "analysis": {"climb": {"n": 3, "n_transient": 3}}})
    from dsac.study import cells, shard

    real_cell_model, real_climb = S.cell_model, cells.REGISTRY["climb"].compute

    def cell_model(base, cell, l_body=None):
        if cell == {"A": 0.7, "omega": 25.0}:
            raise ZeroDivisionError("synthetic failure building the model")
        return real_cell_model(base, cell, l_body)

    def climb(model, cfg, dim, out):
        if model.params.A == 0.9 and abs(model.omega - 20.0) < 1e-9:
            raise MemoryError("synthetic failure inside the analysis")
        return real_climb(model, cfg, dim, out)

    monkeypatch.setattr(shard, "cell_model", cell_model)
    monkeypatch.setitem(cells.REGISTRY, "climb",
                        dataclasses.replace(cells.REGISTRY["climb"], compute=climb))
    lines = []
    ds = S.run_shard({**sw, "on_cell_error": "record"}, 0, 1, log=lines.append)
    _count("exceptions injected into shard cells", 2)
    st_ = ds.status.values
    exc = S.CELL_STATUSES.index("exception")
    assert st_.tolist() == [[0, exc], [0, 0], [exc, 0]]
    assert ds.attrs["cells_failed"] == 2 == ds.attrs["cell_faults"]
    assert np.isnan(ds.climb_per_leap.values[0, 1]) and np.isnan(ds.climb_per_leap.values[2, 0])
    assert np.isfinite(ds.climb_per_leap.values[1]).all()
    assert any("ZeroDivisionError" in ln for ln in lines)
    assert any("MemoryError" in ln for ln in lines)


def _param_strategy(name: str):
    spec = MODEL_PARAMS[name]
    hi = min(spec.hi, {"gamma": 5.0, "l_s": 5.0, "L_s": 10.0, "J_Ls": 1.0}.get(name, spec.hi))
    return st.floats(spec.lo, hi, exclude_min=spec.lo_open, exclude_max=spec.hi_open,
                     allow_nan=False)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(A=_param_strategy("A"), gamma=_param_strategy("gamma"), l_s=_param_strategy("l_s"),
       m_s=_param_strategy("m_s"), L_s=_param_strategy("L_s"), J_Ls=_param_strategy("J_Ls"),
       reading=st.fixed_dictionaries({"leg": st.sampled_from(["below", "above"]),
                                      "body": st.sampled_from(["folded", "straight"]),
                                      "phase_sign": st.sampled_from([1, -1]),
                                      "wall_gap": st.sampled_from([1.0, 2.0])}),
       release=st.sampled_from(["paper", "contact"]))
def test_random_admissible_cells_never_raise(A, gamma, l_s, m_s, L_s, J_Ls, reading, release):
    """Any admissible parameter point (hypothesis; gamma, l_s, L_s and J_Ls below 5, 5, 10
    and 1 to keep it fast) through every analysis of a sweep cell: a result with status 0/1,
    never an exception out of the shard; and no exception inside an analysis either (status 1
    only for numerical ends the analyses report), but for the known ZeroDivisionError of
    Model.omega when d_wall * gamma underflows (test_tiny_admissible_gamma_*)."""
    sw = {"name": "r", "grid": {"A": {"values": [A]}}, "fixed": {"gamma": gamma, "l_s": l_s,
          "m_s": m_s, "L_s": L_s, "J_Ls": J_Ls}, "reading": reading, "release": release,
          "options": {}, "physical": {}, "shards": 1,
          "analysis": {"classify": {"n_transient": 10, "n_keep": 8, "max_period": 8},
                       "orbit": {"n_maps": 4, "n_transient": 10},
                       "climb": {"n": 3, "n_transient": 5},
                       "spectrum": {**S.ANALYSIS_DEFAULTS["spectrum"], "n_leaps": 4,
                                    "n_transient": 5, "n_freq": 17},
                       "trajectory": {"n_leaps": 1, "n_transient": 5, "dt": 0.2}}}
    lines: list[str] = []
    ds = S.run_shard(sw, 0, 1, log=lines.append)
    _count("random admissible sweep cells")
    assert int(ds.status.values[0]) in (0, 1)
    errors = [e for ln in lines if ln.startswith("cell ") for e in ln.split("}: ", 1)[1]
              .split("; ")]
    for e in errors:
        if "ZeroDivisionError" in e and 0.045 * gamma == 0.0:
            _count("cells hit by the known Model.omega underflow (status 1)")
            continue
        assert e in _NUMERICAL_ENDS, (e, A, gamma, l_s, m_s, L_s, J_Ls, reading, release)


#: what an analysis reports as a numerical end of a cell (dsac.analysis.classify's messages)
_NUMERICAL_ENDS = ("classify: non-finite state on the forward orbit",
                   "classify: Lyapunov estimate not finite")


def test_tiny_admissible_gamma_model_omega():
    """gamma = 5e-324 is in (0, 100]: omega is inf, not a ZeroDivisionError (d_wall gamma
    once underflowed to 0)."""
    assert Model(Params(gamma=5e-324)).omega == math.inf


def test_tiny_admissible_gamma_cli_climb():
    """`dsac climb --gamma 5e-324` ends without a traceback (omega = inf in the m/s rate)."""
    code, _out, err = _run_cli(["climb", "--gamma", "5e-324", "--n", "1", "--transient", "0",
                                "--json"])
    assert code in (0, 1, 2) and "Traceback" not in err
