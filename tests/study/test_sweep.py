"""dsac.study: grids, shards, config validation, the schema's defaults, merge checks (a shard's
dataset and the atomic writer: tests/io/test_shard_datasets.py)."""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from support import checked, tiny_config

from dsac import io
from dsac import study as S
from dsac.io import open_results
from dsac.params import MODEL_PARAMS, OPTION_PARAMS

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


# -- grid and shards ------------------------------------------------------------------------
def test_shard_indices_cover_the_outer_dimension_once():
    for n in (1, 2, 7, 60, 64):
        for k in range(1, min(n, 9) + 1):
            rows = S.shard_indices(n, k)
            assert len(rows) == k
            assert sorted(np.concatenate(rows).tolist()) == list(range(n))  # each row once
            sizes = [len(r) for r in rows]
            assert max(sizes) - min(sizes) <= 1 and min(sizes) >= 1
            # contiguous blocks in grid order: the shard files tile the grid
            assert np.concatenate(rows).tolist() == list(range(n))
            assert all(np.all(np.diff(r) == 1) for r in rows)
    with pytest.raises(ValueError):
        S.shard_indices(3, 4)


def test_grid_coords_linspace_and_values():
    sw = {"grid": {"A": {"start": 0.1, "stop": 0.4, "num": 4}, "l_s": {"values": [0.9, 0.8]}}}
    g = S.grid_coords(sw)
    assert list(g) == ["A", "l_s"]
    np.testing.assert_allclose(g["A"], [0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(g["l_s"], [0.9, 0.8])


def test_resolve_merges_model_defaults_and_overrides():
    cfg = checked({"model": {"params": {"A": 0.7}, "release": "paper"},
                   "sweeps": {"s": {"grid": {"omega": {"values": [20.0, 30.0]}},
                                    "fixed": {"l_s": 0.9},
                                    "options": {"rtol": 1e-9},
                                    "analysis": {"climb": True}}}})
    sw = S.resolve_sweep(cfg, "s")
    assert sw["fixed"]["A"] == 0.7 and sw["fixed"]["l_s"] == 0.9
    assert "gamma" not in sw["fixed"]  # omega is on the grid
    assert sw["options"]["rtol"] == 1e-9 and sw["options"]["atol"] == 1e-12
    assert sw["analysis"] == {"climb": {"n": 50, "n_transient": 200}}
    m = S.cell_model(S.base_model(sw), {"omega": 25.0})
    assert m.params.gamma == pytest.approx(0.98 / (0.045 * 25.0**2))
    assert m.params.l_s == 0.9 and m.options.rtol == 1e-9


# -- config validation: one line naming key, value, what is allowed ---------------------------
@pytest.mark.parametrize(
    ("patch", "needle"),
    [
        (lambda c: c["sweeps"]["m"]["grid"]["A"].update(values=[0.5, 0.4, 0.6]),
         "sweeps.m.grid.A"),
        (lambda c: c["sweeps"]["m"]["grid"].update(A={"start": 0.1, "stop": 9.0, "num": 3}),
         "sweeps.m.grid.A (max) = 9; allowed: (0, 3.14159]"),
        (lambda c: c["sweeps"]["m"].update(shards=9), "sweeps.m.shards = 9; allowed: 1 to 4"),
        (lambda c: c["sweeps"]["m"].update(shards=0), "sweeps.m.shards = 0; allowed: >= 1"),
        (lambda c: c["sweeps"]["m"]["analysis"]["orbit"].update(n_maps="many"),
         "sweeps.m.analysis.orbit.n_maps = 'many'; allowed: an integer"),
        (lambda c: c["sweeps"]["m"]["grid"].update(A=[0.5, 0.6]),
         "sweeps.m.grid.A = [0.5, 0.6]; allowed: {values: [v1, v2, ...]} or "
         "{start: a, stop: b, num: n}"),
        (lambda c: c["sweeps"]["m"]["analysis"].update(orbit=5),
         "sweeps.m.analysis.orbit = 5; allowed: a mapping, true/false or null"),
        (lambda c: c["sweeps"]["m"].update(release="sometimes"),
         "sweeps.m.release = 'sometimes'; allowed: one of paper, contact"),
        (lambda c: c["sweeps"]["m"]["grid"].update(wobble={"values": [1.0]}),
         "sweeps.m.grid.wobble: unknown key"),
        (lambda c: c["sweeps"]["m"].update(fixed={"omega": 20.0, "gamma": 0.1}),
         "allowed: give omega or gamma, not both"),
        (lambda c: c["sweeps"]["m"].update(fixed={"A": 0.5}),
         "sweeps.m.fixed.A = 0.5; allowed: a parameter that is not also on the grid"),
        (lambda c: c.update(figures={"f": {"plot": "nope", "sweeps": {"x": "m"}}}),
         "figures.f.plot = 'nope'"),
        (lambda c: c.update(figures={"f": {"plot": "fig4_bifurcation_omega",
                                           "sweeps": {"bif": "missing"}}}),
         "figures.f.sweeps.bif = 'missing'; allowed: one of the sweeps"),
        (lambda c: c["sweeps"]["m"].update(analysis={}), "allowed: at least one of"),
        (lambda c: c.update(sweeps={"Bad-Name": c["sweeps"]["m"]}), "Bad-Name"),
        (lambda c: c.update(model={"options": {"rtol": 5.0}}), "model.options.rtol = 5.0"),
    ],
)
def test_bad_config_is_one_line_naming_key_value_allowed(patch, needle):
    from dsac.plots.paper import FIGURES

    cfg = tiny_config()
    patch(cfg)
    with pytest.raises(S.ConfigError) as e:
        S.check_config(cfg, SCHEMA, FIGURES)
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("config error: ")
    assert needle in msg, msg


def test_schema_every_key_has_description_and_default():
    schema = yaml.safe_load(SCHEMA.read_text())
    missing = []

    def walk(node, path):
        if isinstance(node, dict):
            for key in ("properties",):
                for name, sub in node.get(key, {}).items():
                    if "description" not in sub or "default" not in sub:
                        missing.append(f"{path}.{name}")
                    walk(sub, f"{path}.{name}")
            for name, sub in node.get("patternProperties", {}).items():
                walk(sub, f"{path}.<{name}>")
            for name, sub in node.get("$defs", {}).items():
                walk(sub, f"$defs.{name}")

    walk(schema, "")
    assert not missing, missing


def test_schema_defaults_match_the_parameter_table():
    schema = yaml.safe_load(SCHEMA.read_text())
    model = schema["properties"]["model"]["properties"]
    for section, table in (("params", MODEL_PARAMS), ("options", OPTION_PARAMS)):
        for name, spec in table.items():
            doc = model[section]["properties"][name]["default"]
            assert doc == pytest.approx(spec.default), (
                f"update workflow/schemas/config.schema.yaml: model.{section}.{name} default is "
                f"{spec.default!r} in dsac/params.py, the schema says {doc!r}")
    # the effective defaults always come from the table
    cfg = checked({"sweeps": {}})
    for name, spec in OPTION_PARAMS.items():
        assert cfg["model"]["options"][name] == spec.default, name
    defs = schema["$defs"]
    for a, d in S.ANALYSIS_DEFAULTS.items():
        props = defs[a]["properties"]
        assert set(props) == set(d), a
        for k, v in d.items():
            assert props[k]["default"] == v, (a, k)


#: which library function each analysis setting is passed to (the sweep's own settings, e.g.
#: the stored spectrum axis or the continuation's range, have no library default)
LIBRARY_KEYS = {
    "classify": ("dsac.analysis:classify", ("n_transient", "n_keep", "max_period")),
    "orbit": ("dsac.analysis:orbit", ("n_maps", "n_transient")),
    "climb": ("dsac.analysis:climb_rate", ("n", "n_transient")),
    "spectrum": ("dsac.analysis:power_spectrum",
                 ("n_leaps", "n_transient", "samples_per_drive_period", "n_peaks")),
    "trajectory": ("dsac.analysis:state_on_attractor", ("n_transient",)),
    "continuation": ("dsac.analysis:continuation", ("n_steps", "tol", "period")),
}


def _library_default(where: str, parameter: str):
    import importlib
    import inspect

    module, _, name = where.partition(":")
    obj = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    return inspect.signature(obj).parameters[parameter].default


@pytest.mark.parametrize("analysis", sorted(LIBRARY_KEYS))
def test_schema_analysis_defaults_are_the_library_defaults(analysis):
    """Every analysis setting passed on to a library function has that function's default, in
    the schema, in the registry and in the dsac command's flag."""
    schema = yaml.safe_load(SCHEMA.read_text())
    props = schema["$defs"][analysis]["properties"]
    where, keys = LIBRARY_KEYS[analysis]
    pairs = [(where, k) for k in keys]
    if analysis == "trajectory":
        pairs += [("dsac.model:Model.trajectory", "n_leaps"), ("dsac.model:Model.trajectory", "dt")]
    for fn, key in pairs:
        lib = _library_default(fn, key)
        assert props[key]["default"] == lib, (
            f"workflow/schemas/config.schema.yaml: $defs.{analysis}.{key} default is "
            f"{props[key]['default']!r}, {fn} says {lib!r}")
        assert S.ANALYSIS_DEFAULTS[analysis][key] == lib, (analysis, key)


def test_schema_animation_defaults_are_animate_models():
    schema = yaml.safe_load(SCHEMA.read_text())
    props = schema["properties"]["animation"]["properties"]
    for key in ("n_leaps", "n_transient", "fps", "frames_per_leap", "dpi"):
        assert props[key]["default"] == _library_default("dsac.plots.animate:animate_model", key)


def test_cli_flag_defaults_are_the_library_defaults():
    """The analysis commands' count and tolerance flags default to the library's own."""
    from dsac.cli import build_parser

    a = build_parser().parse_args(["spectrum"])
    assert str(a.peaks) == str(_library_default("dsac.analysis:power_spectrum", "n_peaks"))
    from dsac.cli.args import resolve_library_defaults

    resolve_library_defaults(a)
    assert (a.leaps, a.transient, a.samples, a.peaks, a.frame) == tuple(
        _library_default("dsac.analysis:power_spectrum", k) for k in
        ("n_leaps", "n_transient", "samples_per_drive_period", "n_peaks", "frame"))
    a = build_parser().parse_args(["continue", "--param", "A", "--from", "0.8", "--to", "1.1"])
    resolve_library_defaults(a)
    assert (a.steps, a.tol, a.period, a.jacobian) == tuple(
        _library_default("dsac.analysis:continuation", k)
        for k in ("n_steps", "tol", "period", "jacobian"))


def test_every_registered_cell_analysis_has_its_schema_entry():
    """Adding a cell analysis is one registry entry (dsac.study.cells) plus its schema entry:
    the sweep's analysis properties are the registry's names, in its order."""
    schema = yaml.safe_load(SCHEMA.read_text())
    sweep = next(iter(schema["properties"]["sweeps"]["patternProperties"].values()))
    assert list(sweep["properties"]["analysis"]["properties"]) == list(S.REGISTRY)
    assert S.ANALYSES == tuple(S.REGISTRY)


def test_the_shipped_configs_are_valid():
    from dsac.plots.paper import FIGURES

    for path in (ROOT / "config" / "config.yaml", ROOT / ".test" / "config" / "config.yaml"):
        cfg = S.check_config(yaml.safe_load(path.read_text()), SCHEMA, FIGURES)
        for name in cfg["sweeps"]:
            sw = S.resolve_sweep(cfg, name)
            assert sw["shards"] <= len(next(iter(S.grid_coords(sw).values())))


# -- merge checks ---------------------------------------------------------------------------
def test_merge_equals_one_shard_byte_for_byte(shards):
    sw, paths, whole, _d = shards
    merged = S.merge_shards(list(reversed(paths)), sw)
    assert "shard_count" not in merged.attrs  # the merged file does not depend on it
    for name in list(whole.data_vars) + list(whole.coords):
        a, b = whole[name].values, merged[name].values
        assert a.dtype == b.dtype, name
        assert a.tobytes() == b.tobytes(), name


def test_merge_refuses_a_missing_shard(shards):
    sw, paths, _whole, _d = shards
    with pytest.raises(S.MergeError, match="missing cells A = 0.9, 1.1"):  # shard 1: rows 2, 3
        S.merge_shards(paths[:1], sw)


def test_merge_refuses_a_duplicated_cell(shards, tmp_path):
    sw, paths, _whole, _d = shards
    dup = tmp_path / "shard~2.nc"
    dup.write_bytes(paths[1].read_bytes())
    with pytest.raises(S.MergeError, match=r"shard~2\.nc: duplicated cells A = 0\.9"):
        S.merge_shards([*paths, dup], sw)


@pytest.mark.parametrize("key", ["release_rule", "tolerances", "dsac_version", "model_reading"])
def test_merge_refuses_disagreeing_shards_and_names_the_shard(shards, tmp_path, key):
    import xarray as xr

    sw, paths, _whole, _d = shards
    with xr.open_dataset(paths[1], engine="netcdf4", mask_and_scale=False) as f:
        ds = f.load()
    ds.attrs[key] = "something else"
    bad = tmp_path / "shard~1.nc"
    io.write_dataset(ds, bad)
    with pytest.raises(S.MergeError) as e:
        S.merge_shards([paths[0], bad])  # against each other
    assert str(bad) in str(e.value) and key in str(e.value)
    with pytest.raises(S.MergeError) as e:
        S.merge_shards([bad, paths[0]], sw)  # against the config
    assert str(bad) in str(e.value)


def test_merge_refuses_shards_of_another_config(shards, tmp_path):
    sw, paths, _whole, _d = shards
    other = copy.deepcopy(sw)
    other["analysis"]["orbit"]["n_maps"] = 9
    with pytest.raises(S.MergeError, match="sweep_fingerprint"):
        S.merge_shards(paths, other)


def test_open_shards_decorates_and_merges_a_directory(shards):
    _sw, _paths, whole, d = shards
    ds = S.open_shards(d)  # a directory of shards
    with pytest.raises(IsADirectoryError, match="open_shards"):  # io opens files, study merges
        open_results(d)
    mult = io.complex_pair(ds)
    assert mult.dtype.kind == "c" and "multipliers" not in ds  # ds itself writes back
    np.testing.assert_array_equal(mult.real.values, whole.multipliers_re.values)
    meanings = set(whole.regime.attrs["flag_meanings"].split())
    assert set(np.unique(ds.regime_name.values)) <= meanings | {""}
    stable_hi = ds.stable.where((ds.stable == 1) & (ds.A > 0.75), drop=True)
    assert stable_hi.sizes["A"] >= 1 and float(stable_hi.A.min()) > 0.75


def test_trajectory_and_omega_line(tmp_path):
    cfg = checked(tiny_config())
    sw = S.resolve_sweep(cfg, "line")
    ds = S.run_shard(sw, 0)
    assert ds.sizes["omega"] == 3
    n = int(ds.traj_n.isel(omega=0))
    assert n > 10
    assert np.all(np.isfinite(ds.traj_theta.isel(omega=0).values[:n]))
    assert np.all(np.isnan(ds.traj_theta.isel(omega=0).values[n:]))
    assert int(ds.status.max()) == 0


def test_a_raising_analysis_fails_the_shard_or_is_recorded_when_asked(monkeypatch):
    from dsac.study import cells

    def broken(*a, **k):
        raise RuntimeError("synthetic failure")

    monkeypatch.setattr(cells.climb, "climb_rate", broken)
    cfg = checked(tiny_config())
    sw = S.resolve_sweep(cfg, "m")
    sw["analysis"] = {"climb": {"n": 5, "n_transient": 5}}
    with pytest.raises(S.CellFault, match="climb: RuntimeError: synthetic failure"):
        S.run_shard(sw, 0, 2)
    ds = S.run_shard({**sw, "on_cell_error": "record"}, 0, 2)
    assert np.all(ds.status.values == S.CELL_STATUSES.index("exception"))
    assert np.all(np.isnan(ds.climb_per_leap.values))
    assert ds.attrs["cells_failed"] == ds.status.size == ds.attrs["cell_faults"]


def test_peak_memory_of_the_default_shards_is_estimated_small():
    """The largest shard of the shipped config holds a few MB of data (job RSS << 1 GiB)."""
    from dsac.plots.paper import FIGURES

    cfg = S.check_config(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()), SCHEMA,
                         FIGURES)
    worst = 0
    for name in cfg["sweeps"]:
        sw = S.resolve_sweep(cfg, name)
        coords = S.grid_coords(sw)
        n_outer = len(next(iter(coords.values())))
        cells = max(len(r) for r in S.shard_indices(n_outer, sw["shards"]))
        for c in list(coords.values())[1:]:
            cells *= len(c)
        sizes = {e: d.size for e, d in S.extra_dims(sw, 2).items()}
        per_cell = sum(np.dtype(v.dtype).itemsize * int(np.prod([sizes[e] for e in v.extra] or [1]))
                       for v in S.variables(sw, 2))
        worst = max(worst, cells * per_cell)
    assert worst < 64 * 2**20, worst


def test_env_does_not_leak_into_results(monkeypatch):
    """Results do not depend on the working directory or environment (no paths, no times)."""
    cfg = checked(tiny_config())
    sw = S.resolve_sweep(cfg, "line")
    a = S.run_shard(sw, 0)
    monkeypatch.chdir(os.path.expanduser("~"))
    b = S.run_shard(sw, 0)
    for name in a.data_vars:
        assert a[name].values.tobytes() == b[name].values.tobytes(), name
    assert a.attrs["sweep_config"] == b.attrs["sweep_config"]


def test_code_tables_follow_the_analysis_layer():
    """The stored flag meanings are the analysis layer's own names (plus 'not_found')."""
    from dsac import analysis as AN

    assert S.FIXED_POINT_CODES[:-1] == tuple(AN.FIXED_POINT_STATUSES)
    assert S.BOUNDARY_KINDS == tuple(AN.BOUNDARY_KINDS)
    sw = S.resolve_sweep(checked(tiny_config()), "m")
    regime = next(v for v in S.variables(sw, 2) if v.name == "regime")
    assert regime.flags == tuple(AN.REGIMES)


def test_sweep_config_keeps_the_grid_order(tmp_path):
    """A merged file's sweep_config lists the grid axes in the config's order (its dims), and
    open_shards, which reads the grid from it, gives the same dims; two sweeps that differ only
    in the order of their axes have different fingerprints (their files differ)."""
    sw = S.resolve_sweep(S.check_config(
        {"sweeps": {"m": {"grid": {"omega": {"values": [20.0, 30.0]}, "A": {"values": [0.7, 0.8]}},
                          "analysis": {"classify": {"n_transient": 20, "n_keep": 10}},
                          "shards": 2}}}, SCHEMA), "m")
    paths = [io.write_dataset(S.run_shard(sw, i), tmp_path / "m" / f"shard~{i}.nc")
             for i in range(2)]
    merged = S.merge_shards(paths, sw)
    assert list(json.loads(merged.attrs["sweep_config"])["grid"]) == ["omega", "A"]
    assert merged.status.dims == ("omega", "A")
    io.write_dataset(merged, tmp_path / "m.nc")
    reread = S.open_shards(tmp_path / "m")
    assert reread.status.dims == ("omega", "A")
    swapped = {**sw, "grid": {"A": sw["grid"]["A"], "omega": sw["grid"]["omega"]}}
    assert S.sweep_fingerprint(swapped) != S.sweep_fingerprint(sw)


def test_a_continued_parameter_is_no_scalar_coordinate():
    """A continuation sweep's continued parameter varies within each cell: no scalar coordinate
    claims it holds the model default (omega and gamma go together); its range is in the
    boundary's long_name; the parameters it does not vary stay coordinates."""
    for param, gone in (("A", {"A"}), ("omega", {"omega", "gamma"})):
        start, stop = (0.7, 1.2) if param == "A" else (20.0, 40.0)
        sw = S.resolve_sweep(S.check_config(
            {"sweeps": {"b": {"grid": {"l_s": {"values": [0.8]}},
                              "analysis": {"continuation": {"param": param, "start": start,
                                                            "stop": stop, "n_steps": 2}}}}},
            SCHEMA), "b")
        ds = S.run_shard(sw, 0)
        assert not gone & set(ds.coords), (param, sorted(ds.coords))
        assert {"m_s", "L_s", "J_Ls"} <= set(ds.coords)
        assert ds.boundary_value.attrs["long_name"].endswith(f"lost, from {start:g} to {stop:g}")
