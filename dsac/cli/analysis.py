"""The analysis commands of ``dsac``: fixed-point, orbit, classify, continue, climb, spectrum.

Listed in :data:`dsac.cli.COMMANDS`; each imports its :mod:`dsac.analysis` module when it runs.
Every command takes the same parameter, reading and option flags as ``dsac leap``; a flag that
is passed on to an analysis function defaults to that function's own default
(:class:`dsac.cli.args.LibraryDefault`). Exit codes (:data:`dsac.cli.EXIT_CODES`): 0 on
success, 1 when the computation failed physically or numerically (no fixed point, an orbit that
ends, too few samples, regime "failed": the output says why), 2 on a usage error (one line on
stderr).

Negative numbers in a list value need the ``=`` form: ``--guess=-0.70,0.43``.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from ..params import MODEL_PARAMS, SETTINGS, STATE, ParameterError
from .args import (
    Command,
    Progress,
    UsageError,
    add_jacobian_arg,
    at_most,
    continuation_family,
    emit,
    finite,
    flag,
    given,
    library,
    model_from_args,
    positive,
    request,
    setting,
)


# --------------------------------------------------------------------------------------------
# argument types
# --------------------------------------------------------------------------------------------
def _guess(text: str) -> tuple[float, ...]:
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (2, 3) or any(not p for p in parts):
        raise argparse.ArgumentTypeError(
            f"--guess = {text!r}: give THETA,THETA_DOT (or THETA,THETA_DOT,TAU for --release "
            "contact), e.g. --guess=-0.39,0.37")
    out = []
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--guess = {text!r}: {p!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"--guess = {text!r}: {p!r} is not finite")
        spec = list(STATE.values())[len(out)]
        if not abs(v) <= spec.hi:  # the library's state domain
            raise argparse.ArgumentTypeError(f"--guess = {text!r}: {spec.name} = {p} is out "
                                             f"of range; allowed {spec.range_text()}")
        out.append(v)
    return tuple(out)


#: the count flags' ranges are the library's (dsac.params.SETTINGS); ``continue --tol`` is
#: checked against the floor of its bracket (dsac.analysis.bifurcations.tol_floor) when it runs
#: spectrum: leaps x samples per drive period at most: the sampled trajectory (a leap lasts at
#: most the default flight and stance limits, 4 drive periods) stays inside the library's
#: MAX_TRAJECTORY_BYTES
MAX_SPECTRUM_SAMPLES = 2**21
#: spectrum: samples per drive period at least (dsac.analysis.spectra's
#: MIN_SAMPLES_PER_DRIVE_PERIOD): the Nyquist frequency, half of it, lies above the leap
#: frequency 2, and 2 leaps (half a drive period each) give 8 samples
MIN_SPECTRUM_SAMPLES_PER_PERIOD = SETTINGS["spectrum"]["samples_per_drive_period"].lo


#: parameters ``dsac continue --param`` may follow
CONTINUE_PARAMS = tuple(MODEL_PARAMS) + ("omega",)


def _guess_for(model, g: tuple[float, ...] | None, flag: str = "--guess"):
    if g is None:
        return None
    if model.state_dim == 2 and len(g) == 3:
        raise UsageError(f"dsac: error: {flag} has 3 components (tau) but --release paper's "
                         "map is 2-D (theta, theta_dot)")
    return np.asarray(g, dtype=float)


def _start_flags(p: argparse.ArgumentParser, d, section: str, dropped: str = "leaps") -> None:
    """``--transient`` (the library's ``n_transient``; ``d``: :func:`dsac.cli.args.library` of
    the analysis function, ``section`` its settings' in dsac.params.SETTINGS) and ``--start``:
    where the analysed orbit starts."""
    p.add_argument("--transient", type=setting(section, "n_transient", "transient"),
                   default=d("n_transient"), help=f"{dropped} dropped first (%(default)s)")
    p.add_argument("--start", type=_guess, default=None, metavar="T,TD[,TAU]",
                   help="start state (default: the period-1 point, nudged if unstable)")


# --------------------------------------------------------------------------------------------
# fixed-point
# --------------------------------------------------------------------------------------------
def cmd_fixed_point(a: argparse.Namespace) -> int:
    from ..analysis.fixed_points import find_fixed_points, fixed_point

    if a.all and a.guess is not None:
        raise UsageError("dsac fixed-point: --all and --guess contradict each other: --all "
                         "searches from many starts, --guess starts from one; drop one")
    if a.jacobian == "exact" and given(a, "step"):
        raise UsageError(f"dsac fixed-point: --step {a.step:g} applies to --jacobian forward "
                         "or central (finite differences); --jacobian exact has no step: drop "
                         "--step or choose a difference Jacobian")
    model = model_from_args(a)
    guess = _guess_for(model, a.guess)
    kw = dict(jacobian=a.jacobian, step=a.step, tol=a.tol, max_iter=a.max_iter)
    if guess is not None:
        fps = [fixed_point(model, guess, a.period, **kw)]
    else:
        fps = find_fixed_points(model, a.period, None, **kw)
        if a.period > 1 and not a.all:  # the orbit of the asked period first
            fps.sort(key=lambda f: (f.period != a.period, not f.stable, f.max_modulus))
    if a.all:
        out = {"count": len(fps), "fixed_points": [f.to_dict() for f in fps]}
        if a.json:
            emit(out, True, request(a, model))
        else:
            for i, f in enumerate(fps):
                print(f"# fixed point {i}")
                emit(_text(f.to_dict()), False)
        return 0 if fps else 1
    if not fps:
        from ..analysis.fixed_points import failed_fixed_point as _failed

        # no start converged: there is no point to print (theta, theta_dot: null / "-")
        fps = [_failed(np.full(model.state_dim, math.nan), a.period, "no_convergence")]
    d = fps[0].to_dict()
    emit(d if a.json else _text(d), a.json, request(a, model))
    return 0 if fps[0].ok else 1


def _text(d: dict[str, Any]) -> dict[str, Any]:
    """Readable text rows: multipliers as complex numbers, orbit shortened."""
    t = dict(d)
    t["multipliers"] = ", ".join(f"{re:.9g}{im:+.9g}j" for re, im in d["multipliers"]) or "-"
    t["moduli"] = ", ".join(f"{m:.9g}" for m in d["moduli"]) or "-"
    orbit = d.get("orbit") or []
    t["orbit"] = "; ".join(",".join(f"{x:.9g}" for x in p) for p in orbit[:8]) + (
        " ..." if len(orbit) > 8 else "") or "-"
    return t


def _fixed_point_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.analysis.fixed_points:fixed_point")
    p.add_argument("--period", type=setting("newton", "period"), default=d("period"),
                   help="k of P^k (default %(default)s); the minimal period is reported")
    p.add_argument("--guess", type=_guess, default=None, metavar="T,TD[,TAU]",
                   help="starting guess theta,theta_dot (negative: --guess=-0.39,0.37); "
                   "default: many starts, the best (stable first) is printed")
    add_jacobian_arg(p, d)
    p.add_argument("--step", type=setting("newton", "step"), default=d("step"),
                   help="finite-difference step of --jacobian forward / central (%(default)s)")
    p.add_argument("--tol", type=setting("newton", "tol"), default=d("tol"),
                   help="Newton tolerance on |z - P^k(z)| (%(default)s)")
    p.add_argument("--max-iter", dest="max_iter", type=setting("newton", "max_iter", "max-iter"),
                   default=d("max_iter"), help="Newton iterations at most (%(default)s)")
    p.add_argument("--all", action="store_true", help="print every distinct orbit found")


FIXED_POINT = Command("fixed-point", "fixed point of P^k (Newton), multipliers, stability",
                      _fixed_point_flags, cmd_fixed_point)


# --------------------------------------------------------------------------------------------
# orbit
# --------------------------------------------------------------------------------------------
#: leaps per library call when ``dsac orbit`` draws a progress bar (about 0.2 s each)
ORBIT_CHUNK = 20_000


def orbit_in_chunks(model, z0, n_maps: int, n_transient: int, jacobian: str, progress,
                    chunk: int = ORBIT_CHUNK):
    """:func:`dsac.analysis.orbit` computed ``chunk`` leaps at a time, each call starting
    from the state the last one ended in, with ``progress(done, total)`` after each: the same
    result, bit for bit (a leap depends only on the state it starts from; tested)."""
    from ..analysis.orbits import ForwardOrbit, orbit

    total = n_transient + n_maps
    parts: list[ForwardOrbit] = []
    z, done = z0, 0
    while done < total:
        n = min(chunk, total - done)
        r = orbit(model, z, n_maps=n, n_transient=0, jacobian=jacobian)
        parts.append(r)
        done += n
        progress(done, total)
        if r.n_ok < n:  # the orbit ended in this chunk
            break
        z = np.array([r.theta[-1], r.theta_dot[-1], r.tau[-1]][:model.state_dim])
    n_ok = sum(r.n_ok for r in parts)
    lo = min(n_transient, n_ok)
    cols = (np.concatenate([getattr(r, k) for r in parts])[lo:n_ok]
            for k in ("theta", "theta_dot", "tau", "climb"))
    return ForwardOrbit(*cols, parts[-1].status, n_ok, parts[0].z0)


def cmd_orbit(a: argparse.Namespace) -> int:
    from ..analysis.orbits import detect_period, orbit

    model = model_from_args(a)
    z0 = _guess_for(model, a.start, "--start")
    with Progress(a, a.transient + a.maps, "orbit leaps") as bar:
        if bar.bar is not None and a.transient + a.maps > ORBIT_CHUNK:  # long: show progress
            r = orbit_in_chunks(model, z0, a.maps, a.transient, a.jacobian, bar)
        else:
            r = orbit(model, z0, n_maps=a.maps, n_transient=a.transient, jacobian=a.jacobian)
    pts = r.points
    period = detect_period(pts) if len(pts) else 0
    out: dict[str, Any] = {
        "status": r.status,
        "n_ok": r.n_ok,
        "n_kept": len(r.theta),
        "period": int(period),
        "climb_per_leap": float(np.mean(r.climb)) if len(r.climb) else math.nan,
        "z0": [float(x) for x in r.z0],
    }
    if a.json:
        out.update(theta=r.theta.tolist(), theta_dot=r.theta_dot.tolist(),
                   tau=r.tau.tolist(), climb=r.climb.tolist())
        emit(out, True, request(a, model))
    else:
        emit(out, False)
        if a.points:
            print("# theta\ttheta_dot\ttau\tclimb")
            for row in zip(r.theta, r.theta_dot, r.tau, r.climb, strict=True):
                print("\t".join(f"{x:.12g}" for x in row))
    return 0 if r.status == "ok" else 1  # the orbit ended: a leap failed


def _orbit_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.analysis.orbits:orbit")
    p.add_argument("--maps", type=setting("orbit", "n_maps", "maps"), default=d("n_maps"),
                   help="maps kept after the transient (%(default)s)")
    _start_flags(p, d, "orbit", "maps")
    p.add_argument("--points", action="store_true", help="text mode: print every kept point")
    add_jacobian_arg(p, d)


ORBIT = Command("orbit", "forward iteration of the map (bifurcation-diagram data)", _orbit_flags,
                cmd_orbit)


# --------------------------------------------------------------------------------------------
# classify
# --------------------------------------------------------------------------------------------
def cmd_classify(a: argparse.Namespace) -> int:
    from ..analysis.classification import classify

    model = model_from_args(a)
    c = classify(model, n_transient=a.transient, n_keep=a.keep, max_period=a.max_period,
                 jacobian=a.jacobian)
    d = c.to_dict()
    if a.json:
        emit(d, True, request(a, model))
    else:
        rows = {k: v for k, v in d.items() if k not in ("p1", "p2", "attractor")}
        rows["flags"] = ",".join(c.flags) or "-"
        for name in ("p1", "attractor"):
            f = getattr(c, name)
            if f is not None:
                rows[f"{name}"] = (",".join(f"{x:.9g}" for x in f.z) +
                                   f"  period {f.period}  max|lambda| {f.max_modulus:.6g}"
                                   f"  {'stable' if f.stable else 'unstable'}")
        emit(rows, False)
    return 1 if c.regime == "failed" else 0


def _classify_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.analysis.classification:classify")
    p.add_argument("--transient", type=setting("classify", "n_transient", "transient"),
                   default=d("n_transient"),
                   help="forward-iteration transient at most (%(default)s)")
    p.add_argument("--keep", type=setting("classify", "n_keep", "keep"), default=d("n_keep"),
                   help="attractor points for period and Lyapunov (%(default)s)")
    p.add_argument("--max-period", dest="max_period",
                   type=setting("classify", "max_period", "max-period"),
                   default=d("max_period"), help="longest period detected (%(default)s)")
    add_jacobian_arg(p, d)


CLASSIFY = Command("classify", "regime of a parameter point (stable_p1, p2, chaos, ...)",
                   _classify_flags, cmd_classify)


# --------------------------------------------------------------------------------------------
# continue
# --------------------------------------------------------------------------------------------
def cmd_continue(a: argparse.Namespace) -> int:
    from ..analysis.bifurcations import TOL_FLOOR, continuation, tol_floor

    # omega [rad/s] sets gamma = g/(d_wall omega^2): the two are one parameter
    for name in {"omega": ("omega", "gamma"), "gamma": ("gamma", "omega")}.get(a.param, (a.param,)):
        if getattr(a, name, None) is not None:
            twin = "" if name == a.param else " (gamma = g/(d_wall omega^2))"
            raise UsageError(f"dsac continue: --param {a.param} and {flag(name)} "
                             f"{getattr(a, name):g} contradict each other{twin}: the "
                             f"continuation varies {a.param} from --from to --to; drop "
                             f"{flag(name)}")
    if a.start == a.stop:
        raise UsageError(f"dsac continue: --from = --to = {a.start:g}: nothing to follow; give "
                         "two different values")
    if a.param == "omega" and (a.g is not None or a.d_wall is not None):
        a.omega = a.start  # a physical set: --g / --d-wall convert every omega followed
    model = continuation_family(a, model_from_args(a))  # --preset: the paper's gamma, l_s
    guess = _guess_for(model, a.guess)
    for opt, value in (("--from", a.start), ("--to", a.stop)):
        try:
            model.replace(**{a.param: value})
        except ParameterError as e:
            raise UsageError(f"dsac continue: {opt} = {value:g} for --param {a.param}: "
                             f"{e}") from None
    if not a.tol < abs(a.stop - a.start):  # a boundary would be "located" to the whole range
        raise UsageError(f"dsac continue: --tol = {a.tol:g}; allowed: below |--to - --from| = "
                         f"{abs(a.stop - a.start):g}")
    floor = tol_floor(a.start, a.stop)
    if not a.tol >= floor:  # below it the bisection would wait for a bracket floats cannot hold
        raise UsageError(f"dsac continue: --tol = {a.tol:g}; allowed: >= {floor:.3g} "
                         f"({TOL_FLOOR:g} x max(1, |--from|, |--to|))")
    with Progress(a, a.steps, f"continue {a.param}") as progress:
        c = continuation(model, a.param, a.start, a.stop, n_steps=a.steps, guess=guess,
                         tol=a.tol, period=a.period, jacobian=a.jacobian, progress=progress)
    pts = [{"value": float(v), "theta": float(p.z[0]) if p.ok else None,
            "theta_dot": float(p.z[1]) if p.ok else None, "period": int(p.period),
            "max_modulus": float(p.max_modulus), "stable": bool(p.stable),
            "climb_per_leap": float(p.climb_per_leap), "status": p.status}
           for v, p in zip(c.values, c.points, strict=True)]
    out = {"param": a.param, "from": a.start, "to": a.stop, "steps": a.steps,
           "period": a.period, "boundaries": [b.to_dict() for b in c.boundaries]}
    code = 0 if c.points[0].ok else 1  # no fixed point at --from: nothing was followed
    if a.json:
        out["points"] = pts
        emit(out, True, request(a, model))
        return code
    print(f"# {a.param} from {a.start:g} to {a.stop:g}, {a.steps} steps, period {a.period}: "
          f"{len(c.boundaries)} boundar{'y' if len(c.boundaries) == 1 else 'ies'}")
    for b in c.boundaries:
        mult = ", ".join(f"{m.real:.6g}{m.imag:+.6g}j" for m in b.multipliers)
        print(f"{b.param} = {b.value:.8g}\t{b.kind}\t{b.direction}\t[{mult}]")
    if a.points:
        print("# value\ttheta\ttheta_dot\tmax_modulus\tstable\tstatus")
        for p in pts:
            th, thd = (("-", "-") if p["theta"] is None else
                       (f"{p['theta']:.10g}", f"{p['theta_dot']:.10g}"))
            mod = "-" if math.isnan(p["max_modulus"]) else f"{p['max_modulus']:.6g}"
            print(f"{p['value']:.10g}\t{th}\t{thd}\t{mod}\t{int(p['stable'])}\t{p['status']}")
    return code


def _continue_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.analysis.bifurcations:continuation")
    p.add_argument("--param", required=True, choices=CONTINUE_PARAMS,
                   help="parameter to vary (omega in rad/s sets gamma)")
    p.add_argument("--from", dest="start", type=finite("from"), required=True,
                   help="first value")
    p.add_argument("--to", dest="stop", type=finite("to"), required=True, help="last value")
    p.add_argument("--steps", type=setting("continuation", "n_steps", "steps"),
                   default=d("n_steps"),
                   help="steps (%(default)s)")
    p.add_argument("--tol", type=positive("tol"), default=d("tol"),
                   help="bisection tolerance of a boundary in the parameter (%(default)s; at "
                   "least 1e-12 x max(1, |--from|, |--to|))")
    p.add_argument("--period", type=setting("continuation", "period"), default=d("period"),
                   help="follow a fixed point of P^k (default %(default)s)")
    p.add_argument("--guess", type=_guess, default=None, metavar="T,TD[,TAU]",
                   help="starting guess at --from (default: many starts)")
    add_jacobian_arg(p, d)
    p.add_argument("--points", action="store_true", help="text mode: print every step")


CONTINUE = Command("continue", "follow a fixed point along a parameter; print where it loses "
                   "stability (period doubling, fold, Neimark-Sacker)", _continue_flags,
                   cmd_continue)


# --------------------------------------------------------------------------------------------
# climb, spectrum
# --------------------------------------------------------------------------------------------
def cmd_climb(a: argparse.Namespace) -> int:
    from ..analysis.orbits import climb_rate

    model = model_from_args(a)
    r = climb_rate(model, _guess_for(model, a.start, "--start"), n=a.n, n_transient=a.transient,
                   jacobian=a.jacobian)
    emit(r.to_dict(), a.json, request(a, model))
    return 0 if r.status == "ok" else 1


def _climb_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.analysis.orbits:climb_rate")
    p.add_argument("--n", type=setting("climb", "n"), default=d("n"),
                   help="leaps averaged (%(default)s)")
    _start_flags(p, d, "climb")
    add_jacobian_arg(p, d)


CLIMB = Command("climb", "mean climb per leap and speed on the attractor", _climb_flags, cmd_climb)


def cmd_spectrum(a: argparse.Namespace) -> int:
    from ..analysis.spectra import power_spectrum

    model = model_from_args(a)
    at_most("spectrum", ("--leaps", "--samples"), (a.leaps, a.samples), MAX_SPECTRUM_SAMPLES,
            "samples", "fewer leaps or samples per period")
    r = power_spectrum(model, _guess_for(model, a.start, "--start"), n_leaps=a.leaps,
                       n_transient=a.transient, samples_per_drive_period=a.samples,
                       n_peaks=a.peaks, frame=a.frame, jacobian=a.jacobian)
    out = {"status": r.status, "frame": a.frame, "n_leaps": r.n_leaps,
           "peaks": [float(f) for f in r.peaks]}
    if a.json:
        out.update(freq=r.freq.tolist(), psd=r.psd.tolist())
        emit(out, True, request(a, model))
    else:
        out["peaks"] = ", ".join(f"{f:.6g}" for f in r.peaks) or "-"
        emit(out, False)
    return 0 if r.status == "ok" else 1


def _spectrum_flags(p: argparse.ArgumentParser) -> None:
    d = library("dsac.analysis.spectra:power_spectrum")
    p.add_argument("--leaps", type=setting("spectrum", "n_leaps", "leaps"),
                   default=d("n_leaps"), help="leaps (%(default)s)")
    _start_flags(p, d, "spectrum")
    add_jacobian_arg(p, d)
    p.add_argument("--samples", type=setting("spectrum", "samples_per_drive_period", "samples"),
                   default=d("samples_per_drive_period"),
                   help="samples per drive period (%(default)s; at least "
                   f"{MIN_SPECTRUM_SAMPLES_PER_PERIOD}: fewer give no spectrum)")
    p.add_argument("--peaks", type=setting("spectrum", "n_peaks", "peaks"), default=d("n_peaks"),
                   help="strongest peaks listed (%(default)s)")
    p.add_argument("--frame", choices=("flipped", "real"), default=d("frame"),
                   help="theta in the flipped frame (the paper's) or the real one (default "
                   "%(default)s)")


SPECTRUM = Command("spectrum", "Welch power spectrum of theta(t) on the attractor",
                   _spectrum_flags, cmd_spectrum)


__all__ = ["CONTINUE_PARAMS", "ORBIT_CHUNK", "orbit_in_chunks", "FIXED_POINT", "ORBIT",
           "CLASSIFY", "CONTINUE", "CLIMB", "SPECTRUM", "cmd_fixed_point", "cmd_orbit",
           "cmd_classify", "cmd_continue", "cmd_climb", "cmd_spectrum"]
