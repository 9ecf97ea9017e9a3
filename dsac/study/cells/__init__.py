"""The analyses of one sweep cell: a registry, each entry its variables and its computation.

:data:`REGISTRY` maps an analysis name (a key of a sweep's ``analysis`` section) to a
:class:`CellAnalysis`: its defaults, the variables it stores (:class:`Var`: extra dims, dtype,
CF attributes, codes), the extra dimensions they use (:class:`Dim`) and the function that
computes them for one model. Entries run in registry order (the order the analysis modules are
imported below), which is also the order of the variables in a file. One module each:

* :mod:`.registry` -- :class:`Var`, :class:`Dim`, :class:`CellAnalysis`, the decorator
  :func:`cell_analysis`, :func:`variables` and :func:`extra_dims` of a sweep,
  :func:`analyse_cell`, the cell statuses (:data:`CELL_STATUSES`, :data:`ORBIT_STATUSES`).
* :mod:`.classify` -- fixed points P1 / P2 and the attractor's regime.
* :mod:`.orbit` -- the forward orbit at the section.
* :mod:`.climb` -- the average climb rate.
* :mod:`.spectrum` -- Welch PSD of theta(tau) on the attractor (:func:`spectrum_freqs`).
* :mod:`.trajectory` -- the sampled motion on the attractor.
* :mod:`.continuation` -- stability boundaries along one parameter.

Adding an analysis: one module here with one ``@cell_analysis`` function (its variables, dims
and defaults), imported below in its place in the run order, and its schema entry in
``workflow/schemas/config.schema.yaml`` (``$defs.<name>``, with the same defaults, and
``sweeps.<sweep>.analysis.<name>``; a test checks both).

Every cell is a pure function of its parameters and the analysis settings; a numerical end is
its ``status``, an exception a fault :func:`analyse_cell` lets through to the cell runner
(:func:`dsac.study.run_shard`). The one part of :mod:`dsac.study` calling the analysis layer.
"""

from __future__ import annotations

from typing import Any

# the analyses register in this order: the order they run in a cell and their variables' order
from . import classify, orbit, climb, spectrum, trajectory, continuation  # isort: skip
from .classify import FIXED_POINT_CODES
from .continuation import BOUNDARY_DIRECTIONS, BOUNDARY_KINDS
from .registry import (
    CELL_STATUSES,
    LIMITS,
    ORBIT_STATUSES,
    REGISTRY,
    CellAnalysis,
    Dim,
    Var,
    analyse_cell,
    cell_analysis,
    extra_dims,
    variables,
)
from .spectrum import spectrum_freqs

#: the analysis names, in the order they run in a cell
ANALYSES: tuple[str, ...] = tuple(REGISTRY)
#: defaults of each analysis: the library's own for the settings it passes on (mirrored in
#: workflow/schemas/config.schema.yaml; tests check both)
ANALYSIS_DEFAULTS: dict[str, dict[str, Any]] = {a.name: a.defaults for a in REGISTRY.values()}

__all__ = ["ANALYSES", "ANALYSIS_DEFAULTS", "BOUNDARY_DIRECTIONS", "BOUNDARY_KINDS",
           "CELL_STATUSES", "FIXED_POINT_CODES", "LIMITS", "ORBIT_STATUSES", "REGISTRY",
           "CellAnalysis", "Dim", "Var", "analyse_cell", "cell_analysis", "extra_dims",
           "variables", "spectrum_freqs", "classify", "orbit", "climb", "spectrum", "trajectory",
           "continuation"]
