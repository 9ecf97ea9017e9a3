"""Parameter sweeps: one shard of a grid -> an xarray Dataset with CF attributes; merge checks.

A *sweep* (one entry of the workflow's ``config/config.yaml``, see
``workflow/schemas/config.schema.yaml``) is a grid over some model parameters (``A``, ``omega``
or ``gamma``, ``l_s``, ...), the fixed rest, a model reading and release rule, solver options,
the analyses to run in every grid cell, and a shard count.

* :func:`resolve_sweep` merges the config's ``model`` defaults into one sweep (plain dict).
* :func:`grid_coords` / :func:`shard_indices`: the grid is known in advance; shard ``i`` of ``k``
  holds the outer-dimension rows ``i, i + k, i + 2k, ...`` (strided, not a block: the cost of a
  cell varies ~10x along A, and strided shards all get the same mix, so they take about equal
  time and a 2-core run is not left waiting on one expensive tail shard) and every value of the
  others; the merge puts the rows back in grid order.
* :func:`run_shard` computes one shard cell by cell. Every cell is a pure function of its
  parameters and the analysis settings: no warm start crosses cells, so the numbers do not
  depend on the shard count, the order of the jobs or the number of cores (the workflow tests
  1 shard against 4, byte for byte).
* :func:`write_dataset` writes NetCDF4 (zlib, Fletcher-32 checksums on every variable) to a
  temporary name and ``os.replace``-s it, so a file under its final name is always complete;
  temporaries left by a killed writer on this host are removed when the file is written again.
* :func:`read_dataset` opens one file; a truncated or corrupted one is an
  :class:`UnreadableFileError` naming it (one line), never a NetCDF/HDF5 traceback.
* :func:`merge_shards` refuses to merge when a cell is missing or duplicated, when a shard
  cannot be read, or when shards disagree on the reading, release, tolerances, package version,
  sweep config or variables.
* :func:`check_config` validates a whole workflow config against the JSON schema, fills the
  defaults and checks what a schema cannot (ranges from :mod:`dsac.params`, finite numbers,
  omega -> gamma in range, references between sections, the memory of a shard); every failure
  is a :class:`ConfigError` with one line naming key, value and what is allowed.

Variables (all with ``units`` and ``long_name``; codes with ``flag_values``/``flag_meanings``)
are declared once in :func:`variables`, so every shard of a sweep has the same variables and a
cell whose analysis failed holds fill values (``status`` tells).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .analysis.bifurcations import BOUNDARY_KINDS as _PC_KINDS
from .analysis.fixed_points import FIXED_POINT_STATUSES as _PC_STATUSES
from .io import (  # noqa: F401 - re-exported until the package split
    CHECKSUM_ATTR,
    Tee,
    UnreadableFileError,
    content_checksum,
    encoding_for,
    read_dataset,
    remove_stale_temporaries,
    write_dataset,
)
from .params import (
    FLAGS,
    MODEL_PARAMS,
    OPTION_PARAMS,
    PHYSICAL_PARAMS,
    STATUSES,
    Options,
    ParameterError,
    Params,
    Physical,
    Reading,
)

#: parameters a grid (or ``fixed``) may set: the model table plus ``omega`` (rad/s -> gamma)
GRID_PARAMS: tuple[str, ...] = tuple(MODEL_PARAMS) + ("omega",)
#: cell status codes
CELL_STATUSES: tuple[str, ...] = ("ok", "analysis_error")
#: Newton outcomes (dsac.poincare.FIXED_POINT_STATUSES) plus "not_found" (no point reached)
FIXED_POINT_CODES: tuple[str, ...] = tuple(_PC_STATUSES) + ("not_found",)
#: kinds of a stability boundary along a continuation (dsac.poincare.BOUNDARY_KINDS)
BOUNDARY_KINDS: tuple[str, ...] = tuple(_PC_KINDS)
BOUNDARY_DIRECTIONS: tuple[str, ...] = ("loses_stability", "gains_stability", "ends")
#: leap statuses plus "no_ok_leap" (classification: no guess had a valid leap)
ORBIT_STATUSES: tuple[str, ...] = tuple(STATUSES) + ("no_ok_leap",)
#: the analyses a sweep may ask for, in the order they run in a cell
ANALYSES: tuple[str, ...] = ("classify", "orbit", "climb", "spectrum", "trajectory", "continuation")
#: defaults of each analysis (mirrored in workflow/schemas/config.schema.yaml; a test checks)
ANALYSIS_DEFAULTS: dict[str, dict[str, Any]] = {
    "classify": {"n_transient": 300, "n_keep": 200, "max_period": 64},
    "orbit": {"n_maps": 2000, "n_transient": 500},
    "climb": {"n": 50, "n_transient": 200},
    "spectrum": {"n_leaps": 200, "n_transient": 200, "samples_per_drive_period": 64, "n_freq": 257,
                 "f_max": 8.0, "n_peaks": 8},
    "trajectory": {"n_leaps": 4, "n_transient": 300, "dt": 0.02},
    "continuation": {"param": "omega", "start": 5.0, "stop": 60.0, "n_steps": 40, "tol": 1e-4,
                     "period": 1, "max_boundaries": 4},
}


class ConfigError(ValueError):
    """A bad workflow/sweep config: one line naming the key, the value and what is allowed."""


class MergeError(RuntimeError):
    """Shards that cannot be merged: a missing or duplicated cell, or disagreeing metadata."""


#: the most result data one shard job may hold in memory (the profiles give a job ~1 GB)
MAX_SHARD_BYTES = 512 * 2**20
#: the most result data a merged sweep may hold (the merge job loads every shard)
MAX_SWEEP_BYTES = 4 * 2**30


# ============================================================================================
# config: defaults, validation, one sweep resolved
# ============================================================================================
def _load_yaml(path: str | os.PathLike) -> Any:
    import yaml

    with open(path) as f:
        return yaml.safe_load(f)


def _fill_defaults_validator(schema: dict):
    """A Draft 2020-12 validator that fills ``default`` values into objects as it validates."""
    from jsonschema import Draft202012Validator, validators

    base_props = Draft202012Validator.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for prop, sub in properties.items():
                # a null default documents "absent: inherit / not run"; it is not filled in
                if sub.get("default") is not None and prop not in instance:
                    instance[prop] = copy.deepcopy(sub["default"])
        yield from base_props(validator, properties, instance, schema)

    cls = validators.extend(Draft202012Validator, {"properties": set_defaults})
    return cls(schema)


def _key_path(path: Iterable[Any]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


def _short(v: Any) -> str:
    text = json.dumps(v, default=str) if not isinstance(v, str) else repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


def _schema_message(err) -> str:
    """One line: key, value, what is allowed."""
    key = _key_path(err.absolute_path)
    v = err.validator
    val = err.validator_value
    inst = err.instance
    if v == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(inst) - set(allowed)) if isinstance(inst, dict) else []
        pat = err.schema.get("patternProperties")
        name = extra[0] if extra else "?"
        where = f"{key}.{name}" if key != "(top level)" else name
        if pat:
            return f"config error: {where}: the name is not allowed; allowed: names matching {list(pat)[0]}"
        return f"config error: {where}: unknown key; allowed: {', '.join(allowed)}"
    if v == "required":
        missing = [r for r in val if r not in inst]
        return f"config error: {key}.{missing[0] if missing else '?'} is missing; it is required"
    if v == "enum":
        return f"config error: {key} = {_short(inst)}; allowed: one of {', '.join(map(str, val))}"
    if v == "type":
        t = " or ".join(val) if isinstance(val, list) else val
        return f"config error: {key} = {_short(inst)}; allowed: a value of type {t}"
    bounds = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<"}
    if v in bounds:
        return f"config error: {key} = {_short(inst)}; allowed: {bounds[v]} {val}"
    if v in ("minItems", "maxItems"):
        word = "at least" if v == "minItems" else "at most"
        return f"config error: {key} = {_short(inst)}; allowed: a list of {word} {val} items"
    if v in ("minProperties", "maxProperties"):
        word = "at least" if v == "minProperties" else "at most"
        return f"config error: {key} = {_short(inst)}; allowed: {word} {val} entries"
    if v == "pattern":
        return f"config error: {key} = {_short(inst)}; allowed: text matching {val}"
    if v in ("oneOf", "anyOf"):
        descr = " ".join(str(err.schema.get("description", "")).split())
        first = descr.split(". ")[0].rstrip(".") if descr else "see the schema"
        return f"config error: {key} = {_short(inst)}; allowed: {first}"
    msg = err.message.splitlines()[0]
    return f"config error: {key} = {_short(inst)}; {msg}"


def check_config(config: dict, schema: str | os.PathLike | dict,
                 figure_names: Iterable[str] | None = None) -> dict:
    """Validate a workflow config in place (defaults filled) and return it.

    ``schema``: the JSON schema (a path to YAML/JSON, or the loaded dict). ``figure_names``:
    the registered figure functions (``dsac.figures.FIGURES``) that ``figures.*.plot`` may
    name. Raises :class:`ConfigError` (one line) on the first problem.
    """
    from jsonschema.exceptions import best_match

    sch = _load_yaml(schema) if not isinstance(schema, dict) else copy.deepcopy(schema)
    table_defaults(sch)
    if not isinstance(config, dict):
        raise ConfigError(f"config error: the config is {type(config).__name__}; allowed: a mapping")
    validator = _fill_defaults_validator(sch)
    err = best_match(validator.iter_errors(config))
    if err is not None:
        raise ConfigError(_schema_message(err))
    # what a schema cannot say: finite numbers (a JSON schema's bounds let NaN through),
    # parameter ranges (dsac.params), exclusive choices, references, the size of a shard
    for section in ("model", "sweeps", "figures", "animation"):
        _check_finite(config.get(section), (section,))
    _check_model_section(config.get("model", {}), "model")
    for name, sw in config.get("sweeps", {}).items():
        _check_sweep(config, name, sw)
    known = set(figure_names) if figure_names is not None else None
    for fid, fig in config.get("figures", {}).items():
        plot = fig.get("plot") or fid
        if known is not None and plot not in known:
            raise ConfigError(f"config error: figures.{fid}.plot = {plot!r}; allowed: one of "
                              f"{', '.join(sorted(known))}")
        for role, sname in fig.get("sweeps", {}).items():
            if sname not in config.get("sweeps", {}):
                raise ConfigError(f"config error: figures.{fid}.sweeps.{role} = {sname!r}; allowed: "
                                  f"one of the sweeps {', '.join(sorted(config.get('sweeps', {})))}")
    _check_reproduction(config.get("reproduction"))
    anim = config.get("animation", {})
    if anim.get("enabled", False):
        _check_params(anim.get("fixed", {}), "animation.fixed")
        omega = _given(anim.get("fixed", {})).get("omega")
        if omega is not None:
            _check_omega_gamma(f"animation.fixed.omega = {omega:g}", omega,
                               config.get("model", {}).get("physical", {}))
    return config


def _check_reproduction(section: dict | None) -> None:
    """The ``reproduction`` section, with dsac.reproduction's own check (workflow_config, which
    readings.smk calls when it is included): here it is one line, before any rule file runs."""
    if not section:
        return
    _check_finite(section, ("reproduction",))
    try:
        from .reproduction import workflow_config
    except ImportError:  # the reproduction study is not installed: nothing reads the section
        return
    try:
        workflow_config(copy.deepcopy(section))
    except (ValueError, TypeError, KeyError) as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        msg = msg[len("config "):] if msg.startswith("config ") else f"reproduction: {msg}"
        raise ConfigError(f"config error: {msg}") from None


#: option names whose value may be +inf (dsac.params: ``allow_inf``), e.g. blocked_depth
_INF_OK = frozenset(name for name, spec in OPTION_PARAMS.items() if spec.allow_inf)


def _check_finite(node: Any, path: tuple) -> None:
    """Every number is finite; +inf only for the options that allow it (``.inf`` in YAML)."""
    if isinstance(node, dict):
        for k, v in node.items():
            _check_finite(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _check_finite(v, (*path, i))
    elif isinstance(node, float) and not math.isfinite(node):
        if node == math.inf and any(str(k).startswith(tuple(_INF_OK)) for k in path) and (
                "options" in path or path[0] == "reproduction"):
            return  # e.g. options.blocked_depth, reproduction.basin.blocked_depths[1]
        raise ConfigError(f"config error: {_key_path(path)} = {_short(node)}; allowed: a finite "
                          "number")


def _check_omega_gamma(label: str, omega: float, physical: dict | None) -> None:
    """omega [rad/s] must give gamma = g/(d_wall omega^2) inside gamma's range."""
    phys = Physical(**_given(physical))
    spec = MODEL_PARAMS["gamma"]
    gamma = phys.g / (phys.d_wall * float(omega) ** 2)
    try:
        spec.check(gamma)
    except ParameterError:
        w_min = math.sqrt(phys.g / (phys.d_wall * spec.hi))
        raise ConfigError(f"config error: {label} gives gamma = g/(d_wall omega^2) = {gamma:.4g}; "
                          f"allowed: gamma in {spec.range_text()}, i.e. omega >= {w_min:.4g} rad/s "
                          f"(g = {phys.g:g}, d_wall = {phys.d_wall:g})") from None


def shard_nbytes(sweep: dict) -> tuple[int, int]:
    """(bytes of the largest shard, bytes of the merged sweep) of a resolved sweep's data."""
    coords = grid_coords(sweep)
    dims = list(coords)
    n_outer = len(coords[dims[0]])
    inner = int(np.prod([len(coords[d]) for d in dims[1:]] or [1]))
    block = max(len(r) for r in shard_indices(n_outer, max(1, min(sweep["shards"], n_outer))))
    dim = 2 if sweep.get("release", "paper") == "paper" else 3
    sizes = _dims_sizes(sweep, dim)
    per_cell = sum(np.dtype(v.dtype).itemsize * int(np.prod([sizes[e] for e in v.extra] or [1]))
                   for v in variables(sweep, dim))
    return block * inner * per_cell, n_outer * inner * per_cell


def table_defaults(schema: dict) -> dict:
    """Set the schema's model parameter and option defaults from :mod:`dsac.params` (in place).

    The parameter table is the one declaration; the defaults written in the schema file are
    documentation, kept equal to the table by a test.
    """
    model = schema.get("properties", {}).get("model", {}).get("properties", {})
    for section, table in (("params", MODEL_PARAMS), ("options", OPTION_PARAMS)):
        props = model.get(section, {}).get("properties", {})
        for name, spec in table.items():
            if name in props and spec.default is not None:
                props[name]["default"] = spec.default
    return schema


def _check_params(values: dict, where: str) -> None:
    values = _given(values)
    if "omega" in values and "gamma" in values:
        raise ConfigError(f"config error: {where}.gamma = {values['gamma']!r}; allowed: give omega "
                          "or gamma, not both")
    for k, v in values.items():
        spec = PHYSICAL_PARAMS["omega"] if k == "omega" else MODEL_PARAMS.get(k)
        if spec is None:
            raise ConfigError(f"config error: {where}.{k}: unknown parameter; allowed: "
                              f"{', '.join(GRID_PARAMS)}")
        try:
            spec.check(v)
        except ParameterError as e:
            raise ConfigError(f"config error: {where}.{k} = {_short(v)}; allowed: "
                              f"{spec.range_text()} ({str(e).split(';')[0]})") from None


def _check_model_section(model: dict, where: str) -> None:
    params = _given(model.get("params", {}))
    if "omega" in params:
        params.pop("gamma", None)
    _check_params(params, f"{where}.params")
    for k, v in _given(model.get("options", {})).items():
        spec = OPTION_PARAMS.get(k)
        if spec is None:
            continue  # "strict" and the like: checked by Options below
        try:
            spec.check(v)
        except ParameterError:
            raise ConfigError(f"config error: {where}.options.{k} = {_short(v)}; allowed: "
                              f"{spec.range_text()}") from None
    for k, v in _given(model.get("physical", {})).items():
        spec = PHYSICAL_PARAMS.get(k)
        if spec is None:
            continue
        try:
            spec.check(v)
        except ParameterError:
            raise ConfigError(f"config error: {where}.physical.{k} = {_short(v)}; allowed: "
                              f"{spec.range_text()}") from None
    if "omega" in params:
        _check_omega_gamma(f"{where}.params.omega = {params['omega']:g}", params["omega"],
                           model.get("physical", {}))
    gap = _given(model.get("reading", {})).get("wall_gap")
    if gap is not None:
        try:
            Reading(wall_gap=gap)
        except ParameterError as e:
            allowed = str(e).rsplit("allowed", 1)[-1].strip(" :") or "a positive number"
            raise ConfigError(f"config error: {where}.reading.wall_gap = {_short(gap)}; allowed: "
                              f"{allowed.replace('range ', '')}") from None
    try:
        opts = _given(model.get("options", {}))
        if "strict" in opts:
            opts["strict"] = tuple(opts["strict"])
        Options(**opts)
        Reading(**_given(model.get("reading", {})), release=model.get("release") or "paper")
        Physical(**_given(model.get("physical", {})))
    except (ParameterError, TypeError) as e:
        raise ConfigError(f"config error: {where}: {str(e).splitlines()[0]}") from None


def _check_sweep(config: dict, name: str, sw: dict) -> None:
    where = f"sweeps.{name}"
    grid = _given(sw.get("grid", {}))
    if not grid:
        raise ConfigError(f"config error: {where}.grid = {_short(sw.get('grid'))}; allowed: at least "
                          f"one axis over {', '.join(GRID_PARAMS)}")
    if "omega" in grid and "gamma" in grid:
        raise ConfigError(f"config error: {where}.grid.gamma: allowed: a grid over omega or gamma, "
                          "not both")
    for dim, ax in grid.items():
        both = [k for k in ("start", "stop", "num") if ax.get(k) is not None]
        if ax.get("values") is not None and both:
            raise ConfigError(f"config error: {where}.grid.{dim} = {_short(_given(ax))}; allowed: "
                              "either values or start, stop and num, not both")
        try:
            vals = _axis_values(ax)
        except ConfigError as e:
            raise ConfigError(f"config error: {where}.grid.{dim} {e}") from None
        spec = PHYSICAL_PARAMS["omega"] if dim == "omega" else MODEL_PARAMS[dim]
        for label, v in (("min", float(np.min(vals))), ("max", float(np.max(vals)))):
            try:
                spec.check(v)
            except ParameterError:
                raise ConfigError(f"config error: {where}.grid.{dim} ({label}) = {v:g}; allowed: "
                                  f"{spec.range_text()}") from None
    physical = config.get("model", {}).get("physical", {})
    if "omega" in grid:
        vals = _axis_values(grid["omega"])
        _check_omega_gamma(f"{where}.grid.omega (min) = {float(np.min(vals)):g}", np.min(vals),
                           physical)
    fixed = _given(sw.get("fixed", {}))
    _check_params(fixed, f"{where}.fixed")
    if "omega" in fixed:
        _check_omega_gamma(f"{where}.fixed.omega = {fixed['omega']:g}", fixed["omega"], physical)
    clash = [k for k in fixed if k in grid or (k in ("omega", "gamma") and
                                               ({"omega", "gamma"} & set(grid)))]
    if clash:
        raise ConfigError(f"config error: {where}.fixed.{clash[0]} = {_short(fixed[clash[0]])}; "
                          "allowed: a parameter that is not also on the grid")
    merged = resolve_sweep(config, name)
    _check_model_section(merged, where)
    outer = next(iter(grid))
    n_outer = len(_axis_values(grid[outer]))
    if sw.get("shards", 1) > n_outer:
        raise ConfigError(f"config error: {where}.shards = {sw['shards']}; allowed: 1 to {n_outer} "
                          f"(shards split the outer dimension {outer!r}, which has {n_outer} values)")
    an = merged["analysis"]
    if not any(an.get(a) for a in ANALYSES):
        raise ConfigError(f"config error: {where}.analysis = {_short(sw.get('analysis'))}; "
                          f"allowed: at least one of {', '.join(ANALYSES)}")
    shard, total = shard_nbytes(merged)
    if shard > MAX_SHARD_BYTES or total > MAX_SWEEP_BYTES:
        raise ConfigError(
            f"config error: {where}.shards = {merged['shards']}: one shard would hold "
            f"{shard / 2**20:.4g} MiB and the merged sweep {total / 2**20:.4g} MiB of results; "
            f"allowed: at most {MAX_SHARD_BYTES / 2**20:g} MiB per shard and "
            f"{MAX_SWEEP_BYTES / 2**20:g} MiB per sweep (more shards, a smaller grid, or fewer "
            "maps, frequencies or trajectory samples)")
    cont = an.get("continuation")
    if cont:
        p = cont["param"]
        if p in grid:
            raise ConfigError(f"config error: {where}.analysis.continuation.param = {p!r}; allowed: "
                              "a parameter that is not on the grid")
        spec = PHYSICAL_PARAMS["omega"] if p == "omega" else MODEL_PARAMS[p]
        for k in ("start", "stop"):
            try:
                spec.check(cont[k])
            except ParameterError:
                raise ConfigError(f"config error: {where}.analysis.continuation.{k} = "
                                  f"{cont[k]!r}; allowed: {spec.range_text()}") from None
            if p == "omega":
                _check_omega_gamma(f"{where}.analysis.continuation.{k} = {cont[k]:g}", cont[k],
                                   physical)


def _given(d: dict | None) -> dict:
    """The entries of ``d`` that are not None (null means "inherit" / "not given")."""
    return {k: v for k, v in (d or {}).items() if v is not None}


def resolve_sweep(config: dict, name: str) -> dict:
    """One sweep with the config's ``model`` defaults merged in (a self-contained plain dict).

    Keys: ``name``, ``description``, ``grid`` (ordered), ``fixed`` (model ``params`` overridden by
    the sweep's ``fixed``), ``reading``, ``release``, ``options``, ``physical``, ``analysis``
    (only the analyses asked for, defaults filled), ``shards``.
    """
    if name not in config.get("sweeps", {}):
        raise ConfigError(f"config error: sweeps.{name}: no such sweep; allowed: "
                          f"{', '.join(sorted(config.get('sweeps', {})))}")
    model = config.get("model", {})
    sw = config["sweeps"][name]
    grid = _given(sw.get("grid", {}))
    own = _given(sw.get("fixed", {}))
    fixed = _given(model.get("params", {}))
    if "omega" in fixed:  # model-level omega overrides model-level gamma
        fixed.pop("gamma", None)
    for k in list(fixed):
        if k in grid or k in own or (k in ("omega", "gamma") and
                                     ({"omega", "gamma"} & (set(grid) | set(own)))):
            del fixed[k]
    fixed.update(own)
    reading = _given(model.get("reading", {}))
    reading.update(_given(sw.get("reading", {})))
    options = _given(model.get("options", {}))
    options.update(_given(sw.get("options", {})))
    physical = _given(model.get("physical", {}))
    analysis = {}
    for a in ANALYSES:
        v = sw.get("analysis", {}).get(a)
        if v:
            d = dict(ANALYSIS_DEFAULTS[a])
            if isinstance(v, dict):
                d.update(v)
            analysis[a] = d
    return {
        "name": name,
        "description": sw.get("description", ""),
        "grid": {k: _given(v) for k, v in grid.items()},
        "fixed": fixed,
        "reading": reading,
        "release": sw.get("release") or model.get("release", "paper"),
        "options": options,
        "physical": physical,
        "analysis": analysis,
        "shards": int(sw.get("shards", 1)),
    }


# ============================================================================================
# the grid and its shards
# ============================================================================================
def _axis_values(ax: dict) -> np.ndarray:
    if "values" in ax and ax["values"] is not None:
        vals = np.asarray(ax["values"], dtype=float)
        if vals.ndim != 1 or vals.size < 1:
            raise ConfigError("values: allowed: a non-empty list of numbers")
    else:
        try:
            start, stop, num = float(ax["start"]), float(ax["stop"]), int(ax["num"])
        except (KeyError, TypeError, ValueError):
            raise ConfigError("= " + _short(ax) + "; allowed: {values: [...]} or {start, stop, num}") from None
        if num < 1:
            raise ConfigError(f"num = {num}; allowed: >= 1")
        vals = np.linspace(start, stop, num)
    if not np.all(np.isfinite(vals)):
        raise ConfigError(f"= {_short(vals.tolist())}; allowed: finite numbers")
    d = np.diff(vals)
    if vals.size > 1 and not (np.all(d > 0) or np.all(d < 0)):
        raise ConfigError(f"= {_short(vals.tolist())}; allowed: strictly monotonic values")
    return vals


def grid_coords(sweep: dict) -> dict[str, np.ndarray]:
    """The grid's coordinate values, in the config's order (the first is the outer dimension)."""
    return {dim: _axis_values(ax) for dim, ax in sweep["grid"].items()}


def shard_indices(n_outer: int, n_shards: int) -> list[np.ndarray]:
    """Outer-dimension rows of each shard: shard i holds rows i, i + n_shards, ... (strided, so
    every shard gets the same mix of cheap and expensive cells); sizes differ by at most one."""
    if not (1 <= n_shards <= n_outer):
        raise ValueError(f"n_shards = {n_shards} must be between 1 and {n_outer}")
    return [np.arange(i, n_outer, n_shards) for i in range(n_shards)]


def base_model(sweep: dict):
    """The sweep's model before the grid values are applied."""
    from .model import Model

    phys = Physical(**sweep.get("physical", {}))
    fixed = dict(sweep["fixed"])
    params = {k: v for k, v in fixed.items() if k in MODEL_PARAMS}
    if "omega" in fixed:
        phys = phys.replace(omega=float(fixed["omega"]))
        params["gamma"] = phys.g / (phys.d_wall * phys.omega**2)
    reading = Reading(**sweep["reading"], release=sweep["release"])
    options = Options(**{k: (tuple(v) if k == "strict" else v) for k, v in sweep["options"].items()})
    return Model(Params(**params), reading, options, phys)


def cell_model(base, cell: dict[str, float]):
    """``base`` with one grid cell's values (``omega`` converts to gamma with the physical set)."""
    return base.replace(**{k: float(v) for k, v in cell.items()})


# ============================================================================================
# variables: declared once
# ============================================================================================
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

    @property
    def fill(self):
        return np.nan if self.dtype.startswith("f") else -1


def _dims_sizes(sweep: dict, dim: int) -> dict[str, int]:
    an = sweep["analysis"]
    sizes = {"multiplier": dim, "p2_point": 2}
    if "orbit" in an:
        sizes["map"] = int(an["orbit"]["n_maps"])
    if "spectrum" in an:
        sizes["freq"] = int(an["spectrum"]["n_freq"])
        sizes["peak"] = int(an["spectrum"]["n_peaks"])
    if "trajectory" in an:
        t = an["trajectory"]
        o = Options(**{k: v for k, v in sweep["options"].items() if k != "strict"})
        sizes["sample"] = int(math.floor(t["n_leaps"] * (o.flight_limit + o.stance_limit)
                                         / t["dt"])) + 1
        sizes["release"] = int(t["n_leaps"]) + 1
    if "continuation" in an:
        sizes["boundary"] = int(an["continuation"]["max_boundaries"])
    return sizes


def variables(sweep: dict, dim: int) -> list[Var]:
    """Every data variable a shard of ``sweep`` holds (``dim``: 2 or 3, the map's dimension)."""
    from .analysis.regimes import REGIMES

    an = sweep["analysis"]
    V: list[Var] = [Var("status", (), "i1", "1", "outcome of the analyses of the cell", CELL_STATUSES)]
    contact = dim == 3
    if "classify" in an:
        V += [
            Var("regime", (), "i1", "1", "dynamical regime of the parameter point", tuple(REGIMES),
                "dsac.orbits.classify: Newton search for the period-1 point, then forward iteration"),
            Var("period", (), "i2", "1", "period of the attractor in leaps (0: none found)"),
            Var("lyapunov", (), "f8", "1", "largest Lyapunov exponent of the Poincare map (per leap)"),
            Var("attractor_climb", (), "f8", "d_wall", "mean climb per leap on the attractor"),
            Var("theta_star", (), "f8", "rad", "leg angle theta of the period-1 fixed point P1 (at release)"),
            Var("theta_dot_star", (), "f8", "1", "d theta / d tau of the period-1 fixed point P1 (at release)"),
            Var("multipliers_re", ("multiplier",), "f8", "1",
                "real part of the multipliers of P1 (eigenvalues of DP), largest modulus first"),
            Var("multipliers_im", ("multiplier",), "f8", "1",
                "imaginary part of the multipliers of P1 (eigenvalues of DP), largest modulus first"),
            Var("max_modulus", (), "f8", "1", "largest multiplier modulus of P1"),
            Var("stable", (), "i1", "1", "P1 is orbitally stable (all multipliers inside the unit circle)",
                ("unstable", "stable")),
            Var("p1_status", (), "i1", "1", "outcome of the Newton search for P1", FIXED_POINT_CODES),
            Var("p1_climb", (), "f8", "d_wall", "climb per leap on P1"),
            Var("theta_p2", ("p2_point",), "f8", "rad", "leg angle theta of the two points of the stable period-2 orbit P2"),
            Var("theta_dot_p2", ("p2_point",), "f8", "1", "d theta / d tau of the two points of the stable period-2 orbit P2"),
            Var("multipliers_p2_re", ("multiplier",), "f8", "1", "real part of the multipliers of P2 (eigenvalues of DP^2)"),
            Var("multipliers_p2_im", ("multiplier",), "f8", "1", "imaginary part of the multipliers of P2 (eigenvalues of DP^2)"),
            Var("stable_p2", (), "i1", "1", "a stable period-2 orbit P2 was found", ("no", "yes")),
            Var("p2_climb", (), "f8", "d_wall", "mean climb per leap on P2"),
            Var("classify_orbit_status", (), "i1", "1", "how the classification's forward orbit ended",
                ORBIT_STATUSES),
            Var("attractor_flags", (), "i2", "1", "flags seen on the attractor's leaps (bit set)", FLAGS),
        ]
        if contact:
            V += [Var("tau_star", (), "f8", "rad", "frame phase tau of P1 at release"),
                  Var("tau_p2", ("p2_point",), "f8", "rad", "frame phase tau of the points of P2")]
    if "orbit" in an:
        V += [
            Var("orbit_theta", ("map",), "f8", "rad", "theta at release on the forward orbit (transients dropped)"),
            Var("orbit_theta_dot", ("map",), "f8", "1", "d theta / d tau at release on the forward orbit"),
            Var("orbit_climb", ("map",), "f8", "d_wall", "climb of each leap on the forward orbit"),
            Var("orbit_status", (), "i1", "1", "status of the last leap of the forward orbit", ORBIT_STATUSES),
            Var("orbit_n_ok", (), "i4", "1", "number of ok leaps of the forward orbit, transients included"),
            Var("orbit_period", (), "i2", "1", "period detected on the kept points of the forward orbit (0: none)"),
        ]
        if contact:
            V += [Var("orbit_tau", ("map",), "f8", "rad", "frame phase tau at release on the forward orbit")]
    if "climb" in an:
        V += [
            Var("climb_rate", (), "f8", "d_wall", "average climb per leap (mean over N leaps after transients)"),
            Var("climb_speed", (), "f8", "m s-1", "average climbing speed (physical units)"),
            Var("leap_time", (), "f8", "1", "mean duration of a leap in tau = omega t"),
            Var("climb_n", (), "i4", "1", "number of leaps averaged"),
        ]
    if "spectrum" in an:
        V += [
            Var("psd", ("freq",), "f8", "rad2", "Welch power spectral density of theta(tau) on the attractor "
                "(per unit of drive frequency)"),
            Var("peak_freq", ("peak",), "f8", "1", "frequencies of the largest spectral peaks, in units of the drive frequency"),
            Var("peak_power", ("peak",), "f8", "rad2", "power spectral density at the peaks"),
        ]
    if "trajectory" in an:
        V += [
            Var("traj_t", ("sample",), "f8", "1", "time tau = omega t since the first sampled release"),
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
            Var("release_t", ("release",), "f8", "1", "time tau of each release (Poincare section)"),
            Var("release_theta", ("release",), "f8", "rad", "theta at each release (real frame)"),
            Var("release_theta_dot", ("release",), "f8", "1", "d theta / d tau at each release (real frame)"),
        ]
    if "continuation" in an:
        c = an["continuation"]
        unit = "rad s-1" if c["param"] == "omega" else MODEL_PARAMS[c["param"]].unit
        V += [
            Var("boundary_value", ("boundary",), "f8", unit,
                f"{c['param']} where the followed period-{c['period']} orbit changes stability or is lost"),
            Var("boundary_kind", ("boundary",), "i1", "1", "kind of the boundary", BOUNDARY_KINDS),
            Var("boundary_direction", ("boundary",), "i1", "1", "direction of the boundary along the parameter",
                BOUNDARY_DIRECTIONS),
            Var("boundary_count", (), "i2", "1", "number of boundaries found (those beyond max_boundaries are dropped)"),
        ]
    return V


def _param_attrs(name: str) -> dict[str, str]:
    if name == "omega":
        s = PHYSICAL_PARAMS["omega"]
        return {"units": "rad s-1", "long_name": s.meaning}
    s = MODEL_PARAMS[name]
    return {"units": "rad" if s.unit == "rad" else s.unit, "long_name": s.meaning}


# ============================================================================================
# one cell
# ============================================================================================
def _code(names: Sequence[str], name: str, other: str | None = None) -> int:
    if name in names:
        return names.index(name)
    return names.index(other) if other is not None else -1


def _cell_classify(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    from .analysis.classification import classify
    from .analysis.regimes import REGIMES

    c = classify(model, n_transient=cfg["n_transient"], n_keep=cfg["n_keep"],
                 max_period=cfg["max_period"])
    if c.regime == "failed" and c.message:
        out["_errors"].append(f"classify: {c.message}")
    out["regime"] = REGIMES.index(c.regime)
    out["period"] = int(c.period)
    out["lyapunov"] = float(c.lyapunov)
    out["attractor_climb"] = float(c.climb_rate)
    out["classify_orbit_status"] = _code(ORBIT_STATUSES, c.orbit_status, "no_ok_leap")
    from .params import FLAG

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
        out["p1_climb"] = float(p1.climb_per_leap)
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
        out["p2_climb"] = float(p2.climb_per_leap)


def _cell_orbit(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    from .analysis.orbits import detect_period, orbit

    r = orbit(model, n_maps=cfg["n_maps"], n_transient=cfg["n_transient"])
    n = len(r["theta"])
    for key, var in (("theta", "orbit_theta"), ("theta_dot", "orbit_theta_dot"),
                     ("climb", "orbit_climb")) + ((("tau", "orbit_tau"),) if dim == 3 else ()):
        a = np.full(int(cfg["n_maps"]), np.nan)
        a[:n] = r[key]
        out[var] = a
    out["orbit_status"] = _code(ORBIT_STATUSES, r["status"], "no_ok_leap")
    out["orbit_n_ok"] = int(r["n_ok"])
    if n:
        pts = np.column_stack([r["theta"], r["theta_dot"]] + ([r["tau"]] if dim == 3 else []))
        out["orbit_period"] = int(detect_period(pts))
    else:
        out["orbit_period"] = 0


def _cell_climb(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    from .analysis.orbits import climb_rate

    r = climb_rate(model, n=cfg["n"], n_transient=cfg["n_transient"])
    out["climb_rate"] = float(r["per_leap"])
    out["climb_speed"] = float(r["per_second"])
    out["leap_time"] = float(r.get("leap_time", math.nan))
    out["climb_n"] = int(r["n"])


def _cell_spectrum(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    from .analysis.spectra import power_spectrum

    r = power_spectrum(model, n_leaps=cfg["n_leaps"], n_transient=cfg["n_transient"],
                       samples_per_drive_period=cfg["samples_per_drive_period"])
    f = np.asarray(r["freq"], dtype=float)
    p = np.asarray(r["psd"], dtype=float)
    grid = spectrum_freqs(cfg)
    if f.size >= 2 and np.all(np.isfinite(p)):
        out["psd"] = _resample_psd(f, p, grid)
    peaks = _peaks_of(r, cfg["n_peaks"])
    out["peak_freq"] = peaks[0]
    out["peak_power"] = peaks[1]


def spectrum_freqs(cfg: dict) -> np.ndarray:
    """The fixed frequency axis (units of the drive frequency) a sweep's spectra are stored on."""
    return np.linspace(0.0, float(cfg["f_max"]), int(cfg["n_freq"]))


def _resample_psd(f: np.ndarray, p: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """PSD on ``grid``: the maximum of the native bins that fall into each grid bin (so a
    narrow line keeps its height), linear interpolation where the native axis is coarser."""
    out = np.interp(grid, f, p, left=np.nan, right=np.nan)
    if grid.size < 2:
        return out
    h = grid[1] - grid[0]
    idx = np.floor((f - grid[0]) / h + 0.5).astype(np.int64)
    ok = (idx >= 0) & (idx < grid.size)
    if np.any(ok):
        best = np.full(grid.size, -np.inf)
        np.maximum.at(best, idx[ok], p[ok])
        hit = np.isfinite(best)
        out[hit] = best[hit]
    return out


def _peaks_of(r: dict, n_peaks: int) -> tuple[np.ndarray, np.ndarray]:
    fq = np.full(n_peaks, np.nan)
    pw = np.full(n_peaks, np.nan)
    peaks = r.get("peaks")
    items: list[tuple[float, float]] = []
    if isinstance(peaks, dict):
        f = np.asarray(peaks.get("freq", []), dtype=float)
        p = np.asarray(peaks.get("psd", peaks.get("power", np.full(f.size, np.nan))), dtype=float)
        items = list(zip(f.tolist(), p.tolist(), strict=False))
    elif peaks is not None:
        for pk in peaks:
            if isinstance(pk, dict):
                items.append((float(pk.get("freq", np.nan)),
                              float(pk.get("psd", pk.get("power", np.nan)))))
            elif np.ndim(pk) == 0:  # a bare frequency
                items.append((float(pk), float(np.interp(float(pk), r["freq"], r["psd"]))))
            else:
                items.append((float(pk[0]), float(pk[1]) if len(pk) > 1 else np.nan))
    items.sort(key=lambda t: -t[1] if math.isfinite(t[1]) else math.inf)
    for i, (a, b) in enumerate(items[:n_peaks]):
        fq[i], pw[i] = a, b
    return fq, pw


def _cell_trajectory(model, cfg: dict, dim: int, out: dict[str, Any], n_samples: int) -> None:
    from .analysis.orbits import orbit

    r = orbit(model, n_maps=1, n_transient=cfg["n_transient"])
    if len(r["theta"]) < 1:
        out["traj_n"] = 0
        return
    th, thd = float(r["theta"][-1]), float(r["theta_dot"][-1])
    tau = float(r["tau"][-1]) if dim == 3 else 0.0
    tr = model.trajectory(th, thd, tau, n_leaps=int(cfg["n_leaps"]), dt=float(cfg["dt"]))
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
        a = np.full(n_samples, np.nan)
        a[:n] = v
        out[k] = a
    st = np.full(n_samples, -1, np.int8)
    st[:n] = tr["stance"][:n]
    out["traj_stance"] = st
    lp = np.full(n_samples, -1, np.int16)
    lp[:n] = tr["leap"][:n]
    out["traj_leap"] = lp
    out["traj_n"] = n
    m = int(cfg["n_leaps"]) + 1
    for k, var in (("release_t", "release_t"), ("release_theta", "release_theta"),
                   ("release_theta_dot", "release_theta_dot")):
        a = np.full(m, np.nan)
        v = np.asarray(tr[k])[:m]
        a[: v.size] = v
        out[var] = a


def _cell_continuation(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    from .analysis.bifurcations import continuation

    c = continuation(model, cfg["param"], cfg["start"], cfg["stop"], int(cfg["n_steps"]),
                     tol=float(cfg["tol"]), period=int(cfg["period"]))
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


def analyse_cell(model, analysis: dict, dim: int, sizes: dict[str, int]) -> dict[str, Any]:
    """Run the requested analyses on one model; returns {variable: value} (missing = fill)
    plus ``_errors`` (messages of analyses that raised: the cell's status says so)."""
    out: dict[str, Any] = {"_errors": []}
    steps: list[tuple[str, Callable[[], None]]] = []
    if "classify" in analysis:
        steps.append(("classify", lambda: _cell_classify(model, analysis["classify"], dim, out)))
    if "orbit" in analysis:
        steps.append(("orbit", lambda: _cell_orbit(model, analysis["orbit"], dim, out)))
    if "climb" in analysis:
        steps.append(("climb", lambda: _cell_climb(model, analysis["climb"], dim, out)))
    if "spectrum" in analysis:
        steps.append(("spectrum", lambda: _cell_spectrum(model, analysis["spectrum"], dim, out)))
    if "trajectory" in analysis:
        steps.append(("trajectory", lambda: _cell_trajectory(model, analysis["trajectory"], dim, out,
                                                             sizes["sample"])))
    if "continuation" in analysis:
        steps.append(("continuation", lambda: _cell_continuation(model, analysis["continuation"],
                                                                 dim, out)))
    for name, fn in steps:
        try:
            fn()
        except Exception as e:  # noqa: BLE001 - a sweep cell never raises; status tells
            out["_errors"].append(f"{name}: {type(e).__name__}: {e}")
    out["status"] = 0 if not out["_errors"] else 1
    return out


# ============================================================================================
# one shard
# ============================================================================================
def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def sweep_fingerprint(sweep: dict) -> str:
    """SHA-256 of everything that defines the numbers of a sweep (not its shard count)."""
    d = {k: v for k, v in sweep.items() if k not in ("shards", "description")}
    return hashlib.sha256(_canonical(d).encode()).hexdigest()


def _global_attrs(sweep: dict, model) -> dict[str, Any]:
    from . import __version__

    r = model.reading
    return {
        "Conventions": "CF-1.8",
        "title": f"DSAC sweep {sweep['name']}",
        "summary": sweep.get("description", "") or f"sweep {sweep['name']}",
        "source": f"dsac {__version__} (dsac.sweep)",
        "dsac_version": str(__version__),
        "sweep_name": sweep["name"],
        "grid_dims": " ".join(sweep["grid"]),
        "model_reading": _canonical({"leg": r.leg, "body": r.body, "phase_sign": r.phase_sign,
                                     "wall_gap": r.wall_gap}),
        "release_rule": r.release,
        "tolerances": _canonical(model.options.as_dict()),
        "physical_set": _canonical({"g": (model.physical or Physical()).g,
                                    "d_wall": (model.physical or Physical()).d_wall}),
        "fixed_params": _canonical(sweep["fixed"]),
        "analyses": " ".join(sweep["analysis"]),
        "sweep_config": _canonical(sweep),
        "sweep_fingerprint": sweep_fingerprint(sweep),
    }


def run_shard(sweep: dict, shard: int = 0, n_shards: int | None = None,
              log: Callable[[str], None] | None = None) -> Any:
    """Compute shard ``shard`` of ``n_shards`` (default ``sweep["shards"]``) of a resolved sweep.

    Returns an ``xarray.Dataset`` with dims named after the swept parameters (the outer one
    restricted to this shard's block) plus the analyses' own dims (``map``, ``multiplier``, ...).
    """
    import xarray as xr

    n_shards = int(n_shards if n_shards is not None else sweep["shards"])
    coords = grid_coords(sweep)
    dims = list(coords)
    outer = dims[0]
    if not (0 <= shard < n_shards):
        raise ValueError(f"shard = {shard} must be in [0, {n_shards})")
    rows = shard_indices(len(coords[outer]), n_shards)[shard]
    local = dict(coords)
    local[outer] = coords[outer][rows]
    base = base_model(sweep)
    dim = base.state_dim
    sizes = _dims_sizes(sweep, dim)
    specs = variables(sweep, dim)
    shape = tuple(len(local[d]) for d in dims)
    data = {v.name: np.full(shape + tuple(sizes[e] for e in v.extra), v.fill, dtype=v.dtype)
            for v in specs}
    n_cells = int(np.prod(shape))
    t0 = time.perf_counter()
    n_err = 0
    for flat in range(n_cells):
        idx = np.unravel_index(flat, shape)
        cell = {d: float(local[d][i]) for d, i in zip(dims, idx, strict=True)}
        try:
            model = cell_model(base, cell)
        except Exception as e:  # noqa: BLE001 - e.g. an out-of-range cell (check_config
            # prevents those); a shard never raises for one cell: its status tells
            res = {"status": 1, "_errors": [f"parameters: {type(e).__name__}: {e}"]}
        else:
            res = analyse_cell(model, sweep["analysis"], dim, sizes)
        if res["_errors"]:
            n_err += 1
            if log is not None and n_err <= 20:
                log(f"cell {cell}: " + "; ".join(res["_errors"]))
        for name, val in res.items():
            if name.startswith("_") or name not in data:
                continue
            data[name][idx] = val
        if log is not None and (flat + 1) % max(1, n_cells // 10) == 0:
            dt = time.perf_counter() - t0
            log(f"{flat + 1}/{n_cells} cells, {dt:.1f} s, {dt / (flat + 1) * 1e3:.1f} ms/cell")
    ds = xr.Dataset()
    for d in dims:
        ds.coords[d] = (d, local[d], _param_attrs(d))
    if "omega" in dims:
        phys = base.physical or Physical()
        g = phys.g / (phys.d_wall * local["omega"] ** 2)
        ds.coords["gamma"] = ("omega", g, {**_param_attrs("gamma"),
                                           "comment": "gamma = g / (d_wall omega^2)"})
    if "gamma" in dims:
        phys = base.physical or Physical()
        w = np.sqrt(phys.g / (phys.d_wall * local["gamma"]))
        ds.coords["omega"] = ("gamma", w, {**_param_attrs("omega"),
                                           "comment": "omega = sqrt(g / (d_wall gamma))"})
    extra_coords = {
        "multiplier": ("1", "index of the multiplier, largest modulus first"),
        "p2_point": ("1", "index of the point on the period-2 orbit"),
        "map": ("1", "index of the kept map (leap) on the forward orbit"),
        "peak": ("1", "rank of the spectral peak (largest first)"),
        "sample": ("1", "index of the trajectory sample"),
        "release": ("1", "index of the release on the sampled trajectory"),
        "boundary": ("1", "index of the boundary along the continuation"),
    }
    for e, n in sizes.items():
        if e == "freq":
            ds.coords["freq"] = ("freq", spectrum_freqs(sweep["analysis"]["spectrum"]),
                                 {"units": "1", "long_name": "frequency in units of the drive "
                                  "frequency omega / (2 pi)"})
        elif any(e in v.extra for v in specs):
            u, ln = extra_coords[e]
            ds.coords[e] = (e, np.arange(n, dtype=np.int32), {"units": u, "long_name": ln})
    for v in specs:
        attrs = {"units": v.units, "long_name": v.long_name}
        if v.flags is not None:
            if v.name == "attractor_flags":
                attrs["flag_masks"] = np.array([1 << i for i in range(len(v.flags))], dtype=v.dtype)
            else:
                attrs["flag_values"] = np.arange(len(v.flags), dtype=v.dtype)
            attrs["flag_meanings"] = " ".join(v.flags)
        if v.comment:
            attrs["comment"] = v.comment
        ds[v.name] = (tuple(dims) + v.extra, data[v.name], attrs)
    if "climb" in sweep["analysis"]:
        c = sweep["analysis"]["climb"]
        ds["climb_rate"].attrs["comment"] = (f"dsac.orbits.climb_rate: mean climb over N = {c['n']} "
                                             f"leaps after {c['n_transient']} transient leaps")
    ds.attrs.update(_global_attrs(sweep, base))
    ds.attrs.update({"shard_index": int(shard), "shard_count": int(n_shards),
                     "shard_rows": f"{outer}[{shard}::{n_shards}]",
                     "cells_failed": int(n_err)})
    return ds


# ============================================================================================
# merge
# ============================================================================================
#: global attributes every shard must agree on (with each other and with the expected sweep)
MERGE_KEYS = ("sweep_name", "dsac_version", "model_reading", "release_rule", "tolerances",
              "physical_set", "sweep_fingerprint", "grid_dims")


def merge_shards(paths: Sequence[str | os.PathLike], sweep: dict | None = None):
    """Combine shard files into one Dataset, or raise :class:`MergeError` naming the shard.

    Checks: every shard agrees on :data:`MERGE_KEYS` (and with ``sweep`` when given: the
    workflow passes the config that should have made them); the inner coordinates are the
    grid's; every outer value of the grid is held by exactly one shard (a missing or
    duplicated cell is an error). The result is concatenated along the outer dimension.
    """
    import xarray as xr

    if not paths:
        raise MergeError("no shard files to merge")
    expected = None
    if sweep is not None:
        from . import __version__

        expected = {"sweep_fingerprint": sweep_fingerprint(sweep), "sweep_name": sweep["name"],
                    "dsac_version": str(__version__), "grid_dims": " ".join(sweep["grid"])}
    parts = []
    ref_attrs: dict[str, Any] | None = None
    ref_path = None
    ref_vars: dict[str, tuple[str, ...]] | None = None
    for p in paths:
        try:
            ds = read_dataset(p)
        except UnreadableFileError as e:
            raise MergeError(str(e)) from None
        attrs = ds.attrs
        for k in MERGE_KEYS:
            if k not in attrs:
                raise MergeError(f"{p}: not a dsac sweep shard (global attribute {k!r} missing)")
        if expected is not None:
            for k, v in expected.items():
                if attrs[k] != v:
                    raise MergeError(f"{p}: {k} = {_short(attrs[k])} but the sweep config gives "
                                     f"{_short(v)}; recompute this shard")
        if ref_attrs is None:
            ref_attrs, ref_path = dict(attrs), p
        else:
            for k in MERGE_KEYS:
                if attrs[k] != ref_attrs[k]:
                    raise MergeError(f"{p}: {k} = {_short(attrs[k])} disagrees with "
                                     f"{ref_path} ({_short(ref_attrs[k])})")
        shape = {name: tuple(v.dims) for name, v in ds.data_vars.items()}
        if ref_vars is None:
            ref_vars = shape
            if sweep is not None:
                dim = 2 if sweep.get("release", "paper") == "paper" else 3
                want = {v.name for v in variables(sweep, dim)}
                if set(shape) != want:
                    odd = sorted(set(shape) ^ want)
                    raise MergeError(f"{p}: variables {', '.join(odd[:5])} differ from what the "
                                     "sweep config makes; recompute this shard")
        elif shape != ref_vars:
            odd = sorted(k for k in set(shape) | set(ref_vars) if shape.get(k) != ref_vars.get(k))
            raise MergeError(f"{p}: variables {', '.join(odd[:5])} differ from {ref_path}")
        if "status" in ds:
            st = ds["status"].values
            bad = int(np.sum((st < 0) | (st >= len(CELL_STATUSES))))
            if bad:
                raise MergeError(f"{p}: {bad} cells hold no status (never computed); recompute "
                                 "this shard")
        parts.append((p, ds))
    dims = ref_attrs["grid_dims"].split()
    outer = dims[0]
    full = grid_coords(json.loads(ref_attrs["sweep_config"])) if sweep is None else grid_coords(sweep)
    for p, ds in parts:
        for d in dims[1:]:
            if not np.array_equal(ds[d].values, full[d]):
                raise MergeError(f"{p}: coordinate {d!r} differs from the sweep's grid")
    owner: dict[float, str] = {}
    for p, ds in parts:
        for v in ds[outer].values.tolist():
            if v in owner:
                raise MergeError(f"{p}: duplicated cells {outer} = {v:g} (also in {owner[v]})")
            owner[v] = str(p)
    extra = [v for v in owner if v not in set(full[outer].tolist())]
    if extra:
        raise MergeError(f"{owner[extra[0]]}: cells {outer} = {extra[0]:g} are not on the grid")
    missing = [v for v in full[outer].tolist() if v not in owner]
    if missing:
        raise MergeError(f"missing cells {outer} = {', '.join(f'{v:g}' for v in missing[:5])}"
                         f"{' ...' if len(missing) > 5 else ''}: no shard holds them "
                         f"(shards: {', '.join(str(p) for p, _ in parts)})")
    parts.sort(key=lambda t: float(np.where(full[outer] == t[1][outer].values[0])[0][0]))
    merged = xr.concat([ds for _p, ds in parts], dim=outer, data_vars="minimal",
                       coords="minimal", compat="override", join="override",
                       combine_attrs="override")
    pos = {v: i for i, v in enumerate(full[outer].tolist())}  # strided shards: back to grid order
    merged = merged.isel({outer: np.argsort([pos[v] for v in merged[outer].values.tolist()],
                                            kind="stable")})
    if not np.array_equal(merged[outer].values, full[outer]):
        raise MergeError(f"merged coordinate {outer!r} is not the sweep's grid")
    for k in ("shard_index", "shard_rows", "shard_start", "shard_stop"):
        merged.attrs.pop(k, None)
    merged.attrs["shard_count"] = len(parts)
    merged.attrs["cells_failed"] = int(sum(int(ds.attrs.get("cells_failed", 0)) for _p, ds in parts))
    return merged


__all__ = ["ConfigError", "MergeError", "check_config", "resolve_sweep", "grid_coords",
           "shard_indices", "base_model", "cell_model", "variables", "analyse_cell", "run_shard",
           "write_dataset", "read_dataset", "remove_stale_temporaries", "merge_shards",
           "sweep_fingerprint", "encoding_for", "shard_nbytes", "content_checksum",
           "UnreadableFileError", "ANALYSES",
           "ANALYSIS_DEFAULTS", "GRID_PARAMS", "CELL_STATUSES"]
