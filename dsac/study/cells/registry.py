"""The registry of the per-cell analyses and what runs them: :class:`Var`, :class:`Dim`,
:class:`CellAnalysis`, :func:`cell_analysis`, :func:`variables`, :func:`extra_dims`,
:func:`analyse_cell`; the cell statuses and the helpers the analyses share.

Every cell is a pure function of its parameters and the analysis settings; a numerical end is
its ``status``, an exception a fault :func:`analyse_cell` lets through to the cell runner
(:func:`dsac.study.run_shard`).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...params import STATUSES, Options

#: cell status codes (stored: only append): "analysis_error" a numerical failure (non-finite
#: state or estimate); :data:`LIMITS` numerical ends; "exception" an analysis raised (a software
#: fault), recorded under a sweep's ``on_cell_error: record`` only (else the shard fails)
CELL_STATUSES = ("ok", "analysis_error", "step_limit", "too_few_samples", "exception")
LIMITS = {"step_limit": "a stance used up its step budget (step_limit)",
          "too_few_samples": "too few samples for a spectrum (too_few_samples)"}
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


def defaults_of(function: Callable, *names: str) -> dict[str, Any]:
    """The defaults of ``function``'s parameters ``names``: the settings a cell analysis passes
    on to a library function default to that function's own (its signature is the one
    declaration; the CLI's flags read the same signatures)."""
    params = inspect.signature(function).parameters
    return {name: params[name].default for name in names}


def limit(out: dict[str, Any], analysis: str, status: str) -> None:
    """Record a numerical end of ``analysis``: the cell is not ok, ``cells_failed`` counts it."""
    if status in LIMITS:
        out["_limits"].append((status, f"{analysis}: {LIMITS[status]}"))


def code(names: Sequence[str], name: str, other: str | None = None) -> int:
    """The stored code of ``name`` in ``names`` (``other``'s if it is not there; else -1)."""
    if name in names:
        return names.index(name)
    return names.index(other) if other is not None else -1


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
    limits = out["_limits"]
    status = "analysis_error" if out["_errors"] else limits[0][0] if limits else "ok"
    out["status"] = CELL_STATUSES.index(status)
    return out
