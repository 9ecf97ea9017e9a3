"""Validating a workflow config and resolving one sweep of it.

:func:`check_config` validates a whole workflow config (``config/config.yaml``) against the JSON
schema (:mod:`.schema`, defaults filled) and checks what a schema cannot: parameter ranges from
:mod:`dsac.params`, finite numbers, omega -> gamma in range, exclusive choices, references
between sections, the ``reproduction`` section (:func:`dsac.reproduction.workflow_config`) and
the memory of a shard. Every failure is a :class:`ConfigError` with one line naming key, value
and what is allowed.

:func:`resolve_sweep` merges the config's ``model`` defaults into one sweep: the plain dict a
shard job receives (and whose fingerprint its file carries).
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from ..analysis.bifurcations import tol_floor as continuation_tol_floor
from ..params import (
    MODEL_PARAMS,
    OPTION_PARAMS,
    PHYSICAL_PARAMS,
    Options,
    ParameterError,
    Physical,
    Reading,
    gamma_from_omega,
    omega_from_gamma,
)
from ..plots.animate import animation_problem
from ..reproduction import WORKFLOW_FIGURES, workflow_config
from ..reproduction.presets import get_preset, preset_problem, preset_sweep
from .cells import ANALYSES, ANALYSIS_DEFAULTS
from .curves import DEFAULTS as CURVES_DEFAULTS
from .curves import check_curves, curve_params, library_defaults, resolved_bounds
from .figcheck import check_figure, check_figure_values
from .grid import GRID_PARAMS, axis_length, axis_values, shard_nbytes
from .schema import ConfigError, key_path, short, validate
from .schema import given as _given

#: the most result data one shard job may hold in memory (its job asks for memory in
#: proportion: grid.job_resources)
MAX_SHARD_BYTES = 512 * 2**20
#: the most result data a merged sweep may hold (the merge job loads every shard)
MAX_SWEEP_BYTES = 4 * 2**30


def check_config(config: dict, schema: str | os.PathLike | dict,
                 figure_names: Iterable[str] | None = None) -> dict:
    """Validate a workflow config in place (defaults filled) and return it.

    ``schema``: the JSON schema (a path to YAML/JSON, or the loaded dict). ``figure_names``:
    the names in the figure registry that ``figures.*.plot`` may name; given the registry
    itself (``dsac.plots.paper.FIGURES``, name -> function), each figure's options are checked
    against its function's keyword parameters and its sweeps against what it reads (``needs``).
    Raises :class:`ConfigError` (one line) on the first problem.
    """
    validate(config, schema)
    # what a schema cannot say: text NetCDF can store, finite numbers (a JSON schema's bounds
    # let NaN through), parameter ranges (dsac.params), exclusive choices, references, the size
    # of a shard
    _check_text(config, ())
    _check_names(config)
    if preset_problem(config):  # a named fit (dsac.reproduction.presets) and what it can map
        raise ConfigError(f"config error: {preset_problem(config)}")
    for section in ("model", "sweeps", "figures", "animation"):
        _check_finite(config.get(section), (section,))
    _check_model_section(config.get("model", {}), "model")
    for name, sw in config.get("sweeps", {}).items():
        _check_sweep(config, name, sw)
    for name in config.get("sweeps", {}):
        check_curves(config, name)
    known = set(figure_names) if figure_names is not None else None
    registry = figure_names if isinstance(figure_names, Mapping) else None
    for fid, fig in config.get("figures", {}).items():
        if fid in WORKFLOW_FIGURES:
            raise ConfigError(f"config error: figures.{fid}: the name is taken by an output of the "
                              f"reproduction study (results/figures/{fid}.png); allowed: a name "
                              f"other than {', '.join(WORKFLOW_FIGURES)}")
        plot = fig.get("plot") or fid
        if known is not None and plot not in known:
            raise ConfigError(f"config error: figures.{fid}.plot = {plot!r}; allowed: one of "
                              f"{', '.join(sorted(known))}")
        for role, sname in fig.get("sweeps", {}).items():
            if sname not in config.get("sweeps", {}):
                raise ConfigError(f"config error: figures.{fid}.sweeps.{role} = {sname!r}; "
                                  "allowed: one of the sweeps "
                                  f"{', '.join(sorted(config.get('sweeps', {})))}")
        if registry is not None:
            check_figure(config, fid, fig, registry[plot], resolve_sweep)
        check_figure_values(config, fid, fig)
    _check_reproduction(config.get("reproduction"))
    anim = config.get("animation", {})
    if anim.get("enabled", False):
        why = animation_problem(int(anim.get("n_leaps", 6)), int(anim.get("frames_per_leap", 24)),
                                int(anim.get("dpi", 80)), ("animation.n_leaps",
                                                           "animation.frames_per_leap",
                                                           "animation.dpi"))
        if why:  # every frame is held in memory until the GIF is written
            raise ConfigError(f"config error: animation: {why}")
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
        workflow_config(copy.deepcopy(section))
    except (ValueError, TypeError, KeyError) as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        msg = msg[len("config "):] if msg.startswith("config ") else f"reproduction: {msg}"
        raise ConfigError(f"config error: {msg}") from None


#: option names whose value may be +inf (dsac.params: ``allow_inf``), e.g. blocked_depth
_INF_OK = frozenset(name for name, spec in OPTION_PARAMS.items() if spec.allow_inf)


#: the longest sweep or figure name: its files (``<name>.nc``, ``<id>.png``, a temporary, a log)
#: must fit in a file name of 255 bytes, the limit of most filesystems
MAX_NAME = 200


def _check_names(config: dict) -> None:
    """Sweep and figure names, and the animation's file name, fit in a file name."""
    for section in ("sweeps", "figures"):
        for name in config.get(section, {}):
            if len(os.fsencode(name)) > MAX_NAME:
                raise ConfigError(f"config error: {section}.{short(name)[1:-1][:40]}...: the name "
                                  f"is {len(os.fsencode(name))} bytes long; allowed: at most "
                                  f"{MAX_NAME} (its files must fit in a file name of 255 bytes)")
    filename = str(config.get("animation", {}).get("filename", ""))
    if len(os.fsencode(filename)) > 255:
        raise ConfigError(f"config error: animation.filename = {short(filename)}: "
                          f"{len(os.fsencode(filename))} bytes; allowed: at most 255 (a file name)")


def _text_problem(text: str) -> str | None:
    """What NetCDF cannot store in ``text`` (an attribute is a C string in UTF-8), or None."""
    if "\0" in text:
        return "text without NUL characters (NetCDF cannot store them)"
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return "valid Unicode text (a lone surrogate cannot be written as UTF-8)"
    return None


def _check_text(node: Any, path: tuple) -> None:
    """Every string of the config, keys included, can be stored in a NetCDF attribute: a
    sweep's description becomes its files' ``summary``, and a NUL is stripped on write, so the
    file would never match its checksum and every rerun would fail the merge again."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(
        node, list) else ()
    for k, v in items:
        where = (*path, k)
        why = _text_problem(k) if isinstance(k, str) else None
        if why:
            raise ConfigError(f"config error: {key_path(path)}: the key {short(k)}; allowed: {why}")
        why = _text_problem(v) if isinstance(v, str) else None
        if why:
            raise ConfigError(f"config error: {key_path(where)} = {short(v)}; allowed: {why}")
        _check_text(v, where)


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
        raise ConfigError(f"config error: {key_path(path)} = {short(node)}; allowed: a finite "
                          "number")


def _check_omega_gamma(label: str, omega: float, physical: dict | None) -> None:
    """omega [rad/s] must give gamma = g/(d_wall omega^2) inside gamma's range."""
    phys = Physical(**_given(physical))
    spec = MODEL_PARAMS["gamma"]
    gamma = gamma_from_omega(omega, phys.g, phys.d_wall)  # +inf where d_wall omega^2 underflows
    try:
        spec.check(gamma)
    except ParameterError:
        w_min = omega_from_gamma(spec.hi, phys.g, phys.d_wall)
        raise ConfigError(f"config error: {label} gives gamma = g/(d_wall omega^2) = {gamma:.4g}; "
                          f"allowed: gamma in {spec.range_text()}, i.e. omega >= {w_min:.4g} rad/s "
                          f"(g = {phys.g:g}, d_wall = {phys.d_wall:g})") from None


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
            raise ConfigError(f"config error: {where}.{k} = {short(v)}; allowed: "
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
            raise ConfigError(f"config error: {where}.options.{k} = {short(v)}; allowed: "
                              f"{spec.range_text()}") from None
    for k, v in _given(model.get("physical", {})).items():
        spec = PHYSICAL_PARAMS.get(k)
        if spec is None:
            continue
        try:
            spec.check(v)
        except ParameterError:
            raise ConfigError(f"config error: {where}.physical.{k} = {short(v)}; allowed: "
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
            raise ConfigError(f"config error: {where}.reading.wall_gap = {short(gap)}; allowed: "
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
        raise ConfigError(f"config error: {where}.grid = {short(sw.get('grid'))}; allowed: at "
                          f"least one axis over {', '.join(GRID_PARAMS)}")
    if "omega" in grid and "gamma" in grid:
        raise ConfigError(f"config error: {where}.grid.gamma: allowed: a grid over omega or gamma, "
                          "not both")
    lengths = {}
    for dim, ax in grid.items():
        both = [k for k in ("start", "stop", "num") if ax.get(k) is not None]
        if ax.get("values") is not None and both:
            raise ConfigError(f"config error: {where}.grid.{dim} = {short(_given(ax))}; allowed: "
                              "either values or start, stop and num, not both")
        try:
            lengths[dim] = axis_length(ax)
        except ConfigError as e:
            raise ConfigError(f"config error: {where}.grid.{dim} {e}") from None
    # the sizes from the counts, before any axis is built
    merged = resolve_sweep(config, name)
    _check_model_section(merged, where)  # its options, reading, physical set (the sizes read them)
    an = merged["analysis"]
    if not any(an.get(a) for a in ANALYSES):
        raise ConfigError(f"config error: {where}.analysis = {short(sw.get('analysis'))}; "
                          f"allowed: at least one of {', '.join(ANALYSES)}")
    outer = next(iter(grid))
    n_outer = lengths[outer]
    if sw.get("shards", 1) > n_outer:
        raise ConfigError(f"config error: {where}.shards = {sw['shards']}; allowed: 1 to {n_outer} "
                          f"(shards split the outer dimension {outer!r}, which has {n_outer} "
                          "values)")
    shard, total = shard_nbytes(merged)
    if shard > MAX_SHARD_BYTES or total > MAX_SWEEP_BYTES:
        raise ConfigError(
            f"config error: {where}.shards = {merged['shards']}: one shard would hold "
            f"{shard / 2**20:.4g} MiB and the merged sweep {total / 2**20:.4g} MiB of results "
            f"({' x '.join(f'{n} {d}' for d, n in lengths.items())} cells); allowed: at most "
            f"{MAX_SHARD_BYTES / 2**20:g} MiB per shard and {MAX_SWEEP_BYTES / 2**20:g} MiB per "
            "sweep (more shards, a smaller grid, or fewer maps, frequencies or trajectory "
            "samples)")
    for dim, ax in grid.items():
        try:
            vals = axis_values(ax)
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
        vals = axis_values(grid["omega"])
        _check_omega_gamma(f"{where}.grid.omega (min) = {float(np.min(vals)):g}", np.min(vals),
                           physical)
    fixed = _given(sw.get("fixed", {}))
    _check_params(fixed, f"{where}.fixed")
    if "omega" in fixed:
        _check_omega_gamma(f"{where}.fixed.omega = {fixed['omega']:g}", fixed["omega"], physical)
    clash = [k for k in fixed if k in grid or (k in ("omega", "gamma") and
                                               ({"omega", "gamma"} & set(grid)))]
    if clash:
        raise ConfigError(f"config error: {where}.fixed.{clash[0]} = {short(fixed[clash[0]])}; "
                          "allowed: a parameter that is not also on the grid")
    spec = an.get("spectrum")
    if spec and spec["f_max"] > spec["samples_per_drive_period"] / 2:
        raise ConfigError(f"config error: {where}.analysis.spectrum.f_max = "
                          f"{short(spec['f_max'])}; allowed: at most the Nyquist frequency "
                          "samples_per_drive_period / 2 = "
                          f"{spec['samples_per_drive_period'] / 2:g} (above it the stored PSD "
                          "would be NaN)")
    cont = an.get("continuation")
    if cont:
        _check_continuation_param(where, cont["param"], grid, fixed)
        p = cont["param"]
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
        floor = continuation_tol_floor(cont["start"], cont["stop"])
        if not cont["tol"] >= floor:  # below it the bisection cannot shrink the bracket
            raise ConfigError(f"config error: {where}.analysis.continuation.tol = "
                              f"{short(cont['tol'])}; allowed: >= {floor:.3g} (1e-12 x max(1, "
                              "|start|, |stop|))")


#: omega [rad/s] and gamma are one parameter: gamma = g / (d_wall omega^2)
_SAME = {"omega": ("omega", "gamma"), "gamma": ("gamma", "omega")}


def _check_continuation_param(where: str, p: str, grid: dict, fixed: dict) -> None:
    """The continuation's parameter is neither on the grid nor in the sweep's ``fixed`` (nor
    is its twin omega/gamma): the continuation sets it in every cell, so a grid over it (every
    cell would follow the same branch) or a fixed value of it contradicts it."""
    same = _SAME.get(p, (p,))
    on_grid = [q for q in same if q in grid]
    if on_grid:
        allowed = [q for q in GRID_PARAMS if not set(_SAME.get(q, (q,))) & set(grid)]
        why = "" if on_grid[0] == p else (f" (the grid's {on_grid[0]} sets {p}: gamma = "
                                          "g/(d_wall omega^2); every cell would hold the same "
                                          "boundaries)")
        raise ConfigError(f"config error: {where}.analysis.continuation.param = {p!r}; allowed: "
                          f"a parameter that is not on the grid, one of {', '.join(allowed)}{why}")
    in_fixed = [q for q in same if q in fixed]
    if in_fixed:
        raise ConfigError(f"config error: {where}.fixed.{in_fixed[0]} = "
                          f"{short(fixed[in_fixed[0]])}; allowed: no fixed value of {p}, which "
                          f"analysis.continuation varies from start to stop")


def resolve_sweep(config: dict, name: str) -> dict:
    """One sweep with the config's ``model`` defaults merged in (a self-contained plain dict).

    Keys: ``name``, ``description``, ``grid`` (ordered), ``fixed`` (model ``params`` overridden by
    the sweep's ``fixed``), ``reading``, ``release``, ``jacobian``, ``options``, ``physical``,
    ``analysis`` (only the analyses asked for, defaults filled), ``shards``,
    ``on_cell_error``.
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
    out = {
        "name": name,
        "description": sw.get("description", ""),
        "grid": {k: _given(v) for k, v in grid.items()},
        "fixed": fixed,
        "reading": reading,
        "release": sw.get("release") or model.get("release", "paper"),
        "jacobian": sw.get("jacobian") or model.get("jacobian", "exact"),
        "options": options,
        "physical": physical,
        "analysis": analysis,
        "shards": int(sw.get("shards", 1)),
        "on_cell_error": sw.get("on_cell_error", "fail"),
    }
    if config.get("preset"):  # the paper's values through a named fit's scales
        out = preset_sweep(out, own, get_preset(config["preset"]), sw.get("release"))
    return out


def resolve_curves(config: dict, name: str) -> dict:
    """The resolved sweep (:func:`resolve_sweep`) with ``curves``: the section's
    settings, defaults filled, ``params`` and ``bounds`` resolved (a grid axis is bounded by
    the grid's range unless ``bounds`` says otherwise; another parameter by its own range)."""
    sweep = resolve_sweep(config, name)
    sw = config["sweeps"][name]
    cfg = {**CURVES_DEFAULTS, **library_defaults(), **(sw.get("curves") or {})}
    params = curve_params(sw)
    bounds = resolved_bounds(sw, params)
    seeds = {"from": [], "continuation": None, **(cfg.get("seeds") or {})}
    sweep["curves"] = {**cfg, "params": params, "bounds": bounds, "kinds": list(cfg["kinds"]),
                       "seeds": seeds}
    return sweep
