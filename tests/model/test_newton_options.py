"""Newton's settings are declared once (dsac.model.newton.NewtonOptions, its defaults NEWTON):
every caller's defaults are that declaration's, and its checks are dsac.params.SETTINGS'.
The analysis plumbing (dsac.model._plumbing) gives the Table I gait's numbers as Model did."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import dsac.analysis as A
from dsac import FLAGS, STATUSES, Model, ParameterError
from dsac.analysis import fixed_points as F
from dsac.model import _plumbing
from dsac.model.newton import NEWTON, SAME_POINT, MapJacobian, NewtonOptions, NewtonResult
from dsac.results import Result


def _defaults(function) -> dict:
    return {n: p.default for n, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def test_the_declaration_holds_the_defaults():
    assert (NEWTON.tol, NEWTON.max_iter, NEWTON.same_point, NEWTON.jacobian, NEWTON.step) == (
        1e-11, 40, 1e-6, "exact", 1e-6)
    assert SAME_POINT == NEWTON.same_point == 1e-6


@pytest.mark.parametrize("function", [Model.newton, F.fixed_point, F.find_fixed_points],
                         ids=lambda f: f.__qualname__)
def test_every_newton_default_is_the_declaration(function):
    d = _defaults(function)
    names = [n for n in ("tol", "max_iter", "same_point", "jacobian", "step") if n in d]
    assert len(names) >= 4, names
    assert {n: d[n] for n in names} == {n: getattr(NEWTON, n) for n in names}


def test_the_searches_and_the_continuation_share_it():
    assert _defaults(F.first_orbit)["max_iter"] == NEWTON.max_iter
    assert _defaults(F.first_orbit)["jacobian"] == NEWTON.jacobian
    assert _defaults(A.continuation)["step"] == NEWTON.step
    assert A.SAME_POINT is F.SAME_POINT is SAME_POINT
    assert F.AVOID_TOL == SAME_POINT / 10


@pytest.mark.parametrize(("kw", "message"), [
    ({"tol": 0.0}, r"tol = 0 .*\(0, 1\]"),
    ({"max_iter": 0}, r"max_iter = 0 .*\[1, 10000\]"),
    ({"same_point": -1.0}, r"same_point = -1"),
    ({"jacobian": "backward"}, r"jacobian = 'backward' is not allowed; choose one of exact"),
    ({"step": 0.0}, r"step = 0 "),
])
def test_a_value_out_of_its_range_is_one_parameter_error(kw, message):
    with pytest.raises(ParameterError, match=message):
        NewtonOptions(**kw)


def test_values_are_checked_and_converted():
    o = NewtonOptions(tol=1e-9, max_iter=12, jacobian="central")
    assert (o.tol, o.max_iter, o.same_point, o.jacobian, o.step, o.code) == (
        1e-9, 12, SAME_POINT, "central", 1e-6, 2)
    assert type(o.max_iter) is int
    with pytest.raises(AttributeError):
        o.tol = 1.0  # frozen: one set of options, shared


# --------------------------------------------------------------------------------------------
# the analysis plumbing: the same Newton iterations, the same numbers, bit for bit
# --------------------------------------------------------------------------------------------
def test_newton_and_the_search_over_starts_give_the_same_iterations(gait):
    m = Model()
    r = m.newton(gait)
    assert r.status == "ok" and r.period == 1 and r.iterations == 1
    assert r.z.tolist() == [-0.3874482286613865, 0.3713492566798102]
    assert r.residual == 2.3869795029440866e-15
    assert r.climbs.tolist() == [0.7731746804974851]
    assert r.leap_status == "ok" and r.flags == ("body_crosses_wall", "tip_into_wall")  # 20
    assert r.jacobian.tolist() == [[-0.2718761731015934, -2.606326579911735],
                                   [0.185947229906373, -1.3982003404681016]]
    i, first = _plumbing.newton_first(m, [(5.0, 5.0), gait], 0, 1, 1)  # the first start fails
    assert i == 1 and first.iterations == 1
    assert first.z.tolist() == r.z.tolist() and first.residual == r.residual
    f = m.newton(gait, jacobian="forward")
    assert f.iterations == 1 and f.residual == 1.4027667916138853e-13
    assert f.z.tolist() == [-0.38744822866134104, 0.3713492566798405]


def test_the_jacobian_of_p2_and_the_lyapunov_exponent_along_an_orbit(gait):
    m = Model()
    r = _plumbing.map_jacobian(m, gait, 2)
    assert r.status == "ok" and r.ok
    assert r.z.tolist() == [-0.3874494398448662, 0.371348808267143]
    assert r.jacobian.tolist() == [[-0.4107221265929104, 4.352767148867344],
                            [-0.3105459515202184, 1.4703253336239255]]
    it = m.iterate(*gait, n=20)
    pts = np.vstack([np.array(gait)[None, :], np.column_stack([it.theta, it.theta_dot])])
    assert _plumbing.lyapunov_along(m, pts) == -0.09619345329963244
    assert _plumbing.lyapunov_along(m, pts, "forward") == -0.09619335922314409


def test_the_results_are_of_the_one_family(gait):
    r = Model().newton(gait)
    assert isinstance(r, Result) and isinstance(_plumbing.map_jacobian(Model(), gait), Result)
    d = r.to_dict()
    assert d["status"] == "ok" and d["period"] == 1 and d["leap_status"] == "ok"
    assert d["z"] == [-0.3874482286613865, 0.3713492566798102]
    blocked = Model().replace(A=0.02).newton(gait)  # every leap blocked: names, not codes
    assert (blocked.status, blocked.leap_status, blocked.flags) == ("leap_failed", "blocked", ())
    assert NewtonResult.statuses == (
        "ok", "no_convergence", "leap_failed", "singular", "reached_avoid")
    assert MapJacobian.statuses == STATUSES and blocked.leap_status in STATUSES
    assert set(r.flags) <= set(FLAGS) and d["flags"] == ["body_crosses_wall", "tip_into_wall"]
    r2 = _plumbing.map_jacobian(Model().replace(A=0.02), gait)
    assert r2.status == "blocked" and not r2.ok and np.isnan(r2.z).all()
