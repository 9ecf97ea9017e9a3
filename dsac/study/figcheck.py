"""The figures of a workflow config against the sweeps they read, on load (before any job).

:func:`check_figure`: a figure's options against its function's keyword parameters, its roles
against the function's ``needs`` (:class:`dsac.plots.registry.Needs`: the analyses, the number
and names of the grid's axes) and its own ``check`` of options against sweeps (e.g. a regime
map's axes and boundary sweep); :func:`check_figure_values`: the grid values a figure selects
are values of its sweep's grid. Each failure is a one-line :class:`~.schema.ConfigError` naming
the figure, the role, the sweep and what is allowed.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

from ..plots.panels import match_value, values_text
from ..plots.registry import Needs
from .cells import ANALYSES
from .curves import curve_params
from .grid import axis_values
from .schema import ConfigError, short
from .schema import given as _given


def check_figure_values(config: dict, fid: str, fig: dict) -> None:
    """A figure's ``value`` / ``values`` (and a ``closeup`` list) are values of the grid of the
    one sweep it reads (its first dimension, the one the figure selects along), to
    dsac.plots.panels.VALUE_RTOL: a value not in the sweep is an error here, at load, instead
    of the nearest cell drawn in silence (or an error in the plot job)."""
    opts = fig.get("options") or {}
    roles = fig.get("sweeps") or {}
    close = opts.get("closeup")
    if len(roles) != 1 or (opts.get("value") is None and opts.get("values") is None
                           and not isinstance(close, list)):
        return  # no values to check, or a figure of several sweeps (checked when it is drawn)
    (sname,) = roles.values()
    grid = _given(config["sweeps"][sname].get("grid", {}))
    dim = next(iter(grid))
    axis = axis_values(grid[dim])
    where = f"figures.{fid}.options"
    listed = [("value", opts["value"])] if opts.get("value") is not None else []
    vals = opts.get("values")
    if vals is not None:
        if not isinstance(vals, list):
            raise ConfigError(f"config error: {where}.values = {short(vals)}; allowed: a list of "
                              f"values of sweeps.{sname}.grid.{dim}: {values_text(axis)}")
        listed += [(f"values[{i}]", v) for i, v in enumerate(vals)]
    shown = (f"{where}.values", vals) if vals is not None else (f"sweeps.{sname}.grid.{dim}", axis)
    checks = [(key, v, (f"sweeps.{sname}.grid.{dim}", axis)) for key, v in listed]
    if isinstance(close, list):  # the rows with a close-up: values shown
        checks += [(f"closeup[{i}]", v, shown) for i, v in enumerate(close)]
    for key, v, (of, allowed) in checks:
        number = isinstance(v, int | float) and not isinstance(v, bool)
        if not number or match_value(allowed, v) is None:
            raise ConfigError(f"config error: {where}.{key} = {short(v)}; allowed: a value of "
                              f"{of}: {values_text(allowed)}")


def check_figure(config: dict, fid: str, fig: dict, fn: Callable[..., Any],
                 resolve_sweep: Callable[[dict, str], dict]) -> None:
    """A figure's options against its function's keyword parameters, its roles and the data
    of the sweeps bound to them against what it reads (the function's ``needs``, role ->
    ``dsac.plots.registry.Needs``) and the function's own ``check`` (given the sweeps
    resolved by ``resolve_sweep``): on load, not in the plot job after every sweep has run."""
    where = f"figures.{fid}"
    params = list(inspect.signature(fn).parameters.values())[1:]  # the first: the data
    if not any(p.kind is p.VAR_KEYWORD for p in params):
        names = [p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
        for k in fig.get("options", {}):
            if k not in names:
                raise ConfigError(f"config error: {where}.options.{k}: unknown option; allowed: "
                                  f"{', '.join(names) or f'none ({fn.__name__} takes no options)'}")
    needs = getattr(fn, "needs", None)
    if needs is None:
        return
    bound = fig.get("sweeps", {})
    for role in bound:
        if role not in needs:
            raise ConfigError(f"config error: {where}.sweeps.{role}: unknown role; allowed: "
                              f"{', '.join(needs) or 'none'} (the datasets {fn.__name__} reads)")
    for role, need in needs.items():
        if role not in bound:
            if need.optional:
                continue
            raise ConfigError(f"config error: {where}.sweeps.{role} is missing; it is required "
                              f"({fn.__name__} reads a sweep as {role!r})")
        name = bound[role]
        sw = config["sweeps"][name]
        label = f"config error: {where}.sweeps.{role} = {name!r}"
        if need.curves:  # the sweep's curves file, not its cells
            if not sw.get("curves"):
                raise ConfigError(f"{label}: the sweep has no curves section; allowed: a sweep "
                                  f"with curves ({fn.__name__} reads its curves file)")
            continue
        have = [a for a in ANALYSES if (sw.get("analysis") or {}).get(a)]
        missing = [a for a in need.analyses if a not in have]
        if missing:
            raise ConfigError(f"{label}: the sweep runs no {', '.join(missing)} analysis; "
                              f"allowed: a sweep with {', '.join(need.analyses)} "
                              f"({fn.__name__} reads their variables)")
        dims = list(_given(sw.get("grid", {})))
        if need.ndim is not None and len(dims) != need.ndim:
            raise ConfigError(f"{label}: the sweep's grid is over {', '.join(dims)}; allowed: a "
                              f"grid over {need.ndim} parameter{'s' if need.ndim > 1 else ''}"
                              + (f" of {', '.join(need.dims)}" if need.dims else ""))
        if need.dims is not None and not set(dims) <= set(need.dims):
            raise ConfigError(f"{label}: the sweep's grid is over {', '.join(dims)}; allowed: a "
                              f"grid over {' or '.join(need.dims)}")
    check = getattr(fn, "check", None)
    if check is not None:  # the function's own cross-check of its options against its sweeps
        sweeps = {}
        for role, name in bound.items():
            sweeps[role] = resolve_sweep(config, name)
            sweeps[role]["axes"] = {d: axis_values(a) for d, a in sweeps[role]["grid"].items()}
            if needs.get(role, Needs()).curves:  # the plane of its curves
                sweeps[role]["curve_params"] = curve_params(config["sweeps"][name])
        why = check(sweeps, fig.get("options") or {})
        if why:
            raise ConfigError(f"config error: {where}.{why}")


__all__ = ["check_figure", "check_figure_values"]
