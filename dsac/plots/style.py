"""The look of the paper's figures: matplotlib style, sizes, axis labels, and the atomic save.

IEEE two-column sizes (:data:`COL`, :data:`PAGE`, inches), serif type at 8 pt, thin lines,
Poincaré points as red crosses (:data:`POINCARE`). Units of the axis labels: angles in rad;
``θ′ = dθ/dτ`` with ``τ = ωt`` the nondimensional time; ω in rad/s.

Every figure module (:mod:`dsac.plots.paper`, the reproduction figures) draws inside
:func:`paper_style` and writes with :func:`save`.
"""

from __future__ import annotations

import os
from contextlib import contextmanager

import numpy as np

from ..io import atomic_path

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


def edges(c) -> np.ndarray:
    """Cell edges of a grid of cell centres ``c`` (for ``pcolormesh(..., shading="flat")``)."""
    c = np.asarray(c, dtype=float)
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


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
    return f"{dim} = {v:g}"


__all__ = ["COL", "PAGE", "THETA", "THETA_DOT", "OMEGA", "POINCARE", "STYLE", "pyplot",
           "paper_style", "save", "edges", "axis_label", "value_label"]
