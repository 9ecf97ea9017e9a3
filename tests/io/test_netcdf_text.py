"""Unrecoverable files: strings NetCDF cannot store are config errors on load and refused by
the writer.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from support import base_config as _base_config
from support import config_error as _config_error

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


@pytest.mark.parametrize(("where", "text", "allowed"), [
    (("sweeps", "ls_bif", "description"), "Fig. 8\0 sweep", "without NUL"),
    (("sweeps", "ls_bif", "description"), "lone \ud800 surrogate", "valid Unicode"),
    (("figures", "fig5_omega_15_30", "options", "label"), "x\0", "without NUL"),
])
def test_text_netcdf_cannot_store_is_a_config_error(figures, where, text, allowed):
    """A NUL (or a lone surrogate) in a sweep's description, or in any string of the config:
    a one-line config error naming the key on load (a shard written with the NUL stripped would
    never match its checksum, and delete-and-rerun would repeat that forever)."""
    cfg = _base_config()
    node = cfg
    for k in where[:-1]:
        node = node[k]
    node[where[-1]] = text
    msg = _config_error(cfg, figures)
    assert msg.startswith(f"config error: {'.'.join(where)} = ") and allowed in msg, msg


def test_write_dataset_refuses_text_netcdf_cannot_store(tmp_path):
    import numpy as np
    import xarray as xr

    from dsac import io as dio

    ds = xr.Dataset({"v": ("x", np.arange(3.0), {"units": "1", "long_name": "a\0b"})},
                    attrs={"summary": "fine"})
    target = tmp_path / "x.nc"
    with pytest.raises(ValueError, match=r"x\.nc: attribute v:long_name = 'a\\x00b'"):
        dio.write_dataset(ds, target)
    assert not list(tmp_path.iterdir())
    ds["v"].attrs["long_name"] = "ab"
    ds.attrs["summary"] = "\ud800"
    with pytest.raises(ValueError, match=r"attribute summary"):
        dio.write_dataset(ds, target)
    assert not list(tmp_path.iterdir())
