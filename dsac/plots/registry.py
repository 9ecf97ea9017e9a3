"""The registry of workflow figures: what each figure function reads, and the drawing of one.

A figure function takes ``data`` (role -> ``xarray.Dataset`` opened by
:func:`dsac.io.open_results`; the roles are the figure's ``sweeps`` in the config) and keyword
options, and returns a ``matplotlib.figure.Figure``. ``@figure(role=Needs(...))`` registers it
in :data:`FIGURES` under its name, with what it reads from the sweep of each role (checked
against the config on load, with its keyword options, by :func:`dsac.study.check_config`) and,
optionally, a ``check`` of its options against those sweeps (e.g. the axes a regime map is
drawn over must be axes of its sweep). :func:`draw` looks a figure up and writes PNG and PDF
atomically (:func:`dsac.plots.style.save`).

The generic figures (:mod:`dsac.plots.generic`) and the paper's (:mod:`dsac.plots.paper`)
share this registry; ``dsac.plots.paper.FIGURES`` holds both.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .panels import FigureValueError
from .style import paper_style, save

#: figure id -> function(data, **options) -> matplotlib Figure
FIGURES: dict[str, Callable[..., Any]] = {}


@dataclass(frozen=True)
class Needs:
    """What a figure reads from the sweep bound to one of its roles (``figures.<id>.sweeps``):
    the per-cell analyses whose variables it reads, the number of grid dimensions and the
    dimensions allowed (None: any). ``optional``: the role may be left out. ``curves``: the
    role reads the sweep's bifurcation curves (its ``curves`` section, the file
    ``results/sweeps/<sweep>.curves.nc``) instead of its cells."""

    analyses: tuple[str, ...] = ()
    ndim: int | None = 1
    dims: tuple[str, ...] | None = None
    optional: bool = False
    curves: bool = False


#: ``check(sweeps, options) -> problem or None``: ``sweeps`` role -> resolved sweep
#: (:func:`dsac.study.resolve_sweep`, plus ``axes``: grid dimension -> its values), ``options``
#: the figure's options as configured
Check = Callable[[dict[str, dict], dict[str, Any]], "str | None"]


def figure(check: Check | None = None,
           **needs: Needs) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Register a figure function under its name; ``needs``: role -> :class:`Needs` (stored as
    the function's ``needs``); ``check``: a cross-check of its options against its sweeps
    (stored as ``check``), both run on load."""

    def register(fn: Callable[..., Any]) -> Callable[..., Any]:
        fn.needs = dict(needs)  # type: ignore[attr-defined]
        fn.check = check  # type: ignore[attr-defined]
        FIGURES[fn.__name__] = fn
        return fn

    return register


def draw(figure_id: str, data: dict[str, Any], options: dict[str, Any] | None = None,
         plot: str | None = None, png: str | os.PathLike | None = None,
         pdf: str | os.PathLike | None = None):
    """Draw figure ``plot`` (default ``figure_id``) of the registry and save it."""
    name = plot or figure_id
    if name not in FIGURES:
        raise KeyError(f"figure {name!r} is not registered; known: {', '.join(sorted(FIGURES))}")
    with paper_style() as plt:
        try:
            fig = FIGURES[name](data, **(options or {}))
        except FigureValueError as e:  # one line: the figure, the value, the available ones
            raise FigureValueError(f"figure {figure_id}: {e}") from None
        save(fig, png, pdf)
        plt.close(fig)
    return fig


__all__ = ["FIGURES", "Needs", "Check", "figure", "draw"]
