"""A sweep's bifurcation curves: the ``curves`` section of a sweep, its seeds, its NetCDF file.

A sweep over two parameters may ask for the codimension-1 curves of its plane
(``sweeps.<name>.curves``: the kinds, the period, the two parameters, the seeds, the
continuation's settings). :func:`run_curves` continues one curve per seed with
:func:`dsac.analysis.curves.continue_curve` (in the sweep's model: its fixed parameters,
reading, release rule and options), seeds in a fixed order (the explicit ``from`` points, then
the boundary points of a ``continuation`` sweep over the same plane, row by row), skipping a
seed that lies on a curve already computed (:func:`on_curve`), and builds one
``xarray.Dataset`` (:func:`curves_dataset`): dims ``(curve, point)`` and ``(curve, special)``,
both parameters, the state, the multipliers (real and imaginary parts), the NS angle, the
climb, admissibility, the curve's kind and status as flag variables, the codimension-2 points.
The rule ``sweep_curves`` writes it to ``results/sweeps/<name>.curves.nc``.

The file depends on the config and the merged continuation sweep only, never on a shard
count. A curve whose continuation ends numerically (the gait is lost, a bound, ...) has that
status; an exception inside a continuation is a software fault: :class:`CurveFault` (one line
naming the seed), unless the sweep's ``on_cell_error`` is ``record`` (status ``exception``).
"""

from __future__ import annotations

import hashlib
import inspect
import math
from typing import Any

import numpy as np

from ..analysis.curve_tests import SPECIAL_KINDS as _SPECIAL_KINDS
from ..analysis.curves import END_STATUSES
from ..analysis.dsac_curves import continue_curve
from ..io import CONVENTIONS, FILE_ATTRS, cf_units, in_chain
from ..params import FLAGS, MODEL_PARAMS, PHYSICAL_PARAMS, ParameterError
from ..plots.curves import on_curve, special_flag
from .grid import axis_values, base_model, param_attrs
from .schema import ConfigError, short
from .schema import given as _given
from .shard import ON_CELL_ERROR, _canonical, _origin, _reason, global_attrs, ordered_json

#: the curve kinds (the library's, in its order) and the continuation's boundary kind of each
#: (its boundary points seed the curve)
CURVE_BOUNDARY = {"pd": "period_doubling", "fold": "fold", "ns": "neimark_sacker"}
#: the codimension-2 points a curve may carry (:class:`dsac.analysis.SpecialPoint`)
SPECIAL_KINDS: tuple[str, ...] = tuple(_SPECIAL_KINDS)
#: where a curve's seed came from
SEED_SOURCES = ("from", "continuation")
#: the flags of a curve point: the leaps' (dsac.params.FLAGS) and "friction" (it needs more
#: than dsac.params.MU_MAX)
POINT_FLAGS: tuple[str, ...] = (*FLAGS, "friction")


class CurveFault(RuntimeError):
    """An exception inside a curve's continuation (a software fault, not a physical outcome):
    one line naming the kind and the seed; nothing is written, the next run tries again."""


#: the status names of a curve in the file: the library's, then ``exception`` (a fault
#: recorded under ``on_cell_error: record``)
CURVE_STATUSES: tuple[str, ...] = (*END_STATUSES, "exception")


def library_defaults() -> dict[str, Any]:
    """The settings ``continue_curve`` takes with its own defaults (the config's defaults)."""
    params = inspect.signature(continue_curve).parameters
    return {k: params[k].default for k in ("max_points", "step", "tol", "stop_on_flags")}


#: the defaults of a sweep's ``curves`` section besides the library's (mirrored in the schema)
DEFAULTS: dict[str, Any] = {"kinds": ["pd"], "period": 1, "params": None,
                            "seeds": {"from": [], "continuation": None}, "bounds": {},
                            "on_curve": 0.01}


# ============================================================================================
# the config: checked on load, resolved for the job
# ============================================================================================
def _spec(name: str):
    return PHYSICAL_PARAMS["omega"] if name == "omega" else MODEL_PARAMS[name]


def curve_params(sw: dict) -> list[str]:
    """The two parameters of a sweep's curves: ``params``, else the sweep's two grid axes."""
    cfg = sw.get("curves") or {}
    return list(cfg.get("params") or _given(sw.get("grid", {})))


def check_curves(config: dict, name: str) -> None:
    """A sweep's ``curves`` section, what the schema cannot say: the two parameters (named, or
    the grid's two axes), each seed's values, the bounds, the continuation sweep whose boundary
    points seed the curves (it runs over the same plane, with the same period). Raises a
    one-line :class:`ConfigError`."""
    sw = config["sweeps"][name]
    cfg = sw.get("curves")
    if not cfg:
        return
    where = f"sweeps.{name}.curves"
    params = curve_params(sw)
    if len(params) != 2 or len(set(params)) != 2:
        given = cfg.get("params")
        key = f"{where}.params = {short(given)}" if given else (
            f"{where}.params is missing and sweeps.{name}.grid has {len(params)} axes")
        raise ConfigError(f"config error: {key}; allowed: two different parameters (default: "
                          "the sweep's two grid axes)")
    if set(params) == {"omega", "gamma"}:
        raise ConfigError(f"config error: {where}.params = {short(params)}; allowed: omega or "
                          "gamma, not both (gamma = g/(d_wall omega^2))")
    for p in params:
        if p not in MODEL_PARAMS and p != "omega":
            raise ConfigError(f"config error: {where}.params = {short(params)}; allowed: "
                              f"parameters of {', '.join([*MODEL_PARAMS, 'omega'])}")
    for p, b in (cfg.get("bounds") or {}).items():
        if p not in params:
            raise ConfigError(f"config error: {where}.bounds.{p}: allowed: one of the curves' "
                              f"parameters {', '.join(params)}")
        if not (isinstance(b, list) and len(b) == 2 and b[0] < b[1]):
            raise ConfigError(f"config error: {where}.bounds.{p} = {short(b)}; allowed: "
                              "[low, high] with low < high")
        _check_value(f"{where}.bounds.{p}", p, b[0])
        _check_value(f"{where}.bounds.{p}", p, b[1])
    seeds = cfg.get("seeds") or {}
    points, source = seeds.get("from") or [], seeds.get("continuation")
    if not points and not source:
        raise ConfigError(f"config error: {where}.seeds = {short(seeds)}; allowed: at least one "
                          "point in from, or a continuation sweep")
    for i, pt in enumerate(points):
        if not isinstance(pt, dict) or set(pt) != set(params):
            raise ConfigError(f"config error: {where}.seeds.from[{i}] = {short(pt)}; allowed: a "
                              f"value of each of {', '.join(params)}")
        for p, v in pt.items():
            _check_value(f"{where}.seeds.from[{i}].{p}", p, v)
            lo, hi = resolved_bounds(sw, params)[p]
            if not lo <= v <= hi:
                raise ConfigError(f"config error: {where}.seeds.from[{i}].{p} = {short(v)}; "
                                  f"allowed: [{lo:g}, {hi:g}] (the curves' bounds)")
    if source:
        _check_source(config, where, source, params, int(cfg.get("period", 1)))


def _check_value(key: str, p: str, v: Any) -> None:
    ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
    try:
        if not ok:
            raise ParameterError("not a number")
        _spec(p).check(v)
    except ParameterError:
        raise ConfigError(f"config error: {key} = {short(v)}; allowed: "
                          f"{_spec(p).range_text()}") from None


def _check_source(config: dict, where: str, source: str, params: list[str], period: int) -> None:
    sweeps = config.get("sweeps", {})
    key = f"config error: {where}.seeds.continuation = {source!r}"
    if source not in sweeps:
        raise ConfigError(f"{key}; allowed: one of the sweeps {', '.join(sorted(sweeps))}")
    cont = (sweeps[source].get("analysis") or {}).get("continuation")
    if not cont:
        raise ConfigError(f"{key}: it runs no continuation analysis; allowed: a sweep with one")
    grid = list(_given(sweeps[source].get("grid", {})))
    cparam = cont.get("param", "omega") if isinstance(cont, dict) else "omega"
    cperiod = int(cont.get("period", 1)) if isinstance(cont, dict) else 1
    if len(grid) != 1 or {grid[0], cparam} != set(params):
        raise ConfigError(f"{key}: its grid is over {', '.join(grid)} and its continuation "
                          f"follows {cparam}; allowed: a grid over one of {', '.join(params)} "
                          "with the continuation along the other (the curves' plane)")
    if cperiod != period:
        raise ConfigError(f"{key}: its continuation follows period {cperiod}; allowed: the "
                          f"curves' period {period}")


def resolved_bounds(sw: dict, params: list[str]) -> dict[str, list[float]]:
    """The curves' bounds of each parameter: ``bounds``, else a grid axis' range, else the
    parameter's own range."""
    given, grid = (sw.get("curves") or {}).get("bounds") or {}, _given(sw.get("grid", {}))
    out = {}
    for p in params:
        if p in given:
            out[p] = [float(v) for v in given[p]]
        elif p in grid:
            vals = axis_values(grid[p])
            out[p] = [float(np.min(vals)), float(np.max(vals))]
        else:
            out[p] = [float(_spec(p).lo), float(_spec(p).hi)]
    return out


# ============================================================================================
# seeds (one on a curve already computed is skipped: dsac.plots.curves.on_curve)
# ============================================================================================
def continuation_seeds(ds, params: list[str], kind: str) -> list[tuple[float, float]]:
    """The boundary points of ``kind`` (a curve kind) of a merged continuation sweep, row by
    row along its grid, every one of the row (either direction), as (params[0], params[1])."""
    want = CURVE_BOUNDARY[kind]
    names = str(ds.boundary_kind.attrs["flag_meanings"]).split()
    if want not in names:
        return []
    code = int(np.asarray(ds.boundary_kind.attrs["flag_values"])[names.index(want)])
    dim = str(ds.attrs["grid_dims"]).split()[0]
    kinds = ds.boundary_kind.transpose(dim, "boundary").values
    vals = ds.boundary_value.transpose(dim, "boundary").values
    out = []
    for i, g in enumerate(ds[dim].values):
        for j in np.nonzero(kinds[i] == code)[0]:
            pt = {dim: float(g), next(p for p in params if p != dim): float(vals[i, j])}
            out.append((pt[params[0]], pt[params[1]]))
    return out


# ============================================================================================
# the curves of a sweep
# ============================================================================================
def run_curves(sweep: dict, seeds_ds=None, log=None) -> Any:
    """Every curve of a resolved sweep (:func:`dsac.study.config.resolve_curves`) as one Dataset
    (:func:`curves_dataset`); ``seeds_ds``: the merged continuation sweep named by
    ``seeds.continuation`` (its boundary points seed curves after the ``from`` points; one
    outside the bounds, or on a curve already computed, is skipped)."""
    cfg = sweep["curves"]
    params = cfg["params"]
    if sweep.get("on_cell_error", "fail") not in ON_CELL_ERROR:
        raise ValueError(f"on_cell_error = {sweep['on_cell_error']!r}; allowed: "
                         f"{', '.join(ON_CELL_ERROR)}")
    base = base_model(sweep)
    bounds = [cfg["bounds"][p] for p in params]
    spans = [b[1] - b[0] for b in bounds]
    done: list[tuple[str, str, tuple[float, float], Any]] = []  # kind, source, seed, curve
    skipped = outside = 0
    for kind in cfg["kinds"]:
        seeds = [("from", (float(pt[params[0]]), float(pt[params[1]])))
                 for pt in cfg["seeds"]["from"]]
        if seeds_ds is not None:
            seeds += [("continuation", s) for s in continuation_seeds(seeds_ds, params, kind)]
        for source, seed in seeds:
            if not all(b[0] <= v <= b[1] for v, b in zip(seed, bounds, strict=True)):
                outside += 1  # a row's boundary beyond the plane's bounds
                continue
            same = [c.values for k, _s, _z, c in done if k == kind and c is not None]
            if any(on_curve(seed, v, spans, cfg["on_curve"]) for v in same):
                skipped += 1
                continue
            curve = _one_curve(base, sweep, kind, seed)
            if curve is not None and _traced(curve.values, same, spans, cfg["on_curve"]):
                skipped += 1  # a seed off every curve that located one already traced
                continue
            done.append((kind, source, seed, curve))
            if log is not None:
                status = curve.status if curve is not None else "exception"
                log(f"{kind} curve from {params[0]} = {seed[0]:g}, {params[1]} = {seed[1]:g} "
                    f"({source}): {len(curve) if curve is not None else 0} points, "
                    f"status {status}")
    return curves_dataset(done, sweep, base, skipped, outside)


def _traced(values, same: list, spans, distance: float) -> bool:
    """Whether most points of a new curve lie on one already computed of its kind (curves of
    one kind cross only at isolated points: the seed located a curve traced before)."""
    near = [any(on_curve(p, v, spans, distance) for v in same) for p in np.asarray(values)]
    return bool(near) and sum(near) > len(near) / 2


def _one_curve(base, sweep: dict, kind: str, seed):
    """One continuation, both ways from the seed; an exception fails (:class:`CurveFault`)
    or, under ``on_cell_error: record``, is None (status ``exception``)."""
    cfg = sweep["curves"]
    params = cfg["params"]
    try:
        return continue_curve(base, kind, int(cfg["period"]), tuple(params),
                              dict(zip(params, seed, strict=True)),
                              bounds={p: tuple(cfg["bounds"][p]) for p in params},
                              max_points=int(cfg["max_points"]), step=float(cfg["step"]),
                              tol=float(cfg["tol"]), direction="both",
                              stop_on_flags=bool(cfg["stop_on_flags"]))
    except Exception as e:  # noqa: BLE001 - every fault of a curve: named, then fail or record
        if in_chain(e, (SystemExit, KeyboardInterrupt)) is not None:
            raise
        if sweep.get("on_cell_error", "fail") == "fail":
            where = ", ".join(f"{p} = {v:g}" for p, v in zip(params, seed, strict=True))
            raise CurveFault(f"{kind} curve from {where}: {_reason(e, 'continue_curve')}"
                             f"{_origin(e)}; nothing is written (on_cell_error: fail)") from e
        return None


def _flags(names, dtype, long_name: str, masks: bool = False) -> dict[str, Any]:
    """CF attributes of a flag variable (codes, or a bit set with ``masks``); -1: no value."""
    a = {"units": "1", "long_name": long_name, "flag_meanings": " ".join(names),
         "valid_min": np.dtype(dtype).type(0),
         "comment": "-1: no value (no such curve, point or special point)"}
    key = "flag_masks" if masks else "flag_values"
    a[key] = np.array([1 << i if masks else i for i in range(len(names))], dtype=dtype)
    return a


def curves_dataset(done: list, sweep: dict, base, skipped: int = 0, outside: int = 0) -> Any:
    """The curves ``done`` ((kind, source, seed, Curve or None) each) as a CF Dataset: dims
    ``curve``, ``point``, ``special``, ``multiplier`` (sizes: the curves, the most points and
    codimension-2 points of one, the map's dimension; at least 1 each but ``curve``)."""
    import xarray as xr

    params, dim = sweep["curves"]["params"], base.state_dim
    n_c = len(done)
    curves = [c for *_x, c in done if c is not None]
    n_p = max([1] + [len(c) for c in curves])
    n_s = max([1] + [len(c.special) for c in curves])
    f = np.full
    d = {"values": f((n_c, n_p, 2), np.nan), "z": f((n_c, n_p, dim), np.nan),
         "mult": f((n_c, n_p, dim), np.nan, complex), "ns_angle": f((n_c, n_p), np.nan),
         "climb": f((n_c, n_p), np.nan), "admissible": f((n_c, n_p), -1, np.int8),
         "flags": f((n_c, n_p), -1, np.int16), "n_points": f(n_c, 0, np.int32),
         "kind": f(n_c, -1, np.int8), "status": f(n_c, -1, np.int8),
         "first": f(n_c, -1, np.int8), "source": f(n_c, -1, np.int8),
         "seed": f((n_c, 2), np.nan), "s_kind": f((n_c, n_s), -1, np.int8),
         "s_values": f((n_c, n_s, 2), np.nan), "s_mult": f((n_c, n_s, dim), np.nan, complex),
         "s_z": f((n_c, n_s, dim), np.nan), "s_angle": f((n_c, n_s), np.nan),
         "s_index": f((n_c, n_s), -1, np.int32), "n_special": f(n_c, 0, np.int16)}
    for i, (kind, source, seed, c) in enumerate(done):
        d["kind"][i] = list(CURVE_BOUNDARY).index(kind)
        d["source"][i], d["seed"][i] = SEED_SOURCES.index(source), seed
        if c is None:
            d["status"][i] = CURVE_STATUSES.index("exception")
            continue
        d["status"][i] = CURVE_STATUSES.index(c.status)
        d["first"][i] = CURVE_STATUSES.index(c.status_first)
        n = d["n_points"][i] = len(c)
        d["values"][i, :n] = c.values
        d["z"][i, :n] = np.asarray(c.z, dtype=float)[:, :dim]
        d["mult"][i, :n] = np.asarray(c.multipliers, dtype=complex)[:, :dim]
        d["ns_angle"][i, :n], d["climb"][i, :n] = c.ns_angle, c.climb
        d["admissible"][i, :n] = np.asarray(c.admissible, dtype=bool)
        d["flags"][i, :n] = [sum(1 << POINT_FLAGS.index(x) for x in fl if x in POINT_FLAGS)
                             for fl in c.point_flags]
        d["n_special"][i] = len(c.special)
        for j, sp in enumerate(c.special):
            d["s_kind"][i, j] = SPECIAL_KINDS.index(sp.kind)
            d["s_values"][i, j], d["s_angle"][i, j] = sp.values, sp.ns_angle
            d["s_mult"][i, j] = np.asarray(sp.multipliers, dtype=complex).ravel()[:dim]
            d["s_z"][i, j] = np.asarray(sp.z, dtype=float).ravel()[:dim]
            d["s_index"][i, j] = int(sp.index)
    ds = xr.Dataset()
    dims = {"curve": (n_c, "index of the curve (in the order its seeds were continued)"),
            "point": (n_p, "index of the point along the curve"),
            "special": (n_s, "index of the codimension-2 point along the curve"),
            "multiplier": (dim, "index of the multiplier, largest modulus first")}
    for name, (size, text) in dims.items():
        ds.coords[name] = (name, np.arange(size, dtype=np.int32), {"units": "1",
                                                                   "long_name": text})
    _variables(ds, d, sweep, base, params, dim)
    _attributes(ds, sweep, base, skipped, outside, int(np.sum(
        d["status"] == CURVE_STATUSES.index("exception"))))
    return ds


def _variables(ds, d: dict, sweep: dict, base, params: list[str], dim: int) -> None:
    """The data variables of a curves Dataset from the arrays ``d`` (in place)."""
    k = int(sweep["curves"]["period"])
    d_wall = float(base.physical.d_wall) if base.physical is not None else 0.045
    cp, cs, m = ("curve", "point"), ("curve", "special"), ("multiplier",)
    for j, p in enumerate(params):
        a = param_attrs(p)
        ds[p] = (cp, d["values"][:, :, j], {**a, "long_name": f"{a['long_name']} (along the "
                                            "curve)"})
        ds[f"seed_{p}"] = ("curve", d["seed"][:, j], {**a, "long_name": f"{p} of the seed "
                                                      "the curve was continued from"})
        ds[f"special_{p}"] = (cs, d["s_values"][:, :, j], {**a, "long_name": f"{p} at the "
                                                           "codimension-2 point"})
    state = (("theta", "rad", "leg angle theta"), ("theta_dot", "1", "d theta / d tau"),
             ("tau", "rad", "frame phase tau"))[:dim]
    for j, (name, unit, text) in enumerate(state):
        ds[name] = (cp, d["z"][:, :, j], {"units": unit, "long_name": f"{text} of the "
                                           f"period-{k} point at release"})
        ds[f"special_{name}"] = (cs, d["s_z"][:, :, j], {"units": unit, "long_name":
                                                        f"{text} at the codimension-2 point"})
    for part, get in (("re", np.real), ("im", np.imag)):
        word = "real" if part == "re" else "imaginary"
        ds[f"multipliers_{part}"] = (cp + m, get(d["mult"]), {
            "units": "1", "long_name": f"{word} part of the multipliers of the period-{k} "
            f"point (eigenvalues of DP^{k}), largest modulus first"})
        ds[f"special_multipliers_{part}"] = (cs + m, get(d["s_mult"]), {
            "units": "1", "long_name": f"{word} part of the multipliers at the "
            "codimension-2 point"})
    angle = "argument of the complex multiplier pair (Neimark-Sacker angle; NaN: none)"
    ds["ns_angle"] = (cp, d["ns_angle"], {"units": "rad", "long_name": angle})
    ds["special_ns_angle"] = (cs, d["s_angle"], {"units": "rad", "long_name": angle})
    ds["climb_per_leap"] = (cp, d["climb"], {**cf_units("d_wall", d_wall), "long_name":
                                             f"climb per leap on the period-{k} orbit"})
    ds["admissible"] = (cp, d["admissible"], _flags(
        ("no", "yes"), np.int8, "the gait is admissible (dsac.analysis.forces.admissibility)"))
    ds["flags"] = (cp, d["flags"], _flags(POINT_FLAGS, np.int16, "flags of the orbit's "
                                          "leaps (bit set; friction: above MU_MAX)", True))
    ds["point_count"] = ("curve", d["n_points"], {"units": "1", "long_name": "number of "
                                                  "points of the curve"})
    ds["curve_kind"] = ("curve", d["kind"], _flags(tuple(CURVE_BOUNDARY), np.int8, "kind of "
                        "the curve: period doubling, fold, Neimark-Sacker"))
    ds["curve_status"] = ("curve", d["status"], _flags(CURVE_STATUSES, np.int8, "how the "
                          "curve ends (its last point)"))
    ds["curve_status_first"] = ("curve", d["first"], _flags(CURVE_STATUSES, np.int8, "how "
                                "the curve ends at its first point"))
    ds["seed_source"] = ("curve", d["source"], _flags(SEED_SOURCES, np.int8, "where the "
                         "seed came from: seeds.from or the continuation sweep's boundaries"))
    ds["special_kind"] = (cs, d["s_kind"], _flags(tuple(map(special_flag, SPECIAL_KINDS)),
                          np.int8, "kind of the codimension-2 point (resonance_1to2: 1:2)"))
    ds["special_index"] = (cs, d["s_index"], {"units": "1", "long_name": "index of the "
                           "curve point before the codimension-2 point", "comment": "-1: none"})
    ds["special_count"] = ("curve", d["n_special"], {"units": "1", "long_name": "number "
                           "of codimension-2 points of the curve"})


def _attributes(ds, sweep: dict, base, skipped: int, outside: int, faults: int) -> None:
    """The global attributes: the sweep's provenance, the curves' settings (in place)."""
    cfg = sweep["curves"]
    ds.attrs.update(global_attrs(sweep, base))
    ds.attrs.update({
        "Conventions": CONVENTIONS, "title": f"DSAC curves of sweep {sweep['name']}",
        "summary": f"codimension-1 curves ({', '.join(cfg['kinds'])}) of the "
                   f"period-{cfg['period']} point in ({', '.join(cfg['params'])})",
        "source": f"dsac {ds.attrs['dsac_version']} (dsac.study.curves)",
        "curve_params": " ".join(cfg["params"]), "curves_config": ordered_json(cfg),
        "curves_fingerprint": hashlib.sha256(_canonical(
            {k: v for k, v in sweep.items() if k not in ("shards", "description")}
        ).encode()).hexdigest(),
        "seeds_skipped": int(skipped), "seeds_outside": int(outside),
        "curve_faults": int(faults)})
    ds.encoding[FILE_ATTRS] = ()


__all__ = ["CURVE_BOUNDARY", "SPECIAL_KINDS", "SEED_SOURCES", "POINT_FLAGS", "CURVE_STATUSES",
           "DEFAULTS", "CurveFault", "library_defaults", "curve_params", "check_curves",
           "resolved_bounds", "continuation_seeds", "run_curves", "curves_dataset"]
