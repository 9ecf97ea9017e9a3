"""Figures for any sweep: a regime map over any two swept axes, a bifurcation diagram and a
climb rate over any one axis, phase plots + Poincaré points + spectra at any list of points.

Registered in :data:`dsac.plots.registry.FIGURES` under the names of :data:`GENERIC` (what
``dsac study`` draws for a sweep when the study file has no ``figures:`` section,
:func:`dsac.study.generic_figures`); the paper's Figs. 3, 4, 7, 8 (:mod:`dsac.plots.paper`)
are these drawings with the paper's axes and dressing. Axis labels carry units
(:func:`dsac.plots.style.axis_label`).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ..analysis.regimes import REGIME_COLOUR, REGIME_LABEL
from ..io import code
from .curves import CURVE_STYLE, draw_curves, off_curves
from .panels import FigureValueError, grid_dim, match_value, phase_spectra, values_text
from .registry import Needs, figure
from .style import (
    COL,
    SYMBOL,
    add_title,
    axis_label,
    edges,
    grid_axis,
    is_log,
    pyplot,
    value_label,
)

#: line style and legend text of each boundary kind a regime map draws
BOUNDARY_STYLE = {
    "period_doubling": ("-", "period doubling (continuation)"),
    "neimark_sacker": ("--", "Neimark-Sacker (continuation)"),
    "fold": (":", "fold (continuation)"),
}


def grid_dims(ds) -> list[str]:
    """The grid dimensions of a sweep, in the config's order."""
    return str(ds.attrs.get("grid_dims", " ".join(ds.dims))).split()


def map_axes(dims: list[str], x: str | None, y: str | None) -> tuple[str, str]:
    """The (x, y) axes of a regime map over a 2-D grid: by default x the second dimension and
    y the first (Fig. 3: grid A, omega -> omega across, A up)."""
    x = x or (dims[1] if y in (None, dims[0]) else dims[0])
    y = y or next(d for d in dims if d != x)
    return x, y


def _check_regime_map(sweeps: dict[str, dict], options: dict[str, Any]) -> str | None:
    """On load: ``x`` / ``y`` are the map sweep's axes, and a ``boundary`` sweep runs over one
    of them with its continuation along the other (else its lines would not lie in the map)."""
    dims = list(sweeps["map"]["grid"])
    for k in ("x", "y"):
        v = options.get(k)
        if v is not None and v not in dims:
            return f"options.{k} = {v!r}; allowed: an axis of sweep {sweeps['map']['name']}: " \
                   f"{', '.join(dims)}"
    if options.get("x") is not None and options.get("x") == options.get("y"):
        return f"options.y = {options['y']!r}; allowed: the other axis than x"
    c = sweeps.get("curves")
    if c is not None and set(c["curve_params"]) != set(dims):
        return (f"sweeps.curves = {c['name']!r}: its curves are over "
                f"{', '.join(c['curve_params'])}; allowed: curves over the map's plane "
                f"{', '.join(dims)}")
    b = sweeps.get("boundary")
    if b is not None:
        bdim = next(iter(b["grid"]))
        param = b["analysis"]["continuation"]["param"]
        if {bdim, param} != set(dims):
            return (f"sweeps.boundary = {b['name']!r}: its grid is over {bdim} and its "
                    f"continuation follows {param}; allowed: a grid over one of "
                    f"{', '.join(dims)} with the continuation along the other (the map's plane)")
    return None


def boundary_points(b, kind: str, directions=("loses_stability",)
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(grid value, boundary value) of the first boundary of ``kind`` crossed in one of
    ``directions``, one per cell of the boundary sweep that has one."""
    bdim = grid_dim(b)
    kinds = b.boundary_kind.values
    dirn = b.boundary_direction.values
    want = code(b.boundary_kind, kind)
    ways = [code(b.boundary_direction, d) for d in directions]
    xs, ys = [], []
    for i, v in enumerate(b[bdim].values):
        hit = np.nonzero((kinds[i] == want) & np.isin(dirn[i], ways))[0]
        if hit.size:
            xs.append(v)
            ys.append(float(b.boundary_value.values[i, hit[0]]))
    return np.asarray(xs), np.asarray(ys)


def _no_regime_label(ds, reg) -> str:
    """The legend entry of the cells without a regime (fill value): the cells' statuses."""
    if "status_name" in ds:
        st = sorted({str(v) for v in ds.status_name.transpose(*reg.dims).values[reg.values < 0]})
        return "no regime (cell status: " + ", ".join(st).replace("_", " ") + ")"
    return "no regime (not computed)"


def draw_regime_map(ds, b, x: str, y: str, kinds=("period_doubling",),
                    directions=("loses_stability",), figsize=(COL, 2.9), title: bool = False,
                    curves=None):
    """Regimes over (x, y) as coloured cells (a cell without a regime hatched), the boundaries
    of ``kinds`` crossed in ``directions`` of the continuation sweep ``b`` (or None) as lines,
    the continued curves of those kinds of the curves file ``curves`` (or None:
    :func:`dsac.plots.curves.draw_curves`) in place of the per-row points they pass through,
    the legend below (the regimes present only); the axes span the whole cells (a log axis for
    a log-spaced grid); ``title``: the sweep and what it held fixed
    (:func:`dsac.plots.style.sweep_title`)."""
    plt = pyplot()
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    reg = ds.regime.transpose(y, x)
    names = str(reg.attrs["flag_meanings"]).split()
    cmap = ListedColormap([REGIME_COLOUR.get(n, "#ffffff") for n in names])
    norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    xv, yv = ds[x].values, ds[y].values
    xe, ye = edges(xv, is_log(xv)), edges(yv, is_log(yv))
    fig, ax = plt.subplots(figsize=figsize)
    ax.pcolormesh(xe, ye, np.ma.masked_less(reg.values, 0), cmap=cmap, norm=norm,
                  shading="flat", rasterized=True)
    present = [n for i, n in enumerate(names) if np.any(reg.values == i)]
    handles = [Patch(facecolor=REGIME_COLOUR[n], edgecolor="0.5", lw=0.3,
                     label=REGIME_LABEL.get(n, n)) for n in present]
    if np.any(reg.values < 0):  # no regime: hatched, never a blank that reads as white paper
        ax.pcolor(xe, ye, np.ma.masked_greater_equal(reg.values, 0), hatch="xxxx",
                  cmap=ListedColormap(["white"]), edgecolor="0.3", lw=0.0)
        handles.append(Patch(facecolor="white", edgecolor="0.3", hatch="xxxx", lw=0.3,
                             label=_no_regime_label(ds, reg)))
    ckinds = [k for k, (bk, _ls, _t) in CURVE_STYLE.items() if bk in kinds]
    if curves is not None:
        handles += draw_curves(ax, curves, x, y, ckinds)
    if b is not None:
        bdim = grid_dim(b)
        for kind in kinds:
            gs, vs = boundary_points(b, kind, directions)
            px, py = (gs, vs) if bdim == x else (vs, gs)
            if curves is not None and gs.size:  # the points inside no curve passes through
                keep = off_curves(curves, kind, {x: px, y: py}) & (px >= xe.min()) & (
                    px <= xe.max()) & (py >= ye.min()) & (py <= ye.max())
                gs, vs, px, py = gs[keep], vs[keep], px[keep], py[keep]
                if not gs.size:
                    continue
            if kind != kinds[0] and not gs.size:
                continue  # the first kind is always in the legend (Fig. 3's line), others if seen
            ls, label = BOUNDARY_STYLE.get(kind, ("-.", f"{kind} (continuation)"))
            # a point on the map's edge stays whole; a line beyond the map is cut at its frame
            inside = bool(np.all((px >= xe.min()) & (px <= xe.max()) & (py >= ye.min())
                                 & (py <= ye.max())))
            ls = ls if curves is None else "none"  # beside curves: the rows' points left
            ax.plot(px, py, linestyle=ls, color="k", lw=1.0, marker=".", ms=2.5,
                    clip_on=not inside)
            handles.append(Line2D([], [], color="k", lw=1.0, ls=ls, marker=".", ms=2.5,
                                  label=label))
    ax.set_xscale("log" if is_log(xv) else "linear")
    ax.set_yscale("log" if is_log(yv) else "linear")
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    for v, set_ticks in ((xv, ax.set_xticks), (yv, ax.set_yticks)):
        if v.size <= 6 and not is_log(v):  # a coarse grid: ticks at its values, not its edges
            set_ticks(v)
    ax.set_xlabel(axis_label(x))
    ax.set_ylabel(axis_label(y))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
              fontsize=6, handlelength=1.2, columnspacing=0.8)
    if title:
        add_title(fig, ds, ax)
    fig.tight_layout()
    return fig


@figure(check=_check_regime_map, map=Needs(("classify",), ndim=2),
        boundary=Needs(("continuation",), optional=True),
        curves=Needs(ndim=None, optional=True, curves=True))
def regime_map(data: dict[str, Any], x: str | None = None, y: str | None = None,
               boundaries=("period_doubling", "neimark_sacker")):
    """Regime map over any two swept axes (``x`` across, ``y`` up; default the grid's second
    and first), with the period-doubling and Neimark-Sacker boundaries (either way across) of a
    continuation sweep over the same plane when one is given (role ``boundary``), and the
    continued curves of a sweep's ``curves`` over the same plane (role ``curves``) in place of
    the boundary points they pass through."""
    ds = data["map"]
    x, y = map_axes(grid_dims(ds), x, y)
    return draw_regime_map(ds, data.get("boundary"), x, y, tuple(boundaries),
                           directions=("loses_stability", "gains_stability"), title=True,
                           curves=data.get("curves"))


# ============================================================================================
# one axis: bifurcation diagram, climb rate
# ============================================================================================
def _flag_names(var) -> list[str]:
    return str(var.attrs.get("flag_meanings", "")).split()


def _is_p2(ds, i: int) -> bool:
    """Cell ``i`` (of a 1-D sweep) has a period-2 attractor past an unstable period-1 point."""
    if "regime_name" in ds and str(ds.regime_name.values[i]) == "unstable_p1_stable_p2":
        return True
    return "orbit_period" in ds and int(ds.orbit_period.values[i]) == 2 and (
        "stable" not in ds or int(ds.stable.values[i]) == 0)


def _is_stable_p1(ds, i: int) -> bool:
    """Cell ``i`` has a stable period-1 gait (the classification's verdict where there is one:
    next to a doubling the forward orbit converges too slowly to look periodic)."""
    if "regime_name" in ds:
        return str(ds.regime_name.values[i]).startswith("stable_p1")
    ok = "orbit_period" in ds and int(ds.orbit_period.values[i]) == 1
    return ok and ("stable" not in ds or int(ds.stable.values[i]) == 1)


def doublings(ds, dim: str) -> list[tuple[float, str]]:
    """Where the forward orbits of a 1-D sweep go from a stable period-1 gait to period 2, read
    off neighbouring grid cells, in either direction: (the first grid value past the stable
    period-1 cell, "increases" or "decreases": which way along ``dim`` the gait doubles)."""
    if "orbit_period" not in ds and "regime_name" not in ds:
        return []
    order = np.argsort(ds[dim].values)
    vals = ds[dim].values[order]
    out = []
    for j in range(len(order) - 1):
        a, b = int(order[j]), int(order[j + 1])
        if _is_stable_p1(ds, a) and _is_p2(ds, b):
            out.append((float(vals[j + 1]), "increases"))
        elif _is_p2(ds, a) and _is_stable_p1(ds, b):
            out.append((float(vals[j]), "decreases"))
    return out


def _status_names(ds, var: str, sel: np.ndarray) -> np.ndarray:
    """The status names of ``var`` at the cells ``sel``; where it holds no value (the analysis
    did not run: a cell that raised), ``"cell:"`` and the cell's own status (``status``)."""
    names = _flag_names(ds[var])
    cell = _flag_names(ds.status) if "status" in ds else []
    out = []
    for i in np.nonzero(sel)[0]:
        c = int(ds[var].values[i])
        if 0 <= c < len(names):
            out.append(names[c])
        elif cell and 0 <= int(ds.status.values[i]) < len(cell):
            out.append("cell:" + cell[int(ds.status.values[i])])
        else:
            out.append("no value")
    return np.asarray(out, dtype=object)


def failed_cells(ds, dim: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The cells whose forward orbit ends before it keeps a point (no gait), or without an
    orbit whose climb has no value, by the status of the failed leap (the cell's status where
    the analysis has none): status -> (grid values, ok leaps before the failure; -1: unknown)."""
    if "orbit_status" in ds and "orbit_theta" in ds:
        bad = ~np.isfinite(ds.orbit_theta.transpose(dim, "map").values).any(axis=1)
        var, n_var = "orbit_status", "orbit_n_ok"
    elif "climb_per_leap" in ds:
        bad = ~np.isfinite(ds.climb_per_leap.values)
        var, n_var = None, None
    else:
        return {}
    # a climb stores no status of its own: the cell's where it is not ok
    st = _status_names(ds, var, bad) if var else np.asarray(
        ["cell:" + s if s != "ok" else "climb" for s in _status_names(ds, "status", bad)]
        if "status" in ds else ["climb"] * int(bad.sum()), dtype=object)
    n_all = ds[n_var].values[bad] if n_var in ds else np.full(bad.sum(), -1)
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name in sorted(set(st)):
        out[name] = (ds[dim].values[bad][st == name], np.asarray(n_all[st == name]))
    return out


def _span(a: np.ndarray, fmt: str = "{:g}") -> str:
    lo, hi = float(np.min(a)), float(np.max(a))
    return fmt.format(lo) if lo == hi else f"{fmt.format(lo)}–{fmt.format(hi)}"


def _runs(grid, xs, fmt: str = "{:.4g}") -> str:
    """``xs`` (values of ``grid``) as runs of neighbouring grid values: "0.6–0.75, 1.24–1.3"."""
    g = np.sort(np.asarray(grid, dtype=float))
    idx = np.sort(np.searchsorted(g, np.asarray(xs, dtype=float)))
    cuts = np.nonzero(np.diff(idx) > 1)[0] + 1
    return ", ".join(_span(g[run], fmt) for run in np.split(idx, cuts))


def mark_doublings(ax, ds, dim: str) -> None:
    """A dotted line at each :func:`doublings` value, its value and direction in the legend: the
    first period-2 cell of the grid, so the doubling lies between it and the cell before."""
    sym = {"omega": r"\omega", "l_s": "l_s", "A": "A"}.get(dim, dim)
    for v, way in doublings(ds, dim):
        ax.axvline(v, color="0.5", lw=0.6, ls=":",
                   label=rf"period doubling: first period-2 cell ${sym}$ = {v:.4g} (as ${sym}$ "
                   rf"{way[:-1]}s)")


def mark_failed(ax, ds, dim: str) -> None:
    """The cells without a gait as ticks along the bottom, one legend entry per status with
    the ok leaps before the failure (so no stretch of the axis is blank without a reason)."""
    from matplotlib.transforms import blended_transform_factory

    tr = blended_transform_factory(ax.transData, ax.transAxes)
    sym = SYMBOL.get(dim, dim)
    for (name, (xs, n_ok)), colour in zip(failed_cells(ds, dim).items(),
                                          ("tab:orange", "tab:purple", "tab:brown", "0.4"),
                                          strict=False):
        sel = np.isin(ds[dim].values, xs)
        # the classification's P2 search ran there too: say that it found none
        no_p2 = "stable_p2" in ds and not np.any(ds.stable_p2.values[sel] == 1)
        leaps = f"\nafter {_span(n_ok)} leaps" if np.all(n_ok >= 0) else ""
        at = f"at {sym} = {_runs(ds[dim].values, xs)}"
        if name == "climb":
            label = f"no climb {at}: the climb's orbit ended in a failed leap"
        elif name.startswith("cell:"):  # the analysis did not run: the cell's own status
            label = f"no gait {at}: not computed (cell status {name[5:].replace('_', ' ')})"
        else:
            label = (f"no gait {at}: the orbit from the P1 is {name.replace('_', ' ')}{leaps}"
                     + (" (the P2 search found no stable P2)" if no_p2 else ""))
        ax.plot(xs, np.full(xs.size, 0.03), "|", color=colour, ms=7, mew=1.2, transform=tr,
                clip_on=False, label=label)


def _legend_below(ax) -> None:
    """The legend under the axes (its entries are sentences: inside they would hide points)."""
    labels = ax.get_legend_handles_labels()[1]
    if labels:
        lines = sum(1 + lab.count("\n") for lab in labels)
        w, h = ax.figure.get_size_inches()
        ax.figure.set_size_inches(w, h + 0.12 * lines + 0.1)  # the axes keep their height
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=1, fontsize=5.5,
                  handlelength=1.6)


def _drawn(y, label: str) -> str:
    """``label`` when ``y`` holds a finite value (else no legend entry for an empty mark)."""
    return label if np.isfinite(np.asarray(y, dtype=float)).any() else "_nolegend_"


def _unstable_p1(ax, ds, vals, y) -> None:
    """The unstable period-1 branch (Newton), dashed, a dot per cell (a lone cell shows)."""
    y = np.where(ds.stable.values == 0, y, np.nan)
    ax.plot(vals, y, "--", color="tab:red", lw=0.8, marker=".", ms=2.5,
            label=_drawn(y, "unstable period-1 (Newton)"))


def draw_bifurcation(ds, dim: str, n_points: int | None = None, ms: float = 2.5,
                     title: bool = False):
    """θ at release against the axis ``dim``: the distinct points of each forward orbit (a
    period-k orbit draws k points; marker size ``ms`` points), the unstable period-1 branch
    dashed when classified, the period doublings of the data dotted, the cells without a gait
    marked along the bottom; ``title``: the sweep and what it held fixed."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(COL, 2.4))
    vals = ds[dim].values
    th = ds.orbit_theta.transpose(dim, "map").values
    if n_points is not None:
        th = th[:, -n_points:]
    xs, ys = [], []
    for v, row in zip(vals, th, strict=True):
        u = np.unique(np.round(row[np.isfinite(row)], 9))  # periodic orbits: k points
        xs.append(np.full(u.size, v))
        ys.append(u)
    ys = np.concatenate(ys)
    ax.plot(np.concatenate(xs), ys, ".", color="k", ms=ms, mew=0, alpha=0.8, rasterized=True,
            label=_drawn(ys, f"forward orbit: distinct points of the last {th.shape[1]} maps"))
    if "theta_star" in ds and "stable" in ds:
        _unstable_p1(ax, ds, vals, ds.theta_star.values)
    mark_doublings(ax, ds, dim)
    mark_failed(ax, ds, dim)
    _legend_below(ax)
    ax.set_xlabel(axis_label(dim))
    ax.set_ylabel(r"$\theta$ at release (rad)")
    grid_axis(ax, vals)
    if title:
        add_title(fig, ds, ax)
    fig.tight_layout()
    return fig


def climb_leaps(ds) -> str:
    """"N = 50 leaps after 200 transient leaps", from the sweep's climb settings (the most
    leaps averaged, ``climb_n``, when the dataset has none)."""
    try:
        cfg = json.loads(ds.attrs["sweep_config"])["analysis"]["climb"]
        return f"N = {int(cfg['n'])} leaps after {int(cfg['n_transient'])} transient leaps"
    except (KeyError, TypeError, ValueError):
        n = int(np.nanmax(ds.climb_n.values)) if "climb_n" in ds else 0
        return f"N = {n} leaps" if n > 0 else "N leaps"


def draw_climb_rate(ds, dim: str, title: bool = False):
    """Mean climb per leap against the axis ``dim`` (the unstable period-1 climb dashed), the
    cells without a gait marked along the bottom; ``title``: the sweep and what it held
    fixed."""
    plt = pyplot()
    vals = ds[dim].values
    fig, ax = plt.subplots(figsize=(COL, 2.3))
    ax.plot(vals, ds.climb_per_leap.values, "-", color="k", marker=".", ms=3,
            label=_drawn(ds.climb_per_leap.values, f"forward orbit, mean of {climb_leaps(ds)}"))
    if "p1_climb_per_leap" in ds and "stable" in ds:
        _unstable_p1(ax, ds, vals, ds.p1_climb_per_leap.values)
    mark_doublings(ax, ds, dim)
    mark_failed(ax, ds, dim)
    ax.set_xlabel(axis_label(dim))
    ax.set_ylabel(r"average climb $\Delta y$ ($d_{wall}$ per leap)")
    grid_axis(ax, vals)
    _legend_below(ax)
    if title:
        add_title(fig, ds, ax)
    fig.tight_layout()
    return fig


@figure(sweep=Needs(("orbit",)))
def bifurcation_diagram(data: dict[str, Any], n_points: int | None = None):
    """Bifurcation diagram over any one swept axis: θ at release of the forward orbits."""
    ds = data["sweep"]
    return draw_bifurcation(ds, grid_dim(ds), n_points=n_points, title=True)


@figure(sweep=Needs(("climb",)))
def climb_rate(data: dict[str, Any]):
    """Average climb per leap (N leaps after transients) over any one swept axis."""
    ds = data["sweep"]
    return draw_climb_rate(ds, grid_dim(ds), title=True)


# ============================================================================================
# any points: phase plot, Poincaré points, spectrum
# ============================================================================================
def _check_points(sweeps: dict[str, dict], options: dict[str, Any]) -> str | None:
    """On load: every point names each axis of the sweep once, with a value on its grid."""
    sw = sweeps["cases"]
    pts = options.get("points")
    if pts is None:
        return None if len(sw["grid"]) == 1 else (
            f"options.points is missing; allowed: a list of points, each a mapping of "
            f"{', '.join(sw['grid'])} to grid values (sweep {sw['name']} has "
            f"{len(sw['grid'])} axes)")
    if not isinstance(pts, list) or not pts:
        return "options.points: allowed: a non-empty list"
    for i, p in enumerate(pts):
        p = p if isinstance(p, dict) else {next(iter(sw["grid"])): p}
        if set(p) != set(sw["grid"]):
            return (f"options.points[{i}] = {p!r}; allowed: a value of each of "
                    f"{', '.join(sw['grid'])}")
        for d, v in p.items():
            axis = sw["axes"][d]
            ok = isinstance(v, int | float) and not isinstance(v, bool)
            if not ok or match_value(axis, v) is None:
                return (f"options.points[{i}].{d} = {v!r}; allowed: a value of "
                        f"sweeps.{sw['name']}.grid.{d}: {values_text(axis)}")
    return None


def pick_points(ds, points) -> tuple[list, list[str]]:
    """The cells at ``points`` (mappings dim -> value, or values of a 1-D sweep) and their
    labels; a value not on the grid is a :class:`FigureValueError`."""
    dims = grid_dims(ds)
    cells, labels = [], []
    for p in points:
        p = p if isinstance(p, dict) else {dims[0]: p}
        idx = {}
        for d in dims:
            i = match_value(ds[d].values, p[d])
            if i is None:
                raise FigureValueError(f"{d} = {float(p[d]):.10g} is not in sweep "
                                       f"{ds.attrs.get('sweep_name', '')}; available: "
                                       f"{values_text(ds[d].values)}")
            idx[d] = i
        cells.append(ds.isel(idx))
        labels.append(", ".join(value_label(d, float(ds[d].values[idx[d]])) for d in dims))
    return cells, labels


@figure(check=_check_points, cases=Needs(("trajectory", "orbit", "spectrum"), ndim=None))
def phase_portraits(data: dict[str, Any], points=None, closeup: bool = False,
                    f_max: float | None = None):
    """Phase plot with Poincaré points, Welch spectrum (and a close-up) at any list of points
    of a sweep: ``points`` a list of grid values (1-D sweep; default all) or of mappings axis ->
    value."""
    ds = data["cases"]
    if points is None:
        if len(grid_dims(ds)) != 1:
            raise FigureValueError("points: give the points of a sweep over several axes")
        points = list(ds[grid_dims(ds)[0]].values)
    return phase_spectra(ds, None, bool(closeup), f_max, picked=pick_points(ds, points),
                         title=True)


#: the generic figures: the one that fits a sweep is drawn when a study names no figures
GENERIC = ("regime_map", "bifurcation_diagram", "climb_rate", "phase_portraits")

__all__ = ["GENERIC", "BOUNDARY_STYLE", "grid_dims", "map_axes", "boundary_points",
           "draw_regime_map", "doublings", "failed_cells", "mark_doublings", "climb_leaps",
           "mark_failed", "draw_bifurcation", "draw_climb_rate",
           "pick_points", *GENERIC]
