"""The workflow glue (workflow/rules/readings.smk, workflow/scripts/reproduction.py): the
``reproduction`` config section with its defaults, its setups, the study's targets, and the basin
and maps of that section."""

from __future__ import annotations

import copy
import math
from dataclasses import replace
from typing import Any

import numpy as np

from ..analysis import TABLE_I_GAIT, basin, preferred_p1
from ..io import cf_units
from ..params import D_WALL, OPTION_PARAMS, Reading
from .maps import stability_maps
from .presets import PRESETS
from .search import search_setups
from .setups import Setup, reading_setups, scale_setups

_BLOCKED_DEPTH = OPTION_PARAMS["blocked_depth"].default

#: defaults of ``config["reproduction"]``, the one place they are declared (the schema's
#: ``reproduction`` section describes the keys); a given key overrides (nested dicts merged)
WORKFLOW_DEFAULTS: dict[str, Any] = {
    "shards": 2,  # jobs the setups are split into
    "readings": "all",  # "all": the 16 readings + contact; "default": the default one
    "scales": True,  # also the scales of the paper's (A, omega) onto the model's
    "lifted": False,  # also the default reading and contact with blocked_depth = inf
    "search": False,  # also the search grid (dsac.reproduction.search) and the presets
    "neimark_sacker": False,  # also the Neimark-Sacker scan and the 1:2 resonance table
    "preset_figures": False,  # also the paper's figures under every preset (rules/preset.smk)
    "blocked_depth": _BLOCKED_DEPTH,  # docs/MODEL.md §7 (the bd=inf setups keep inf)
    "basin": {
        "theta": [-1.0, 0.2],
        "theta_dot": [-0.2, 1.1],
        "n_theta": 120,
        "n_theta_dot": 120,
        "n_max": 200,  # leaps at most per initial state
        "chunk": 10,  # leaps per Model.iterate call between convergence checks
        "radius": 0.05,  # converged: this close to the gait in its eigenbasis
        "blocked_depths": [_BLOCKED_DEPTH, math.inf],  # one panel each
    },
    "maps": {  # Fig. 3's ranges (config sweeps.stability_map), coarser
        "A": {"start": 0.05, "stop": 1.25, "num": 25},
        "omega": {"start": 5.0, "stop": 80.0, "num": 25},
    },
}
WORKFLOW_FIGURES = ("reproduction_readings", "reproduction_basin", "reproduction_friction_map",
                    "reproduction_contact_map")


def _number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and not math.isnan(v)


def _check_leaf(key: str, default, v) -> None:
    """A value of the default's kind: bool, integer >= 1 (counts), number, list of numbers."""
    if isinstance(default, bool):
        if not isinstance(v, bool):
            raise ValueError(f"config {key} = {v!r}: allowed: true or false")
    elif isinstance(default, int):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"config {key} = {v!r}: allowed: an integer >= 1")
    elif isinstance(default, float):
        if not _number(v):
            raise ValueError(f"config {key} = {v!r}: allowed: a number")
    elif isinstance(default, list | tuple):
        if not isinstance(v, list | tuple) or not all(_number(x) for x in v):
            raise ValueError(f"config {key} = {v!r}: allowed: a list of numbers")


def _merge(base: dict, over: dict, where: str) -> dict:
    """``over`` into ``base`` (in place), nested dicts merged, every key and leaf checked."""
    for k, v in over.items():
        if k not in base:
            raise ValueError(f"config {where}{k}: unknown key; allowed: {', '.join(base)}")
        if isinstance(base[k], dict):
            if not isinstance(v, dict):
                raise ValueError(f"config {where}{k} = {v!r}: expected a mapping")
            _merge(base[k], v, f"{where}{k}.")
        else:
            _check_leaf(f"{where}{k}", base[k], v)
            base[k] = copy.deepcopy(v)
    return base


def workflow_config(section: dict | None = None) -> dict[str, Any]:
    """:data:`WORKFLOW_DEFAULTS` updated with a ``reproduction`` config section (nested dicts
    merged); an unknown key or a bad ``readings``/``shards`` value raises ``ValueError``."""
    cfg = _merge(copy.deepcopy(WORKFLOW_DEFAULTS), section or {}, "reproduction.")
    if cfg["readings"] not in ("all", "default"):
        raise ValueError(f"config reproduction.readings = {cfg['readings']!r}: choose all or "
                         "default")
    if int(cfg["shards"]) < 1:
        raise ValueError(f"config reproduction.shards = {cfg['shards']!r}: must be >= 1")
    return cfg


def setups_from_config(section: dict | None = None) -> list[Setup]:
    """The setups of a ``reproduction`` config section (:func:`workflow_config`: ``readings``
    all|default, ``scales``, ``lifted``, ``search`` (the search grid, then every preset's
    setup), ``blocked_depth`` for every setup that does not lift it)."""
    cfg = workflow_config(section)
    out = (reading_setups(cfg["lifted"]) if cfg["readings"] == "all"
           else [Setup(Reading().label(), Reading())])
    if cfg["scales"]:
        out += scale_setups()
    if cfg["search"]:
        out += search_setups() + [p.setup for p in PRESETS.values()]
    bd = float(cfg["blocked_depth"])
    return [replace(s, blocked_depth=s.blocked_depth if math.isinf(s.blocked_depth) else bd)
            for s in out]


def workflow_targets(cfg: dict | None = None) -> list[str]:
    """Every output of the study (``cfg``: :func:`workflow_config`'s; None: the defaults'):
    what ``rule readings`` (and ``rule all``) request."""
    out = ["results/reproduction/readings.csv", "results/reproduction/readings.md",
           "results/reproduction/search.csv", "results/reproduction/search.md"]
    if cfg is not None and cfg["neimark_sacker"]:
        out += ["results/reproduction/neimark_sacker.csv",
                "results/reproduction/resonance_1to2.csv",
                "results/reproduction/resonance_curves.csv"]
        # with the scan, the torus it finds at leg_com 0.55 (dsac.reproduction.analogue)
        out += ["results/reproduction/torus.nc", "results/figures/reproduction_torus_analogue.png",
                "results/figures/reproduction_torus_analogue.pdf"]
    for f in WORKFLOW_FIGURES:
        out += [f"results/figures/{f}.png", f"results/figures/{f}.pdf"]
    return out


def basin_from_config(cfg: dict | None = None, setup: Setup | None = None):
    """The basin panels (:func:`dsac.analysis.basin`) of the ``reproduction.basin`` config: one
    Dataset per ``blocked_depth`` (default 0.1 and inf), concatenated along ``blocked_depth``."""
    import xarray as xr

    cfg = {**WORKFLOW_DEFAULTS["basin"], **(cfg or {})}
    su = setup or Setup(Reading().label(), Reading())
    th = np.linspace(*cfg["theta"], int(cfg["n_theta"]))
    td = np.linspace(*cfg["theta_dot"], int(cfg["n_theta_dot"]))
    panels = []
    depths = [float(x) for x in cfg["blocked_depths"]]
    for bd in depths:
        m = su.model(blocked_depth=bd)
        fp = preferred_p1(m, [TABLE_I_GAIT])
        if fp is None or not fp.stable:
            raise RuntimeError(f"basin: no stable period-1 gait at Table I ({su.name})")
        panels.append(basin(m, fp, th, td, int(cfg["n_max"]), int(cfg["chunk"]),
                            float(cfg["radius"])))
    ds = xr.concat(panels, dim="blocked_depth", combine_attrs="drop_conflicts")
    ds = ds.assign_coords(blocked_depth=("blocked_depth", np.array(depths), {
        "long_name": "how far the tip may move into the wall it leaves",
        **cf_units("d_wall", D_WALL)}))
    ds.attrs["leaps"] = int(sum(p.attrs["leaps"] for p in panels))
    return ds


def maps_from_config(cfg: dict | None = None, progress=None):
    """:func:`dsac.reproduction.maps.stability_maps` on the grid of the ``reproduction.maps``
    config section."""
    cfg = cfg or {}
    a, w = ({**WORKFLOW_DEFAULTS["maps"][k], **(cfg.get(k) or {})} for k in ("A", "omega"))
    return stability_maps(np.linspace(a["start"], a["stop"], int(a["num"])),
                          np.linspace(w["start"], w["stop"], int(w["num"])), progress=progress)


__all__ = ["WORKFLOW_DEFAULTS", "WORKFLOW_FIGURES", "workflow_config", "setups_from_config",
           "workflow_targets",
           "basin_from_config", "maps_from_config"]
