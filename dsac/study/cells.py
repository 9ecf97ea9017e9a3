"""The analyses of one sweep cell: a registry, each entry its variables and its computation.

:data:`REGISTRY` maps an analysis name (a key of a sweep's ``analysis`` section) to a
:class:`CellAnalysis`: its defaults, the variables it stores (:class:`Var`: extra dims, dtype,
CF attributes, codes), the extra dimensions they use (:class:`Dim`) and the function that
computes them for one model. Entries run in registry order (the order of the ``@cell_analysis``
functions below), which is also the order of the variables in a file.

Adding an analysis: one ``@cell_analysis`` function here (with its variables, dims and
defaults), and its schema entry in ``workflow/schemas/config.schema.yaml`` (``$defs.<name>``,
with the same defaults, and ``sweeps.<sweep>.analysis.<name>``; a test checks both).

Every cell is a pure function of its parameters and the analysis settings; a numerical end is
its ``status``, an exception a fault :func:`analyse_cell` lets through to the cell runner
(:func:`dsac.study.run_shard`). The one module of :mod:`dsac.study` calling the analysis layer.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..analysis import BOUNDARY_KINDS as _BOUNDARY_KINDS
from ..analysis import (
    FIXED_POINT_STATUSES,
    REGIMES,
    classify,
    climb_rate,
    continuation,
    detect_period,
    orbit,
    power_spectrum,
    resample_psd,
    sampled_start,
    state_on_attractor,
)
from ..model import Model
from ..params import FLAG, FLAGS, MODEL_PARAMS, STATUSES, Options

#: cell status codes (stored: only append): "analysis_error" a numerical failure (non-finite
#: state or estimate); :data:`LIMITS` numerical ends; "exception" an analysis raised (a software
#: fault), recorded under a sweep's ``on_cell_error: record`` only (else the shard fails)
CELL_STATUSES = ("ok", "analysis_error", "step_limit", "too_few_samples", "exception")
LIMITS = {"step_limit": "a stance used up its step budget (step_limit)",
          "too_few_samples": "too few samples for a spectrum (too_few_samples)"}
#: Newton outcomes (the analysis layer's FIXED_POINT_STATUSES) plus "not_found" (no point reached)
FIXED_POINT_CODES: tuple[str, ...] = tuple(FIXED_POINT_STATUSES) + ("not_found",)
#: kinds of a stability boundary along a continuation (the analysis layer's BOUNDARY_KINDS)
BOUNDARY_KINDS: tuple[str, ...] = tuple(_BOUNDARY_KINDS)
BOUNDARY_DIRECTIONS: tuple[str, ...] = ("loses_stability", "gains_stability", "ends")
#: leap statuses plus "no_ok_leap" (classification: no guess had a valid leap); statuses
#: appended to dsac.params.STATUSES since (step_limit) follow it: stored codes keep meaning
_STORED = STATUSES[: STATUSES.index("not_run") + 1]
ORBIT_STATUSES: tuple[str, ...] = (tuple(_STORED) + ("no_ok_leap",)
                                   + tuple(STATUSES[len(_STORED):]))


@dataclass(frozen=True)
class Var:
    """One data variable: extra dims (beyond the grid), dtype, CF attributes, fill, codes."""

    name: str
    extra: tuple[str, ...]
    dtype: str
    units: str
    long_name: str
    flags: tuple[str, ...] | None = None
    comment: str = ""
    coord: bool = False  # stored as a coordinate (a time axis: traj_t, release_t)

    @property
    def fill(self):
        return np.nan if self.dtype.startswith("f") else -1


@dataclass(frozen=True)
class Dim:
    """An extra dimension of an analysis' variables: its size and its coordinate (the index
    ``0 .. size - 1`` unless ``values`` are given)."""

    size: int
    long_name: str
    values: np.ndarray | None = None


@dataclass(frozen=True)
class CellAnalysis:
    """One per-cell analysis: ``compute(model, cfg, dim, out)`` fills ``out[variable]`` for
    the variables ``variables(cfg, dim)``; ``dims(cfg, options, dim)`` sizes their extra
    dimensions. ``cfg`` is the sweep's settings of this analysis (``defaults`` filled in;
    ``compute``'s also has the sweep's ``jacobian``), ``dim`` the map's dimension (2, or 3 with
    the contact release: tau is a state)."""

    name: str
    defaults: dict[str, Any]
    variables: Callable[[dict, int], list[Var]]
    dims: Callable[[dict, Options, int], dict[str, Dim]]
    compute: Callable[[Any, dict, int, dict[str, Any]], None]


#: the analyses a sweep may ask for, in the order they run in a cell
REGISTRY: dict[str, CellAnalysis] = {}


def _no_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {}


def cell_analysis(name: str, defaults: dict[str, Any], variables: Callable[[dict, int], list[Var]],
                  dims: Callable[[dict, Options, int], dict[str, Dim]] = _no_dims):
    """Register the decorated ``compute`` function as the analysis ``name``."""

    def register(compute):
        REGISTRY[name] = CellAnalysis(name, defaults, variables, dims, compute)
        return compute

    return register


def _defaults_of(function: Callable, *names: str) -> dict[str, Any]:
    """The defaults of ``function``'s parameters ``names``: the settings a cell analysis passes
    on to a library function default to that function's own (its signature is the one
    declaration; the CLI's flags read the same signatures)."""
    params = inspect.signature(function).parameters
    return {name: params[name].default for name in names}


def _limit(out: dict[str, Any], analysis: str, status: str) -> None:
    """Record a numerical end of ``analysis``: the cell is not ok, ``cells_failed`` counts it."""
    if status in LIMITS:
        out["_limits"].append((status, f"{analysis}: {LIMITS[status]}"))


def _code(names: Sequence[str], name: str, other: str | None = None) -> int:
    if name in names:
        return names.index(name)
    return names.index(other) if other is not None else -1


# ============================================================================================
# classify: fixed points P1 / P2 and the attractor's regime
# ============================================================================================
def _classify_vars(cfg: dict, dim: int) -> list[Var]:
    V = [
        Var("regime", (), "i1", "1", "dynamical regime of the parameter point", tuple(REGIMES),
            "dsac.analysis.classify: Newton search for the period-1 point, then forward iteration"),
        Var("period", (), "i2", "1", "period of the attractor in leaps (0: none found)"),
        Var("lyapunov", (), "f8", "1", "largest Lyapunov exponent of the Poincare map (per leap)"),
        Var("attractor_climb_per_leap", (), "f8", "d_wall", "mean climb per leap on the attractor"),
        Var("theta_star", (), "f8", "rad", "leg angle theta of the period-1 fixed point P1 (at release)"),
        Var("theta_dot_star", (), "f8", "1", "d theta / d tau of the period-1 fixed point P1 (at release)"),
        Var("multipliers_re", ("multiplier",), "f8", "1",
            "real part of the multipliers of P1 (eigenvalues of DP), largest modulus first"),
        Var("multipliers_im", ("multiplier",), "f8", "1",
            "imaginary part of the multipliers of P1 (eigenvalues of DP), largest modulus first"),
        Var("max_modulus", (), "f8", "1", "largest multiplier modulus of P1"),
        Var("stable", (), "i1", "1", "P1 is orbitally stable (all multipliers inside the unit circle)",
            ("no", "yes")),
        Var("p1_status", (), "i1", "1", "outcome of the Newton search for P1", FIXED_POINT_CODES),
        Var("p1_climb_per_leap", (), "f8", "d_wall", "climb per leap on P1"),
        Var("theta_p2", ("p2_point",), "f8", "rad", "leg angle theta of the two points of the stable period-2 orbit P2"),
        Var("theta_dot_p2", ("p2_point",), "f8", "1", "d theta / d tau of the two points of the stable period-2 orbit P2"),
        Var("multipliers_p2_re", ("multiplier",), "f8", "1", "real part of the multipliers of P2 (eigenvalues of DP^2)"),
        Var("multipliers_p2_im", ("multiplier",), "f8", "1", "imaginary part of the multipliers of P2 (eigenvalues of DP^2)"),
        Var("stable_p2", (), "i1", "1", "a stable period-2 orbit P2 was found", ("no", "yes")),
        Var("p2_climb_per_leap", (), "f8", "d_wall", "mean climb per leap on P2"),
        Var("classify_orbit_status", (), "i1", "1", "how the classification's forward orbit ended",
            ORBIT_STATUSES),
        Var("attractor_flags", (), "i2", "1", "flags seen on the attractor's leaps (bit set)", FLAGS),
    ]
    if dim == 3:
        V += [Var("tau_star", (), "f8", "rad", "frame phase tau of P1 at release"),
              Var("tau_p2", ("p2_point",), "f8", "rad", "frame phase tau of the points of P2")]
    return V


def _classify_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"multiplier": Dim(dim, "index of the multiplier, largest modulus first"),
            "p2_point": Dim(2, "index of the point on the period-2 orbit")}


@cell_analysis("classify", _defaults_of(classify, "n_transient", "n_keep", "max_period"),
               _classify_vars, _classify_dims)
def _cell_classify(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    c = classify(model, n_transient=cfg["n_transient"], n_keep=cfg["n_keep"],
                 max_period=cfg["max_period"], jacobian=cfg["jacobian"])
    if c.regime == "failed" and c.orbit_status == "step_limit":
        _limit(out, "classify", c.orbit_status)
    elif c.regime == "failed" and c.message:
        out["_errors"].append(f"classify: {c.message}")
    out["regime"] = REGIMES.index(c.regime)
    out["period"] = int(c.period)
    out["lyapunov"] = float(c.lyapunov)
    out["attractor_climb_per_leap"] = float(c.climb_per_leap)
    out["classify_orbit_status"] = _code(ORBIT_STATUSES, c.orbit_status, "no_ok_leap")
    out["attractor_flags"] = int(sum(FLAG[f] for f in c.flags if f in FLAG))
    p1 = c.p1
    if p1 is not None:
        out["p1_status"] = _code(FIXED_POINT_CODES, p1.status, "not_found")
    else:
        out["p1_status"] = FIXED_POINT_CODES.index("not_found")
    if p1 is not None and p1.ok:
        out["theta_star"] = float(p1.z[0])
        out["theta_dot_star"] = float(p1.z[1])
        if dim == 3:
            out["tau_star"] = float(p1.z[2])
        m = np.full(dim, np.nan, complex)
        m[: len(p1.multipliers)] = p1.multipliers[:dim]
        out["multipliers_re"] = m.real
        out["multipliers_im"] = m.imag
        out["max_modulus"] = float(p1.max_modulus)
        out["stable"] = int(bool(p1.stable))
        out["p1_climb_per_leap"] = float(p1.climb_per_leap)
    p2 = c.p2
    out["stable_p2"] = 0
    if p2 is not None and p2.ok and p2.period == 2:
        orb = np.asarray(p2.orbit)
        out["theta_p2"] = orb[:2, 0]
        out["theta_dot_p2"] = orb[:2, 1]
        if dim == 3:
            out["tau_p2"] = orb[:2, 2]
        m = np.full(dim, np.nan, complex)
        m[: len(p2.multipliers)] = p2.multipliers[:dim]
        out["multipliers_p2_re"] = m.real
        out["multipliers_p2_im"] = m.imag
        out["stable_p2"] = int(bool(p2.stable))
        out["p2_climb_per_leap"] = float(p2.climb_per_leap)


# ============================================================================================
# orbit: the forward orbit at the section
# ============================================================================================
def _orbit_vars(cfg: dict, dim: int) -> list[Var]:
    V = [
        Var("orbit_theta", ("map",), "f8", "rad", "theta at release on the forward orbit (transients dropped)"),
        Var("orbit_theta_dot", ("map",), "f8", "1", "d theta / d tau at release on the forward orbit"),
        Var("orbit_climb", ("map",), "f8", "d_wall", "climb of each leap on the forward orbit"),
        Var("orbit_status", (), "i1", "1", "status of the last leap of the forward orbit", ORBIT_STATUSES),
        Var("orbit_n_ok", (), "i4", "1", "number of ok leaps of the forward orbit, transients included"),
        Var("orbit_period", (), "i2", "1", "period detected on the kept points of the forward orbit (0: none)"),
    ]
    if dim == 3:
        V += [Var("orbit_tau", ("map",), "f8", "rad", "frame phase tau at release on the forward orbit")]
    return V


def _orbit_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"map": Dim(int(cfg["n_maps"]), "index of the kept map (leap) on the forward orbit")}


@cell_analysis("orbit", _defaults_of(orbit, "n_maps", "n_transient"), _orbit_vars, _orbit_dims)
def _cell_orbit(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    r = orbit(model, n_maps=cfg["n_maps"], n_transient=cfg["n_transient"], jacobian=cfg["jacobian"])
    n = len(r["theta"])
    for key, var in (("theta", "orbit_theta"), ("theta_dot", "orbit_theta_dot"),
                     ("climb", "orbit_climb")) + ((("tau", "orbit_tau"),) if dim == 3 else ()):
        a = np.full(int(cfg["n_maps"]), np.nan)
        a[:n] = r[key]
        out[var] = a
    out["orbit_status"] = _code(ORBIT_STATUSES, r["status"], "no_ok_leap")
    _limit(out, "orbit", r["status"])
    out["orbit_n_ok"] = int(r["n_ok"])
    if n:
        pts = np.column_stack([r["theta"], r["theta_dot"]] + ([r["tau"]] if dim == 3 else []))
        out["orbit_period"] = int(detect_period(pts))
    else:
        out["orbit_period"] = 0


# ============================================================================================
# climb: the average climb rate
# ============================================================================================
def _climb_vars(cfg: dict, dim: int) -> list[Var]:
    return [
        Var("climb_per_leap", (), "f8", "d_wall", "average climb per leap (mean over N leaps after transients)",
            comment=f"dsac.analysis.climb_rate: mean climb over N = {cfg['n']} leaps after "
                    f"{cfg['n_transient']} transient leaps"),
        Var("climb_speed", (), "f8", "m s-1", "average climbing speed (physical units)"),
        Var("leap_time", (), "f8", "1", "mean duration of a leap in tau = omega t"),
        Var("climb_n", (), "i4", "1", "number of leaps averaged"),
    ]


@cell_analysis("climb", _defaults_of(climb_rate, "n", "n_transient"), _climb_vars)
def _cell_climb(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    r = climb_rate(model, n=cfg["n"], n_transient=cfg["n_transient"], jacobian=cfg["jacobian"])
    _limit(out, "climb", r["status"])
    out["climb_per_leap"] = float(r["climb_per_leap"])
    out["climb_speed"] = float(r["climb_speed"])
    out["leap_time"] = float(r["leap_time"])
    out["climb_n"] = int(r["n"])


# ============================================================================================
# spectrum: Welch PSD of theta(tau) on the attractor, on a fixed frequency axis
# ============================================================================================
def spectrum_freqs(cfg: dict) -> np.ndarray:
    """The fixed frequency axis (units of the drive frequency) a sweep's spectra are stored on."""
    return np.linspace(0.0, float(cfg["f_max"]), int(cfg["n_freq"]))


def _spectrum_vars(cfg: dict, dim: int) -> list[Var]:
    return [
        Var("psd", ("freq",), "f8", "rad2", "Welch power spectral density of theta(tau) on the attractor "
            "(per unit of drive frequency)"),
        Var("peak_freq", ("peak",), "f8", "1", "frequencies of the largest spectral peaks, in units of the drive frequency"),
        Var("peak_power", ("peak",), "f8", "rad2", "power spectral density at the peaks"),
    ]


def _spectrum_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"freq": Dim(int(cfg["n_freq"]), "frequency in units of the drive frequency omega / (2 pi)",
                        spectrum_freqs(cfg)),
            "peak": Dim(int(cfg["n_peaks"]), "rank of the spectral peak (largest first)")}


def _peaks_of(r: dict, n_peaks: int) -> tuple[np.ndarray, np.ndarray]:
    """The first ``n_peaks`` of ``power_spectrum``'s peak frequencies, strongest first, with
    the PSD interpolated at each (NaN where there are fewer peaks)."""
    fq = np.full(n_peaks, np.nan)
    pw = np.full(n_peaks, np.nan)
    items = [(float(pk), float(np.interp(float(pk), r["freq"], r["psd"]))) for pk in r["peaks"]]
    items.sort(key=lambda t: -t[1] if math.isfinite(t[1]) else math.inf)
    for i, (a, b) in enumerate(items[:n_peaks]):
        fq[i], pw[i] = a, b
    return fq, pw


@cell_analysis("spectrum", {**_defaults_of(power_spectrum, "n_leaps", "n_transient",
                                           "samples_per_drive_period", "n_peaks"),
                            "n_freq": 257, "f_max": 8.0},
               _spectrum_vars, _spectrum_dims)
def _cell_spectrum(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    r = power_spectrum(model, n_leaps=cfg["n_leaps"], n_transient=cfg["n_transient"],
                       samples_per_drive_period=cfg["samples_per_drive_period"],
                       n_peaks=cfg["n_peaks"], jacobian=cfg["jacobian"])
    _limit(out, "spectrum", r["status"])  # also too_few_samples: an empty spectrum is no result
    f = np.asarray(r["freq"], dtype=float)
    p = np.asarray(r["psd"], dtype=float)
    if f.size >= 2 and np.all(np.isfinite(p)):
        out["psd"] = resample_psd(f, p, spectrum_freqs(cfg))
    out["peak_freq"], out["peak_power"] = _peaks_of(r, cfg["n_peaks"])


# ============================================================================================
# trajectory: the sampled motion on the attractor
# ============================================================================================
def _n_samples(cfg: dict, options: Options) -> int:
    """Samples of ``n_leaps`` leaps every ``dt``: each leap lasts at most the flight and
    stance limits."""
    return int(math.floor(cfg["n_leaps"] * (options.flight_limit + options.stance_limit)
                          / cfg["dt"])) + 1


def _trajectory_vars(cfg: dict, dim: int) -> list[Var]:
    return [
        Var("traj_t", ("sample",), "f8", "1", "time tau = omega t since the first sampled release", coord=True),
        Var("traj_theta", ("sample",), "f8", "rad", "leg angle theta (real frame)"),
        Var("traj_theta_dot", ("sample",), "f8", "1", "d theta / d tau (real frame)"),
        Var("traj_phi", ("sample",), "f8", "rad", "joint angle phi (real frame)"),
        Var("traj_theta_frame", ("sample",), "f8", "rad", "leg angle theta in the flipped frame of the map"),
        Var("traj_theta_dot_frame", ("sample",), "f8", "1", "d theta / d tau in the flipped frame of the map"),
        Var("traj_tip_x", ("sample",), "f8", "d_wall", "x of the leg tip (real frame, walls at +-wall_gap/2)"),
        Var("traj_tip_y", ("sample",), "f8", "d_wall", "height of the leg tip"),
        Var("traj_joint_x", ("sample",), "f8", "d_wall", "x of the joint (real frame)"),
        Var("traj_joint_y", ("sample",), "f8", "d_wall", "height of the joint"),
        Var("traj_body_x", ("sample",), "f8", "d_wall", "x of the body point mass (real frame)"),
        Var("traj_body_y", ("sample",), "f8", "d_wall", "height of the body point mass"),
        Var("traj_stance", ("sample",), "i1", "1", "phase of the motion", ("flight", "stance")),
        Var("traj_leap", ("sample",), "i2", "1", "index of the leap a sample belongs to"),
        Var("traj_n", (), "i4", "1", "number of valid samples"),
        Var("traj_status", (), "i1", "1", "ok: samples on the attractor; else the orbit's "
            "end, the samples its last leaps before it", ORBIT_STATUSES),
        Var("traj_n_ok", (), "i4", "1", "ok leaps before the samples end (the transient)"),
        Var("release_t", ("release",), "f8", "1", "time tau of each release (Poincare section)", coord=True),
        Var("release_theta", ("release",), "f8", "rad", "theta at each release (real frame)"),
        Var("release_theta_dot", ("release",), "f8", "1", "d theta / d tau at each release (real frame)"),
    ]


def _trajectory_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"sample": Dim(_n_samples(cfg, options), "index of the trajectory sample"),
            "release": Dim(int(cfg["n_leaps"]) + 1, "index of the release on the sampled trajectory")}


@cell_analysis("trajectory", {**_defaults_of(Model.trajectory, "n_leaps", "dt"),
                              **_defaults_of(state_on_attractor, "n_transient")},
               _trajectory_vars, _trajectory_dims)
def _cell_trajectory(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    n_samples = _n_samples(cfg, model.options)
    (th, thd, tau), status, n_ok = sampled_start(model, cfg["n_transient"], cfg["n_leaps"],
                                                 jacobian=cfg["jacobian"])
    out["traj_status"], out["traj_n_ok"] = _code(ORBIT_STATUSES, status, "no_ok_leap"), n_ok
    _limit(out, "trajectory", status)
    n_leaps = int(cfg["n_leaps"]) if status == "ok" else min(int(cfg["n_leaps"]), n_ok)
    out["traj_n"] = 0
    if n_leaps == 0:  # no gait, and no ok leap before the failure to show
        return
    tr = model.trajectory(th, thd, tau, n_leaps=n_leaps, dt=float(cfg["dt"]))
    if status == "ok" and len(tr["climb"]) < int(cfg["n_leaps"]):  # it ended early: why?
        it = model.iterate(th, thd, tau, int(cfg["n_leaps"]))
        _limit(out, "trajectory", STATUSES[int(it["status"][int(it["n_ok"])])])
    n = min(len(tr["t"]), n_samples)
    # flips so far (the leap index in its flight, one more in its stance): real -> map frame
    sign = (-1.0) ** (tr["leap"][:n] + tr["stance"][:n])
    cols = {"traj_t": tr["t"][:n], "traj_theta": tr["theta"][:n],
            "traj_theta_dot": tr["theta_dot"][:n], "traj_phi": tr["phi"][:n],
            "traj_theta_frame": sign * tr["theta"][:n],
            "traj_theta_dot_frame": sign * tr["theta_dot"][:n],
            "traj_tip_x": tr["tip_x"][:n], "traj_tip_y": tr["tip_y"][:n],
            "traj_joint_x": tr["joint_x"][:n], "traj_joint_y": tr["joint_y"][:n],
            "traj_body_x": tr["body_x"][:n], "traj_body_y": tr["body_y"][:n]}
    for k, v in cols.items():
        out[k] = np.concatenate([np.asarray(v, dtype=float), np.full(n_samples - n, np.nan)])
    for k, typ, key in (("traj_stance", np.int8, "stance"), ("traj_leap", np.int16, "leap")):
        a = np.full(n_samples, -1, typ)
        a[:n] = tr[key][:n]
        out[k] = a
    out["traj_n"] = n
    m = int(cfg["n_leaps"]) + 1
    for k in ("release_t", "release_theta", "release_theta_dot"):
        v = np.asarray(tr[k], dtype=float)[:m]
        out[k] = np.concatenate([v, np.full(m - v.size, np.nan)])


# ============================================================================================
# continuation: stability boundaries along one parameter
# ============================================================================================
def _continuation_vars(cfg: dict, dim: int) -> list[Var]:
    unit = "rad s-1" if cfg["param"] == "omega" else MODEL_PARAMS[cfg["param"]].unit
    return [
        Var("boundary_value", ("boundary",), "f8", unit, f"{cfg['param']} where the followed period-"
            f"{cfg['period']} orbit changes stability or is lost, from {cfg['start']:g} to {cfg['stop']:g}"),
        Var("boundary_kind", ("boundary",), "i1", "1", "kind of the boundary", BOUNDARY_KINDS),
        Var("boundary_direction", ("boundary",), "i1", "1", "direction of the boundary along the parameter",
            BOUNDARY_DIRECTIONS),
        Var("boundary_count", (), "i2", "1", "number of boundaries found (those beyond max_boundaries are dropped)"),
    ]


def _continuation_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"boundary": Dim(int(cfg["max_boundaries"]), "index of the boundary along the continuation")}


@cell_analysis("continuation", {"param": "omega", "start": 5.0, "stop": 60.0,
                                **_defaults_of(continuation, "n_steps", "tol", "period"),
                                "max_boundaries": 4},
               _continuation_vars, _continuation_dims)
def _cell_continuation(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    c = continuation(model, cfg["param"], cfg["start"], cfg["stop"], n_steps=int(cfg["n_steps"]),
                     tol=float(cfg["tol"]), period=int(cfg["period"]),
                     jacobian=cfg["jacobian"])
    nb = int(cfg["max_boundaries"])
    val = np.full(nb, np.nan)
    kind = np.full(nb, -1, np.int8)
    dirn = np.full(nb, -1, np.int8)
    for i, b in enumerate(c.boundaries[:nb]):
        val[i] = float(b["value"])
        kind[i] = _code(BOUNDARY_KINDS, b.get("kind", ""), None)
        dirn[i] = _code(BOUNDARY_DIRECTIONS, b.get("direction", ""), None)
    out["boundary_value"] = val
    out["boundary_kind"] = kind
    out["boundary_direction"] = dirn
    out["boundary_count"] = len(c.boundaries)
    ends = {b.get("leap_status", "ok") for b in c.boundaries} | {p.leap_status for p in c.points}
    _limit(out, "continuation", "step_limit" if "step_limit" in ends else "ok")


# ============================================================================================
# the registry, read by the rest of dsac.study
# ============================================================================================
#: the analysis names, in the order they run in a cell
ANALYSES: tuple[str, ...] = tuple(REGISTRY)
#: defaults of each analysis: the library's own for the settings it passes on (mirrored in
#: workflow/schemas/config.schema.yaml; tests check both)
ANALYSIS_DEFAULTS: dict[str, dict[str, Any]] = {a.name: a.defaults for a in REGISTRY.values()}


def extra_dims(sweep: dict, dim: int) -> dict[str, Dim]:
    """The extra dimensions (beyond the grid) of a resolved sweep's variables, in file order."""
    an = sweep["analysis"]
    options = Options(**{k: v for k, v in sweep["options"].items() if k != "strict"})
    out: dict[str, Dim] = {}
    for name, entry in REGISTRY.items():
        if name in an:
            out.update(entry.dims(an[name], options, dim))
    return out


def variables(sweep: dict, dim: int) -> list[Var]:
    """Every data variable a shard of ``sweep`` holds (``dim``: 2 or 3, the map's dimension)."""
    an = sweep["analysis"]
    V = [Var("status", (), "i1", "1", "outcome of the analyses of the cell", CELL_STATUSES)]
    for name, entry in REGISTRY.items():
        if name in an:
            V += entry.variables(an[name], dim)
    return V


def analyse_cell(model, analysis: dict, dim: int, jacobian: str = "exact",
                 out: dict[str, Any] | None = None) -> dict[str, Any]:
    """The requested analyses of one model into ``out`` (a new dict by default), returned:
    {variable: value} (missing = fill), ``_errors`` (numerical failures) and ``_limits``
    ((status, message) of :data:`LIMITS`), the status (``analysis_error`` first). ``jacobian``:
    the sweep's. An exception passes (``out["_running"]``: the analysis last started)."""
    out = {} if out is None else out
    out.update({"_errors": [], "_limits": []})
    for name, entry in REGISTRY.items():
        if name in analysis:
            out["_running"] = name
            entry.compute(model, {**analysis[name], "jacobian": jacobian}, dim, out)
    status = "analysis_error" if out["_errors"] else out["_limits"][0][0] if out["_limits"] else "ok"
    out["status"] = CELL_STATUSES.index(status)
    return out
