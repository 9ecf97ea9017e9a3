"""One leap and one fixed-point solve: numba kernels vs the plain SciPy reference, side by side.

Run: ``.venv/bin/python benchmarks/leap.py [--states 1000] [--scipy-states 1000]``.
Prints µs/leap for both on the same states (after warm-up; numba: one ``Model.leap_many`` call
for all states, and a Python loop over single leaps), their ratio, the largest state
difference, the cost of one leap's exact Jacobian against the plain leap and against
finite-difference Jacobians (the leaps they take, in one numba call), a peer: the Table I stance
phase by CyRK's DOP853 (``nbsolve_ivp``, ``pysolve_ivp``; optional, ``pip install -e
'.[bench]'``) against dsac's whole leap, the Newton solve at Table I for both, the
JIT/warm-cache start-up and peak memory.
Numbers, not assertions: nothing here is a test.
"""

from __future__ import annotations

import argparse
import math
import resource
import subprocess
import sys
import time

import numpy as np

from dsac import Model, Options
from dsac.analysis import fixed_point
from dsac.reference import reference_fixed_point, reference_leap

TABLE_I = dict(A=0.8, gamma=0.03486, l_s=0.8, m_s=0.7, L_s=5 / 3, J_Ls=0.00355)
Z_STAR = (-0.387448, 0.371349)


def _ref_kw(rtol: float, atol: float) -> dict:
    return dict(TABLE_I, rtol=rtol, atol=atol, blocked_depth=1e6)  # never blocked, as numba


def states(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.array(Z_STAR) + rng.normal(scale=[0.03, 0.03], size=(n, 2))


def time_numba(model: Model, z: np.ndarray,
               repeat: int = 9) -> tuple[float, float, np.ndarray, float, float]:
    """(s/leap with one numba call for all states (median of ``repeat``), s/leap with a Python
    loop over leap_kernel (best of 3), the states after one leap, the best one-call s/leap,
    s/leap with a Python loop over Model.leap (best of 3)). Process time."""
    from dsac.kernels import leap_kernel

    q = model.q
    model.leap_many(z[:2, 0], z[:2, 1])  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        r = model.leap_many(z[:, 0], z[:, 1])
        times.append(time.process_time() - t0)
    out = np.column_stack([r.theta, r.theta_dot])
    leap_kernel(z[0, 0], z[0, 1], 0.0, q)
    best_loop = math.inf
    for _ in range(3):
        t0 = time.process_time()
        for i in range(len(z)):
            leap_kernel(z[i, 0], z[i, 1], 0.0, q)
        best_loop = min(best_loop, time.process_time() - t0)
    best_model = math.inf
    for _ in range(3):
        t0 = time.process_time()
        for i in range(len(z)):
            model.leap(z[i, 0], z[i, 1])
        best_model = min(best_model, time.process_time() - t0)
    return (float(np.median(times)) / len(z), best_loop / len(z), out, min(times) / len(z),
            best_model / len(z))


def time_iterate(model: Model, n: int = 20000, repeat: int = 5) -> float:
    model.iterate(*Z_STAR, n=10)
    best = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        model.iterate(*Z_STAR, n=n)
        best = min(best, time.process_time() - t0)
    return best / n


def _median_per_leap(fn, n: int, repeat: int = 9) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return float(np.median(times)) / n


def time_jacobian(model: Model, z: np.ndarray) -> dict[str, float]:
    """s per state (medians of 9, one numba call for all states each): the plain leap, the
    leap with its exact Jacobian (dsac.kernels.jacobian), and the leaps a finite-difference
    Jacobian of the 2-D map takes: forward (the leap and 2 more) and central (the leap and 4
    more); also one leap_jacobian_kernel call at the gait against one leap_kernel call."""
    from dsac.kernels import (
        leap_jacobian_kernel,
        leap_kernel,
        leap_many_jacobian_kernel,
        leap_many_kernel,
    )

    q = model.q
    n = len(z)
    th, thd, ta = np.ascontiguousarray(z[:, 0]), np.ascontiguousarray(z[:, 1]), np.zeros(n)
    h = 1e-6
    fw = np.concatenate([z, z + [h, 0], z + [0, h]])
    ce = np.concatenate([z, z + [h, 0], z - [h, 0], z + [0, h], z - [0, h]])

    def many(pts):
        pts = np.ascontiguousarray(pts)
        return lambda: leap_many_kernel(pts[:, 0].copy(), pts[:, 1].copy(), np.zeros(len(pts)), q)

    out = {
        "plain": _median_per_leap(lambda: leap_many_kernel(th, thd, ta, q), n),
        "exact": _median_per_leap(lambda: leap_many_jacobian_kernel(th, thd, ta, q), n),
        "forward": _median_per_leap(many(fw), n),
        "central": _median_per_leap(many(ce), n),
    }
    reps = 20000
    for name, fn in (("plain_gait", leap_kernel), ("exact_gait", leap_jacobian_kernel)):
        def loop(fn=fn):
            for _ in range(reps):
                fn(Z_STAR[0], Z_STAR[1], 0.0, q)
        out[name] = _median_per_leap(loop, reps, repeat=5)
    return out


def time_scipy(z: np.ndarray, rtol: float, atol: float) -> tuple[float, np.ndarray]:
    kw = _ref_kw(rtol, atol)
    reference_leap(z[0, 0], z[0, 1], **kw)
    out = np.empty((len(z), 2))
    t0 = time.process_time()
    for i in range(len(z)):
        r = reference_leap(z[i, 0], z[i, 1], **kw)
        out[i] = r["theta"], r["theta_dot"]
    return (time.process_time() - t0) / len(z), out


def time_cyrk(model: Model, repeat: int = 2000) -> dict | None:
    """The stance phase of the leap from the Table I gait (landing -> release at tau = 2 pi),
    integrated by CyRK's DOP853 with the same rtol, atol and max_step and the same stance
    equation (dsac's njit ``stance_accel``): ``nbsolve_ivp`` (numba) and ``pysolve_ivp``
    (Cython, a Python right-hand side), one call per stance from Python, against dsac's whole
    leap (flight, wall guard, impact, stance, release) as one ``leap_kernel`` call; and both
    with no Python in the loop (``*_in``: an @njit loop calls ``nbsolve_ivp`` / dsac's ``_leap``
    ``repeat`` times). s per call, the best of 7 interleaved rounds of ``repeat`` calls
    (process time). None when CyRK is not installed (``pip install -e '.[bench]'``)."""
    try:
        from CyRK import nbsolve_ivp, pysolve_ivp
    except ImportError:
        return None
    from numba import njit

    from dsac import kernels as K

    q = model.q
    o = model.options
    r = K._leap(Z_STAR[0], Z_STAR[1], 0.0, q, np.empty((1, 4)))
    accel = K.stance_accel

    @njit
    def rhs_nb(t, y, q):
        dy = np.empty(2)
        dy[0] = y[1]
        dy[1] = accel(t, y[0], y[1], q)
        return dy

    def rhs_py(dy, t, y, q):
        dy[0] = y[1]
        dy[1] = accel(t, y[0], y[1], q)

    y0 = np.array([r.theta_land, r.theta_dot_land])
    span = (r.t_land, 2.0 * math.pi)
    kw = dict(rtol=o.rtol, atol=o.atol, max_step=o.max_step)

    def nb():
        return nbsolve_ivp(rhs_nb, span, y0, args=(q,), rk_method=2, warnings=False, **kw)

    def py():
        return pysolve_ivp(rhs_py, span, y0, method="DOP853", args=(q,), pass_dy_as_arg=True,
                           **kw)

    def leap():
        return K.leap_kernel(Z_STAR[0], Z_STAR[1], 0.0, q)

    # the same comparison with no Python in the loop on either side: nbsolve_ivp is itself a
    # numba function, so an @njit loop calls it n times (same diffeq, same arguments), and
    # another calls dsac's whole leap (_leap) n times at the same Table I state
    leap1 = K._leap
    t0s, t1s = span
    rtol, atol, hmax = o.rtol, o.atol, o.max_step

    @njit
    def nb_loop(n, y0, q):
        acc = 0.0
        for _ in range(n):
            res = nbsolve_ivp(rhs_nb, (t0s, t1s), y0, args=(q,), rk_method=2, rtol=rtol,
                              atol=atol, max_step=hmax, warnings=False)
            acc += res.y[0, -1]
        return acc

    @njit
    def leap_loop(n, th, thd, q):
        acc = 0.0
        rec = np.empty((1, 4))
        for _ in range(n):
            acc += leap1(th, thd, 0.0, q, rec).theta
        return acc

    def nb_in():
        return nb_loop(repeat, y0, q)

    def leap_in():
        return leap_loop(repeat, Z_STAR[0], Z_STAR[1], q)

    out: dict = {}
    fns = (("nbsolve_ivp", nb), ("pysolve_ivp", py), ("dsac_leap", leap))
    fns_in = (("nbsolve_ivp_in", nb_in), ("dsac_leap_in", leap_in))
    for _name, fn in fns_in:
        fn()  # compile (nbsolve_ivp is not cached) and warm up
    for name, fn in fns:
        res = fn()
        if name != "dsac_leap":
            yend = np.asarray(res.y)[:, -1]
            out[name + "_diff"] = float(np.max(np.abs(yend - [r.theta, r.theta_dot])))
            out[name + "_steps"] = int(np.asarray(res.t).size - 1)
    best = {name: math.inf for name, _fn in fns + fns_in}
    for _ in range(7):  # interleaved rounds, the best of each: the VM's speed drifts
        for name, fn in fns:
            t0 = time.process_time()
            for _ in range(repeat):
                fn()
            best[name] = min(best[name], (time.process_time() - t0) / repeat)
        for name, fn in fns_in:  # one call runs all repeat
            t0 = time.process_time()
            fn()
            best[name] = min(best[name], (time.process_time() - t0) / repeat)
    out.update(best)
    import CyRK

    out["version"] = CyRK.__version__
    return out


def startup() -> float:
    """Wall time of `dsac leap` in a fresh process (warm numba cache)."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "dsac", "leap", "--theta", "-0.3874",
                    "--theta-dot", "0.3713", "--json"], check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=1000)
    ap.add_argument("--scipy-states", type=int, default=1000)
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--atol", type=float, default=1e-12)
    a = ap.parse_args()

    model = Model(options=Options(rtol=a.rtol, atol=a.atol, blocked_depth=math.inf))
    z = states(a.states)
    t_nb, t_loop, out_nb, t_best, t_model = time_numba(model, z)
    t_it = time_iterate(model)
    zs = z[: a.scipy_states]
    t_sp, out_sp = time_scipy(zs, a.rtol, a.atol)
    ok = np.isfinite(out_sp).all(axis=1) & np.isfinite(out_nb[: len(zs)]).all(axis=1)
    diff = np.abs(out_sp[ok] - out_nb[: len(zs)][ok]).max()
    # a tighter SciPy run shows the numba map's own error
    n_tight = min(100, len(zs))
    t_sp_tight, out_sp_tight = time_scipy(zs[:n_tight], 1e-13, 1e-15)
    err_nb = np.abs(out_sp_tight - out_nb[:n_tight]).max()

    print(f"# one leap, rtol={a.rtol:g} atol={a.atol:g}, Table I, {len(z)} states near the gait")
    print(f"{'implementation':34s} {'us/leap':>10s} {'leaps/s':>10s}")
    print(f"{'numba Model.leap_many (one call)':34s} {t_nb * 1e6:10.2f} {1 / t_nb:10.0f}"
          f"   (median of 9; best {t_best * 1e6:.2f} us = {1 / t_best:.0f}/s)")
    print(f"{'numba leap_kernel (Python loop)':34s} {t_loop * 1e6:10.2f} {1 / t_loop:10.0f}")
    print(f"{'numba Model.leap (Python loop)':34s} {t_model * 1e6:10.2f} {1 / t_model:10.0f}")
    print(f"{'numba iterate_kernel (orbit)':34s} {t_it * 1e6:10.2f} {1 / t_it:10.0f}")
    print(f"{'scipy solve_ivp DOP853 + events':34s} {t_sp * 1e6:10.1f} {1 / t_sp:10.1f}")
    print(f"ratio scipy/numba on the same states: {t_sp / t_nb:.0f}x   "
          f"(Python loop: {t_sp / t_loop:.0f}x)")
    print(f"max |state difference| numba vs scipy at equal tolerances: {diff:.2e}")
    print(f"max |state error| numba vs scipy at rtol 1e-13: {err_nb:.2e}")
    tj = time_jacobian(model, z)
    print(f"# one leap's Jacobian of the 2-D map, same {len(z)} states "
          "(one numba call, median of 9)")
    print(f"{'method':44s} {'us/state':>10s} {'x plain leap':>13s}")
    for label, key in (("plain leap (no Jacobian)", "plain"),
                       ("leap + exact Jacobian (leap_jacobian)", "exact"),
                       ("forward differences (3 leaps)", "forward"),
                       ("central differences (5 leaps)", "central")):
        print(f"{label:44s} {tj[key] * 1e6:10.2f} {tj[key] / tj['plain']:13.2f}")
    print(f"at the gait, one call from Python (median of 5 x 20000): leap_kernel "
          f"{tj['plain_gait'] * 1e6:.2f} us, leap_jacobian_kernel {tj['exact_gait'] * 1e6:.2f} us "
          f"({tj['exact_gait'] / tj['plain_gait']:.2f}x)")

    cy = time_cyrk(model)
    print(f"# peer: the Table I stance phase (landing -> release at tau = 2 pi) by CyRK's DOP853, "
          f"rtol={a.rtol:g} atol={a.atol:g} max_step={model.options.max_step:g}, dsac's "
          "stance equation; one call per stance from Python, then the same in one @njit loop "
          "(process time, best of 7 interleaved "
          "rounds of 2000)")
    if cy is None:
        print("CyRK is not installed: no peer row (pip install -e '.[bench]', i.e. cyrk>=0.20)")
    else:
        print(f"{'integrator':44s} {'us/call':>10s} {'x dsac leap':>12s}  note")
        for name, label in (("nbsolve_ivp", f"CyRK {cy['version']} nbsolve_ivp, stance only"),
                            ("pysolve_ivp", f"CyRK {cy['version']} pysolve_ivp, stance only")):
            print(f"{label:44s} {cy[name] * 1e6:10.2f} {cy[name] / cy['dsac_leap']:12.1f}  "
                  f"{cy[name + '_steps']} steps, release state vs dsac's "
                  f"{cy[name + '_diff']:.1e}")
        print(f"{'dsac leap_kernel, the whole leap':44s} {cy['dsac_leap'] * 1e6:10.2f} {1.0:12.1f}")
        print("no Python in the loop on either side: an @njit loop of 2000 calls each "
              "(same arguments; best of the same 7 rounds)")
        label = f"CyRK {cy['version']} nbsolve_ivp, stance only"
        print(f"{label:44s} {cy['nbsolve_ivp_in'] * 1e6:10.2f} "
              f"{cy['nbsolve_ivp_in'] / cy['dsac_leap_in']:12.1f}")
        print(f"{'dsac _leap, the whole leap':44s} {cy['dsac_leap_in'] * 1e6:10.2f} {1.0:12.1f}")
        print(f"a whole dsac leap vs CyRK's stance alone (nbsolve_ivp): "
              f"{cy['nbsolve_ivp_in'] / cy['dsac_leap_in']:.1f}x in numba (the fair ratio), "
              f"{cy['nbsolve_ivp'] / cy['dsac_leap']:.1f}x called from Python; "
              f"{cy['pysolve_ivp'] / cy['dsac_leap']:.1f}x (pysolve_ivp, from Python); "
              "target >= 10x")

    guess = (-0.33, 0.42)  # ~0.05 from z*: a few Newton iterations
    fixed_point(model, guess)
    t0 = time.perf_counter()
    fp = fixed_point(model, guess)
    t_fp = time.perf_counter() - t0
    kw = _ref_kw(a.rtol, a.atol)
    kw.pop("rtol")
    kw.pop("atol")
    t0 = time.perf_counter()
    zr, _jac, _eig = reference_fixed_point(guess, rtol=a.rtol, atol=a.atol, **kw)
    t_fr = time.perf_counter() - t0
    print(f"# fixed point at Table I from {guess}")
    print(f"numba Newton: {t_fp * 1e3:.2f} ms, {fp.iterations} iterations, z*={fp.z}")
    print(f"scipy root(hybr): {t_fr * 1e3:.0f} ms, z*={zr}; ratio {t_fr / t_fp:.0f}x; "
          f"|dz*|={np.abs(np.asarray(zr) - fp.z[:2]).max():.2e}")
    print(f"# start-up: `dsac leap` in a fresh process, warm cache: {startup():.2f} s")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"# peak memory (RSS): {peak:.0f} MiB")


if __name__ == "__main__":
    main()
