"""Integrity of the shards: truncated, empty, garbage and bit-flipped shards are one-line errors
naming the file (merge, open_results, the merge rule); random bit flips are detected or
harmless, never a silently different number; shards that disagree in metadata or variables, or
hold cells without status, are refused naming the shard (beyond tests/study/test_sweep.py's
cases); stale temporaries are removed, live ones kept.

What was injected is counted in the terminal summary ("reliability: faults injected and bad
inputs tried").
"""

from __future__ import annotations

import copy
import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from support import (
    KILL_CONFIG,
    TARGET,
    run_smk,
    smk_env,
)
from support import count as _count
from support import one_line as _one_line
from support import resolved as _resolved
from support import same_bytes as _same_bytes
from support import smk_cmd as _smk_cmd
from support import write_config as _write_config

from dsac import io as dio
from dsac import study as S
from dsac.io import open_results

pytestmark = pytest.mark.usefixtures("reliability_tally")

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def _smk_env() -> dict:
    return smk_env(pythonpath=False)


def _run_smk(wd: Path, *args: str, timeout: float = 180) -> subprocess.CompletedProcess:
    return run_smk(wd, *args, timeout=timeout, pythonpath=False)


SMALL = {
    "grid": {"A": {"values": [0.7, 0.8, 0.9]}, "omega": {"values": [20.0, 30.0]}},
    "analysis": {"orbit": {"n_maps": 5, "n_transient": 20}, "climb": {"n": 5, "n_transient": 10}},
    "shards": 3,
}


@pytest.fixture(scope="module")
def small_shards(tmp_path_factory):
    d = tmp_path_factory.mktemp("small")
    sw = _resolved(SMALL, "small")
    paths = [dio.write_dataset(S.run_shard(sw, i), d / f"shard~{i}.nc") for i in range(3)]
    return sw, paths


def _flip_coordinate_byte(data: bytes, values: np.ndarray) -> bytes:
    pos = data.find(values.astype("<f8").tobytes())
    assert pos >= 0
    b = bytearray(data)
    b[pos + 3] ^= 0x10
    return bytes(b)


def _corruptions(good: bytes, coord: np.ndarray) -> dict[str, bytes]:
    rng = random.Random(6)
    mid = len(good) // 2
    return {
        "truncated-half": good[:mid],
        "truncated-header": good[:64],
        "empty": b"",
        "garbage": bytes(rng.getrandbits(8) for _ in range(4096)),
        "text": b"this is not NetCDF\n",
        "coordinate-bit-flip": _flip_coordinate_byte(good, coord),  # caught by Fletcher-32
    }


def test_corrupted_shards_are_one_line_errors_naming_the_file(small_shards, tmp_path):
    """Truncated, empty, garbage, text, and one flipped bit in a coordinate (Fletcher-32):
    merge_shards raises MergeError, open_results on the file raises
    UnreadableFileError and open_shards on the directory MergeError; one line naming the file."""
    sw, paths = small_shards
    good = paths[1].read_bytes()
    with open_results(paths[1], decorate=False) as ds:
        coord = ds.omega.values
    for name, data in _corruptions(good, coord).items():
        d = tmp_path / name
        d.mkdir()
        for i, p in enumerate(paths):
            (d / p.name).write_bytes(data if i == 1 else p.read_bytes())
        bad = d / paths[1].name
        _count("corrupted shard files")
        with pytest.raises(S.MergeError) as e:
            S.merge_shards([d / p.name for p in paths], sw)
        msg = _one_line(str(e.value))
        assert str(bad) in msg and "truncated or corrupted" in msg, (name, msg)
        with pytest.raises(dio.UnreadableFileError) as e:
            open_results(bad)
        assert str(bad) in _one_line(str(e.value)), name
        assert isinstance(e.value, OSError)
        with pytest.raises(S.MergeError) as e:
            S.open_shards(d)
        assert str(bad) in _one_line(str(e.value)), name
    # a directory under a shard's name, a missing shard file
    d = tmp_path / "dir"
    d.mkdir()
    (d / "shard~0.nc").mkdir()
    with pytest.raises(S.MergeError, match="shard~0.nc: not a file"):
        S.merge_shards([d / "shard~0.nc", *paths[1:]], sw)
    with pytest.raises(S.MergeError, match="shard~9.nc: no such file"):
        S.merge_shards([*paths, d / "shard~9.nc"], sw)


def test_random_bit_flips_are_detected_or_harmless(small_shards, tmp_path):
    """150 random single-bit flips anywhere in a shard: each read either fails with one line
    naming the file or returns exactly the data written, never a silently different number.
    (Fletcher-32 alone let 2 in 300 through, flips in HDF5's chunk index: the content
    checksum attribute catches those.)"""
    _sw, paths = small_shards
    good = paths[0].read_bytes()
    ref = dio.read_dataset(paths[0])
    rng = random.Random(61)
    bad = tmp_path / "shard~0.nc"
    detected = 0
    for _ in range(150):
        b = bytearray(good)
        b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
        bad.write_bytes(bytes(b))
        _count("bit flips injected")
        try:
            got = dio.read_dataset(bad)
        except dio.UnreadableFileError as e:
            assert str(bad) in _one_line(str(e))
            detected += 1
            continue
        _same_bytes(ref, got, "undetected flip")
        assert got.attrs == ref.attrs
    _count("bit flips detected (the rest hit unused bytes)", detected)
    assert detected > 0


def test_a_rewritten_value_fails_the_content_checksum(small_shards, tmp_path):
    """A value changed in place through the NetCDF library (valid HDF5, Fletcher-32 redone):
    the content checksum written with the file catches it, and so does the file whose
    checksum was deleted too (tests/io/test_checksums.py)."""
    import netCDF4

    _sw, paths = small_shards
    bad = tmp_path / "shard~0.nc"
    bad.write_bytes(paths[0].read_bytes())
    with netCDF4.Dataset(bad, "a") as nc:
        nc["climb_per_leap"][0, 0] = nc["climb_per_leap"][0, 0] + 1e-9
    with pytest.raises(dio.UnreadableFileError, match=r"shard~0\.nc: contents differ from the "
                                                     "checksum"):
        dio.read_dataset(bad)
    with netCDF4.Dataset(bad, "a") as nc:
        nc.groups[dio.FILE_GROUP].delncattr(dio.CHECKSUM_ATTR)
    with pytest.raises(dio.UnreadableFileError, match=r"shard~0\.nc: the checksum written "
                                                     "with it is missing"):
        dio.read_dataset(bad)


def _edited(path: Path, out: Path, edit) -> Path:
    ds = dio.read_dataset(path)
    edit(ds)
    return dio.write_dataset(ds, out)


@pytest.mark.parametrize(("edit", "needle"), [
    (lambda ds: ds.attrs.update(physical_set='{"d_wall":0.05,"g":0.98}'), "physical_set"),
    (lambda ds: ds.attrs.update(sweep_name="other"), "sweep_name"),
    (lambda ds: ds.attrs.update(grid_dims="omega A"), "grid_dims"),
    (lambda ds: ds.attrs.pop("tolerances"), "global attribute 'tolerances' missing"),
    (lambda ds: ds.__delitem__("climb_per_leap"), "variables climb_per_leap"),
    (lambda ds: ds["status"].values.__setitem__((0, 0), -1), "1 cells hold no status"),
    (lambda ds: ds.__setitem__("omega", ds.omega + 1.0), "coordinate 'omega' differs"),
    (lambda ds: ds.__setitem__("A", ds.A + 0.05), "not on the grid"),
], ids=["physical-set", "sweep-name", "grid-dims", "attr-missing", "variable-missing",
        "cell-without-status", "inner-coordinate", "outer-coordinate"])
def test_merge_refuses_a_bad_shard_and_names_it(small_shards, tmp_path, edit, needle):
    """Beyond tests/study/test_sweep.py (missing, duplicated, reading/release/tolerances/version,
    fingerprint): the physical set, sweep name, grid dims, a missing attribute, a missing
    variable, a cell without status, coordinates off the grid."""
    sw, paths = small_shards
    bad = _edited(paths[1], tmp_path / "shard~1.nc", edit)
    _count("inconsistent shards")
    for against in (sw, None):  # with the config (the workflow) and shards among themselves
        if against is None and needle in ("not on the grid",):
            continue  # without the config, a shard's own grid is the reference
        with pytest.raises(S.MergeError) as e:
            S.merge_shards([paths[0], bad, paths[2]], against)
        msg = _one_line(str(e.value))
        assert needle in msg and str(bad) in msg, msg


def test_merge_refuses_shards_that_disagree_on_variables(small_shards, tmp_path):
    """Two shards of the same sweep where one lost a variable: named, also without the config."""
    _sw, paths = small_shards
    bad = _edited(paths[2], tmp_path / "shard~2.nc", lambda ds: ds.__delitem__("orbit_climb"))
    with pytest.raises(S.MergeError, match=r"shard~2\.nc: variables orbit_climb differ from"):
        S.merge_shards([paths[0], paths[1], bad])


def test_stale_temporaries_are_removed_live_ones_kept(small_shards, tmp_path):
    """A killed writer's temporary (same host, dead pid) is removed when the file is written
    again; a live writer's, another host's, and other files' temporaries are kept."""
    import socket

    sw, paths = small_shards
    ds = dio.read_dataset(paths[0])
    target = tmp_path / "shard~0.nc"
    host = socket.gethostname()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".shard~0.nc.{host}.{dead.pid}.tmp"
    live = tmp_path / f".shard~0.nc.{host}.{os.getppid()}.tmp"
    other_host = tmp_path / ".shard~0.nc.elsewhere.1.tmp"
    other_file = tmp_path / f".shard~1.nc.{host}.{dead.pid}.tmp"
    for p in (stale, live, other_host, other_file):
        p.write_bytes(b"half a file")
    dio.write_dataset(ds, target)
    _count("stale temporaries planted")
    assert not stale.exists()
    assert live.exists() and other_host.exists() and other_file.exists()
    assert dio.read_dataset(target).equals(ds)


@pytest.mark.slow
def test_merge_rule_names_a_corrupted_shard(tmp_path):
    """Through the real workflow: a shard truncated after the run makes the merge rule fail
    with one line naming it (in the rule's log); deleting it and rerunning repairs it."""
    cfg = copy.deepcopy(KILL_CONFIG)
    cfg["sweeps"]["slow"]["grid"]["omega"]["num"] = 2
    cfg["sweeps"]["slow"]["shards"] = 2
    wd = _write_config(tmp_path / "wf", cfg)
    _run_smk(wd, "--cores", "2", TARGET)
    shard = wd / "results" / "sweeps" / "slow" / "shard~1.nc"
    data = shard.read_bytes()
    good = open_results(wd / TARGET, decorate=False)
    shard.write_bytes(data[: len(data) // 2])
    (wd / TARGET).unlink()
    _count("corrupted shard files")
    proc = subprocess.run(_smk_cmd(wd, "--cores", "1", TARGET), cwd=wd, env=_smk_env(),
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    log = (wd / "results" / "logs" / "merge_sweep" / "slow.log").read_text()
    lines = [ln for ln in log.splitlines() if ln.startswith("merge_sweep: ")]
    assert len(lines) >= 1 and "shard~1.nc" in lines[0] and "truncated or corrupted" in lines[0]
    assert "Traceback" not in log
    shard.unlink()
    _run_smk(wd, "--cores", "2", TARGET)
    _same_bytes(good, open_results(wd / TARGET, decorate=False), "repaired")
