"""Parameter sweeps: a config's grid, cut into shards, each cell analysed, merged into NetCDF.

A *sweep* (one entry of the workflow's ``config/config.yaml``, see
``workflow/schemas/config.schema.yaml`` and ``config/README.md``) is a grid over some model
parameters (``A``, ``omega`` or ``gamma``, ``l_s``, ...), the fixed rest, a model reading and
release rule, solver options, the analyses to run in every grid cell, and a shard count.
The data flow, one module each:

* :mod:`.config` -- :func:`check_config` validates the whole config (:mod:`.schema`: the JSON
  schema, defaults filled, one-line :class:`ConfigError`); :func:`resolve_sweep` gives one
  sweep as a self-contained plain dict.
* :mod:`.grid` -- :func:`grid_coords`, :func:`shard_indices` (contiguous blocks of the outer
  dimension), :func:`base_model` / :func:`cell_model`, :func:`shard_nbytes`.
* :mod:`.cells` -- :data:`REGISTRY` of the per-cell analyses (classify, orbit, climb, spectrum,
  trajectory, continuation): each one's defaults, :class:`Var` variables, dims and compute
  function; :func:`variables` of a sweep, :func:`analyse_cell`.
* :mod:`.shard` -- :func:`run_shard`: one shard -> an ``xarray.Dataset`` with CF attributes
  and the global attributes the merge checks (:func:`sweep_fingerprint`).
* :mod:`.studyfile` -- :func:`study_config`: a user's study file over the defaults (what
  ``dsac study`` runs), :func:`generic_figures` for its sweeps when it names none.
* :mod:`.figcheck` -- each figure's options and sweeps against what its function reads.
* :mod:`.report` -- :func:`~.report.key_numbers_rst`, the report's front page from the
  reproduction study's claim rows (rule ``key_numbers``); imported on its own.
* :mod:`.jobs` -- :func:`~.jobs.job`, the frame of a workflow script (its log, signals, an
  OSError as one line, ending with the Snakemake that started it); imported on its own.
* :mod:`.merge` -- :func:`merge_shards` (:class:`MergeError` on a gap, a duplicate or
  disagreeing shards; :class:`StaleShardError` on a shard the config did not make),
  :func:`stale_shards`, :func:`open_shards`.

Files are written and read by :mod:`dsac.io` (atomic NetCDF with checksums).
"""

from .cells import (
    ANALYSES,
    ANALYSIS_DEFAULTS,
    BOUNDARY_DIRECTIONS,
    BOUNDARY_KINDS,
    CELL_STATUSES,
    FIXED_POINT_CODES,
    ORBIT_STATUSES,
    REGISTRY,
    CellAnalysis,
    Dim,
    Var,
    analyse_cell,
    cell_analysis,
    extra_dims,
    spectrum_freqs,
    variables,
)
from .config import MAX_SHARD_BYTES, MAX_SWEEP_BYTES, check_config, resolve_sweep
from .grid import (
    GRID_PARAMS,
    axis_values,
    base_model,
    cell_model,
    grid_coords,
    map_dim,
    shard_indices,
    shard_nbytes,
)
from .merge import (
    MERGE_KEYS,
    MergeError,
    StaleShardError,
    merge_shards,
    open_shards,
    stale_shards,
)
from .schema import ConfigError, load_yaml, table_defaults
from .shard import global_attrs, run_shard, sweep_fingerprint
from .studyfile import generic_figures, study_config

__all__ = [
    "ConfigError", "check_config", "resolve_sweep", "table_defaults", "load_yaml",
    "MAX_SHARD_BYTES",
    "MAX_SWEEP_BYTES",
    "GRID_PARAMS", "axis_values", "grid_coords", "shard_indices", "base_model", "cell_model",
    "map_dim", "shard_nbytes",
    "REGISTRY", "CellAnalysis", "cell_analysis", "Var", "Dim", "ANALYSES", "ANALYSIS_DEFAULTS",
    "CELL_STATUSES", "FIXED_POINT_CODES", "BOUNDARY_KINDS", "BOUNDARY_DIRECTIONS",
    "ORBIT_STATUSES", "variables", "extra_dims", "analyse_cell", "spectrum_freqs",
    "run_shard", "global_attrs", "sweep_fingerprint",
    "MergeError", "StaleShardError", "MERGE_KEYS", "merge_shards", "stale_shards", "open_shards",
    "study_config", "generic_figures",
]
