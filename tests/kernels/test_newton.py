"""Newton, multipliers and Lyapunov exponents in one numba call each (dsac/kernels/newton.py,
Model.newton / lyapunov, the analysis plumbing map_jacobian / lyapunov_along, and the analysis
that uses them).

Numbers (default reading, release "paper", Table I unless stated):

* the gait's multipliers -0.835038 +- 0.409253i, |lambda| = 0.92993, log|lambda| = -0.072642;
* the period doubling along A at omega = 25 rad/s: A = 1.00528 (bisection to 1e-4);
* with ``jacobian="forward"`` or ``"central"`` the kernel runs finite differences and
  reproduces a plain-Python Newton with the same differences (below, the oracle).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import GAIT, GAIT_4

from dsac import Model, Reading
from dsac.analysis import (
    TABLE_I_GAIT,
    canon,
    classify,
    continuation,
    diff,
    fixed_point,
    jacobian,
    lyapunov,
    lyapunov_along,
    map_jacobian,
    norm,
    power_map,
)
from dsac.analysis.jacobians import leap_jacobian as fd_leap_jacobian
from dsac.analysis.jacobians import multipliers
from dsac.analysis.maps import leaps, states
from dsac.kernels.linalg import _solve, cond2

P2_POINT = (-0.5937077, 0.4495963)  # on the stable period-2 orbit at A = 1.03


@pytest.fixture(scope="module")
def table1():
    return Model()


@pytest.fixture(scope="module")
def gait(table1):
    fp = fixed_point(table1, GAIT_4)
    assert fp.ok and fp.period == 1
    return fp


# --------------------------------------------------------------------------------------------
# the oracle: Newton in plain Python and numpy, with the kernel's finite differences
# --------------------------------------------------------------------------------------------
def python_newton(model, z, k, method, step=1e-6, tol=1e-11, max_iter=40):
    """(z, residual, iterations, status, leap status): the kernel's Newton with finite
    differences, step for step, in Python."""
    dim = model.state_dim
    z = canon(z)
    pz, _c, st = power_map(model, z, k)
    if st != 0:
        return z, math.nan, 0, "leap_failed", st
    f = diff(z, pz)
    r = norm(f)
    it = 0
    stall = 0
    while it < max_iter:
        if r <= tol:
            return z, r, it, "ok", 0
        it += 1
        jac = jacobian(model, z, k, method, step)
        if not np.all(np.isfinite(jac)):
            return z, r, it, "leap_failed", 0
        a = np.eye(dim) - jac
        if np.linalg.cond(a) > 1e14:
            return z, r, it, "singular", 0
        dz = np.linalg.solve(a, -f)
        big = norm(dz)
        if big > 0.5:
            dz *= 0.5 / big
        alpha = 1.0
        accepted = False
        for _ in range(12):
            zt = canon(z + alpha * dz)
            pt, _c, st = power_map(model, zt, k)
            if st == 0:
                ft = diff(zt, pt)
                rt = norm(ft)
                if rt < (1.0 - 1e-4 * alpha) * r or rt <= tol:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            if r <= max(1e3 * tol, 1e-9):
                return z, r, it, "ok", 0
            return z, r, it, "no_convergence", 0
        step_size = norm(zt - z)
        z, f, r = zt, ft, rt
        if step_size < 1e-14:
            stall += 1
            if stall >= 2:
                break
    if r <= tol or r <= max(1e3 * tol, 1e-9):
        return z, r, it, "ok", 0
    return z, r, it, "no_convergence", 0


def python_lyapunov_along(model, pts, step=1e-7):
    """``lyapunov_along`` with forward differences against the next point, in Python."""
    v = np.ones(pts.shape[1]) / math.sqrt(pts.shape[1])
    total = 0.0
    for i in range(len(pts) - 1):
        v = fd_leap_jacobian(model, pts[i], pts[i + 1], step) @ v
        g = float(np.linalg.norm(v))
        total += math.log(g)
        v /= g
    return total / (len(pts) - 1)


CASES = [  # (model changes, guess, period)
    ({}, GAIT_4, 1),
    ({}, (-0.30, 0.30), 1),
    ({}, (-0.70, 0.43), 1),
    ({"A": 1.03}, P2_POINT, 2),
    ({"A": 1.03}, (-0.40, 0.40), 1),
    ({"A": 0.5, "omega": 40.0}, TABLE_I_GAIT, 1),
    ({"release": "contact"}, (-0.2, 0.35, 0.3), 1),
    ({"A": 0.02}, TABLE_I_GAIT, 1),  # every leap blocked
]


@pytest.mark.parametrize("method", ["forward", "central"])
@pytest.mark.parametrize(("change", "guess", "k"), CASES)
def test_finite_differences_reproduce_the_python_newton(change, guess, k, method):
    """forward / central in numba = the Python Newton: the same status, the same
    iterations, the same point (to a few ulps: numpy's LAPACK solve and the kernel's own
    elimination round differently) and the multipliers to the differences' noise."""
    m = Model().replace(**change)
    g = np.asarray(guess[: m.state_dim], dtype=float)
    z0, r0, it0, st0, lst0 = python_newton(m, g, k, method)
    res = m.newton(g, k, method, same_point=0.0)
    assert res.status == st0 and res.iterations == it0
    if st0 == "leap_failed" and it0 == 0:
        assert res.leap_status != "ok"
        return
    assert np.max(np.abs(diff(res.z, z0))) <= 1e-13
    if st0 == "ok":
        assert res.residual <= max(1e3 * 1e-11, 1e-9)
        want = np.sort_complex(np.linalg.eigvals(jacobian(m, z0, k, method)).astype(complex))
        got = np.sort_complex(np.linalg.eigvals(res.jacobian).astype(complex))
        # the same differences at points a few ulps apart: forward ones move by up to ~3e-8
        # (the noise that makes finite-difference multipliers and Lyapunov exponents fragile)
        assert np.max(np.abs(got - want)) <= (1e-7 if method == "forward" else 1e-8)


def test_central_reproduces_the_python_newtons_table1_numbers(table1):
    """Central differences: the numbers the Python Newton gives at Table I."""
    fp = fixed_point(table1, (-0.387, 0.371), jacobian="central")
    assert fp.iterations == 2
    # the Python Newton's output (numpy/OpenBLAS solve) on this machine, to the ulps its solve
    # may round differently and the central differences' noise
    assert fp.z == pytest.approx([-0.38744822866138723, 0.3713492566798098], abs=1e-15)
    lam = fp.multipliers[np.argmax(fp.multipliers.imag)]
    assert lam == pytest.approx(complex(-0.8350382566107983, 0.4092525829682785), abs=1e-9)


def test_forward_lyapunov_reproduces_the_python_lyapunov(table1):
    fc = fixed_point(table1, (-0.387, 0.371), jacobian="central")
    got = lyapunov(table1, fc.z, n=300, n_transient=0, jacobian="forward")
    assert got == pytest.approx(-0.06842395612844161, abs=1e-14)  # the Python oracle's value
    it = leaps(table1, fc.z, 301)
    pts = states(table1, it, 0, 301)
    assert lyapunov_along(table1, pts, jacobian="forward") == pytest.approx(
        python_lyapunov_along(table1, pts), abs=1e-14)


# --------------------------------------------------------------------------------------------
# the exact multipliers
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
def test_table1_exact_multipliers(gait):
    lam = gait.multipliers[np.argmax(gait.multipliers.imag)]
    assert round(lam.real, 6) == -0.835038 and round(lam.imag, 6) == 0.409253
    assert round(float(gait.moduli[0]), 5) == 0.92993
    assert gait.stable and gait.residual <= 1e-11


def test_exact_multipliers_against_fine_central_differences(table1, gait):
    """The exact Jacobian against central differences of the map integrated at rtol 1e-13,
    Richardson-extrapolated (error O(h^4)): 1e-8 asked, ~5e-12 reached. The forward differences
    of the paper are 2e-7 away: their O(step) error."""
    fine = table1.replace(rtol=1e-13, atol=1e-15)
    h = 1e-3
    j1 = jacobian(fine, gait.z, method="central", step=h)
    j2 = jacobian(fine, gait.z, method="central", step=h / 2)
    rich = (4.0 * j2 - j1) / 3.0
    assert np.max(np.abs(gait.jacobian - rich)) <= 1e-10
    want = np.sort_complex(np.linalg.eigvals(rich).astype(complex))
    assert np.max(np.abs(np.sort_complex(gait.multipliers) - want)) <= 1e-8
    fwd = fixed_point(table1, GAIT_4, jacobian="forward")
    lam = fwd.multipliers[np.argmax(fwd.multipliers.imag)]
    assert lam == pytest.approx(complex(-0.835038, 0.409253), abs=1e-6)
    assert np.max(np.abs(np.sort_complex(fwd.multipliers)
                         - np.sort_complex(gait.multipliers))) <= 1e-6


def test_p2_jacobian_is_the_product_of_the_leaps():
    m = Model().replace(A=1.03)
    fp = fixed_point(m, P2_POINT, 2)
    assert fp.ok and fp.period == 2 and fp.stable
    z0, z1 = fp.orbit
    r2 = map_jacobian(m, z0, 2)
    p2, j2, st = r2.z, r2.jacobian, r2.status
    j0 = map_jacobian(m, z0, 1).jacobian
    j1 = map_jacobian(m, z1, 1).jacobian
    assert st == "ok"
    assert np.max(np.abs(j2 - j1 @ j0)) <= 1e-12
    assert np.max(np.abs(j2 - fp.jacobian)) <= 1e-9  # fp.z is z0
    assert np.max(np.abs(p2 - z0)) <= 1e-10


def test_contact_release_exact_newton():
    m = Model(reading=Reading(release="contact"))
    fp = fixed_point(m, (-0.2, 0.35, 0.3))
    assert fp.ok and fp.z.size == 3 and fp.multipliers.size == 3
    assert min(fp.moduli) < 1e-6  # the release is a section of the flow
    c = fixed_point(m, (-0.2, 0.35, 0.3), jacobian="central")
    assert np.max(np.abs(diff(fp.z, c.z))) <= 1e-10
    assert np.max(np.abs(np.sort_complex(fp.multipliers) - np.sort_complex(c.multipliers))) <= 1e-6


def test_period_doubling_on_the_exact_multipliers(table1):
    """Along A at omega = 25 rad/s the gait doubles at A = 1.00528 (the value central
    differences give too; docs/MODEL.md §10: 1.0053)."""
    c = continuation(table1, "A", 0.8, 1.2)
    (b,) = c.boundaries
    assert b.kind == "period_doubling" and b.direction == "loses_stability"
    assert round(b.value, 5) == 1.00528
    lam = b.multipliers[0]
    assert abs(lam.imag) < 1e-12 and -1.001 < lam.real < -1.0
    for method in ("forward", "central"):
        (bm,) = continuation(table1, "A", 0.8, 1.2, jacobian=method).boundaries
        assert round(bm.value, 5) == 1.00528


def test_lyapunov_tends_to_log_modulus(table1, gait):
    want = math.log(gait.max_modulus)
    assert round(want, 6) == -0.072642
    errs = [abs(lyapunov(table1, gait.z, n=n, n_transient=0) - want) for n in (2000, 8000, 32000)]
    assert errs[0] <= 1e-3
    assert errs[2] < errs[1] < errs[0]
    assert errs[2] <= 1e-4


def test_classify_lyapunov_per_method(table1):
    for method in ("exact", "forward", "central"):
        c = classify(table1.replace(A=1.03), jacobian=method)
        assert c.regime == "unstable_p1_stable_p2" and c.period == 2
        assert c.lyapunov == pytest.approx(-0.124991, abs=2e-6)


# --------------------------------------------------------------------------------------------
# failures are statuses; user errors raise
# --------------------------------------------------------------------------------------------
@pytest.mark.nojit
def test_failures_never_raise():
    blocked = Model().replace(A=0.02)
    r = blocked.newton(TABLE_I_GAIT)
    assert r.status == "leap_failed" and r.leap_status == "blocked" and r.iterations == 0
    assert np.all(np.isnan(r.jacobian))
    r = Model().newton((math.nan, 0.3))
    assert r.status == "leap_failed" and r.leap_status == "nonfinite"
    r = Model().newton((-0.2, 0.1), max_iter=1)
    assert r.status == "no_convergence" and r.iterations == 1
    r = map_jacobian(blocked, TABLE_I_GAIT)
    pz, jac, st = r.z, r.jacobian, r.status
    assert st == "blocked" and np.all(np.isnan(pz)) and np.all(np.isnan(jac))
    assert math.isnan(blocked.lyapunov(TABLE_I_GAIT, 10))
    assert math.isnan(lyapunov(blocked, TABLE_I_GAIT, n=10, n_transient=0, jacobian="forward"))
    fp = fixed_point(blocked, TABLE_I_GAIT, jacobian="forward")
    assert fp.status == "leap_failed" and fp.leap_status == "blocked"


@pytest.mark.nojit
def test_bad_arguments_raise(table1):
    with pytest.raises(ValueError, match="jacobian"):
        table1.newton(TABLE_I_GAIT, jacobian="backward")
    with pytest.raises(ValueError, match="jacobian"):
        fixed_point(table1, TABLE_I_GAIT, jacobian="backward")
    with pytest.raises(ValueError, match="jacobian"):
        classify(table1, jacobian="backward")
    with pytest.raises(ValueError, match="step"):
        table1.newton(TABLE_I_GAIT, jacobian="forward", step=0.0)
    with pytest.raises(ValueError, match="components"):
        table1.newton((0.1, 0.2, 0.3))
    with pytest.raises(ValueError, match="period"):
        map_jacobian(table1, TABLE_I_GAIT, 0)


@pytest.mark.nojit
def test_small_linear_algebra_against_numpy():
    """The kernel's elimination and 2-norm condition number (no LAPACK in numba)."""
    rng = np.random.default_rng(7)
    for n in (2, 3):
        for _ in range(200):
            a = rng.normal(size=(n, n)) * 10.0 ** rng.uniform(-3, 3, size=(n, 1))
            b = rng.normal(size=n)
            x = np.empty(n)
            assert _solve(a, b, n, x)
            assert np.allclose(x, np.linalg.solve(a, b), rtol=1e-8, atol=0)
            assert cond2(a, n) == pytest.approx(np.linalg.cond(a), rel=1e-6)
        sing = np.ones((n, n))
        assert not _solve(sing, np.ones(n), n, np.empty(n))
        assert not cond2(sing, n) <= 1e14
        near = np.eye(n)
        near[-1, -1] = 1e-15  # cond 1e15 > 1e14: Newton calls it singular
        assert cond2(near, n) == pytest.approx(1e15, rel=1e-6)
        assert not cond2(np.full((n, n), np.nan), n) <= 1e14


@pytest.mark.nojit
def test_multipliers_closed_form_against_lapack():
    """The 2 x 2 multipliers in closed form = numpy's eigvals (LAPACK) to 1e-13 relative, in
    the same order (largest modulus first, a complex pair with +imag first); 3 x 3 are numpy's."""
    rng = np.random.default_rng(11)
    cases = [rng.normal(size=(2, 2)) * 10.0 ** rng.uniform(-3, 3) for _ in range(2000)]
    cases += [np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([[2.0, 0.0], [0.0, -0.5]]),
              np.array([[1e-8, 1.0], [0.0, 1e-8]]), np.zeros((2, 2))]
    for jac in cases:
        got = multipliers(jac)
        want = np.linalg.eigvals(jac).astype(complex)
        want = want[np.argsort(-np.abs(want), kind="stable")]
        scale = max(float(np.max(np.abs(want))), 1e-300)
        if abs(abs(want[0]) - abs(want[1])) > 1e-9 * scale or want[0].imag != 0:
            assert np.max(np.abs(got - want)) <= 1e-13 * scale
        else:  # equal moduli, both real (+-lambda or a double root): the order is a tie
            assert np.max(np.abs(np.sort_complex(got) - np.sort_complex(want))) <= 1e-7 * scale
    j3 = rng.normal(size=(3, 3))
    w3 = np.linalg.eigvals(j3)
    assert np.allclose(np.sort_complex(multipliers(j3)), np.sort_complex(w3), rtol=0, atol=1e-14)
    assert np.all(np.diff(np.abs(multipliers(j3))) <= 0)
    assert np.isnan(multipliers(np.full((2, 2), np.nan))).all()


# --------------------------------------------------------------------------------------------
# the option end to end: CLI, config, the dataset's provenance
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["fixed-point", "orbit", "classify", "continue", "climb",
                                     "spectrum"])
def test_cli_jacobian_flag(command, capsys):
    from dsac.cli import build_parser, main
    from dsac.cli.args import resolve_library_defaults

    extra = ["--param", "A", "--from", "0.8", "--to", "0.9"] if command == "continue" else []
    a = resolve_library_defaults(build_parser().parse_args([command, *extra]))
    assert a.jacobian == "exact"  # the library function's default
    args = build_parser().parse_args([command, *extra, "--jacobian", "forward"])
    assert args.jacobian == "forward"
    assert main([command, *extra, "--jacobian", "backward"]) == 2
    assert "--jacobian" in capsys.readouterr().err


def test_cli_fixed_point_per_method(gait_4, capsys):
    import json

    from dsac.cli import main

    for method in ("exact", "forward", "central"):
        assert main(["fixed-point", f"--guess={gait_4[0]},{gait_4[1]}", "--jacobian", method,
                     "--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        lib = fixed_point(Model(), gait_4, jacobian=method)
        got = np.array([complex(*v) for v in d["multipliers"]])
        assert np.max(np.abs(np.sort_complex(got) - np.sort_complex(lib.multipliers))) <= 1e-14


def test_sweep_jacobian_config_and_provenance():
    from pathlib import Path

    from dsac import study as S

    schema = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"
    base = {"sweeps": {"m": {"grid": {"A": {"values": [0.8, 1.03]}},
                             "analysis": {"classify": {"n_transient": 60, "n_keep": 40}}}}}
    import copy

    cfg = S.check_config(copy.deepcopy(base), schema)
    assert cfg["model"]["jacobian"] == "exact" and S.resolve_sweep(cfg, "m")["jacobian"] == "exact"
    ds = {}
    for method in ("exact", "forward"):
        c = copy.deepcopy(base)
        c["sweeps"]["m"]["jacobian"] = method
        sw = S.resolve_sweep(S.check_config(c, schema), "m")
        assert sw["jacobian"] == method
        ds[method] = S.run_shard(sw, 0, 1)
        assert ds[method].attrs["jacobian"] == method
    c = copy.deepcopy(base)
    c["model"] = {"jacobian": "central"}
    assert S.resolve_sweep(S.check_config(c, schema), "m")["jacobian"] == "central"
    # the same regimes; the multipliers of the paper's differences 1e-7 off the exact ones
    assert (ds["exact"]["regime"].values == ds["forward"]["regime"].values).all()
    d = np.abs(ds["exact"]["max_modulus"].values - ds["forward"]["max_modulus"].values)
    assert 0 < np.nanmax(d) < 1e-6
    bad = copy.deepcopy(base)
    bad["sweeps"]["m"]["jacobian"] = "backward"
    with pytest.raises(S.ConfigError, match="jacobian"):
        S.check_config(bad, schema)


def test_ctrl_c_during_the_first_compiled_call():
    """Ctrl-C while the first (and long) iterate_kernel call runs: one line and exit 130. numba
    boxes a kernel's first results partly in Python; a KeyboardInterrupt raised there killed the
    process with SIGSEGV (dsac.cli waits until numba has handed the results over)."""
    import os
    import signal
    import subprocess
    import sys
    import time

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env = {**os.environ, "PYTHONPATH": root}
    cmd = [sys.executable, "-m", "dsac", "orbit", "--maps", "1000000", "--transient", "0",
           "--json", f"--start={GAIT[0]},{GAIT[1]}"]
    subprocess.run([*cmd[:5], "10", *cmd[6:]], env=env, capture_output=True, check=True)  # cache
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)
    time.sleep(2.0)  # start-up ~0.7 s, then ~4 s inside the compiled orbit
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and err == "dsac: interrupted\n" and out == ""
