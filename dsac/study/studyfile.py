"""A user's study file over the defaults: the config ``dsac study`` runs in the study's folder.

A study file holds only what differs from the defaults (the schema's, i.e. Table I, the default
reading and release, the solver options): a file with just a ``sweeps:`` section is a study.
Unlike ``snakemake --configfile``, nothing of the paper's ``config/config.yaml`` comes along:

* ``sweeps`` -- required, at least one;
* ``figures`` -- absent: each sweep gets the generic figure that fits it
  (:func:`generic_figures`: 2 axes and ``classify`` -> a regime map, with the boundary of a
  continuation sweep over the same plane; 1 axis -> a bifurcation diagram (``orbit``) and a
  climb rate (``climb``); 1 axis with trajectory, orbit and spectrum -> phase portraits);
  ``figures: {}`` draws none;
* ``animation`` -- absent: not made;
* ``reproduction`` -- absent: not run (the Snakefile's ``all`` includes it only when the
  config has the section).

:func:`study_config` validates the whole file (:func:`~.config.check_config`: the schema and
every cross-check) before anything runs; every problem is one :class:`~.schema.ConfigError` line.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .config import check_config, resolve_sweep
from .curves import curve_params
from .grid import axis_values
from .schema import ConfigError, load_yaml, validate

#: the first line of a config written by ``dsac study`` (a folder whose config/config.yaml
#: does not start with it is not overwritten)
MARK = "# written by dsac study"
#: the most rows of the generic phase portraits of a 1-D sweep (evenly spread over its grid)
MAX_PORTRAITS = 6


def _boundary_for(config: dict, dims: list[str]) -> str | None:
    """A 1-D sweep whose continuation traces a boundary in the plane ``dims``: its grid over
    one of them, its continuation along the other."""
    for name, sw in config["sweeps"].items():
        cont = (sw.get("analysis") or {}).get("continuation")
        grid = [d for d, ax in (sw.get("grid") or {}).items() if ax is not None]
        if cont and len(grid) == 1:
            param = resolve_sweep(config, name)["analysis"]["continuation"]["param"]
            if {grid[0], param} == set(dims):
                return name
    return None


def generic_figures(config: dict) -> tuple[dict, list[str]]:
    """The generic figures that fit each sweep of a (validated) config, and one note per sweep
    that gets none (what it would need)."""
    figures: dict[str, dict] = {}
    notes = []
    for name in config["sweeps"]:
        sw = resolve_sweep(config, name)
        dims, an = list(sw["grid"]), sw["analysis"]
        got = []
        if len(dims) == 2 and "classify" in an:
            roles = {"map": name}
            b = _boundary_for(config, dims)
            if b is not None:
                roles["boundary"] = b
            if config["sweeps"][name].get("curves") and set(
                    curve_params(config["sweeps"][name])) == set(dims):
                roles["curves"] = name  # its own curves, over its plane
            got.append(("regime_map", {"plot": "regime_map", "sweeps": roles}))
        if len(dims) == 1 and "orbit" in an:
            got.append(("bifurcation", {"plot": "bifurcation_diagram", "sweeps": {"sweep": name}}))
        if len(dims) == 1 and "climb" in an:
            got.append(("climb_rate", {"plot": "climb_rate", "sweeps": {"sweep": name}}))
        if len(dims) == 1 and {"trajectory", "orbit", "spectrum"} <= set(an):
            vals = axis_values(sw["grid"][dims[0]])
            pick = np.unique(np.linspace(0, vals.size - 1, min(vals.size, MAX_PORTRAITS)).round())
            got.append(("phase_portraits", {"plot": "phase_portraits", "sweeps": {"cases": name},
                                            "options": {"points": [float(vals[int(i)])
                                                                   for i in pick]}}))
        for suffix, fig in got:
            figures[f"{name}_{suffix}"] = fig
        if not got and not _is_boundary(config, name):
            notes.append(f"sweep {name} ({len(dims)} axis{'es' if len(dims) > 1 else ''}: "
                         f"{', '.join(dims)}; analyses {', '.join(an)}) gets no generic figure: "
                         "a regime map needs 2 axes and classify; a bifurcation diagram 1 axis "
                         "and orbit; a climb rate 1 axis and climb")
    return figures, notes


def _is_boundary(config: dict, name: str) -> bool:
    """Sweep ``name`` is the boundary of a 2-D classified sweep's regime map."""
    for other, sw in config["sweeps"].items():
        dims = [d for d, ax in (sw.get("grid") or {}).items() if ax is not None]
        an = sw.get("analysis") or {}
        if other != name and len(dims) == 2 and an.get("classify") and \
                _boundary_for(config, dims) == name:
            return True
    return False


def study_config(path: str | os.PathLike, schema: str | os.PathLike | dict,
                 figures: Mapping[str, Any]) -> tuple[dict, list[str]]:
    """The study file at ``path`` over the defaults, validated as a whole (``schema``, the
    figure registry ``figures``), ready to be written as the study folder's config; and the
    notes of :func:`generic_figures`. Raises :class:`ConfigError` (one line)."""
    user = load_yaml(path)
    if user is None:
        raise ConfigError(f"config error: {path} is empty; allowed: a mapping with at least a "
                          "sweeps section")
    if not isinstance(user, dict):
        raise ConfigError(f"config error: {path} holds a {type(user).__name__}; allowed: a "
                          "mapping of sections (model, sweeps, figures, animation, reproduction)")
    validate(copy.deepcopy(user), schema)  # an unknown key is named before a missing section
    if not user.get("sweeps"):
        raise ConfigError(f"config error: {path}: sweeps is missing or empty; allowed: at least "
                          "one sweep (config/README.md, section sweeps)")
    cfg = copy.deepcopy(user)
    cfg.setdefault("animation", {"enabled": False})
    notes: list[str] = []
    if "figures" not in user:
        # the sweeps checked first: the generic figures read their grids and analyses
        filled = check_config(copy.deepcopy({**cfg, "figures": {}}), schema, figures)
        cfg["figures"], notes = generic_figures(filled)
    out = check_config(cfg, schema, figures)
    if "reproduction" not in user:
        del out["reproduction"]  # filled by the schema; absent: the study does not run it
    return out, notes


__all__ = ["MARK", "MAX_PORTRAITS", "generic_figures", "study_config"]
