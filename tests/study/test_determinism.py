"""Same config, same bytes: byte-identical data variables across repeated runs and 1, 3 and 7
shards (in-process); merged files that do not depend on the shard count; reproduction outputs
that hold no wall-clock time. (--cores 1 against --cores 2 through Snakemake:
tests/workflow/test_reruns.py.)
"""

from __future__ import annotations

import copy
from pathlib import Path

from support import resolved as _resolved
from support import same_bytes as _same_bytes

from dsac import io as dio
from dsac import study as S

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


SEVEN = {
    "grid": {"A": {"values": [0.6, 0.7, 0.8, 0.9, 1.0, 1.05, 1.15]},
             "omega": {"values": [20.0, 40.0]}},
    "analysis": {"classify": {"n_transient": 40, "n_keep": 20},
                 "orbit": {"n_maps": 6, "n_transient": 30},
                 "climb": {"n": 5, "n_transient": 10},
                 "spectrum": {"n_leaps": 8, "n_transient": 10, "n_freq": 33},
                 "trajectory": {"n_leaps": 1, "n_transient": 10, "dt": 0.1}},
}


def test_same_config_same_bytes_for_1_3_7_shards(tmp_path):
    """The same sweep (every analysis) in 1, 3 and 7 shards, written and merged, and the
    1-shard run repeated: byte-identical data variables and coordinates."""
    sw = _resolved(SEVEN, "seven")
    merged = {}
    for n in (1, 3, 7):
        d = tmp_path / f"n{n}"
        paths = [dio.write_dataset(S.run_shard(sw, i, n), d / f"shard~{i}.nc") for i in range(n)]
        merged[n] = S.merge_shards(paths, sw)
        assert "shard_count" not in merged[n].attrs
    again = S.run_shard(sw, 0, 1)
    _same_bytes(merged[1], again, "repeat")
    for n in (3, 7):
        _same_bytes(merged[1], merged[n], f"{n} shards")
    for k in S.MERGE_KEYS:
        assert merged[1].attrs[k] == merged[7].attrs[k]


def _resolved_alone(sweep: dict, name: str) -> dict:
    """The sweep resolved in a config without figures and animation."""
    from dsac import study as S

    cfg = S.check_config({"sweeps": {name: copy.deepcopy(sweep)}, "figures": {},
                          "animation": {"enabled": False}}, SCHEMA)
    return S.resolve_sweep(cfg, name)


def test_merged_file_bytes_do_not_depend_on_the_shard_count(tmp_path):
    """One sweep in 1, 2 and 3 shards, merged and written: the same file, byte for byte (the
    merged file held shard_count and sweep_config.shards). The shards keep their own
    shard_index / shard_count; the fingerprint the merge checks ignores the count."""
    from dsac import io as dio
    from dsac import study as S

    sweep = {"grid": {"A": {"values": [0.6, 0.75, 0.9]}, "omega": {"values": [20.0, 40.0]}},
             "analysis": {"classify": {"n_transient": 40, "n_keep": 20},
                          "orbit": {"n_maps": 4, "n_transient": 10}}}
    files, prints = {}, set()
    for n in (1, 2, 3):
        sw = _resolved_alone(dict(sweep, shards=n), "bytes")
        prints.add(S.sweep_fingerprint(sw))
        d = tmp_path / f"n{n}"
        paths = [dio.write_dataset(S.run_shard(sw, i), d / f"shard~{i}.nc") for i in range(n)]
        assert dio.read_dataset(paths[-1]).attrs["shard_count"] == n
        files[n] = dio.write_dataset(S.merge_shards(paths, sw), d / "merged.nc").read_bytes()
    assert len(prints) == 1
    assert files[1] == files[2] == files[3]


def test_reproduction_outputs_hold_no_wall_clock_time(tmp_path):
    """basin.nc and maps.nc carried a ``seconds`` attribute, readings.csv and the claims JSON a
    ``seconds`` column, readings.md a Timings section: two clean runs differed. Computed twice,
    the same bytes (the times go to the rule's log and benchmark file)."""
    from dsac import io as dio
    from dsac import reproduction as R

    blobs: dict[str, list[bytes]] = {}
    setup = R.setups_from_config(R.workflow_config({"readings": "default", "scales": False}))[0]
    for k in range(2):
        d = tmp_path / f"run{k}"
        d.mkdir()
        basin = R.basin_from_config({"n_theta": 4, "n_theta_dot": 3, "blocked_depths": [0.1]})
        maps = R.maps_from_config({"A": {"num": 2}, "omega": {"num": 2}})
        assert "seconds" not in basin.attrs and "seconds" not in maps.attrs
        rows = R.check_setup(setup)
        assert not any("seconds" in r for r in rows)
        R.write_csv(rows, d / "readings.csv")
        files = {"basin.nc": dio.write_dataset(basin, d / "basin.nc").read_bytes(),
                 "maps.nc": dio.write_dataset(maps, d / "maps.nc").read_bytes(),
                 "claims.json": R.dumps(rows).encode(),
                 "readings.csv": (d / "readings.csv").read_bytes(),
                 "readings.md": R.markdown(rows).encode()}
        for name, b in files.items():
            blobs.setdefault(name, []).append(b)
    for name, (a, b) in blobs.items():
        assert a == b, name
    assert b"seconds" not in blobs["readings.csv"][0] and b"Timings" not in blobs["readings.md"][0]
