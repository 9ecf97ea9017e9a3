"""A sweep's ``curves`` section end to end without Snakemake: the config check, the seeds of a
continuation sweep, the curves file (dims, CF attributes, flag meanings), its values against
:func:`dsac.analysis.curves.continue_curve` called directly, the same bytes whatever the
continuation sweep's shard count, a bad section as one line."""

from __future__ import annotations

import copy
import functools
import json
from pathlib import Path

import numpy as np
import pytest

from dsac import study as S
from dsac.analysis import END_STATUSES, continue_curve
from dsac.io import open_results, read_dataset, write_dataset
from dsac.io.cf import cf_check
from dsac.study import curves as SC
from dsac.study.grid import base_model

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"

#: a tiny study: a 2 x 2 map over (A, omega) with a doubling curve, seeded by one explicit
#: point and by the per-row doublings of a continuation along A at two omegas near it
STUDY = {
    "model": {"params": {"A": 0.8, "gamma": 0.03486, "l_s": 0.8}},
    "sweeps": {
        "plane": {
            "grid": {"A": {"values": [0.75, 0.85]}, "omega": {"values": [60.0, 70.0]}},
            "analysis": {"classify": {"n_transient": 20, "n_keep": 20}},
            "curves": {"kinds": ["pd"], "max_points": 12,
                       "seeds": {"from": [{"A": 0.80, "omega": 63.0}], "continuation": "rows"}},
        },
        "rows": {
            "grid": {"omega": {"values": [62.0, 66.0, 70.0]}},
            "analysis": {"continuation": {"param": "A", "start": 0.7, "stop": 0.9, "n_steps": 4,
                                          "tol": 1.0e-4, "max_boundaries": 2}},
            "shards": 1,
        },
    },
}


def checked(cfg: dict) -> dict:
    return S.check_config(copy.deepcopy(cfg), SCHEMA)


@pytest.fixture(scope="module")
def curves_file(tmp_path_factory):
    """The curves of ``plane`` from a 1-shard and a 2-shard continuation sweep, written."""
    cfg = checked(STUDY)
    out = {}
    for shards in (1, 2):
        d = tmp_path_factory.mktemp(f"s{shards}")
        rows = []
        sweep = S.resolve_sweep(cfg, "rows")
        sweep["shards"] = shards
        for i in range(shards):
            rows.append(write_dataset(S.run_shard(sweep, i, shards), d / f"shard~{i}.nc"))
        merged = write_dataset(S.merge_shards(rows, sweep), d / "rows.nc")
        ds = SC.run_curves(S.resolve_curves(cfg, "plane"), open_results(merged, decorate=False))
        out[shards] = write_dataset(ds, d / "plane.curves.nc")
    return cfg, out


def test_the_file_has_curve_and_point_dims_cf_attributes_and_flags(curves_file):
    _cfg, paths = curves_file
    ds = read_dataset(paths[1])
    assert ds.attrs["Conventions"] == "CF-1.8"
    assert ds.attrs["curve_params"] == "A omega"
    assert ds.A.dims == ("curve", "point") and ds.omega.dims == ("curve", "point")
    assert ds.multipliers_re.dims == ("curve", "point", "multiplier")
    assert ds.special_kind.dims == ("curve", "special")
    assert ds.A.attrs["units"] == "rad" and ds.omega.attrs["units"] == "rad s-1"
    for name, var in ds.data_vars.items():
        assert var.attrs.get("units") is not None and var.attrs.get("long_name"), name
    assert ds.curve_kind.attrs["flag_meanings"] == "pd fold ns"
    assert list(ds.curve_kind.attrs["flag_values"]) == [0, 1, 2]
    assert ds.curve_status.attrs["flag_meanings"].split() == [*END_STATUSES, "exception"]
    assert ds.special_kind.attrs["flag_meanings"].split() == [
        "resonance_1to1", "resonance_1to2", "resonance_1to3", "resonance_1to4", "fold_flip",
        "pd_ns", "fold_ns"]
    assert ds.admissible.attrs["flag_meanings"] == "no yes"
    cfg = json.loads(ds.attrs["curves_config"])
    assert cfg["params"] == ["A", "omega"] and cfg["bounds"] == {"A": [0.75, 0.85],
                                                                 "omega": [60.0, 70.0]}


def test_the_curves_are_continue_curves_own_and_seeds_on_them_are_skipped(curves_file):
    cfg, paths = curves_file
    ds = read_dataset(paths[1])
    # the explicit seed first; the rows' three doublings lie on its curve: skipped
    assert ds.sizes["curve"] == 1
    assert ds.attrs["seeds_skipped"] == 3
    assert list(ds.seed_source.values) == [0]
    sweep = S.resolve_curves(cfg, "plane")
    c = continue_curve(base_model(sweep), "pd", 1, ("A", "omega"),
                          {"A": 0.80, "omega": 63.0},
                          bounds={"A": (0.75, 0.85), "omega": (60.0, 70.0)},
                          max_points=12, step=sweep["curves"]["step"],
                          tol=sweep["curves"]["tol"], direction="both")
    n = len(c.values)
    assert int(ds.point_count.values[0]) == n
    np.testing.assert_array_equal(ds.A.values[0, :n], c.values[:, 0])
    np.testing.assert_array_equal(ds.omega.values[0, :n], c.values[:, 1])
    np.testing.assert_array_equal(ds.theta.values[0, :n], c.z[:, 0])
    m = np.asarray(c.multipliers)
    np.testing.assert_array_equal(ds.multipliers_re.values[0, :n], m.real)
    np.testing.assert_array_equal(ds.multipliers_im.values[0, :n], m.imag)
    np.testing.assert_array_equal(ds.climb_per_leap.values[0, :n], c.climb)
    np.testing.assert_array_equal(ds.admissible.values[0, :n] == 1, c.admissible)
    assert ds.curve_status.values[0] == list(END_STATUSES).index(c.status)
    assert int(ds.special_count.values[0]) == len(c.special)
    assert np.all(np.isnan(ds.A.values[0, n:]))


def test_the_cf_checker_finds_no_error_in_the_curves_file(curves_file):
    report = cf_check(curves_file[1][1])
    assert report.errors == (), report.errors


def test_the_same_bytes_whatever_the_continuation_sweeps_shard_count(curves_file):
    _cfg, paths = curves_file
    assert paths[1].read_bytes() == paths[2].read_bytes()


@pytest.mark.parametrize("edit,line", [
    (lambda c: c.update(max_points=1),
     "config error: sweeps.plane.curves.max_points = 1; allowed: >= 2"),
    (lambda c: c.update(kinds=["pd", "hopf"]),
     "config error: sweeps.plane.curves.kinds[1] = 'hopf'; allowed: one of pd, ns, fold"),
    (lambda c: c["seeds"]["from"][0].update(omega=75.0),
     "config error: sweeps.plane.curves.seeds.from[0].omega = 75.0; allowed: [60, 70] (the "
     "curves' bounds)"),
    (lambda c: c["seeds"]["from"][0].update(A=9.0),
     "config error: sweeps.plane.curves.seeds.from[0].A = 9.0; allowed: (0, 3.14159]"),
    (lambda c: c.update(bounds={"l_s": [0.5, 1.0]}),
     "config error: sweeps.plane.curves.bounds.l_s: allowed: one of the curves' parameters "
     "A, omega"),
    (lambda c: c.update(period=2),
     "config error: sweeps.plane.curves.seeds.continuation = 'rows': its continuation follows "
     "period 1; allowed: the curves' period 2"),
    (lambda c: c.update(seeds={}),
     "config error: sweeps.plane.curves.seeds = {\"from\": []}; "
     "allowed: at least one point in from, or a continuation sweep"),
])
def test_a_bad_curves_section_is_one_line_naming_the_key_and_range(edit, line):
    cfg = copy.deepcopy(STUDY)
    edit(cfg["sweeps"]["plane"]["curves"])
    with pytest.raises(S.ConfigError) as e:
        checked(cfg)
    assert str(e.value) == line


def test_the_schema_has_continue_curves_defaults_and_ranges():
    """max_points, step and tol default to continue_curve's own and have its ranges."""
    from dsac.analysis import dsac_curves
    from dsac.study.schema import load_yaml, setting_bounds

    props = load_yaml(SCHEMA)["$defs"]["curves"]["properties"]
    assert {k: props[k]["default"] for k in ("max_points", "step", "tol", "stop_on_flags")} \
        == SC.library_defaults()
    for key, spec in (("max_points", dsac_curves._MAX_POINTS), ("step", dsac_curves._STEP),
                      ("tol", dsac_curves._TOL)):
        assert {k: v for k, v in props[key].items() if "imum" in k} == setting_bounds(spec), key
    assert {k: props[k]["default"] for k in SC.DEFAULTS} == SC.DEFAULTS | {"seeds": {}}


@functools.wraps(continue_curve)  # its signature: the defaults the section reads
def _raising(*args, **kwargs):
    raise ZeroDivisionError("boom")


def test_an_exception_in_a_continuation_fails_with_one_line_naming_the_seed(monkeypatch):
    cfg = checked(STUDY)
    monkeypatch.setattr(SC, "continue_curve", _raising)
    with pytest.raises(SC.CurveFault) as e:
        SC.run_curves(S.resolve_curves(cfg, "plane"))
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("pd curve from A = 0.8, omega = 63: continue_curve: "
                          "ZeroDivisionError: boom (at ")
    assert msg.endswith("; nothing is written (on_cell_error: fail)")


def test_under_record_an_exception_is_the_curves_status(monkeypatch):
    cfg = copy.deepcopy(STUDY)
    cfg["sweeps"]["plane"]["on_cell_error"] = "record"
    monkeypatch.setattr(SC, "continue_curve", _raising)
    ds = SC.run_curves(S.resolve_curves(checked(cfg), "plane"))
    assert ds.sizes["curve"] == 1 and ds.attrs["curve_faults"] == 1
    names = ds.curve_status.attrs["flag_meanings"].split()
    assert names[int(ds.curve_status.values[0])] == "exception"
    assert int(ds.point_count.values[0]) == 0 and ds.seed_A.values[0] == 0.8


def test_a_study_without_figures_draws_its_curves_on_its_regime_map():
    from dsac.study.studyfile import generic_figures

    figures, notes = generic_figures(checked(STUDY))
    assert figures == {"plane_regime_map": {"plot": "regime_map", "sweeps": {
        "map": "plane", "boundary": "rows", "curves": "plane"}}} and notes == []


def test_a_seed_off_every_curve_that_locates_a_traced_one_adds_no_curve():
    """In (leg_com, A) at omega 25 rad/s the second seed lies off the doubling curve (on the
    Neimark-Sacker one); the doubling it locates from there is the first seed's curve."""
    cfg = {"model": {"params": {"A": 0.8, "omega": 25.0, "l_s": 0.8}}, "sweeps": {"lc": {
        "grid": {"leg_com": {"values": [0.5, 0.75]}, "A": {"values": [0.9, 1.45]}},
        "analysis": {"classify": True},
        "curves": {"seeds": {"from": [{"leg_com": 0.7, "A": 1.079},
                                      {"leg_com": 0.595, "A": 1.062}]}}}}}
    ds = SC.run_curves(S.resolve_curves(checked(cfg), "lc"))
    assert ds.sizes["curve"] == 1 and ds.attrs["seeds_skipped"] == 1
    assert (ds.seed_leg_com.values[0], ds.seed_A.values[0]) == (0.7, 1.079)
