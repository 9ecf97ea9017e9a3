"""The data behave like xarray data: the CF checker finds no error in any
NetCDF file the workflow writes; codes stay integers under a plain ``xr.open_dataset``; fixed
parameters and time-like samples are coordinates; lengths in d_wall are CF units ``1`` with
their scale; a subset or an edit saved by xarray reopens with ``dsac.open_results(path,
require_checksum=False)`` (by default a file without dsac's checksum is refused);
``open_results`` output writes back with ``to_netcdf``; the shards of a sweep open with one
``xr.open_mfdataset`` call, no per-shard attribute in the combination; shards left by a
larger ``shards:`` value are not read.

The workflow part runs the `.test` config's NetCDF targets in a temporary folder (Snakemake
in a subprocess, like tests/workflow/test_workflow.py), marked slow.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from dsac import io
from dsac import study as S
from dsac.io import cf as io_cf

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def _sweep(name: str = "s", shards: int = 1, **over) -> dict:
    sw = {"grid": {"A": {"values": [0.7, 0.8, 0.9]}}, "fixed": {"omega": 30.0},
          "analysis": {"classify": {"n_transient": 40, "n_keep": 20},
                       "trajectory": {"n_leaps": 1, "n_transient": 20, "dt": 0.1}},
          "shards": shards, **over}
    return S.resolve_sweep(S.check_config({"sweeps": {name: sw}}, SCHEMA), name)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A sweep at fixed omega over A (classify + trajectory), 3 shards, merged, on disk."""
    d = tmp_path_factory.mktemp("conv")
    sw = _sweep(shards=3)
    shards = []
    for i in range(3):
        shards.append(io.write_dataset(S.run_shard(sw, i), d / "s" / f"shard~{i}.nc"))
    merged = io.write_dataset(S.merge_shards(shards, sw), d / "s.nc")
    return sw, shards, merged


def cf_check(path: Path) -> tuple[list[str], list[str]]:
    """(errors, warnings) of the CF checker on ``path``, offline (the empty tables that
    dsac check-cf passes, dsac/io/cf_tables)."""
    report = io_cf.cf_check(path)
    return list(report.errors), list(report.warnings)


def test_dsac_check_cf(files, tmp_path):
    """``dsac check-cf``: offline, one summary line per file and its findings; exit 0 on the
    project's files, 1 on a file with a CF error (a unit UDUNITS does not know), 2 on a missing
    file (one line, no traceback)."""
    _sw, _shards, merged = files
    dsac_cmd = [sys.executable, "-m", "dsac", "check-cf"]
    proc = subprocess.run([*dsac_cmd, str(merged)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [f"{merged}: CF-1.8, 0 errors, 1 warning",
                                        "  L_s: WARN: (2.3): variable clash"]
    bad = tmp_path / "bad.nc"
    with xr.open_dataset(merged) as ds:
        ds = ds.load()
    ds["lyapunov"].attrs["units"] = "furlongs per fortnight squared"
    ds.to_netcdf(bad)
    proc = subprocess.run([*dsac_cmd, "--json", str(bad)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 1, proc.stderr
    (rep,) = json.loads(proc.stdout)
    assert rep["ok"] is False and rep["conventions"] == "CF-1.8"
    assert rep["errors"] == [
        "lyapunov: ERROR: (3.1): Invalid units: furlongs per fortnight squared"]
    proc = subprocess.run([*dsac_cmd, str(tmp_path / "none.nc")], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip().splitlines() == [
        f"dsac check-cf: {tmp_path / 'none.nc'}: no such file"]


# -- one sweep, in memory and on disk ------------------------------------------------------
def test_codes_stay_integers_under_plain_xarray(files):
    _sw, shards, merged = files
    for path in [merged, *shards]:
        with xr.open_dataset(path) as ds:
            for name in ("status", "regime", "stable", "p1_status", "attractor_flags",
                         "traj_stance", "period", "traj_n"):
                assert ds[name].dtype.kind == "i", (path, name, ds[name].dtype)
                assert "_FillValue" not in ds[name].encoding, name
            # the codes' "no value" (-1) lies below valid_min; every stored value is declared
            st = ds.traj_stance.values
            assert set(np.unique(st).tolist()) <= {-1, 0, 1} and -1 in st
            assert int(ds.regime.attrs["valid_min"]) == 0
            fv = np.asarray(ds.regime.attrs["flag_values"])
            assert fv.dtype == ds.regime.dtype  # CF: flag_values of the variable's type
            assert fv.tolist() == list(range(len(ds.regime.attrs["flag_meanings"].split())))


def test_fixed_parameters_and_time_samples_are_coordinates(files):
    _sw, _shards, merged = files
    with xr.open_dataset(merged) as ds:
        assert "omega" in ds.coords and ds.omega.ndim == 0 and float(ds.omega) == 30.0
        assert ds.omega.attrs["units"] == "rad s-1"
        # gamma = g / (d_wall omega^2) with footnote 1's g = 0.98, d_wall = 0.045
        assert float(ds.gamma) == pytest.approx(0.98 / (0.045 * 30.0 ** 2), rel=1e-12)
        assert float(ds.l_s) == 0.8 and "A" in ds.dims
        assert {"traj_t", "release_t"} <= set(ds.coords) and "traj_t" not in ds.data_vars
        assert ds.traj_t.dims == ("A", "sample")
        assert float(ds.traj_t.isel(A=0, sample=0)) == 0.0
        assert float(ds.release_t.isel(A=0, release=1)) > 0.0
        assert ds.traj_theta.sel(A=0.8).dropna("sample").size == int(ds.traj_n.sel(A=0.8))


def test_lengths_are_cf_unit_one_with_their_scale(files):
    _sw, _shards, merged = files
    with xr.open_dataset(merged) as ds:
        for name in ("attractor_climb_per_leap", "p1_climb_per_leap", "traj_tip_y", "traj_body_x"):
            assert ds[name].attrs["units"] == "1", name
            assert ds[name].attrs["length_unit"] == "d_wall = 0.045 m", name
        units = {str(v.attrs.get("units")) for v in ds.variables.values()}
        assert "d_wall" not in units and "None" not in units


def test_a_subset_or_an_edit_saved_by_xarray_reopens(files, tmp_path):
    _sw, _shards, merged = files
    with xr.open_dataset(merged) as ds:  # plain xarray: copies every global attribute
        ds.sel(A=slice(0.75, 1)).to_netcdf(tmp_path / "sub.nc")
        edited = ds.load().copy()
    edited["lyapunov"] = edited.lyapunov * 2
    edited.to_netcdf(tmp_path / "edited.nc")
    with pytest.raises(io.ForeignFileError, match="not a file written by dsac"):
        io.open_results(tmp_path / "sub.nc")  # nothing vouches for it: only when asked
    sub = io.open_results(tmp_path / "sub.nc", require_checksum=False)  # the user's file
    assert sub.A.values.tolist() == [0.8, 0.9] and sub.regime.dtype.kind == "i"
    assert sub.regime_name.sel(A=0.8).item() == "stable_p1"
    whole = io.open_results(merged)
    np.testing.assert_array_equal(io.open_results(tmp_path / "edited.nc",
                                                  require_checksum=False).lyapunov.values,
                                  2 * whole.lyapunov.values)
    # the workflow's own file changed in place: still caught
    import netCDF4

    bad = tmp_path / "bad.nc"
    bad.write_bytes(merged.read_bytes())
    with netCDF4.Dataset(bad, "a") as nc:
        nc["lyapunov"][0] = nc["lyapunov"][0] + 1e-9
    with pytest.raises(io.UnreadableFileError, match="contents differ from the checksum"):
        io.open_results(bad)


def test_open_results_round_trips_through_to_netcdf(files, tmp_path):
    _sw, _shards, merged = files
    ds = io.open_results(merged)
    ds.to_netcdf(tmp_path / "copy.nc")
    back = io.open_results(tmp_path / "copy.nc", require_checksum=False)
    xr.testing.assert_identical(ds, back)
    assert all(v.dtype.kind != "c" for v in ds.variables.values())
    lam = io.complex_pair(back)  # the multipliers as complex numbers, from the stored pair
    assert lam.dtype.kind == "c" and lam.dims == ("A", "multiplier")
    np.testing.assert_array_equal(np.abs(lam).max("multiplier").values,
                                  ds.max_modulus.values)
    errors, _w = cf_check(tmp_path / "copy.nc")  # the user's copy is CF too
    assert errors == []


def test_shards_open_with_one_open_mfdataset_call(files):
    _sw, shards, merged = files
    # the call the README documents
    with xr.open_mfdataset(str(shards[0].parent / "shard~*.nc"), combine="by_coords") as mf:
        whole = io.open_results(merged, decorate=False)
        assert mf.A.values.tolist() == [0.7, 0.8, 0.9]
        for name in whole.variables:
            np.testing.assert_array_equal(mf[name].values, whole[name].values, err_msg=name)
        assert mf.regime.dtype.kind == "i"
        for key in ("shard_index", "shard_count", "shard_rows", "cells_failed", "dsac_checksum"):
            assert key not in mf.attrs, key
        assert mf.attrs["sweep_fingerprint"] == whole.attrs["sweep_fingerprint"]
    # dsac's own view of one shard still has them (from the file's group)
    one = io.read_dataset(shards[1])
    assert (one.attrs["shard_index"], one.attrs["shard_count"], one.attrs["shard_rows"]) == \
        (1, 3, "A[1:2]")


def test_shards_of_a_larger_shards_value_are_not_read(files, tmp_path):
    sw3, shards3, merged = files
    d = tmp_path / "s"
    d.mkdir()
    for p in shards3:  # a run with shards: 3 ...
        (d / p.name).write_bytes(p.read_bytes())
    sw2 = _sweep(shards=2)  # ... then shards: 2 into the same folder
    two = [io.write_dataset(S.run_shard(sw2, i), d / f"shard~{i}.nc") for i in range(2)]
    assert S.merge.current_shards(d) == two
    ds = S.open_shards(d, decorate=False)
    assert ds.A.values.tolist() == [0.7, 0.8, 0.9]
    assert S.merge.leftover_shards(d, two) == [d / "shard~2.nc"]
    # the same bytes whatever the shard count
    io.write_dataset(ds, tmp_path / "two.nc")
    assert (tmp_path / "two.nc").read_bytes() == merged.read_bytes()


# -- every file the workflow writes ---------------------------------------------------------
def _workflow():
    """tests/workflow/test_workflow.py as a module: its Snakemake runner and work folder (the test
    modules are no package, --import-mode=importlib)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("_dsac_test_workflow",
                                                  ROOT / "tests" / "workflow" / "test_workflow.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def workflow_files(tmp_path_factory):
    """The .test config's NetCDF files, written by the workflow into a temporary folder."""
    wf = _workflow()
    cfg = yaml.safe_load(wf.TEST_CONFIG.read_text())
    wd = wf.make_workdir(tmp_path_factory.mktemp("wfcf"), cfg)
    targets = [f"results/sweeps/{s}.nc" for s in cfg["sweeps"]]
    targets += ["results/reproduction/basin.nc", "results/reproduction/maps.nc"]
    wf.ok(wf.snakemake(wd, "--cores", "2", *targets))
    return wd, cfg


@pytest.mark.slow
def test_cf_checker_finds_no_error_in_any_file_the_workflow_writes(workflow_files):
    wd, cfg = workflow_files
    paths = sorted((wd / "results").rglob("*.nc"))
    names = {str(p.relative_to(wd / "results")) for p in paths}
    assert {"reproduction/basin.nc", "reproduction/maps.nc"} <= names
    assert {f"sweeps/{s}.nc" for s in cfg["sweeps"]} <= names
    assert "sweeps/stability_map/shard~3.nc" in names  # the shards too
    for p in paths:
        errors, warnings = cf_check(p)
        assert errors == [], (p, errors)
        # the one warning: CF advises against names that differ only in case (l_s, L_s: the
        # paper's symbols)
        assert {w for w in warnings if "variable clash" not in w} == set(), (p, warnings)
        with xr.open_dataset(p) as ds:
            assert ds.attrs["Conventions"] == io.CONVENTIONS, p
            for name, v in ds.variables.items():
                assert "units" in v.attrs and "long_name" in v.attrs, (p, name)
                # the empty tables of dsac/io/cf_tables hide no check
                assert not {"standard_name", "area_type", "region"} & set(v.attrs), (p, name)
                if v.dtype.kind in "iu":
                    assert "_FillValue" not in v.encoding, (p, name)


@pytest.mark.slow
def test_lowering_shards_leaves_only_the_new_shards(workflow_files):
    wf = _workflow()
    wd, cfg = workflow_files
    before = (wd / "results" / "sweeps" / "stability_map.nc").read_bytes()
    cfg = {**cfg, "sweeps": {**cfg["sweeps"],
                             "stability_map": {**cfg["sweeps"]["stability_map"], "shards": 2}}}
    (wd / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    wf.ok(wf.snakemake(wd, "--cores", "2", "results/sweeps/stability_map.nc"))
    d = wd / "results" / "sweeps" / "stability_map"
    assert sorted(p.name for p in d.glob("shard~*.nc")) == ["shard~0.nc", "shard~1.nc"]
    assert (wd / "results" / "sweeps" / "stability_map.nc").read_bytes() == before
    with xr.open_mfdataset(str(d / "shard~*.nc"), combine="by_coords") as mf:
        assert mf.sizes["A"] == 4 and "shard_count" not in mf.attrs


def test_yes_no_codes_read_alike_and_a_missing_file_names_both_workflows(files, tmp_path):
    """The two yes/no codes of classify say it the same way (``stable`` read "unstable stable"
    where ``stable_p2`` read "no yes"); a results file that is not there names what writes the
    paper's and a study's files, not only make paper."""
    _sw, _shards, merged = files
    with xr.open_dataset(merged) as ds:
        assert ds.stable.attrs["flag_meanings"] == ds.stable_p2.attrs["flag_meanings"] == "no yes"
    with pytest.raises(FileNotFoundError) as e:
        io.open_results(tmp_path / "results" / "sweeps" / "none.nc")
    assert "make paper" in str(e.value) and "dsac study FILE --out DIR" in str(e.value)
