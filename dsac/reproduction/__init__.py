"""The reproduction study (docs/REPRODUCTION.md): the paper's claims checked per model reading
and scale, and two analyses past the paper over Fig. 3's plane (friction demand, release rule);
the basin of attraction of the Table I gait is :func:`dsac.analysis.basin`, the study only runs
it.

Modules, each importing only those before it (and the layers below: dsac.params, dsac.model,
dsac.analysis; never the plots):

* :mod:`.claims`   -- the paper's claims (:data:`CLAIMS`, :data:`CLAIM_ROWS`), the verdicts
  (:data:`VERDICTS`), the row every check returns, how a classification reads in a row
* :mod:`.setups`   -- :class:`Setup` (a model reading plus a scale of the paper's A, omega), the
  two ways to vary l_s (:data:`LS_MODES`), the setups of the study, the ``"fit"`` scales
* :mod:`.cascades` -- the l_s cascade and doubling checks, the cascade along A (Feigenbaum)
* :mod:`.checks`   -- :func:`check_setup`: every claim of one setup, one row each
* :mod:`.tables`   -- rows as JSON, CSV and the generated Markdown; scores per setup
* :mod:`.search`   -- the search for the paper's model (docs/REPRODUCTION.md §6): its grid,
  the scoring rule, the table of every scored setup
* :mod:`.presets`  -- named presets (``paper_fit``: the search's best setup) for the command
  line and the config
* :mod:`.torus`    -- the torus test: periodic (locked) or quasi-periodic past a Neimark-Sacker
* :mod:`.neimark`  -- the Neimark-Sacker scan (every P1 branch, the P2 of every doubling, the
  criticality, the torus test)
* :mod:`.resonance` -- the 1:2 resonance of P1 and the P2's Neimark-Sacker next to it
* :mod:`.resonance_curves` -- the same 1:2 point read off the P1's doubling and Neimark-Sacker
  curves in (A, leg_com)
* :mod:`.analogue` -- the leg_com 0.55 torus at 47 and 55 rad/s, with the wall forces that
  make it inadmissible (its figure: :func:`dsac.plots.reproduction.fig_torus_analogue`)
* :mod:`.maps`     -- :func:`stability_maps`: friction demand and contact vs paper release
  across Fig. 3's (A, omega) plane
* :mod:`.workflow` -- the ``reproduction`` config section (:data:`WORKFLOW_DEFAULTS`,
  :func:`workflow_config`), its setups (:func:`setups_from_config`), the targets, the basin and
  maps of the config

Tables are plain lists of dicts, maps ``xarray.Dataset``; the figures of the study are in
:mod:`dsac.plots.reproduction`.
"""

from .cascades import cascade_along_A
from .checks import check_setup
from .claims import CLAIM_ROWS, CLAIMS, VERDICTS, claim_of
from .maps import CONTACT_VERDICTS, stability_maps
from .presets import PRESETS, Preset, PresetFamily, get_preset
from .search import search_setups, search_table
from .setups import (
    LS_MODES,
    OMEGA_TABLE_I,
    SCALES,
    TABLE_I,
    Setup,
    default_setups,
    fit_scale,
    ls_params,
    reading_setups,
    scale_setups,
)
from .tables import best_setups, dumps, markdown, read_csv, scores, write_csv
from .workflow import (
    WORKFLOW_DEFAULTS,
    WORKFLOW_FIGURES,
    basin_from_config,
    maps_from_config,
    setups_from_config,
    workflow_config,
    workflow_targets,
)

__all__ = [
    # claims
    "CLAIMS", "CLAIM_ROWS", "VERDICTS", "claim_of",
    # setups
    "Setup", "LS_MODES", "SCALES", "TABLE_I", "OMEGA_TABLE_I", "ls_params", "reading_setups",
    "scale_setups", "default_setups", "fit_scale",
    # checks
    "check_setup", "cascade_along_A",
    # tables
    "dumps", "write_csv", "read_csv", "scores", "best_setups", "markdown",
    # search, presets
    "search_setups", "search_table", "PRESETS", "Preset", "PresetFamily", "get_preset",
    # maps
    "CONTACT_VERDICTS", "stability_maps",
    # workflow
    "WORKFLOW_DEFAULTS", "WORKFLOW_FIGURES", "workflow_config", "setups_from_config",
    "workflow_targets",
    "basin_from_config", "maps_from_config",
]
