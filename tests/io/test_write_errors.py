"""Write errors name the file: a full disk during a NetCDF write and for figures (a tmpfs,
needs root; skipped otherwise), and a NetCDF library error as an OSError.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest


@pytest.fixture
def tiny_disk(tmp_path):
    """A 2 MB tmpfs (needs root); skipped where it cannot be mounted."""
    d = tmp_path / "tiny"
    d.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(d)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs: {r.stderr.strip()}")
    try:
        yield d
    finally:
        subprocess.run(["umount", "-l", str(d)], check=False)


def _big_dataset():
    import numpy as np
    import xarray as xr

    return xr.Dataset({"v": ("x", np.random.default_rng(0).random(600_000), {"units": "1"})})


def test_full_disk_during_a_netcdf_write_is_one_line_naming_the_file(tiny_disk):
    """A full disk (netCDF4's opaque ``RuntimeError: NetCDF: HDF error``) is an OSError naming
    the file and "no space left", nothing left behind; in a workflow job, one log line."""
    from dsac import io as dio
    from dsac import study as S
    from dsac.study import jobs  # noqa: F401 - S.jobs

    target = tiny_disk / "sweeps" / "x.nc"
    with pytest.raises(OSError) as e:
        dio.write_dataset(_big_dataset(), target)
    assert e.value.errno == 28 and e.value.filename == str(target)
    assert S.jobs._os_error_text(e.value) == f"{target}: cannot write, no space left on device"
    assert not list(target.parent.iterdir())  # no temporary, no half file
    log = tiny_disk.parent / "job.log"
    with pytest.raises(SystemExit) as ex, S.jobs.job(log, "sweep_shard"):
        dio.write_dataset(_big_dataset(), target)
    assert ex.value.code == 1
    assert log.read_text() == (f"sweep_shard: error: {target}: cannot write, no space left on "
                               "device\n")


def test_full_disk_for_figures_names_the_file(tiny_disk):
    import numpy as np

    from dsac.plots.style import paper_style, save

    with paper_style() as plt:
        fig, ax = plt.subplots(figsize=(20, 20))
        ax.imshow(np.random.default_rng(1).random((1500, 1500)))
        with pytest.raises(OSError) as e:
            save(fig, tiny_disk / "f.png", tiny_disk / "f.pdf")
        plt.close(fig)
    assert e.value.errno == 28 and e.value.filename == str(tiny_disk / "f.png")
    assert not list(tiny_disk.iterdir())


def test_netcdf_library_error_is_an_oserror_naming_the_file(tmp_path, monkeypatch):
    """Without a real full disk: netCDF4's RuntimeError is an OSError naming the file, with the
    library's words when the disk is not full, "no space left" when it is."""
    import xarray as xr

    from dsac import io as dio

    def hdf_error(self, path, *a, **k):
        Path(path).write_bytes(b"half")
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", hdf_error)
    with pytest.raises(OSError, match=r"cannot write \(NetCDF: HDF error\)") as e:
        dio.write_dataset(_big_dataset(), tmp_path / "x.nc")
    assert e.value.filename == str(tmp_path / "x.nc") and not list(tmp_path.iterdir())
    monkeypatch.setattr(dio.netcdf, "_disk_full", lambda folder: True)  # where write_dataset looks
    with pytest.raises(OSError, match="no space left on device") as e:
        dio.write_dataset(_big_dataset(), tmp_path / "x.nc")
    assert e.value.errno == 28 and not list(tmp_path.iterdir())
