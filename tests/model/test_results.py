"""The one family of result types (dsac/results.py): every member is a frozen dataclass whose
docstring's ``Attributes`` section names each field with its units, whose ``status`` is a name
from its declared tuple and whose ``flags`` are names, and whose ``to_dict()`` is plain JSON;
and the methods that return them give the numbers they gave as dicts (the literals below were
computed before the conversion, on the ``gait`` fixture)."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import json
import math
import pkgutil
import re

import numpy as np
import pytest

import dsac
from dsac import FLAGS, STATUSES, Model
from dsac.results import FAMILY, Result, plain


def _import_everything() -> None:
    """Every dsac module, so that every result type has registered itself in FAMILY."""
    for info in pkgutil.walk_packages(dsac.__path__, "dsac."):
        if info.name.endswith("__main__"):
            continue
        importlib.import_module(info.name)


_import_everything()


def _examples(gait) -> dict:
    """One way to get each type of the family, by the type's name (called when tested)."""
    from dsac.analysis import (
        admissibility,
        cell_regime,
        classify,
        climb_rate,
        continuation,
        continue_curve,
        fixed_point,
        friction_demand,
        lyapunov_ns,
        map_jacobian,
        ns_criticality,
        orbit,
        power_spectrum,
        signal_spectrum,
    )
    from dsac.analysis.curves import SmoothMap, continue_map

    m = Model()
    henon = SmoothMap(lambda x, p: np.array([1 - p[0] * x[0] ** 2 + x[1], p[1] * x[0]]),
                      lambda x, p: np.array([[-2 * p[0] * x[0], 1.0], [p[1], 0.0]]), ("a", "b"))
    rot = 0.9 * np.array([[math.cos(1.0), -math.sin(1.0)], [math.sin(1.0), math.cos(1.0)]])
    t = np.arange(512) * (2 * np.pi / 32)
    return {
        "LeapResult": lambda: m.leap(*gait, jacobian=True),
        "MapResult": lambda: m.map(gait),
        "Leaps": lambda: m.leap_many([gait[0], 0.3], [gait[1], 3.0]),
        "Iteration": lambda: m.iterate(*gait, n=3, jacobian=True),
        "Trajectory": lambda: m.trajectory(*gait, n_leaps=1, dt=0.1),
        "StanceProfile": lambda: m.stance_profile(gait),
        "NewtonResult": lambda: m.newton(gait),
        "MapJacobian": lambda: map_jacobian(m, gait),
        "ForwardOrbit": lambda: orbit(m, gait, n_maps=3, n_transient=2),
        "ClimbRate": lambda: climb_rate(m, gait, n=3, n_transient=2),
        "SignalSpectrum": lambda: signal_spectrum(np.sin(t), 2 * np.pi / 32),
        "PowerSpectrum": lambda: power_spectrum(m, gait, n_leaps=8, n_transient=2),
        "Boundary": lambda: continuation(m, "A", 0.95, 1.05, n_steps=4, tol=1e-3).boundaries[0],
        "Continuation": lambda: continuation(m, "A", 0.95, 1.05, n_steps=4, tol=1e-3),
        "FixedPoint": lambda: fixed_point(m, gait),
        "Curve": lambda: continue_curve(m, "pd", 1, ("A", "omega"), {"A": 0.8, "omega": 65.0},
                                        max_points=4),
        "SpecialPoint": lambda: continue_map(henon, "pd", 1, [0.5, 0.15], [0.35, 0.3],
                                             bounds=((-5.0, 10.0), (-1.5, 1.2)), step=0.05,
                                             direction="both", max_points=300).special[0],
        "Classification": lambda: classify(m),
        "Admissibility": lambda: admissibility(m, [gait]),
        "NormalForm": lambda: lyapunov_ns(lambda x: rot, np.zeros(2)),
        "Criticality": lambda: ns_criticality(m, gait),
        "WallForce": lambda: m.wall_force(2 * np.pi, *gait),
        "FrictionDemand": lambda: friction_demand(m, [gait]),
        "CellRegime": lambda: cell_regime(m, [gait]),
        "Animation": lambda: _animation(m),
    }


def _animation(m):
    """An animation of one leap, written to a folder deleted after."""
    import tempfile
    from pathlib import Path

    from dsac.plots.animate import animate_model

    with tempfile.TemporaryDirectory() as d:
        return animate_model(m, Path(d) / "a.gif", n_leaps=1, n_transient=5, frames_per_leap=2,
                             dpi=20)


def _attributes(cls) -> list[tuple[list[str], str]]:
    """The ``Attributes`` section of a class's docstring: (names, description) per entry."""
    doc = inspect.getdoc(cls) or ""
    m = re.search(r"^Attributes\n-{10,}\n(.*?)(?=^\S[^\n]*\n-{3,}\n|\Z)", doc, re.S | re.M)
    assert m, f"{cls.__name__}: no Attributes section in its docstring"
    entries: list[tuple[list[str], str]] = []
    for line in m.group(1).splitlines():
        if line and not line[0].isspace():
            names = [n.strip() for n in line.split(" : ")[0].split(",")]
            entries.append((names, ""))
        elif entries and line.strip():
            entries[-1] = (entries[-1][0], entries[-1][1] + " " + line.strip())
    return entries


@pytest.mark.parametrize("cls", FAMILY, ids=lambda c: c.__name__)
def test_a_member_is_a_frozen_dataclass_whose_attributes_give_units(cls):
    assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen, cls
    assert issubclass(cls, Result)
    entries = _attributes(cls)
    documented = [n for names, _d in entries for n in names]
    names = [f.name for f in dataclasses.fields(cls)]
    assert sorted(documented) == sorted(names), f"{cls.__name__}: Attributes vs fields"
    for entry_names, text in entries:
        units = re.findall(r"\[[^\]]+\]", text)
        assert len(units) == 1 or len(units) >= len(entry_names), (
            f"{cls.__name__}.{', '.join(entry_names)}: a unit in [...] per name: {text!r}")
    if "status" in names:
        assert cls.statuses and all(isinstance(s, str) for s in cls.statuses), cls


def test_every_type_of_the_family_has_an_example(gait):
    missing = [c.__name__ for c in FAMILY if c.__name__ not in _examples(gait)]
    assert not missing, f"add an example to _examples for {missing}"


def _check_names(cls, r) -> None:
    for f in dataclasses.fields(r):
        v = getattr(r, f.name)
        if f.name == "status" and v is not None:
            assert isinstance(v, str) and v in cls.statuses, (cls.__name__, v)
        elif f.name.endswith("status") and v is not None:
            assert isinstance(v, str), (cls.__name__, f.name, v)
        if f.name == "flags":
            assert isinstance(v, tuple) and all(x in FLAGS for x in v), (cls.__name__, v)
        if isinstance(v, Result):
            _check_names(type(v), v)
        if isinstance(v, tuple):
            for x in v:
                if isinstance(x, Result):
                    _check_names(type(x), x)


@pytest.mark.parametrize("cls", FAMILY, ids=lambda c: c.__name__)
def test_a_member_is_plain_json_with_names_for_status_and_flags(cls, gait):
    make = _examples(gait).get(cls.__name__)
    if make is None:
        pytest.fail(f"no example of {cls.__name__} (test_every_type_of_the_family_has_an_example)")
    r = make()
    assert type(r) is cls
    first = dataclasses.fields(r)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(r, first, None)
    d = r.to_dict()
    text = json.dumps(d, allow_nan=True)
    assert json.loads(text).keys() == d.keys()
    _check_names(cls, r)
    if hasattr(r, "to_xarray"):
        ds = r.to_xarray()
        empty = [d for d, n in ds.sizes.items() if n == 0]  # e.g. a curve's special points
        assert set(ds.data_vars) and all(ds[k].size for k in ds.data_vars if k != "jacobian"
                                         and not set(ds[k].dims) & set(empty))


def test_plain_writes_complex_numbers_as_re_im_pairs():
    assert plain(np.array([1 + 2j, 3 - 4j])) == [[1.0, 2.0], [3.0, -4.0]]
    assert plain((np.complex128(0.5 - 1j), np.float64(2.0))) == [[0.5, -1.0], 2.0]


# --------------------------------------------------------------------------------------------
# the same numbers as the dicts the methods returned (computed on the gait fixture)
# --------------------------------------------------------------------------------------------
def _same(a, b):
    assert np.asarray(a, dtype=float).tolist() == pytest.approx(b, rel=1e-12, abs=1e-15)


def test_leap_and_map_give_the_same_numbers_with_names(gait):
    m = Model()
    r = m.leap(*gait)
    _same([r.theta, r.theta_dot, r.climb, r.flight_time, r.stance_time, r.max_lambda_n,
           r.friction_demand], [-0.38744762183756315, 0.37134965808855436, 0.7731745802441045,
                                1.5500989586813405, 1.5914936949084524, -0.19683871033492564,
                                3.955071857391154])
    assert r.flags == ("body_crosses_wall", "tip_into_wall")
    assert r.to_dict()["flags"] == ["body_crosses_wall", "tip_into_wall"]
    assert "jacobian" not in r.to_dict()
    p = m.map(gait)
    _same([*p.z, p.climb], [-0.38744762183756315, 0.37134965808855436, 0.7731745802441045])
    assert p.status == "ok" and p.ok
    bad = m.map([0.3, 3.0])
    assert bad.status in STATUSES and bad.status != "ok" and np.isnan(bad.z).all()


def test_leap_many_and_iterate_keep_codes_inside_their_arrays(gait):
    m = Model()
    lm = m.leap_many([gait[0], 0.3], [gait[1], 0.1])
    _same(lm.theta, [-0.38744762183756315, -0.06915105398995361])
    _same(lm.climb, [0.7731745802441045, 0.15213030897382285])
    assert lm.status_codes.tolist() == [0, 0] and lm.flag_bits.tolist() == [20, 12]
    it = m.iterate(*gait, n=5)
    _same(it.climb, [0.7731745802441045, 0.7731738327849962, 0.7731761829399477,
                     0.7731729043886043, 0.7731763474630043])
    _same(it.t_release, [np.pi * k for k in range(1, 6)])
    assert it.n_ok == 5 and it.status == "ok" and it.flag_bits.tolist() == [20] * 5
    assert it.jacobian is None and "jacobian" not in it.to_dict()
    ends = m.iterate(0.3, 3.0, n=4)  # the first leap fails: its status names it
    assert ends.n_ok < 4 and ends.status == STATUSES[int(ends.status_codes[ends.n_ok])] != "ok"


def test_trajectory_and_stance_profile_give_the_same_samples(gait):
    m = Model()
    tr = m.trajectory(*gait, n_leaps=2, dt=0.05)
    assert len(tr.theta) == 126 and tr.status == "ok" and tr.frame == "real"
    _same(tr.theta[:4], [-0.387448, -0.3688643142622931, -0.3501832627971509,
                         -0.3313077232407495])
    _same(tr.tip_y[1:3], [0.0011931141919492294, 0.004847515603088937])
    _same(tr.release_t, [0.0, np.pi, 2 * np.pi])
    _same(tr.release_theta, [-0.387448, 0.38744762183756315, -0.3874494398448662])
    _same(tr.climb, [0.7731745802441045, 0.7731738327849962])
    ds = tr.to_xarray()
    assert ds.sizes["sample"] == 126 and ds.sizes["release"] == 3 and ds.attrs["status"] == "ok"
    sp = m.stance_profile(gait)
    assert len(sp.tau) == 135 and sp.status == "ok"
    _same([np.max(sp.lambda_n), np.max(sp.lambda_t)], [-0.19683871033492545, 0.7785112436908317])


def test_orbit_climb_rate_and_spectrum_give_the_same_numbers():
    from dsac.analysis import climb_rate, orbit, power_spectrum

    m = Model()
    o = orbit(m, n_maps=5, n_transient=10)
    _same(o.theta, [-0.3874482286614019, -0.38744822866136974, -0.387448228661401,
                    -0.3874482286613742, -0.38744822866140083])
    assert o.status == "ok" and o.n_ok == 15 and o.points.shape == (5, 2)
    _same(o.z0, [-0.3874482286613865, 0.3713492566798102])
    c = climb_rate(m, n=10, n_transient=20)
    _same([c.climb_per_leap, c.climb_speed, c.leap_time],
          [0.7731746804974848, 0.27681100634141503, 3.141592653589793])
    assert (c.n, c.units, c.status) == (10, "footnote_1", "ok")
    assert list(c.to_dict()) == ["climb_per_leap", "climb_speed", "n", "leap_time", "units",
                                 "status"]
    s = power_spectrum(m, n_leaps=40, n_transient=20)
    _same(s.peaks, [2.0, 4.0, 6.0, 8.0, 10.0])
    _same([np.sum(s.psd), s.dt], [2.3111018254054945, 0.09817477042468103])
    assert (len(s.freq), s.nperseg, s.n_leaps, s.status) == (641, 1280, 40, "ok")


def test_continuation_boundaries_are_boundaries_with_the_same_numbers():
    from dsac.analysis import Boundary, continuation

    c = continuation(Model(), "A", 0.95, 1.05, n_steps=4, tol=1e-3)
    (b,) = c.boundaries
    assert isinstance(b, Boundary) and isinstance(c.boundaries, tuple)
    assert (b.kind, b.direction, b.param) == ("period_doubling", "loses_stability", "A")
    _same([b.value, *b.bracket, b.jump], [1.0050781250000003, 1.0046875000000002,
                                          1.0054687500000001, 0.0046609221474132045])
    _same([b.multipliers[0].real, b.multipliers[1].real], [-1.0009822960547285,
                                                           -0.8409630797489309])
    assert b.status is None and b.multiplier_kind is None
    d = c.to_dict()
    assert list(d) == ["param", "period", "values", "points", "boundaries"]
    assert d["boundaries"] == [{"param": "A", "value": b.value, "kind": "period_doubling",
                                "direction": "loses_stability",
                                "multipliers": [[-1.0009822960547285, 0.0],
                                                [-0.8409630797489309, 0.0]],
                                "bracket": list(b.bracket), "jump": b.jump}]


def test_admissibility_and_friction_give_the_same_numbers(gait):
    from dsac.analysis import admissibility, friction_demand

    m = Model()
    a = admissibility(m, [gait])
    assert a.admissible and a.why == () and a.flags == ("body_crosses_wall", "tip_into_wall")
    _same([a.friction_demand, a.max_lambda_n], [3.955071857391154, -0.19683871033492564])
    need = friction_demand(m, [gait])
    _same([need.friction_demand, need.max_lambda_n], [3.9550718573911476, -0.19683871033492545])
