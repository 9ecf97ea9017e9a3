"""Reading a sweep's cells for a figure, and the phase-plot / spectrum panels of Figs. 5, 6, 9.

A "cell" is one grid point of a 1-D sweep (``ds.sel({dim: value})``) whose analysis stored a
sampled trajectory (``traj_*``), the forward orbit's Poincaré points (``orbit_*``) and a Welch
spectrum (``freq``, ``psd``); see the sweep's variables in ``config/config.yaml``.
"""

from __future__ import annotations

import numpy as np

from ..analysis.regimes import REGIME_LABEL
from .style import COL, PAGE, POINCARE, THETA, THETA_DOT, add_title, pyplot, value_label

#: the transient up to a failure, drawn where a cell has no gait (not a gait: not the paper's
#: black line and red crosses)
TRANSIENT = "tab:orange"
TRANSIENT_RELEASE = {"marker": "+", "color": "tab:orange", "linestyle": "none",
                     "markersize": 4, "mew": 0.7}


# ============================================================================================
# cells of a sweep
# ============================================================================================
def grid_dim(ds) -> str:
    """The (first) grid dimension of a sweep."""
    return ds.attrs.get("grid_dims", list(ds.dims)[0]).split()[0]


#: a figure's value is a grid value when they agree to this, relative (a linspace grid and a
#: value written in decimal in the config may differ in the last bits; the grids' spacings
#: are many orders of magnitude wider)
VALUE_RTOL = 1e-9


class FigureValueError(ValueError):
    """A figure asks for a value its sweep does not hold (one line naming the value and the
    available ones; :func:`dsac.plots.paper.draw` prefixes the figure)."""


def match_value(grid, value: float) -> int | None:
    """Index of the grid value equal to ``value`` to :data:`VALUE_RTOL` (relative), or None."""
    g = np.asarray(grid, dtype=float)
    v = float(value)
    hit = np.nonzero(np.abs(g - v) <= VALUE_RTOL * np.maximum(np.abs(g), abs(v)))[0]
    return int(hit[0]) if hit.size else None


def values_text(grid) -> str:
    """The grid values for a one-line message."""
    return ", ".join(f"{float(x):.10g}" for x in np.asarray(grid, dtype=float))


def cell(ds, dim: str, value: float):
    """The cell of a 1-D sweep at ``value`` (to :data:`VALUE_RTOL`, never the nearest other
    one): :class:`FigureValueError` naming the value and the available ones when it is not on
    the grid."""
    i = match_value(ds[dim].values, value)
    if i is None:
        sweep = ds.attrs.get("sweep_name", "the sweep")
        raise FigureValueError(f"{dim} = {float(value):.10g} is not in sweep {sweep}; available: "
                               f"{values_text(ds[dim].values)}")
    return ds.isel({dim: i})


def cells(ds, dim: str, values) -> list:
    """The cells at ``values`` (every one checked before anything is drawn: :func:`cell`)."""
    return [cell(ds, dim, v) for v in values]


def period_text(c) -> str:
    """What a cell's attractor is, in a few words ("period-2", "chaotic", a regime label)."""
    if "regime_name" in c:
        reg = str(c.regime_name.values)
    elif "regime" in c:
        names = str(c.regime.attrs.get("flag_meanings", "")).split()
        r = int(c.regime)
        reg = names[r] if 0 <= r < len(names) else "?"
    else:
        reg = ""
    k = int(c.period) if "period" in c else int(c.orbit_period) if "orbit_period" in c else 0
    if reg == "quasi_periodic":
        return "quasi-periodic"
    if reg == "chaotic":
        return "chaotic"
    if k > 0:
        return f"period-{k}"
    return REGIME_LABEL.get(reg, reg)


def frame_segments(c) -> tuple[np.ndarray, np.ndarray]:
    """The flipped-frame phase curve of a sampled trajectory, NaN-broken at each impact/flip."""
    n = int(c.traj_n)
    th = np.asarray(c.traj_theta_frame.values[:n], dtype=float)
    td = np.asarray(c.traj_theta_dot_frame.values[:n], dtype=float)
    st = np.asarray(c.traj_stance.values[:n])
    brk = np.nonzero(np.diff(st) != 0)[0]
    # break only where the flip happens (flight -> stance); stance -> flight is continuous
    brk = [b for b in brk if st[b] == 0 and st[b + 1] == 1]
    th = np.insert(th, [b + 1 for b in brk], np.nan)
    td = np.insert(td, [b + 1 for b in brk], np.nan)
    return th, td


def poincare_points(c, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The finite Poincaré points of a cell's forward orbit (the last ``n`` of them)."""
    th = np.asarray(c.orbit_theta.values, dtype=float)
    td = np.asarray(c.orbit_theta_dot.values, dtype=float)
    ok = np.isfinite(th) & np.isfinite(td)
    th, td = th[ok], td[ok]
    if n is not None:
        th, td = th[-n:], td[-n:]
    return th, td


def distinct(th: np.ndarray, td: np.ndarray, decimals: int = 9) -> tuple[np.ndarray, np.ndarray]:
    """The distinct points (to ``decimals``): a period-k orbit draws k markers, not 2000."""
    if th.size == 0:
        return th, td
    pts = np.unique(np.round(np.column_stack([th, td]), decimals), axis=0)
    return pts[:, 0], pts[:, 1]


def _flag(c, var: str) -> str:
    names = str(c[var].attrs.get("flag_meanings", "")).split()
    k = int(c[var])
    return names[k] if 0 <= k < len(names) else "no value"


def no_gait(c) -> str | None:
    """Why a cell has no gait to draw (how its forward orbit ends, after how many leaps), or
    None when its forward orbit kept Poincaré points."""
    if "orbit_theta" in c and np.isfinite(np.asarray(c.orbit_theta.values, dtype=float)).any():
        return None
    if "traj_status" in c and int(c.traj_status) > 0:
        status, n_ok = _flag(c, "traj_status"), int(c.traj_n_ok)
    elif "orbit_status" in c:
        status, n_ok = _flag(c, "orbit_status"), int(c.orbit_n_ok)
    else:
        return "no forward orbit stored"
    return f"the orbit is {status.replace('_', ' ')} after {n_ok} leaps"


def transient_releases(c) -> tuple[np.ndarray, np.ndarray]:
    """The release states (map frame) of a cell's sampled motion (real frame: every other
    release flipped)."""
    th = np.asarray(c.release_theta.values, dtype=float)
    td = np.asarray(c.release_theta_dot.values, dtype=float)
    sign = (-1.0) ** np.arange(th.size)
    ok = np.isfinite(th) & np.isfinite(td)
    return (sign * th)[ok], (sign * td)[ok]


def _say(ax, text: str) -> None:
    """A panel without data says why, in its middle (its ticks would mean nothing)."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=6,
            color="0.25", wrap=True)
    ax.set_xticks([])
    ax.set_yticks([])


# ============================================================================================
# Figs. 5, 6, 9: phase plots, Poincaré points, spectra, close-ups
# ============================================================================================
def closeup_box(th: np.ndarray, td: np.ndarray,
                extent: tuple[float, float]) -> tuple[float, float, float, float]:
    """A box around the cluster of Poincaré points that holds the last point."""
    if th.size == 0:
        return (0, 0, 0, 0)
    x0, y0 = th[-1], td[-1]
    r = 0.08 * max(extent)
    near = (np.abs(th - x0) < r) & (np.abs(td - y0) < r)
    xs, ys = th[near], td[near]
    hx = max(0.5 * (xs.max() - xs.min()), 2e-3 * extent[0])
    hy = max(0.5 * (ys.max() - ys.min()), 2e-3 * extent[1])
    cx, cy = 0.5 * (xs.max() + xs.min()), 0.5 * (ys.max() + ys.min())
    return (cx - 1.25 * hx, cx + 1.25 * hx, cy - 1.25 * hy, cy + 1.25 * hy)


def phase_spectra(ds, values, closeup: bool | list = False, f_max: float | None = None,
                  n_poincare: int = 2000, picked: tuple[list, list[str]] | None = None,
                  title: bool = False):
    """One row per value of the sweep's dimension: (a) the phase plot with its Poincaré points,
    (b) the Welch spectrum, and (c) a close-up of the Poincaré points where ``closeup`` says
    (True: every row; a list: the rows of those values). ``picked``: (cells, their labels)
    chosen by the caller instead of ``values`` (points of a sweep over several axes).
    ``title``: the sweep and what it held fixed above the figure."""
    plt = pyplot()
    from matplotlib.patches import Rectangle

    dim = grid_dim(ds)
    if picked is not None:
        sel, labels = picked
        values = list(range(len(sel)))
    else:
        values = list(values) if values is not None else list(ds[dim].values)
    rows = len(values)
    if isinstance(closeup, list | tuple):
        missing = [x for x in closeup if match_value(values, x) is None]
        if missing:
            raise FigureValueError(f"closeup value {float(missing[0]):.10g} is not among the "
                                   f"values shown; available: {values_text(values)}")
        close = [any(match_value([v], x) is not None for x in closeup) for v in values]
    else:
        close = [bool(closeup)] * rows
    if picked is None:
        sel = cells(ds, dim, values)
        labels = [value_label(dim, float(c[dim])) for c in sel]
    ncol = 3 if any(close) else 2
    fig, axes = plt.subplots(rows, ncol,
                             figsize=(PAGE if ncol == 3 else COL * 1.6, 1.45 * rows + 0.4),
                             squeeze=False,
                             gridspec_kw={"width_ratios": [1.2, 1.0, 0.8][:ncol]})
    transients = False
    for r, c in enumerate(sel):
        ax = axes[r, 0]
        why = no_gait(c)
        what = period_text(c) or "no gait"
        th, td = frame_segments(c) if int(c.traj_n) > 0 else (np.array([]), np.array([]))
        if why is None:
            ax.plot(th, td, "-", color="k", lw=0.5)
        pth, ptd = distinct(*poincare_points(c, n_poincare))
        ax.plot(pth, ptd, markersize=3.5, mew=0.7, rasterized=pth.size > 300, **POINCARE)
        ax.set_ylabel(THETA_DOT if r == rows // 2 else r"$\theta'$")
        if why is None:
            ax.text(0.02, 0.95, f"{labels[r]}\n{period_text(c)}",
                    transform=ax.transAxes, va="top", fontsize=6.5)
        elif th.size and int(c.traj_status if "traj_status" in c else 1) > 0:
            # no gait: the samples are the last leaps of the transient up to the failure
            transients = True
            ax.plot(th, td, "-", color=TRANSIENT, lw=0.5)
            ax.plot(*transient_releases(c), **TRANSIENT_RELEASE)
            k = int(np.nanmax(c.traj_leap.values)) + 1
            ax.text(0.02, 0.95, f"{labels[r]}: {what}\n{why};\nshown: "
                    f"its last {k} leaps before the failure", transform=ax.transAxes, va="top",
                    fontsize=5.5, bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})
        else:
            _say(ax, f"{labels[r]}: {what}\n{why}\n(no ok leap to show)")
        # spectrum
        axs = axes[r, 1]
        f = ds.freq.values
        p = np.asarray(c.psd.values, dtype=float)
        ok = np.isfinite(p) & (p > 0)
        if ok.any() and why is None:  # without a gait a spectrum would be the transient's
            axs.semilogy(f[ok], p[ok], "-", color="k", lw=0.6)
            top = float(np.max(p[ok]))
            axs.set_ylim(top * 1e-9, top * 30)
        else:
            _say(axs, f"no spectrum: no gait at {labels[r]}\n({why})" if why
                 else "no spectrum (too few samples)")
        axs.set_xlim(0, f_max if f_max is not None else f.max())
        axs.set_ylabel(r"PSD (rad$^2$ per $\omega/2\pi$)" if r == rows // 2 else "PSD")
        if close[r] and ncol == 3 and why is not None:
            _say(axes[r, 2], "no close-up:\nno Poincaré points\non an attractor")
        elif close[r] and ncol == 3:
            axc = axes[r, 2]
            xl, yl = ax.get_xlim(), ax.get_ylim()
            box = closeup_box(pth, ptd, (xl[1] - xl[0], yl[1] - yl[0]))
            ax.add_patch(Rectangle((box[0], box[2]), box[1] - box[0], box[3] - box[2], fill=False,
                                   ec="tab:blue", lw=0.7))
            inside = (pth >= box[0]) & (pth <= box[1]) & (ptd >= box[2]) & (ptd <= box[3])
            axc.plot(pth[inside], ptd[inside], markersize=2.5, mew=0.5,
                     rasterized=int(inside.sum()) > 300, **POINCARE)
            axc.set_xlim(box[0], box[1])
            axc.set_ylim(box[2], box[3])
            axc.ticklabel_format(useOffset=True, style="sci", scilimits=(-2, 3))
            axc.tick_params(labelsize=5.5)
            axc.set_title(f"close-up ({int(inside.sum())} distinct points)", fontsize=6.5)
        elif ncol == 3:
            axes[r, 2].axis("off")
    axes[-1, 0].set_xlabel(THETA + " (map frame)")
    axes[-1, 1].set_xlabel(r"frequency ($\omega/2\pi$)")
    if ncol == 3:
        axes[-1, 2].set_xlabel(THETA)
    axes[0, 0].set_title("(a) phase plot, Poincaré points ×", fontsize=7)
    axes[0, 1].set_title("(b) power spectrum (Welch, Hamming)", fontsize=7)
    if ncol == 3 and close[0]:
        axes[0, 2].set_title("(c) " + (axes[0, 2].get_title() or "close-up"), fontsize=6.5)
    if title:
        add_title(fig, ds)
    if transients:  # marks the paper does not have: a legend for them
        from matplotlib.lines import Line2D

        gaits = [] if all(no_gait(c) for c in sel) else [
            Line2D([], [], color="k", lw=0.5, label="motion on the attractor"),
            Line2D([], [], markersize=3.5, mew=0.7, label="Poincaré points", **POINCARE)]
        fig.legend(handles=gaits + [
            Line2D([], [], color=TRANSIENT, lw=0.5, label="no gait: the transient's last leaps"),
            Line2D([], [], label="its releases", **TRANSIENT_RELEASE)],
            loc="lower center", ncol=4, fontsize=6, bbox_to_anchor=(0.5, 0.0))
        fig.tight_layout(h_pad=0.3, w_pad=0.6, rect=(0, 0.22 / fig.get_size_inches()[1], 1, 1))
    else:
        fig.tight_layout(h_pad=0.3, w_pad=0.6)
    return fig


__all__ = ["VALUE_RTOL", "FigureValueError", "match_value", "values_text", "grid_dim", "cell",
           "cells", "period_text", "frame_segments", "poincare_points", "distinct",
           "closeup_box", "no_gait", "transient_releases", "phase_spectra", "TRANSIENT",
           "TRANSIENT_RELEASE"]
