"""Parameter sweeps: a config's grid, cut into shards, each cell analysed, merged into NetCDF.

A *sweep* (one entry of the workflow's ``config/config.yaml``, see
``workflow/schemas/config.schema.yaml`` and ``config/README.md``) is a grid over some model
parameters (``A``, ``omega`` or ``gamma``, ``l_s``, ...), the fixed rest, a model reading and
release rule, solver options, the analyses to run in every grid cell, and a shard count.
The data flow, one module each:

* :mod:`.config` -- :func:`check_config` validates the whole config (:mod:`.schema`: the JSON
  schema, defaults filled, one-line :class:`ConfigError`); :func:`resolve_sweep` gives one
  sweep as a self-contained plain dict, :func:`resolve_curves` a sweep with its curves'
  settings.
* :mod:`.grid` -- :func:`grid_coords`, :func:`shard_indices` (contiguous blocks of the outer
  dimension), :func:`base_model` / :func:`cell_model`, :func:`shard_nbytes`,
  :func:`job_resources` (what a sweep's jobs ask the scheduler for).
* :mod:`.cells` -- :data:`REGISTRY` of the per-cell analyses (classify, orbit, climb, spectrum,
  trajectory, continuation): each one's defaults, :class:`Var` variables, dims and compute
  function; :func:`variables` of a sweep, :func:`analyse_cell`.
* :mod:`.shard` -- :func:`run_shard`: one shard -> an ``xarray.Dataset`` with CF attributes
  and the global attributes the merge checks (:func:`sweep_fingerprint`); the cell runner, the
  one place that catches an exception of a cell (:class:`CellFault`, ``on_cell_error``).
* :mod:`.curves` -- a sweep's ``curves`` section (checked by :func:`check_config`, resolved by
  :func:`resolve_curves`): :func:`run_curves` continues its bifurcation curves from their
  seeds into one ``xarray.Dataset`` (dims ``curve``, ``point``, ``special``; rule
  ``sweep_curves``); a fault in a continuation is a :class:`CurveFault`.
* :mod:`.studyfile` -- :func:`study_config`: a user's study file over the defaults (what
  ``dsac study`` runs), :func:`generic_figures` for its sweeps when it names none.
* :mod:`.figcheck` -- each figure's options and sweeps against what its function reads.
* :mod:`.preflight` -- :func:`~.preflight.workdir_problem`, what the Snakefile checks before
  Snakemake reads the config (one line, not a traceback); imported on its own.
* :mod:`.describe` -- :func:`~.describe.sweep_summary`, a sweep's axes and fixed parameters
  in words with units (the figure captions' "Data:" line); imported on its own.
* :mod:`.report` -- :func:`~.report.key_numbers_rst`, the report's front page from the
  reproduction study's claim rows (rule ``key_numbers``); imported on its own.
* :mod:`.jobs` -- :func:`~.jobs.job`, the frame of a workflow script (its log, signals, an
  OSError as one line, ending with the Snakemake that started it); imported on its own.
* :mod:`.folder` -- the folder of a ``dsac study``: what counts as one, one study at a time in
  it, Snakemake's lock left by a killed one, Snakemake ending with the command; imported on
  its own.
* :mod:`.merge` -- :func:`merge_shards` (:class:`MergeError` on a gap, a duplicate or
  disagreeing shards; :class:`StaleShardError` on a shard the config did not make),
  :func:`stale_shards`, :func:`open_shards`.

Files are written and read by :mod:`dsac.io` (atomic NetCDF with checksums).
"""

from importlib import import_module

#: the public names of each module (each imported on first use, PEP 562: a workflow job loads
#: the modules it runs, not the whole study)
_NAMES = {
    "config": ("check_config", "resolve_sweep", "resolve_curves", "MAX_SHARD_BYTES",
               "MAX_SWEEP_BYTES"),
    "schema": ("ConfigError", "table_defaults", "load_yaml"),
    "grid": ("GRID_PARAMS", "axis_values", "grid_coords", "shard_indices", "base_model",
             "cell_model", "map_dim", "shard_nbytes", "job_resources"),
    "cells": ("REGISTRY", "CellAnalysis", "cell_analysis", "Var", "Dim", "ANALYSES",
              "ANALYSIS_DEFAULTS", "CELL_STATUSES", "FIXED_POINT_CODES", "BOUNDARY_KINDS",
              "BOUNDARY_DIRECTIONS", "ORBIT_STATUSES", "variables", "extra_dims",
              "analyse_cell", "spectrum_freqs"),
    "shard": ("run_shard", "global_attrs", "sweep_fingerprint", "CellFault", "ON_CELL_ERROR"),
    "curves": ("run_curves", "curves_dataset", "CurveFault"),
    "merge": ("MergeError", "StaleShardError", "MERGE_KEYS", "merge_shards", "stale_shards",
              "open_shards", "untrusted_files"),
    "studyfile": ("study_config", "generic_figures"),
}
_MODULE_OF = {name: module for module, names in _NAMES.items() for name in names}

__all__ = list(_MODULE_OF)
#: every module of the package (``dsac.study.merge`` is an attribute before its first import too)
_MODULES = (*_NAMES, "describe", "figcheck", "folder", "jobs", "preflight", "report")


def __getattr__(name: str):
    if name in _MODULE_OF:
        globals()[name] = value = getattr(import_module(f".{_MODULE_OF[name]}", __name__), name)
        return value
    if name in _MODULES:
        return import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
