"""The Python API refuses what the CLI and the config schema refuse, from one declaration.

Every public function's arguments are checked before any work: a count that is no int in its
range (2.7, a bool, 2**63), a tolerance or step that is not finite or out of range, a state of
the wrong length or outside the state domain, an object of the wrong type, an unknown field.
Each is a one-line ``ParameterError`` (a ``ValueError``) naming the argument and what is
allowed. The kernels are replaced by a function that fails the test, so a check that came after
the work would show (the trajectory's memory bound needs its leaps, so it keeps ``iterate``).
The ranges come from ``dsac.params.SETTINGS``, which the CLI's flags and the config schema read
too (the last tests).
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest
from conftest import GAIT

import dsac.kernels as K
from dsac import Model, Options, ParameterError, Physical, Reading
from dsac.analysis import (
    basin,
    classify,
    climb_rate,
    continuation,
    detect_period,
    find_fixed_points,
    fixed_point,
    lyapunov,
    orbit,
    power_spectrum,
    signal_spectrum,
    state_on_attractor,
)
from dsac.analysis.jacobians import jacobian as fd_jacobian
from dsac.cli import build_parser, main
from dsac.model import _plumbing
from dsac.params import MAX_TRAJECTORY_BYTES, SETTINGS, STATE, Count, setting
from dsac.study.schema import load_yaml, section_properties, setting_bounds, table_bounds

SCHEMA = "workflow/schemas/config.schema.yaml"
#: every kernel the Model calls (dsac.model reads them as K.<name> when it calls them)
KERNELS = ("leap_kernel", "leap_jacobian_kernel", "map_kernel", "leap_many_kernel",
           "leap_many_jacobian_kernel", "newton_kernel", "newton_first_kernel",
           "map_jacobian_kernel", "lyapunov_kernel", "lyapunov_along_kernel", "iterate_kernel",
           "iterate_jacobian_kernel", "sample_kernel", "_leap", "stance_force", "record_forces")


@pytest.fixture(scope="module")
def m2() -> Model:
    return Model()


@pytest.fixture(scope="module")
def m3() -> Model:
    return Model(reading=Reading(release="contact"))


def _no_work(monkeypatch, keep: tuple[str, ...] = ()) -> None:
    def boom(*_a, **_k):
        raise AssertionError("a kernel ran before the arguments were checked")

    for name in KERNELS:
        if name not in keep:
            monkeypatch.setattr(K, name, boom)


# (id, call on (paper model, contact model), text naming the argument, text of what is allowed)
CASES = [
    # the cases
    ("climb_rate n=0", lambda m, _: climb_rate(m, n=0), "n = 0", "an integer in [1, 1000000]"),
    ("climb_rate n=-3", lambda m, _: climb_rate(m, n=-3), "n = -3", "[1, 1000000]"),
    ("newton tol=inf", lambda m, _: m.newton(GAIT, tol=math.inf), "tol = inf", "(0, 1]"),
    ("newton avoid nan", lambda m, _: m.newton(GAIT, avoid=(math.nan, math.nan)),
     "avoid: theta = nan", "[-1000, 1000]"),
    ("fixed_point avoid nan", lambda m, _: fixed_point(m, GAIT, avoid=(math.nan, math.nan)),
     "avoid: theta = nan", "[-1000, 1000]"),
    ("classify n_keep=0", lambda m, _: classify(m, n_keep=0), "n_keep = 0", "[2, 100000]"),
    ("classify n_keep=-1", lambda m, _: classify(m, n_keep=-1), "n_keep = -1", "[2, 100000]"),
    ("classify max_period=0", lambda m, _: classify(m, max_period=0), "max_period = 0",
     "[1, 1000]"),
    ("classify n_transient=-10", lambda m, _: classify(m, n_transient=-10),
     "n_transient = -10", "[0, 1000000]"),
    ("map 3-vector on 2-D", lambda m, _: m.map(np.array([*GAIT, 1.0])), "z has 3 components",
     "'paper' has 2"),
    ("map 4-vector on 2-D", lambda m, _: m.map(np.array([*GAIT, 0.0, 1.0])),
     "z has 4 components", "'paper' has 2"),
    ("iterate n=2.7", lambda m, _: m.iterate(*GAIT, n=2.7), "n = 2.7 is not an integer",
     "[1, 2000000]"),
    ("iterate n=2**63", lambda m, _: m.iterate(*GAIT, n=2**63), "n = 9223372036854775808",
     "[1, 2000000]"),
    ("iterate n=2**64", lambda m, _: m.iterate(*GAIT, n=2**64), "n = 18446744073709551616",
     "[1, 2000000]"),
    ("Physical L=1e-300", lambda *_: Model.from_physical(Physical(L=1e-300)), "L = 1e-300",
     "allowed: L^2 (m + M) > 0"),
    ("Physical.to_params L=1e-300", lambda *_: Physical(L=1e-300).to_params(), "L = 1e-300",
     "allowed: L^2 (m + M) > 0"),
    ("Model params=None", lambda *_: Model(params=None), "params = None", "dsac.Params"),
    ("replace strict str", lambda m, _: m.replace(strict="tip_into_wall"),
     "strict = 'tip_into_wall' is not a list of flags", "('tip_into_wall',)"),
    ("replace foo", lambda m, _: m.replace(foo=1), "foo = 1: not a model field",
     "allowed: omega, A, gamma"),
    ("leap theta=1e20", lambda m, _: m.leap(1e20, 0.3), "theta = 1e+20", "[-1000, 1000]"),
    # counts: ints in range, never a bool or a float
    ("iterate n=True", lambda m, _: m.iterate(*GAIT, n=True), "n = True is not an integer",
     "[1, 2000000]"),
    ("iterate n=3.0", lambda m, _: m.iterate(*GAIT, n=3.0), "n = 3.0 is not an integer",
     "[1, 2000000]"),
    ("iterate n=0", lambda m, _: m.iterate(*GAIT, n=0), "n = 0", "[1, 2000000]"),
    ("iterate n='5'", lambda m, _: m.iterate(*GAIT, n="5"), "n = '5' is not an integer",
     "[1, 2000000]"),
    ("climb_rate n_transient=-1", lambda m, _: climb_rate(m, n_transient=-1),
     "n_transient = -1", "[0, 1000000]"),
    ("classify chunk=0", lambda m, _: classify(m, chunk=0), "chunk = 0", "[1, 100000]"),
    ("classify n_keep=2.5", lambda m, _: classify(m, n_keep=2.5), "n_keep = 2.5",
     "[2, 100000]"),
    ("orbit n_maps=0", lambda m, _: orbit(m, n_maps=0), "n_maps = 0", "[1, 1000000]"),
    ("orbit n_transient=1.5", lambda m, _: orbit(m, n_transient=1.5), "n_transient = 1.5",
     "[0, 1000000]"),
    ("state_on_attractor n_transient=-1", lambda m, _: state_on_attractor(m, -1),
     "n_transient = -1", "[0, 1000000]"),
    ("lyapunov n=0", lambda m, _: lyapunov(m, GAIT, n=0), "n = 0", "[1, 1000000]"),
    ("Model.lyapunov n_transient=-1", lambda m, _: m.lyapunov(GAIT, 10, -1),
     "n_transient = -1", "[0, 1000000]"),
    ("detect_period max_period=0", lambda *_: detect_period(np.zeros((40, 2)), max_period=0),
     "max_period = 0", "[1, 1000]"),
    ("detect_period tol=-1", lambda *_: detect_period(np.zeros((40, 2)), tol=-1.0),
     "tol = -1", "(0, inf]"),
    ("power_spectrum samples=4", lambda m, _: power_spectrum(m, samples_per_drive_period=4),
     "samples_per_drive_period = 4", "[8, 4096]"),
    ("power_spectrum n_leaps=1", lambda m, _: power_spectrum(m, n_leaps=1), "n_leaps = 1",
     "[2, 100000]"),
    ("power_spectrum n_peaks=0", lambda m, _: power_spectrum(m, n_peaks=0), "n_peaks = 0",
     "[1, 1000]"),
    ("power_spectrum n_transient=-1", lambda m, _: power_spectrum(m, n_transient=-1),
     "n_transient = -1", "[0, 1000000]"),
    ("power_spectrum frame", lambda m, _: power_spectrum(m, frame="sideways"),
     "frame = 'sideways'", "'flipped' or 'real'"),
    ("continuation n_steps=0", lambda m, _: continuation(m, "A", 0.8, 0.9, n_steps=0),
     "n_steps = 0", "[1, 100000]"),
    ("continuation period=0", lambda m, _: continuation(m, "A", 0.8, 0.9, period=0),
     "period = 0", "[1, 1000]"),
    ("continuation start=nan", lambda m, _: continuation(m, "A", math.nan, 0.9),
     "start = nan is not finite", "allowed range"),
    ("continuation tol=inf", lambda m, _: continuation(m, "A", 0.8, 0.9, tol=math.inf),
     "tol = inf is not finite", "[1e-12, inf]"),
    ("signal_spectrum dt=0", lambda *_: signal_spectrum(np.ones(64), 0.0), "dt = 0",
     "(0, inf]"),
    ("signal_spectrum n_peaks=-1", lambda *_: signal_spectrum(np.ones(64), 0.1, n_peaks=-1),
     "n_peaks = -1", "[1, 1000]"),
    # Newton's settings
    ("newton tol=0", lambda m, _: m.newton(GAIT, tol=0.0), "tol = 0", "(0, 1]"),
    ("newton tol=nan", lambda m, _: m.newton(GAIT, tol=math.nan), "tol = nan", "(0, 1]"),
    ("newton period=0", lambda m, _: m.newton(GAIT, period=0), "period = 0", "[1, 1000]"),
    ("newton period=2.0", lambda m, _: m.newton(GAIT, period=2.0), "period = 2.0",
     "[1, 1000]"),
    ("newton max_iter=0", lambda m, _: m.newton(GAIT, max_iter=0), "max_iter = 0",
     "[1, 10000]"),
    ("newton step=0", lambda m, _: m.newton(GAIT, jacobian="forward", step=0.0), "step = 0",
     "(0, 1]"),
    ("newton same_point=-1", lambda m, _: m.newton(GAIT, same_point=-1.0), "same_point = -1",
     "[0, inf]"),
    ("newton avoid_tol=nan", lambda m, _: m.newton(GAIT, avoid_tol=math.nan),
     "avoid_tol = nan", "[0, inf]"),
    ("newton avoid 1 component", lambda m, _: m.newton(GAIT, avoid=(0.1,)),
     "avoid has 1 components", "'paper' has 2"),
    ("newton z=1e20", lambda m, _: m.newton((1e20, 0.0)), "z: theta = 1e+20", "[-1000, 1000]"),
    ("newton jacobian", lambda m, _: m.newton(GAIT, jacobian="backward"),
     "jacobian = 'backward'", "exact, forward, central"),
    ("newton_first first=5", lambda m, _: _plumbing.newton_first(m, [GAIT], first=5),
     "first = 5", "[0, 0]"),
    ("newton_first starts 3 numbers", lambda m, _: _plumbing.newton_first(m, [0.1, 0.2, 0.3]),
     "starts has 3 numbers", "rows of 2"),
    ("newton_first start 1e20", lambda m, _: _plumbing.newton_first(m, [GAIT, (0.1, 1e20)]),
     "starts[1]: theta_dot = 1e+20", "[-1000, 1000]"),
    ("map_jacobian period=0", lambda m, _: _plumbing.map_jacobian(m, GAIT, 0), "period = 0",
     "[1, 1000]"),
    ("lyapunov_along 3 numbers", lambda m, _: _plumbing.lyapunov_along(m, [0.1, 0.2, 0.3]),
     "points has 3 numbers", "rows of 2"),
    ("fixed_point guess 4-vector", lambda m, _: fixed_point(m, (0.1, 0.2, 0.3, 0.4)),
     "guess has 4 components", "'paper' has 2"),
    ("fixed_point guess text", lambda m, _: fixed_point(m, ("a", "b")), "guess = ('a', 'b')",
     "allowed 2 numbers"),
    ("classify guesses 1e20", lambda m, _: classify(m, guesses=[(1e20, 0.0)]),
     "guesses[0]: theta = 1e+20", "[-1000, 1000]"),
    ("classify jacobian", lambda m, _: classify(m, jacobian="x"), "jacobian = 'x'",
     "exact, forward, central"),
    ("find_fixed_points period=0", lambda m, _: find_fixed_points(m, period=0), "period = 0",
     "[1, 1000]"),
    ("find_fixed_points tol=inf", lambda m, _: find_fixed_points(m, tol=math.inf),
     "tol = inf", "(0, 1]"),
    ("fd jacobian period=0", lambda m, _: fd_jacobian(m, GAIT, period=0), "period = 0",
     "[1, 1000]"),
    ("fd jacobian step=inf", lambda m, _: fd_jacobian(m, GAIT, step=math.inf), "step = inf",
     "(0, 1]"),
    ("fd jacobian z 3 on 2-D", lambda m, _: fd_jacobian(m, (0.1, 0.2, 0.3)),
     "z has 3 components", "'paper' has 2"),
    ("basin n_max=0", lambda m, _: basin(m, None, [0.1], [0.1], n_max=0), "n_max = 0",
     "[1, 100000]"),
    ("basin chunk=0.5", lambda m, _: basin(m, None, [0.1], [0.1], chunk=0.5), "chunk = 0.5",
     "[1, 100000]"),
    ("basin radius=0", lambda m, _: basin(m, None, [0.1], [0.1], radius=0.0), "radius = 0",
     "(0, inf]"),
    ("orbit z0=1e20", lambda m, _: orbit(m, z0=(1e20, 0.0)), "z0: theta = 1e+20",
     "[-1000, 1000]"),
    ("climb_rate z0 3 on 2-D", lambda m, _: climb_rate(m, z0=(0.1, 0.2, 0.3)),
     "z0 has 3 components", "'paper' has 2"),
    # states: the map's dimension and the domain
    ("map 2-vector on 3-D", lambda _, m: m.map(np.array(GAIT)), "z has 2 components",
     "'contact' has 3"),
    ("map theta=1e20", lambda m, _: m.map(np.array([1e20, 0.0])), "z: theta = 1e+20",
     "[-1000, 1000]"),
    ("leap theta_dot=-1e5", lambda m, _: m.leap(0.1, -1e5), "theta_dot = -100000",
     "[-1000, 1000]"),
    ("leap tau=2000", lambda m, _: m.leap(*GAIT, 2000.0), "tau = 2000", "[-1000, 1000]"),
    ("leap theta text", lambda m, _: m.leap("x", 0.3), "theta = 'x' is not a number",
     "[-1000, 1000]"),
    ("leap_many theta 1e20", lambda m, _: m.leap_many(np.array([0.1, 1e20]), 0.3),
     "theta = 1e+20 (at index [1])", "[-1000, 1000]"),
    ("leap_many broadcast", lambda m, _: m.leap_many(np.zeros(2), np.zeros(3)),
     "theta, theta_dot and tau cannot be broadcast", "broadcast"),
    ("iterate theta=1e20", lambda m, _: m.iterate(1e20, 0.3, n=2), "theta = 1e+20",
     "[-1000, 1000]"),
    ("stance_profile n=0", lambda m, _: m.stance_profile(GAIT, n=0), "n = 0", "[1, 1000000]"),
    ("stance_profile z=1e20", lambda m, _: m.stance_profile((1e20, 0.0)), "z: theta = 1e+20",
     "[-1000, 1000]"),
    ("wall_force theta=1e20", lambda m, _: m.wall_force(0.0, 1e20, 0.0), "theta = 1e+20",
     "[-1000, 1000]"),
    # the trajectory's own settings (its memory: below)
    ("trajectory dt=0", lambda m, _: m.trajectory(*GAIT, dt=0.0), "dt = 0", "(0, inf]"),
    ("trajectory dt=-1", lambda m, _: m.trajectory(*GAIT, dt=-1.0), "dt = -1", "(0, inf]"),
    ("trajectory dt=nan", lambda m, _: m.trajectory(*GAIT, dt=math.nan), "dt = nan",
     "(0, inf]"),
    ("trajectory n_leaps=0", lambda m, _: m.trajectory(*GAIT, n_leaps=0), "n_leaps = 0",
     "[1, 1000000]"),
    ("trajectory frame", lambda m, _: m.trajectory(*GAIT, frame="x"), "frame = 'x'",
     "'real' or 'flipped'"),
    # construction
    ("Model reading str", lambda *_: Model(reading="paper"), "reading = 'paper'",
     "dsac.Reading"),
    ("Model options dict", lambda *_: Model(options={}), "options = {}", "dsac.Options"),
    ("Model physical int", lambda *_: Model(physical=3), "physical = 3",
     "dsac.Physical or None"),
    ("from_physical None", lambda *_: Model.from_physical(None), "physical = None",
     "dsac.Physical"),
    ("Options strict str", lambda *_: Options(strict="tip_into_wall"), "strict =",
     "is not a list of flags"),
]


@pytest.mark.parametrize("call, argument, allowed", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_a_bad_argument_is_a_parameter_error_before_any_work(monkeypatch, m2, m3, call,
                                                             argument, allowed):
    _no_work(monkeypatch)
    with pytest.raises(ParameterError) as e:
        call(m2, m3)
    msg = str(e.value)
    assert isinstance(e.value, ValueError)
    assert argument in msg and allowed in msg, msg
    assert "\n" not in msg


@pytest.mark.parametrize("dt", [5e-8, 1e-320])
def test_a_trajectory_past_the_memory_budget_is_refused_before_it_is_sampled(monkeypatch, m2,
                                                                             dt):
    """dt = 5e-8 (6.55 GiB of samples) and dt = 1e-320 (an OverflowError unless checked): one
    line naming dt, the memory and the budget, before the samples are allocated (the leaps
    have run)."""
    _no_work(monkeypatch, keep=("iterate_kernel",))
    with pytest.raises(ParameterError) as e:
        m2.trajectory(*GAIT, dt=dt)
    msg = str(e.value)
    assert msg.startswith(f"dt = {dt:g}: the samples of 1 leaps lasting tau = 3.142 take ")
    assert f"allowed: at most {MAX_TRAJECTORY_BYTES / 2**30:g} GiB" in msg
    if dt == 5e-8:
        assert "take 6.55 GiB" in msg and "dt >= 3.28e-07" in msg


def test_a_trajectory_inside_the_budget_runs(m2):
    tr = m2.trajectory(*GAIT, dt=0.05)
    assert len(tr.t) == 63 and tr.t[1] == pytest.approx(0.05)


def test_cli_leap_outside_the_state_domain_is_one_line(capsys):
    """Reproduces: dsac leap --theta 1e20 (unchecked, status ok with theta = -1e20: the leap
    lost below the float spacing): exit 2, one line naming the flag and the domain."""
    code = main(["leap", "--theta", "1e20", "--theta-dot", "0.3"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.strip() == ("dsac leap: argument --theta: --theta = '1e20' is out of range; "
                           "allowed [-1000, 1000]")


@pytest.mark.parametrize("argv, line", [
    (["climb", "--start=1e20,0"], "theta = 1e20 is out of range; allowed [-1000, 1000]"),
    (["orbit", "--release", "contact", "--start=0.1,0,5000"],
     "tau = 5000 is out of range; allowed [-1000, 1000]"),
    (["classify", "--keep", "1"], "--keep = 1; allowed: 2 to 100000"),
    (["fixed-point", "--tol", "inf"], "--tol = 'inf' is not finite"),
    (["fixed-point", "--tol", "2"], "--tol = '2' is out of range; allowed (0, 1]"),
])
def test_cli_refuses_the_librarys_ranges_in_one_line(capsys, argv, line):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert line in err


def test_nonfinite_states_stay_a_status(m2):
    """A NaN or an infinity is no silent result: the leap's status nonfinite (docs/MODEL.md §7);
    only finite states beyond the domain are refused."""
    assert m2.leap(math.nan, 0.3).status == "nonfinite"
    r = m2.leap_many(np.array([math.nan, GAIT[0]]), GAIT[1])
    assert r.status_codes.tolist() == [4, 0]


# --------------------------------------------------------------------------------------------
# one declaration: the CLI, the config schema and the library read the same bounds
# --------------------------------------------------------------------------------------------
def _flag_type(command: str, flag: str):
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    action = next(a for a in sub.choices[command]._actions if flag in a.option_strings)
    return action.type


#: (section, setting, CLI command, its flag, the library call with the setting)
SHARED = [
    ("classify", "n_keep", "classify", "--keep", lambda m, v: classify(m, n_keep=v)),
    ("classify", "max_period", "classify", "--max-period",
     lambda m, v: classify(m, max_period=v)),
    ("classify", "n_transient", "classify", "--transient",
     lambda m, v: classify(m, n_transient=v)),
    ("climb", "n", "climb", "--n", lambda m, v: climb_rate(m, n=v)),
    ("orbit", "n_maps", "orbit", "--maps", lambda m, v: orbit(m, n_maps=v)),
    ("spectrum", "samples_per_drive_period", "spectrum", "--samples",
     lambda m, v: power_spectrum(m, samples_per_drive_period=v)),
    ("spectrum", "n_leaps", "spectrum", "--leaps", lambda m, v: power_spectrum(m, n_leaps=v)),
    ("continuation", "n_steps", "continue", "--steps",
     lambda m, v: continuation(m, "A", 0.8, 0.9, n_steps=v)),
    ("newton", "period", "fixed-point", "--period", lambda m, v: m.newton(GAIT, period=v)),
    ("newton", "max_iter", "fixed-point", "--max-iter",
     lambda m, v: m.newton(GAIT, max_iter=v)),
    ("newton", "max_iter", "fixed-point", "--max-iter",
     lambda m, v: find_fixed_points(m, max_iter=v)),
]


@pytest.mark.parametrize("section, name, command, flag, call", SHARED,
                         ids=[f"{s[0]}.{s[1]}" for s in SHARED])
def test_cli_schema_and_library_read_one_bound(monkeypatch, m2, section, name, command, flag,
                                               call):
    spec = SETTINGS[section][name]
    assert isinstance(spec, Count)
    parse = _flag_type(command, flag)
    # the CLI: the ends accepted, one past them refused
    assert parse(str(spec.lo)) == spec.lo and parse(str(spec.hi)) == spec.hi
    for v in (spec.lo - 1, spec.hi + 1):
        with pytest.raises(argparse.ArgumentTypeError, match=f"allowed: {spec.lo} to {spec.hi}"):
            parse(str(v))
    # the library: the same ends, before any work
    _no_work(monkeypatch)
    assert setting(section, name, spec.lo) == spec.lo
    for v in (spec.lo - 1, spec.hi + 1):
        with pytest.raises(ParameterError, match=rf"{name} = {v} is out of range; allowed an "
                           rf"integer in \[{spec.lo}, {spec.hi}\]"):
            call(m2, v)
    # the schema: the section's setting, where the config has it, bounded by the same ends
    props = section_properties(load_yaml(SCHEMA), section)
    if name in props:
        assert {k: v for k, v in props[name].items() if "imum" in k} == setting_bounds(spec)


def test_the_schema_file_writes_the_tables_bounds():
    """Every per-cell analysis setting the table declares: the schema file's bounds are the
    table's (table_bounds sets them on load; the file's copies are documentation)."""
    schema = load_yaml(SCHEMA)
    loaded = table_bounds(load_yaml(SCHEMA))
    seen = 0
    for section, table in SETTINGS.items():
        props = section_properties(schema, section)
        for name, spec in table.items():
            if name in props:
                seen += 1
                written = {k: v for k, v in props[name].items() if "imum" in k}
                assert written == setting_bounds(spec), f"$defs.{section}.{name}"
                assert section_properties(loaded, section)[name] == props[name]
    # classify 3, orbit 2, climb 2, spectrum 5, trajectory 3, continuation 4, basin 3
    assert seen == 22


def test_the_cli_state_flags_and_spectrum_budget_are_the_librarys():
    from dsac.cli.analysis import MAX_SPECTRUM_SAMPLES, MIN_SPECTRUM_SAMPLES_PER_PERIOD

    parse = _flag_type("leap", "--theta")
    assert parse(str(STATE["theta"].hi)) == STATE["theta"].hi
    with pytest.raises(argparse.ArgumentTypeError, match=r"allowed \[-1000, 1000\]"):
        parse("1000.5")
    assert MIN_SPECTRUM_SAMPLES_PER_PERIOD == SETTINGS["spectrum"]["samples_per_drive_period"].lo
    # the CLI's spectrum bound fits the library's trajectory budget: leaps x samples per drive
    # period, each leap at most the default flight and stance limits (4 drive periods)
    o = Options()
    rows = MAX_SPECTRUM_SAMPLES * (o.flight_limit + o.stance_limit) / (2 * math.pi)
    assert rows * K.N_TRAJ_FIELDS * 8 <= MAX_TRAJECTORY_BYTES
