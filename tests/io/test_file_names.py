"""Odd file names and paths: an animation ``--out`` and a path near PATH_MAX; names and
folders that are not UTF-8, for the CLI, NetCDF and the whole workflow (marked ``slow``).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from support import (
    ANIM,
    SMALL,
)
from support import assert_ok as _ok
from support import cli as _cli
from support import smk as _smk
from support import smk_env as _smk_env
from support import tiny_ds as _tiny_ds
from support import write_config as _write_config

ROOT = Path(__file__).resolve().parents[2]


def test_a_long_animation_out_and_a_path_near_path_max(tmp_path):
    name = "a" * 251 + ".gif"
    code, out, err = _cli(ANIM + ["--leaps", "1", "--frames-per-leap", "2", "--dpi", "20",
                                  "--out", str(tmp_path / name), "--json"])
    assert code == 0 and err == "" and (tmp_path / name).stat().st_size > 100, err
    from dsac import io as dio

    deep = tmp_path
    while len(str(deep)) < 3800:
        deep = deep / ("c" * 200)
    target = deep / ("d" * (4095 - len(str(deep)) - 1 - 3 - 40) + ".nc")  # 4055 bytes
    dio.write_dataset(_tiny_ds(), target)
    assert dio.read_dataset(target).sizes["x"] == 3


def test_non_utf8_out_path_and_folders(tmp_path):
    """``--out`` with bytes that are not UTF-8: the GIF is written under those bytes, and the
    text output (stdout strict UTF-8) shows them escaped, not a UnicodeEncodeError traceback
    after the file was written. NetCDF (netCDF4 encodes paths as UTF-8) writes and reads in a
    folder, and under a name, that are not UTF-8."""
    from dsac import io as dio

    out = os.fsdecode(bytes(tmp_path) + b"/\xff\xfe.gif")
    proc = subprocess.run([sys.executable, "-m", "dsac", *ANIM, "--leaps", "1",
                           "--frames-per-leap", "2", "--dpi", "20", "--out", out],
                          capture_output=True, env=dict(_smk_env(),
                                                        PYTHONIOENCODING="utf-8:strict"),
                          timeout=120)
    assert proc.returncode == 0 and proc.stderr == b"", proc.stderr[-500:]
    assert b"\\udcff\\udcfe.gif" in proc.stdout
    assert os.path.getsize(os.fsencode(out)) > 100
    folder = Path(os.fsdecode(bytes(tmp_path) + b"/dir\xff"))
    folder.mkdir()
    for name in ("a.nc", os.fsdecode(b"b\xfe.nc")):
        p = dio.write_dataset(_tiny_ds(), folder / name)
        assert dio.read_dataset(p).v.values.tolist() == [0.0, 1.0, 2.0]
    assert sorted(os.listdir(os.fsencode(folder))) == [b"a.nc", b"b\xfe.nc"]


@pytest.mark.slow
def test_the_workflow_in_a_folder_that_is_not_utf8(tmp_path):
    """netCDF4 encodes paths as UTF-8: every shard job failed (UnicodeEncodeError) in a working
    directory whose name is not UTF-8. It completes (Snakemake's own logging prints encoding
    errors there; they are not ours)."""
    from dsac.io import read_dataset

    wd = _write_config(Path(os.fsdecode(bytes(tmp_path) + b"/run\xff\xfe")), SMALL)
    _ok(_smk(wd, "--cores", "2", "results/sweeps/small.nc"))
    assert read_dataset(wd / "results" / "sweeps" / "small.nc").attrs["sweep_name"] == "small"
