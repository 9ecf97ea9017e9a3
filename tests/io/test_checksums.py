"""A checksum cannot be removed: every file dsac writes carries one, and a reader requires it.

Reproduces: a value changed with netCDF4 and the checksum attribute deleted (unguarded,
``open_results`` would return the changed value and a rerun of the study keep it); the group
``/dsac`` copied away (an xarray copy of a result); a change detected after a study's run
(``dsac study`` fails without printing "done" on stdout first); two shard files' names swapped
(the message names the swap, not "no shard files").
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from dsac import io as dio
from dsac import study as S

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    """A 2 x 2 sweep in two shards (one row of A each), written by write_dataset."""
    d = tmp_path_factory.mktemp("shards")
    cfg = S.check_config({"sweeps": {"m": {
        "grid": {"A": {"values": [0.7, 0.8]}, "omega": {"values": [20.0, 40.0]}},
        "analysis": {"climb": {"n": 3, "n_transient": 3}}, "shards": 2}},
        "figures": {}, "animation": {"enabled": False}}, SCHEMA)
    sw = S.resolve_sweep(cfg, "m")
    paths = [dio.write_dataset(S.run_shard(sw, i), d / f"shard~{i}.nc") for i in range(2)]
    merged = dio.write_dataset(S.merge_shards(paths, sw), d / "m.nc")
    return sw, paths, merged


def _copy(src: Path, dst: Path) -> Path:
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_bytes(src.read_bytes())
    return dst


def _edit_and_drop_checksum(path: Path) -> None:
    import netCDF4

    with netCDF4.Dataset(path, "a") as nc:
        nc["climb_per_leap"][0, 0] = nc["climb_per_leap"][0, 0] + 1.0
        nc.groups[dio.FILE_GROUP].delncattr(dio.CHECKSUM_ATTR)


def _one_line(msg: str) -> str:
    assert msg and "\n" not in msg.strip() and "Traceback" not in msg, msg
    return msg


def test_a_value_changed_and_the_checksum_deleted_is_refused(shards, tmp_path):
    _sw, _paths, merged = shards
    bad = _copy(merged, tmp_path / "m.nc")
    _edit_and_drop_checksum(bad)
    for read in (dio.read_dataset, dio.open_results,
                 lambda p: dio.open_results(p, require_checksum=False)):
        with pytest.raises(dio.UnreadableFileError) as e:
            read(bad)
        msg = _one_line(str(e.value))
        assert msg.startswith(f"{bad}: the checksum written with it is missing "
                              f"(attribute dsac_checksum of group /dsac): changed after it "
                              "was written"), msg


def test_only_the_checksum_deleted_is_refused_too(shards, tmp_path):
    import netCDF4

    _sw, paths, _m = shards
    bad = _copy(paths[0], tmp_path / "shard~0.nc")
    with netCDF4.Dataset(bad, "a") as nc:
        nc.groups[dio.FILE_GROUP].delncattr(dio.CHECKSUM_ATTR)
    with pytest.raises(dio.UnreadableFileError, match="checksum written with it is missing"):
        dio.read_dataset(bad)
    with pytest.raises(S.MergeError, match=r"shard~0\.nc: the checksum written with it is "
                                           "missing"):
        S.merge_shards([bad, paths[1]])


def test_a_file_without_the_group_is_not_ours(shards, tmp_path):
    """An xarray copy of a result (xarray writes the root group only): refused as a file dsac
    did not write, one line saying how to open a file of one's own; opened unchecked when
    asked (the user's subset)."""
    _sw, _paths, merged = shards
    with xr.open_dataset(merged) as ds:
        changed = ds.load()
    changed["climb_per_leap"] = changed.climb_per_leap + 1.0
    foreign = tmp_path / "copy.nc"
    changed.to_netcdf(foreign)
    with pytest.raises(dio.ForeignFileError) as e:
        dio.open_results(foreign)
    msg = _one_line(str(e.value))
    assert msg == (f"{foreign}: not a file written by dsac (no group /dsac with its checksum), "
                   "so its contents cannot be checked; a file of your own (e.g. a subset saved "
                   "with xarray) opens with open_results(path, require_checksum=False)")
    assert isinstance(e.value, dio.UnreadableFileError) and isinstance(e.value, OSError)
    mine = dio.open_results(foreign, require_checksum=False)
    np.testing.assert_array_equal(mine.climb_per_leap.values, changed.climb_per_leap.values)


def test_a_shard_without_the_group_is_stale_and_recomputed(shards, tmp_path):
    sw, paths, _m = shards
    with xr.open_dataset(paths[1]) as ds:
        copied = ds.load()
    d = tmp_path / "s"
    d.mkdir()
    first = _copy(paths[0], d / "shard~0.nc")
    copied.to_netcdf(d / "shard~1.nc")
    stale = S.stale_shards([first, d / "shard~1.nc"], sw)
    assert [e.path for e in stale] == [d / "shard~1.nc"]
    assert "not a file written by dsac" in str(stale[0])
    with pytest.raises(S.StaleShardError, match=r"shard~1\.nc: not a file written by dsac"):
        S.merge_shards([first, d / "shard~1.nc"], sw)


def test_swapped_shard_names_say_what_is_wrong(shards, tmp_path):
    sw, paths, _m = shards
    d = tmp_path / "swapped"
    _copy(paths[0], d / "shard~1.nc")
    _copy(paths[1], d / "shard~0.nc")
    want = (f"{d / 'shard~0.nc'}: holds rows A[1:2] (shard 1 of 2), expected rows A[0:1] "
            "(shard 0): shard files renamed or swapped; rename them back, or delete them and "
            "rerun to recompute them")
    with pytest.raises(S.MergeError) as e:
        S.open_shards(d)
    assert _one_line(str(e.value)) == want
    with pytest.raises(S.MergeError) as e:
        S.merge_shards([d / "shard~0.nc", d / "shard~1.nc"], sw)
    assert str(e.value) == want
    # a shard renamed beyond the count
    d2 = tmp_path / "beyond"
    _copy(paths[0], d2 / "shard~0.nc")
    _copy(paths[1], d2 / "shard~5.nc")
    with pytest.raises(S.MergeError, match=r"shard~5\.nc: holds rows A\[1:2\] \(shard 1 of 2\), "
                                           r"expected rows none \(beyond the shard count\)"):
        S.open_shards(d2)


STUDY = ("sweeps:\n  m:\n    grid:\n      A: {values: [0.7, 0.8]}\n"
         "      omega: {values: [20.0, 40.0]}\n    analysis:\n"
         "      climb: {n: 3, n_transient: 3}\n    shards: 2\nfigures: {}\n")


def test_checksum_problem_reads_the_group_only(shards, tmp_path):
    import netCDF4

    _sw, paths, merged = shards
    assert dio.checksum_problem(merged) is None and dio.checksum_problem(tmp_path / "x") is None
    bad = _copy(paths[0], tmp_path / "a" / "shard~0.nc")
    with netCDF4.Dataset(bad, "a") as nc:  # a changed value alone: read_dataset's business
        nc["climb_per_leap"][0, 0] = nc["climb_per_leap"][0, 0] + 1.0
    assert dio.checksum_problem(bad) is None
    _edit_and_drop_checksum(bad)
    assert dio.checksum_problem(bad) == (f"{bad}: the checksum written with it is missing "
                                         "(attribute dsac_checksum of group /dsac): changed "
                                         "after it was written; delete it and rerun to "
                                         "recompute it")
    with xr.open_dataset(merged) as ds:
        ds.load().to_netcdf(tmp_path / "copy.nc")
    assert "not a file written by dsac" in dio.checksum_problem(tmp_path / "copy.nc")
    # the merged file of each sweep under a folder (one not there yet is nothing to trust)
    root = tmp_path / "study"
    _copy(merged, root / "results" / "sweeps" / "m.nc")
    _copy(bad, root / "results" / "sweeps" / "n.nc")
    assert S.untrusted_files(["m", "n", "absent"], root) == [
        dio.checksum_problem(root / "results" / "sweeps" / "n.nc")]


def _fake_snakemake(monkeypatch) -> None:
    """Snakemake that has nothing to do (the changed file is newer than its inputs)."""
    from dsac.cli import study as cli_study

    monkeypatch.setattr(cli_study, "_run", lambda *a, **k: 0)


def _study_folder(study: Path, out: Path, capsys) -> bytes:
    """``out`` made a study folder of ``study`` by a first run (Snakemake faked: nothing done),
    as dsac study refuses a non-empty folder that is not a study's; its config's bytes."""
    from dsac.cli import main

    assert main(["study", str(study), "--out", str(out)]) == 0
    capsys.readouterr()
    return (out / "config" / "config.yaml").read_bytes()


def test_dsac_study_after_a_removed_checksum_is_one_failure_exit_2(shards, tmp_path, capsys,
                                                                  monkeypatch):
    """Refused before Snakemake runs (nothing written: the study folder's config stays as it
    was): one line, exit 2, nothing on stdout."""
    from dsac.cli import main

    _sw, _paths, merged = shards
    study = tmp_path / "s.yaml"
    study.write_text(STUDY)
    out = tmp_path / "run"
    _fake_snakemake(monkeypatch)
    config = _study_folder(study, out, capsys)
    bad = _copy(merged, out / "results" / "sweeps" / "m.nc")
    _edit_and_drop_checksum(bad)
    code = main(["study", str(study), "--out", str(out)])
    cap = capsys.readouterr()
    assert code == 2 and cap.out == ""
    assert cap.err == (f"dsac: error: {bad}: the checksum written with it is missing (attribute "
                       "dsac_checksum of group /dsac): changed after it was written; delete it "
                       "and rerun to recompute it\n")
    assert (out / "config" / "config.yaml").read_bytes() == config


def test_dsac_study_after_a_changed_value_is_one_failure_exit_2(shards, tmp_path, capsys,
                                                               monkeypatch):
    """The checksum kept, a value changed: the summary reads every dataset before anything
    claims success (never "dsac study: done" first, then the error)."""
    import netCDF4

    from dsac.cli import main

    _sw, _paths, merged = shards
    study = tmp_path / "s.yaml"
    study.write_text(STUDY)
    out = tmp_path / "run"
    _fake_snakemake(monkeypatch)
    _study_folder(study, out, capsys)
    bad = _copy(merged, out / "results" / "sweeps" / "m.nc")
    with netCDF4.Dataset(bad, "a") as nc:
        nc["climb_per_leap"][0, 0] = nc["climb_per_leap"][0, 0] + 1.0
    code = main(["study", str(study), "--out", str(out)])
    cap = capsys.readouterr()
    assert code == 2 and cap.out == ""
    assert cap.err.splitlines()[-1] == (f"dsac: error: {bad}: contents differ from the checksum "
                                        "written with them, truncated or corrupted; delete it "
                                        "and rerun to recompute it")


@pytest.mark.slow
def test_a_rerun_of_a_study_refuses_a_changed_result(tmp_path):
    """Reproduces, end to end: a study, its merged file changed with netCDF4 and its checksum
    deleted, the study run again: exit 2, one line naming the file, nothing on stdout."""
    study = tmp_path / "s.yaml"
    study.write_text(STUDY)
    out = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "dsac", "study", str(study), "--out", str(out), "--cores", "2"]
    first = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr[-3000:]
    target = out / "results" / "sweeps" / "m.nc"
    _edit_and_drop_checksum(target)
    again = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 2 and again.stdout == "", again.stdout + again.stderr[-3000:]
    assert again.stderr == (f"dsac: error: {target}: the checksum written with it is missing "
                            "(attribute dsac_checksum of group /dsac): changed after it was "
                            "written; delete it and rerun to recompute it\n")
    # Snakemake itself (make paper, snakemake --directory): refused on load, before any job
    smk = subprocess.run([sys.executable, "-m", "snakemake", "--snakefile",
                          str(ROOT / "workflow" / "Snakefile"), "--directory", str(out),
                          "--cores", "1"], cwd=out, env=env, capture_output=True, text=True,
                         timeout=300)
    assert smk.returncode == 1
    mine = [ln for ln in smk.stderr.splitlines() if ln.startswith("dsac: error: ")]
    assert mine == ["dsac: error: results/sweeps/m.nc: the checksum written with it is "
                    "missing (attribute dsac_checksum of group /dsac): changed after it was "
                    "written; delete it and rerun to recompute it"], smk.stderr[-3000:]
    target.unlink()  # as the line says: the rerun recomputes it
    healed = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert healed.returncode == 0 and healed.stdout.startswith("dsac study: done in ")
    assert dio.checksum_problem(target) is None and dio.read_dataset(target).sizes["A"] == 2
