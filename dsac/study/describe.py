"""A sweep in words: its axes and what it holds fixed, with units, for captions and titles.

:func:`sweep_summary` is what the report's figure captions print under each figure (rule
``plot_<figure>`` passes it as a param, so the caption names the grid the figure was drawn from
whatever config ran); :func:`held_fixed` is the part a figure's title needs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..params import MODEL_PARAMS, PHYSICAL_PARAMS
from ..plots.style import unit_text
from .grid import grid_coords

#: at most this many values of an axis are listed one by one; longer axes print as a range
LISTED_VALUES = 6


def unit_of(name: str) -> str:
    """The parameter table's unit of a grid or fixed parameter, as a caption prints it
    (:func:`dsac.plots.style.unit_text`, as the figures' titles: ``""`` for a ratio)."""
    spec = MODEL_PARAMS.get(name) or PHYSICAL_PARAMS.get(name)
    return unit_text(spec.unit if spec is not None else "1")


def _num(v: float) -> str:
    return f"{float(v):.4g}"


def _with_unit(text: str, name: str) -> str:
    unit = unit_of(name)
    return f"{text} {unit}" if unit else text


def axis_text(name: str, values: np.ndarray) -> str:
    """One axis: ``omega = 30, 50 rad/s`` or ``A = 0.6-1.2 rad (4 values)``."""
    vals = np.asarray(values, dtype=float)
    if vals.size <= LISTED_VALUES:
        return _with_unit(f"{name} = " + ", ".join(_num(v) for v in vals), name)
    span = _with_unit(f"{name} = {_num(vals.min())}–{_num(vals.max())}", name)
    return f"{span} ({vals.size} values)"


def held_fixed(sweep: dict[str, Any]) -> str:
    """The parameters a resolved sweep holds fixed, in the parameter table's order:
    ``A = 0.8 rad, l_s = 0.8, ...`` (a swept parameter is left out)."""
    fixed = {k: v for k, v in sweep.get("fixed", {}).items() if k not in sweep["grid"]}
    order = [*MODEL_PARAMS, "omega"]
    names = sorted(fixed, key=lambda k: order.index(k) if k in order else len(order))
    return ", ".join(_with_unit(f"{k} = {_num(fixed[k])}", k) for k in names)


def sweep_summary(sweep: dict[str, Any]) -> str:
    """One line on a resolved sweep (:func:`dsac.study.resolve_sweep`): its name, its axes in
    the grid's order, what it holds fixed, and the release rule."""
    axes = "; ".join(axis_text(k, v) for k, v in grid_coords(sweep).items())
    fixed = held_fixed(sweep)
    out = f"sweep {sweep['name']}: {axes}"
    if fixed:
        out += f"; fixed {fixed}"
    return out + f"; release rule {sweep['release']}"
