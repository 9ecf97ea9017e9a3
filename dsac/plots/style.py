"""The look of the paper's figures: matplotlib style, sizes, axis labels, and the atomic save.

IEEE two-column sizes (:data:`COL`, :data:`PAGE`, inches), serif type at 8 pt, thin lines,
Poincaré points as red crosses (:data:`POINCARE`). Units of the axis labels: angles in rad;
``θ′ = dθ/dτ`` with ``τ = ωt`` the nondimensional time; ω in rad/s.

Every figure module (:mod:`dsac.plots.paper`, the reproduction figures) draws inside
:func:`paper_style` and writes with :func:`save`.
"""

from __future__ import annotations

import json
import os
from contextlib import contextmanager

import numpy as np

from ..io import atomic_path
from ..params import READINGS, RELEASES

COL = 3.5  # IEEE single column, inches
PAGE = 7.16  # IEEE two columns
THETA = r"$\theta$ (rad)"
THETA_DOT = r"$\theta' = d\theta/d\tau$ (rad, $\tau = \omega t$)"
OMEGA = r"$\omega$ (rad/s)"
#: line style of Poincaré points (the paper's red crosses)
POINCARE = {"marker": "x", "color": "red", "linestyle": "none"}

#: axis labels of the sweep dimensions
_AXIS_LABELS = {"omega": OMEGA, "l_s": r"$l_s = l/L$", "A": r"$A$ (rad)", "gamma": r"$\gamma$",
                "m_s": r"$m_s = m/(m+M)$", "L_s": r"$L_s = L/d_{wall}$",
                "J_Ls": r"$J_{Ls} = J_L/(L^2 (m+M))$", "J_Bs": r"$J_{Bs} = J_B/(L^2 (m+M))$",
                "leg_com": r"leg centre of mass (fraction of $L$ from the tip)"}

STYLE = {
    "font.family": "serif",
    "font.serif": ["STIXGeneral", "Times New Roman", "Times", "DejaVu Serif"],
    "mathtext.fontset": "stix",
    "font.size": 8,
    "axes.labelsize": 8,
    "axes.titlesize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "axes.linewidth": 0.6,
    "lines.linewidth": 0.8,
    "lines.markersize": 3,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.major.width": 0.5,
    "ytick.major.width": 0.5,
    "legend.frameon": False,
    "savefig.dpi": 200,
    "figure.dpi": 100,
    "pdf.fonttype": 42,
    "svg.hashsalt": "dsac",
}


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (imported on first use: it is slow to load)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


@contextmanager
def paper_style():
    """matplotlib rcParams of the paper's figures (serif, 8 pt, thin lines); yields pyplot."""
    plt = pyplot()
    with plt.rc_context(STYLE):
        yield plt


def save(fig, png: str | os.PathLike | None = None, pdf: str | os.PathLike | None = None) -> None:
    """Write PNG and/or PDF through :func:`dsac.io.atomic_path` (no half-written file).

    The tight bounding box is computed once and shared by both formats (``bbox_inches="tight"``
    would lay the figure out again for each file).
    """
    bbox = "tight"
    try:
        bbox = fig.get_tightbbox(fig.canvas.get_renderer()).padded(0.02)
    except (AttributeError, TypeError, ValueError):  # a canvas without a renderer
        pass
    for path, fmt in ((png, "png"), (pdf, "pdf")):
        if path is None:
            continue
        # no software name or date in the file: the same figure is the same bytes
        meta = {"Software": None} if fmt == "png" else {"Creator": None, "Producer": None,
                                                         "CreationDate": None}
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, metadata=meta, bbox_inches=bbox, pad_inches=0.02)


def is_log(c) -> bool:
    """A grid is drawn on a log axis when it is positive, of 3 values or more, spans a factor
    10 or more, and its steps in log are within a factor 1.5 of each other (a ``values:`` list
    such as 1e-4, 3e-4, 1e-3, ...; never a linspace)."""
    c = np.sort(np.asarray(c, dtype=float))
    if c.size < 3 or c[0] <= 0 or c[-1] / c[0] < 10:
        return False
    r = np.diff(np.log(c))
    return bool(r.min() > 0 and r.max() <= 1.5 * r.min())


def edges(c, log: bool = False) -> np.ndarray:
    """Cell edges of a grid of cell centres ``c`` (for ``pcolormesh(..., shading="flat")``):
    midpoints (geometric ones when ``log``); a single cell spans 10 % of its value."""
    c = np.asarray(c, dtype=float)
    if c.size == 1:
        h = 0.05 * abs(c[0]) or 0.5
        return np.array([c[0] - h, c[0] + h])
    if log:
        return np.exp(edges(np.log(c)))
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def grid_axis(ax, c, which: str = "x", margin: float = 0.04) -> None:
    """Limits of an axis over grid values ``c``: ``margin`` of the span beyond the first and
    last value (points there stay clear of the frame), a log axis for a log-spaced grid
    (:func:`is_log`), 10 % either side of a single value."""
    c = np.asarray(c, dtype=float)
    log = is_log(c)
    lo, hi = (np.log(c.min()), np.log(c.max())) if log else (c.min(), c.max())
    pad = margin * (hi - lo) if hi > lo else (0.1 * abs(lo) or 0.5) if not log else 0.1
    lo, hi = lo - pad, hi + pad
    getattr(ax, f"set_{which}scale")("log" if log else "linear")
    getattr(ax, f"set_{which}lim")((np.exp(lo), np.exp(hi)) if log else (lo, hi))


#: how a sweep's parameter reads in a title (mathtext)
SYMBOL = {"A": "$A$", "omega": r"$\omega$", "gamma": r"$\gamma$", "l_s": "$l_s$",
          "m_s": "$m_s$", "L_s": "$L_s$", "J_Ls": "$J_{Ls}$", "J_Bs": "$J_{Bs}$",
          "leg_com": "leg_com"}


def unit_text(units: str) -> str:
    """A CF unit string as a reader writes it: ``1`` as nothing, ``rad s-1`` as rad/s."""
    out = []
    for tok in str(units).split():
        base = tok.rstrip("-0123456789")
        exp = tok[len(base):]
        if tok == "1":
            continue
        if exp.startswith("-"):
            out.append(f"/{base}" + ("" if exp == "-1" else f"^{exp[1:]}"))
        else:
            out.append(f" {base}" + (f"^{exp}" if exp else ""))
    return "".join(out).strip()


def fixed_items(ds) -> list[str]:
    """``name = value unit`` of each parameter a sweep held fixed: its scalar coordinates with
    ``units`` and ``long_name`` (CF), in the dataset's order."""
    out = []
    for name, c in ds.coords.items():
        if c.ndim or "units" not in c.attrs or "long_name" not in c.attrs:
            continue
        u = unit_text(c.attrs["units"])
        out.append(f"{SYMBOL.get(name, name)} = {float(c.values):.4g}" + (f" {u}" if u else ""))
    return out


def model_items(ds) -> list[str]:
    """The model reading and the release rule of a sweep where they differ from the defaults
    (global attributes ``model_reading``, a JSON mapping, and ``release_rule``)."""
    out = []
    try:
        reading = json.loads(ds.attrs.get("model_reading", "{}"))
    except (TypeError, ValueError):
        reading = {}
    for k, v in reading.items():
        if k in READINGS and v != READINGS[k][0]:
            out.append(f"{k} {v}")
    rule = ds.attrs.get("release_rule")
    if rule is not None and rule != RELEASES[0]:
        out.append(f"release {rule}")
    return out


def _visible(s: str) -> int:
    """Characters of a title item as drawn (mathtext's markup takes no room)."""
    return len(s) - sum(s.count(ch) for ch in "${}\\") - 4 * s.count("\\omega")


def sweep_title(ds, width: float = COL, fontsize: float = 6.5) -> str:
    """The title of a generic figure: the sweep's name and what it held fixed (units as its
    coordinates say), with the model reading and release rule where they are not the defaults,
    wrapped to ``width`` inches at ``fontsize`` points."""
    head = f"sweep {ds.attrs.get('sweep_name', '?')}"
    items = fixed_items(ds)
    model = model_items(ds)
    words = [head + (" \N{EM DASH} fixed:" if items else "")]
    words += [f"{it}," for it in items[:-1]] + items[-1:]
    if model:
        words[-1] += ";"
        model[0] = f"model: {model[0]}"
        words += [f"{m}," for m in model[:-1]] + model[-1:]
    limit = max(20, int(width * 72 / (0.5 * fontsize)))
    lines, line = [], ""
    for w in words:
        if line and _visible(line) + 1 + _visible(w) > limit:
            lines.append(line)
            line = w
        else:
            line = f"{line} {w}" if line else w
    return "\n".join([*lines, line])


def add_title(fig, ds, ax=None, fontsize: float = 6.5) -> None:
    """Put :func:`sweep_title` on ``ax`` (or above the whole figure when None); the figure
    grows by the title's height (the axes keep theirs)."""
    w, h = fig.get_size_inches()
    text = sweep_title(ds, w, fontsize)
    fig.set_size_inches(w, h + (text.count("\n") + 1) * fontsize * 1.3 / 72 + 0.05)
    if ax is None:
        fig.suptitle(text, fontsize=fontsize)
    else:
        ax.set_title(text, fontsize=fontsize, pad=3)


def axis_label(dim: str) -> str:
    """The axis label of a sweep dimension, with its unit."""
    return _AXIS_LABELS.get(dim, dim)


def value_label(dim: str, v: float) -> str:
    """``dim = v`` with its unit, for a panel's title."""
    if dim == "omega":
        return rf"$\omega = {v:g}$ rad/s"
    if dim == "l_s":
        return rf"$l_s = {v:g}$"
    if dim == "A":
        return rf"$A = {v:g}$ rad"
    return f"{SYMBOL.get(dim, dim)} = {v:g}"


__all__ = ["COL", "PAGE", "THETA", "THETA_DOT", "OMEGA", "POINCARE", "STYLE", "SYMBOL", "pyplot",
           "paper_style", "save", "is_log", "edges", "grid_axis", "unit_text", "fixed_items",
           "model_items", "sweep_title", "add_title", "axis_label", "value_label"]
