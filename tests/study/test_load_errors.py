"""Errors on load, one line: grid sizes from counts (no allocation), the reproduction section's
counts, figure options and the data a figure needs, duplicate YAML keys, figure ids that
collide with the reproduction's outputs, a bad name reported under its own name, names that
cannot be files; config files that are a symlink, dangling, a directory, not UTF-8, in a
read-only folder, and a read-only working directory.

Tests that run Snakemake are marked ``slow``; the read-only bind mounts need root (skipped
otherwise).
"""

from __future__ import annotations

import copy
import os
import subprocess
from pathlib import Path

import pytest
import yaml
from support import SMALL
from support import assert_ok as _ok
from support import base_config as _base_config
from support import config_error as _config_error
from support import one_line as _one_line
from support import patched as _patched
from support import smk as _smk
from support import smk_cmd as _smk_cmd
from support import smk_env as _smk_env
from support import write_config as _write_config

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


def test_huge_grid_count_is_one_line_not_a_traceback(figures):
    """Reproduces: ``grid.A.num: 1e20`` (a ValueError traceback from numpy.linspace unless
    checked): one line on load naming the field and its bound."""
    cfg = _patched(lambda c: c["sweeps"]["stability_map"]["grid"]["A"].update(num=10**20))
    msg = _config_error(cfg, figures)
    assert msg == ("config error: sweeps.stability_map.grid.A.num = 100000000000000000000; "
                   "allowed: <= 1000000"), msg
    from dsac import study as S

    with pytest.raises(S.ConfigError, match=r"num = 100000000000000000000; allowed: 1 to 1000000"):
        S.axis_values({"start": 0.1, "stop": 1.0, "num": 10**20})  # without the schema too


@pytest.mark.parametrize("grid", [
    {"A": {"start": 0.6, "stop": 1.2, "num": 10**9}},                       # 7.45 GiB of A
    {"A": {"start": 0.6, "stop": 1.2, "num": 10**6},
     "omega": {"start": 15.0, "stop": 60.0, "num": 10**6}},                  # 10^12 cells
])
def test_sweep_size_is_refused_before_any_allocation(figures, grid):
    """``num: 1e9`` allocated 7.45 GiB before any size check (MemoryError under a 6 GiB cap):
    the sizes are computed from the counts, refused with one line while Python's allocations
    stay below 50 MB."""
    import tracemalloc

    cfg = _patched(lambda c: c["sweeps"]["stability_map"].update(grid=grid))
    tracemalloc.start()
    try:
        msg = _config_error(cfg, figures)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20, peak
    assert msg.startswith("config error: sweeps.stability_map."), msg
    assert ("allowed: <= 1000000" in msg) or ("at most 512 MiB per shard" in msg), msg


@pytest.mark.parametrize(("section", "expected"), [
    ({"basin": {"n_theta": 10**20}}, "reproduction.basin.n_theta = 100000000000000000000; "
     "allowed: <= 10000"),
    ({"basin": {"n_max": 10**12}}, "reproduction.basin.n_max = 1000000000000; allowed: <= 100000"),
    ({"maps": {"A": {"num": 10**9}}}, "reproduction.maps.A.num = 1000000000; allowed: <= 1000"),
    ({"shards": 10**6}, "reproduction.shards = 1000000; allowed: <= 1000"),  # a DAG of 10^6 jobs
])
def test_reproduction_counts_are_bounded_on_load(figures, section, expected):
    """The reproduction section's counts passed the load: a linspace ValueError in the basin
    job, a map for days, a million claim jobs for Snakemake to plan."""
    cfg = _patched(lambda c: c.update(reproduction=section))
    assert _config_error(cfg, figures) == f"config error: {expected}"


def test_shard_bytes_from_counts_do_not_overflow():
    """Sizes are Python integers from the counts: 10^18 cells do not wrap around int64."""
    from dsac import study as S

    sw = _resolved({"grid": {"A": {"values": [0.6, 0.8]}}, "analysis": {"orbit": True}}, "n")
    sw["grid"] = {d: {"start": 0.5, "stop": 1.0, "num": 10**6} for d in ("A", "l_s", "m_s")}
    shard, total = S.shard_nbytes(sw)
    assert total > 10**18 * 2000 * 8 and shard == total


def _fig(c, fid):
    return c["figures"][fid]


#: (id, patch, the exact one-line error): unchecked, each would pass the load and fail in the plot
#: job after every sweep had run (TypeError, AttributeError 'regime', KeyError 'map'), or silently
FIGURE_CONFIGS = [
    ("unknown-option", lambda c: _fig(c, "fig5_omega_15_30")["options"].update(valuez=[15.0]),
     "config error: figures.fig5_omega_15_30.options.valuez: unknown option; allowed: values, "
     "closeup, f_max"),
    ("option-of-a-figure-without-options", lambda c: _fig(c, "fig3_stability_map").update(
        options={"values": [1]}), "config error: figures.fig3_stability_map.options.values: "
     "unknown option; allowed: none (fig3_stability_map takes no options)"),
    ("map-without-classify", lambda c: _fig(c, "fig3_stability_map")["sweeps"].update(
        map="ls_bif"), "config error: figures.fig3_stability_map.sweeps.map = 'ls_bif': the sweep "
     "runs no classify analysis; allowed: a sweep with classify (fig3_stability_map reads their "
     "variables)"),
    ("bifurcation-without-orbit", lambda c: _fig(c, "fig4_bifurcation_omega")["sweeps"].update(
        bif="pd_boundary"), "config error: figures.fig4_bifurcation_omega.sweeps.bif = "
     "'pd_boundary': the sweep runs no orbit analysis; allowed: a sweep with orbit "
     "(fig4_bifurcation_omega reads their variables)"),
    ("bifurcation-over-the-wrong-axis", lambda c: _fig(c, "fig4_bifurcation_omega")["sweeps"]
     .update(bif="ls_bif"), "config error: figures.fig4_bifurcation_omega.sweeps.bif = 'ls_bif': "
     "the sweep's grid is over l_s; allowed: a grid over omega"),
    ("climb-on-a-2d-map", lambda c: _fig(c, "fig7_climb_rate")["sweeps"].update(
        bif="stability_map"), "config error: figures.fig7_climb_rate.sweeps.bif = "
     "'stability_map': the sweep runs no climb analysis; allowed: a sweep with climb "
     "(fig7_climb_rate reads their variables)"),
    ("map-over-one-axis", lambda c: (c["sweeps"]["stability_map"]["grid"].pop("omega"),
                                     c["sweeps"]["stability_map"].pop("curves", None)),
     "config error: figures.fig3_stability_map.sweeps.map = 'stability_map': the sweep's grid is "
     "over A; allowed: a grid over 2 parameters of A, omega"),
    ("time-series-over-l_s", lambda c: _fig(c, "fig12_time_series")["sweeps"].update(
        cases="ls_cases"), "config error: figures.fig12_time_series.sweeps.cases = 'ls_cases': "
     "the sweep's grid is over l_s; allowed: a grid over omega or gamma"),
    ("unknown-role", lambda c: _fig(c, "fig3_stability_map").update(
        sweeps={"mapp": "stability_map"}), "config error: figures.fig3_stability_map.sweeps.mapp: "
     "unknown role; allowed: map, boundary, curves (the datasets fig3_stability_map reads)"),
    ("missing-role", lambda c: _fig(c, "fig3_stability_map").update(
        sweeps={"boundary": "pd_boundary"}), "config error: figures.fig3_stability_map.sweeps.map "
     "is missing; it is required (fig3_stability_map reads a sweep as 'map')"),
    ("id-collides-with-reproduction", lambda c: c["figures"].update(
        reproduction_basin={"plot": "fig7_climb_rate", "sweeps": {"bif": "omega_bif"}}),
     "config error: figures.reproduction_basin: the name is taken by an output of the "
     "reproduction study (results/figures/reproduction_basin.png); allowed: a name other than "
     "reproduction_readings, reproduction_basin, reproduction_friction_map, "
     "reproduction_contact_map"),
    ("bad-sweep-name-sorted-last", lambda c: c["sweeps"].update({"zz-top": c["sweeps"]["ls_bif"]}),
     "config error: sweeps.zz-top: the name is not allowed; allowed: names matching "
     "^[a-z][a-z0-9_]*$"),
    ("bad-figure-name-sorted-last", lambda c: c["figures"].update(
        {"zz-top": c["figures"]["fig7_climb_rate"]}), "config error: figures.zz-top: the name is "
     "not allowed; allowed: names matching ^[a-z][a-z0-9_]*$"),
    ("bad-name-among-several", lambda c: c["sweeps"].update(
        {k: c["sweeps"]["ls_bif"] for k in ("b_ok", "Cbad", "d_ok")}),
     "config error: sweeps.Cbad: the name is not allowed; allowed: names matching "
     "^[a-z][a-z0-9_]*$"),
]


@pytest.mark.parametrize(("patch", "expected"), [f[1:] for f in FIGURE_CONFIGS],
                         ids=[f[0] for f in FIGURE_CONFIGS])
def test_figure_configs_are_checked_on_load(figures, patch, expected):
    from dsac import study as S

    S.check_config(_base_config(), SCHEMA, figures)  # the base is valid
    assert _config_error(_patched(patch), figures) == expected


def test_every_figure_declares_what_it_reads(figures):
    """Each registered figure says per role what it reads; the real config satisfies it."""
    from dsac import study as S

    for name, fn in figures.items():
        assert fn.needs, name
        for need in fn.needs.values():
            assert set(need.analyses) <= set(S.ANALYSES), name
    S.check_config(S.load_yaml(ROOT / "config" / "config.yaml"), SCHEMA, figures)


@pytest.mark.parametrize(("text", "line", "key", "first"), [
    ("sweeps:\n  a:\n    shards: 1\n    shards: 2\n", 4, "'shards'", 3),
    ("figures: {}\nanimation: {}\nfigures: {f: 1}\n", 3, "'figures'", 1),
    ('{"sweeps": {}, "sweeps": {"a": 1}}', 1, "'sweeps'", 1),
])
def test_duplicate_yaml_keys_are_an_error_naming_key_and_lines(tmp_path, text, line, key, first):
    """PyYAML, and Snakemake's loader, keep the last of a key given twice, silently."""
    from dsac import study as S

    path = tmp_path / "config.yaml"
    path.write_text(text)
    with pytest.raises(S.ConfigError) as e:
        S.load_yaml(path)
    assert _one_line(str(e.value)) == (f"config error: {path} line {line}: duplicate key {key} "
                                       f"(also on line {first}); allowed: each key once in a "
                                       "mapping")
    merge = tmp_path / "merge.yaml"  # a YAML merge key overriding is no duplicate
    merge.write_text("base: &b {x: 1}\nm:\n  <<: *b\n  x: 2\n")
    assert S.load_yaml(merge)["m"] == {"x": 2}


@pytest.mark.slow
def test_load_errors_stop_the_real_workflow_before_any_job(tmp_path):
    """Through `snakemake` (side by side): a duplicate key in config/config.yaml, a NUL in a
    description, num 1e20, an unknown figure option, a figure bound to a sweep without its
    data, a figure id that collides: exit code not 0, one line on stderr (besides
    Snakemake's notes on profiles and config files), no results/."""
    base = TEST_CONFIG.read_text()
    cases = {
        "duplicate-key": (base.replace("  ls_bif:\n", "  ls_bif:\n    shards: 1\n    shards: 1\n"),
                          "duplicate key 'shards'"),
    }
    for name, patch, expected in [
            ("nul", lambda c: c["sweeps"]["ls_bif"].update(description="a\0b"), "without NUL"),
            ("num-1e20", lambda c: c["sweeps"]["stability_map"]["grid"]["A"].update(num=10**20),
             "grid.A.num = 100000000000000000000; allowed: <= 1000000"),
            *[(f[0], f[1], f[2]) for f in FIGURE_CONFIGS if f[0] in (
                "unknown-option", "bifurcation-without-orbit", "id-collides-with-reproduction",
                "bad-sweep-name-sorted-last")]]:
        cases[name] = (yaml.safe_dump(_patched(patch), sort_keys=False), expected)
    procs = {}
    for name, (text, expected) in cases.items():
        wd = tmp_path / name
        (wd / "config").mkdir(parents=True)
        (wd / "config" / "config.yaml").write_text(text)
        procs[name] = (wd, expected, subprocess.Popen(
            _smk_cmd(wd, "--cores", "1"), cwd=wd, env=_smk_env(), stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True))
    for name, (wd, expected, proc) in procs.items():
        _out, err = proc.communicate(timeout=180)
        assert proc.returncode != 0, (name, err)
        lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("Using ")]
        assert len(lines) == 1 and lines[0].startswith("config error: "), (name, err)
        assert expected in lines[0], (name, lines[0])
        assert not (wd / "results").exists(), name


def _resolved(sweep: dict, name: str) -> dict:
    from dsac import study as S

    cfg = S.check_config({"sweeps": {name: copy.deepcopy(sweep)}, "figures": {},
                          "animation": {"enabled": False}}, SCHEMA)
    return S.resolve_sweep(cfg, name)


def test_names_that_cannot_be_files_are_config_errors(figures):
    cfg = _patched(lambda c: c["sweeps"].update({"s" + "x" * 250: c["sweeps"]["ls_bif"]}))
    assert "the name is 251 bytes long; allowed: at most 200" in _config_error(cfg, figures)
    cfg = _patched(lambda c: c["animation"].update(filename="a" * 300 + ".gif"))
    assert "animation.filename" in _config_error(cfg, figures)


def test_config_files_that_are_not_utf8_or_not_files(tmp_path):
    from dsac import study as S

    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(b"sweeps:\n  a:\n    description: \"caf\xe9\"\n")
    with pytest.raises(S.ConfigError) as e:
        S.load_yaml(bad)
    assert str(e.value) == (f"config error: {bad} line 3: byte 0xe9 is not UTF-8; allowed: a "
                            "file in UTF-8")
    link = tmp_path / "link.yaml"
    os.symlink(tmp_path / "nowhere.yaml", link)
    with pytest.raises(S.ConfigError, match=r"a link to .*nowhere.yaml\): No such file"):
        S.load_yaml(link)
    with pytest.raises(S.ConfigError, match="Is a directory"):
        S.load_yaml(tmp_path)


@pytest.fixture
def bind_ro():
    """``mount --bind -o ro DIR DIR`` (needs root); skipped where it cannot be done."""
    mounted = []

    def mount(d: Path) -> None:
        r = subprocess.run(["mount", "--bind", "-o", "ro", str(d), str(d)], capture_output=True,
                           text=True)
        if r.returncode != 0:
            pytest.skip(f"cannot bind-mount read-only: {r.stderr.strip()}")
        mounted.append(d)

    yield mount
    for d in reversed(mounted):
        subprocess.run(["umount", "-l", str(d)], check=False)


@pytest.mark.slow
def test_config_symlinked_or_read_only_through_snakemake(tmp_path, bind_ro):
    """A config that is a symlink, or in a folder mounted read-only, loads (a dry run plans the
    jobs); a dangling link, a directory, a byte that is not UTF-8, and a working directory
    mounted read-only are one line each (Snakemake: a two-line WorkflowError, tracebacks)."""
    src = _write_config(tmp_path / "src", SMALL) / "config" / "config.yaml"
    ok = {}
    wd = tmp_path / "symlink"
    (wd / "config").mkdir(parents=True)
    os.symlink(src, wd / "config" / "config.yaml")
    ok["symlink"] = wd
    wd = _write_config(tmp_path / "roconf", SMALL)
    bind_ro(wd / "config")
    ok["read-only config"] = wd
    for name, wd in ok.items():
        plan = _ok(_smk(wd, "--cores", "1", "-n", "results/sweeps/small.nc")).stdout
        assert plan.count("rule sweep_shard:") == 2, (name, plan[-1500:])
    bad = {}
    wd = tmp_path / "dangling"
    (wd / "config").mkdir(parents=True)
    os.symlink(tmp_path / "nowhere.yaml", wd / "config" / "config.yaml")
    bad["dangling"] = (wd, "(a link to ")
    wd = tmp_path / "dir"
    (wd / "config" / "config.yaml").mkdir(parents=True)
    bad["directory"] = (wd, "Is a directory")
    wd = tmp_path / "latin1"
    (wd / "config").mkdir(parents=True)
    (wd / "config" / "config.yaml").write_bytes(src.read_bytes().replace(
        b"small:\n", b"small:\n    description: \"caf\xe9\"\n"))
    bad["latin-1"] = (wd, "byte 0xe9 is not UTF-8")
    wd = _write_config(tmp_path / "rowd", SMALL)
    bind_ro(wd)
    bad["read-only workdir"] = (wd, "is not writable (Read-only file system)")
    for name, (wd, expected) in bad.items():
        proc = _smk(wd, "--cores", "1", "-n")
        lines = [ln for ln in proc.stderr.splitlines()
                 if ln.strip() and not ln.startswith("Using ")]
        assert proc.returncode != 0 and len(lines) == 1 and expected in lines[0], (name, lines)
