"""A shard's dataset as dsac.io writes it: dimensions, attributes, integer codes with their
flag tables, CF conventions, compression and declared fills; and the write is atomic
(``dsac.io.atomic_path``, the one atomic writer of the package).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dsac import io
from dsac.io import code, open_results

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


# -- datasets -------------------------------------------------------------------------------
def test_shard_dataset_dims_attrs_and_cf(shards):
    sw, paths, whole, _d = shards
    ds = open_results(paths[0], decorate=False)
    assert list(ds.regime.dims) == ["A", "omega"]
    assert ds.sizes["A"] == 2 and ds.sizes["omega"] == 2 and ds.sizes["map"] == 8
    for name, v in list(ds.data_vars.items()) + list(ds.coords.items()):
        assert "units" in v.attrs and "long_name" in v.attrs, name
    for name in ("regime", "stable", "status", "orbit_status", "p1_status"):
        v = ds[name]
        assert v.dtype.kind == "i", name
        assert len(v.attrs["flag_values"]) == len(v.attrs["flag_meanings"].split()), name
    for key in ("model_reading", "release_rule", "tolerances", "dsac_version", "sweep_config",
                "sweep_fingerprint", "Conventions"):
        assert key in ds.attrs, key
    assert json.loads(ds.attrs["sweep_config"])["name"] == "m"
    assert json.loads(ds.attrs["tolerances"])["rtol"] == 1e-10
    assert ds.attrs["release_rule"] == "paper"
    assert ds.attrs["shard_index"] == 0 and ds.attrs["shard_count"] == 2
    assert ds.attrs["shard_rows"] == "A[0:2]"  # a contiguous block of the outer dimension
    np.testing.assert_array_equal(ds.A.values, whole.A.values[0:2])
    if 0.8 not in ds.A.values:
        ds = open_results(paths[1], decorate=False)
    # the gamma coordinate follows omega
    np.testing.assert_allclose(ds.gamma.values, 0.98 / (0.045 * ds.omega.values ** 2))
    # Table I neighbourhood: a stable period-1 gait
    c = ds.sel(A=0.8, omega=20.0)
    assert int(c.regime) == code(ds.regime, "stable_p1")
    assert int(c.stable) == 1 and int(c.period) == 1
    assert float(c.max_modulus) < 1.0


def test_netcdf_is_compressed_with_declared_fills(shards):
    import netCDF4

    _sw, paths, _whole, _d = shards
    with netCDF4.Dataset(paths[0]) as nc:
        v = nc.variables["orbit_theta"]
        assert v.filters()["zlib"] is True
        assert np.isnan(v.getncattr("_FillValue"))
        # a code declares no fill (xarray would make it float): -1 lies below valid_min
        assert "_FillValue" not in nc.variables["regime"].ncattrs()
        assert nc.variables["regime"].getncattr("valid_min") == 0


def test_write_is_atomic(tmp_path, monkeypatch, shards):
    _sw, _paths, whole, _d = shards
    target = tmp_path / "out.nc"

    def boom(self, path, *a, **k):
        Path(path).write_bytes(b"half")
        raise OSError("disk full")

    monkeypatch.setattr(type(whole), "to_netcdf", boom)
    with pytest.raises(OSError):
        io.write_dataset(whole, target)
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary left behind


def test_atomic_path_renames_on_success_removes_on_error(tmp_path):
    """The one atomic writer of the package (NetCDF, figures, animation, tables)."""
    target = tmp_path / "sub" / "table.csv"
    with io.atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp.name.endswith(".tmp")
        tmp.write_text("a,b\n")
        assert not target.exists()  # nothing under the final name before the rename
    assert target.read_text() == "a,b\n"
    with pytest.raises(RuntimeError), io.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("writer failed")
    assert target.read_text() == "a,b\n"  # the old file stays, the temporary is gone
    assert [p.name for p in target.parent.iterdir()] == ["table.csv"]
