"""The wall force, the friction demand, a cell's verdict and an animation as members of the
results family (dsac/results.py): :meth:`dsac.Model.wall_force` and ``release_force`` give a
``WallForce``, ``friction_demand`` a ``FrictionDemand``, ``cell_regime`` a ``CellRegime``,
``render_gif`` and ``animate_model`` an ``Animation``, with the numbers the tuples and dicts
they replace gave (the literals were computed before the conversion, on the ``gait``
fixture)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dsac import Model, Params
from dsac.analysis import (
    CellRegime,
    FixedPoint,
    FrictionDemand,
    cell_regime,
    friction_demand,
    release_force,
)
from dsac.results import WallForce


def _same(a, b):
    assert np.asarray(a, dtype=float).tolist() == pytest.approx(b, rel=1e-12, abs=1e-15)


def test_wall_force_and_release_force_are_wall_forces(gait):
    m = Model()
    f = m.wall_force(1.0, *gait)
    assert type(f) is WallForce
    _same([f.lambda_n, f.lambda_t], [0.6804278288952812, 0.09338475706596017])
    r = release_force(m, gait)
    assert type(r) is WallForce and r == m.wall_force(2 * math.pi, *gait)
    _same([r.lambda_n, r.lambda_t], [-0.38988239239279376, -0.9409144514774279])
    assert r.to_dict() == {"lambda_n": r.lambda_n, "lambda_t": r.lambda_t}


def test_friction_demand_names_its_two_numbers(gait):
    m = Model()
    need = friction_demand(m, [gait])
    assert type(need) is FrictionDemand
    _same([need.friction_demand, need.max_lambda_n], [3.9550718573911476, -0.19683871033492545])
    assert list(need.to_dict()) == ["friction_demand", "max_lambda_n"]
    blocked = friction_demand(m, [gait, (2.5, -4.0)])  # a leap of the orbit fails: both NaN
    assert math.isnan(blocked.friction_demand) and math.isnan(blocked.max_lambda_n)


def test_cell_regime_names_the_verdict_and_its_orbits(gait):
    c = cell_regime(Model(), [gait])
    assert type(c) is CellRegime and c.regime == "stable_p1" and c.p2 is None
    assert isinstance(c.p1, FixedPoint) and c.p1.period == 1 and c.p1.stable
    _same([*c.p1.z, c.p1.max_modulus, c.p1.climb_per_leap],
          [-0.3874482286613865, 0.3713492566798102, 0.9299336350308827, 0.7731746804974851])
    d = c.to_dict()
    assert list(d) == ["regime", "p1", "p2"] and d["p2"] is None and d["p1"]["period"] == 1
    past = cell_regime(Model(Params(A=1.05)), [gait])  # past the doubling at A = 1.005
    assert past.regime == "p2" and not past.p1.stable and past.p2.stable
    _same([*past.p1.z, past.p1.max_modulus], [-0.3487804084279665, 0.5368329292793755,
                                              1.1513471772237165])
    _same(past.p2.orbit.ravel(), [-0.08861663988356885, 0.6238290085936912,
                                  -0.6711589341259104, 0.4343443659648986])
    _same([past.p2.climb_per_leap], [1.015198096684472])


def test_render_gif_and_animate_model_are_animations(gait, tmp_path):
    from dsac.plots.animate import Animation, animate_model, render_gif

    tr = Model().trajectory(*gait, n_leaps=1, dt=math.pi / 2)
    a = render_gif(tr, tmp_path / "r.gif", dpi=20, fps=10)
    assert type(a) is Animation and (a.frames, a.fps, a.leaps) == (2, 10, None)
    _same([a.climb], [0.7731745802441045])
    assert a.to_dict() == {"frames": 2, "fps": 10, "climb": a.climb,
                           "path": str(tmp_path / "r.gif")}
    b = animate_model(Model(), tmp_path / "a.gif", n_leaps=1, n_transient=10,
                      frames_per_leap=3, dpi=20)
    assert (b.frames, b.fps, b.leaps, b.path) == (3, 20, 1, str(tmp_path / "a.gif"))
    _same([b.climb], [0.7731746804975048])
    assert list(b.to_dict()) == ["frames", "fps", "climb", "path", "leaps"]
    assert (tmp_path / "a.gif").read_bytes()[:3] == b"GIF"
