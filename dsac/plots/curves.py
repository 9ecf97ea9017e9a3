"""Bifurcation curves on a figure: reading a sweep's curves file, drawing its curves.

A curves file (``results/sweeps/<sweep>.curves.nc``, :mod:`dsac.study.curves`) holds curves
over two parameters (its ``curve_params``); :func:`curve_lines` reads them as plain dicts,
:func:`draw_curves` draws them over the axes of a regime map of the same plane (a line per
curve, its codimension-2 points marked, one legend entry per kind), and :func:`on_curve` says
whether a point lies on one (a seed already continued, a per-row boundary point the curve
replaces on the map).
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: a curve kind's boundary kind (a continuation's ``boundary_kind``), line style and legend text
CURVE_STYLE = {
    "pd": ("period_doubling", "-", "period doubling (continued curve)"),
    "ns": ("neimark_sacker", "--", "Neimark-Sacker (continued curve)"),
    "fold": ("fold", ":", "fold (continued curve)"),
}
#: marker and legend text of each codimension-2 point (a kind of
#: :data:`dsac.analysis.curve_tests.SPECIAL_KINDS`)
SPECIAL_STYLE = {
    "1:1": ("s", "1:1 resonance"), "1:2": ("D", "1:2 resonance"),
    "1:3": ("^", "1:3 resonance"), "1:4": ("v", "1:4 resonance"),
    "fold_flip": ("P", "fold-flip"), "pd_ns": ("X", "doubling meets Neimark-Sacker"),
    "fold_ns": ("*", "fold meets Neimark-Sacker"),
}


def special_flag(kind: str) -> str:
    """A codimension-2 kind as a CF flag meaning (letters, digits, _ only): "1:2" ->
    "resonance_1to2"; the others as they are."""
    return f"resonance_{kind.replace(':', 'to')}" if ":" in kind else kind


def special_kind(flag: str) -> str:
    """The inverse of :func:`special_flag`."""
    return flag.removeprefix("resonance_").replace("to", ":") if flag.startswith(
        "resonance_") else flag


def on_curve(point, values, spans, distance: float) -> bool:
    """Whether ``point`` (2 values) lies within ``distance`` of the polyline ``values`` (n x 2),
    each parameter divided by its ``spans`` entry (the distance is a fraction of the plane)."""
    v = np.asarray(values, dtype=float).reshape(-1, 2)
    v = v[np.all(np.isfinite(v), axis=1)]
    if v.shape[0] == 0:
        return False
    span = np.asarray(spans, dtype=float)
    p = np.asarray(point, dtype=float) / span
    v = v / span
    if v.shape[0] == 1:
        return bool(np.hypot(*(v[0] - p)) <= distance)
    a, d = v[:-1], np.diff(v, axis=0)
    t = np.einsum("ij,ij->i", p - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    near = a + np.clip(t, 0.0, 1.0)[:, None] * d
    return bool(np.min(np.hypot(*(near - p).T)) <= distance)


def _meanings(da) -> list[str]:
    return str(da.attrs.get("flag_meanings", "")).split()


def curve_lines(ds) -> list[dict[str, Any]]:
    """The curves of a curves file as plain dicts, in the file's order: ``kind`` (pd, ns,
    fold), ``status``, ``values`` (n x 2, in the order of ``params``), ``params`` (the file's
    ``curve_params``), ``special`` (a list of (kind, (v1, v2)))."""
    params = str(ds.attrs["curve_params"]).split()
    kinds, stats = _meanings(ds.curve_kind), _meanings(ds.curve_status)
    sk = [special_kind(m) for m in _meanings(ds.special_kind)]
    out = []
    for i in range(ds.sizes["curve"]):
        n = int(ds.point_count.values[i])
        vals = np.column_stack([ds[p].values[i, :n] for p in params])
        special = [(sk[int(ds.special_kind.values[i, j])],
                    tuple(float(ds[f"special_{p}"].values[i, j]) for p in params))
                   for j in range(int(ds.special_count.values[i]))]
        out.append({"kind": kinds[int(ds.curve_kind.values[i])],
                    "status": stats[int(ds.curve_status.values[i])], "values": vals,
                    "params": params, "special": special})
    return out


def draw_curves(ax, ds, x: str, y: str, kinds=("pd",)) -> list:
    """The curves of ``kinds`` of the curves file ``ds`` on ``ax`` (``x`` across, ``y`` up:
    the file's two parameters): a line per curve, every codimension-2 point marked; returns
    the legend handles (one per curve kind and one per kind of point drawn)."""
    from matplotlib.lines import Line2D

    handles, seen = [], set()
    for c in curve_lines(ds):
        if c["kind"] not in kinds or len(c["values"]) == 0:
            continue
        ix, iy = c["params"].index(x), c["params"].index(y)
        _b, ls, label = CURVE_STYLE[c["kind"]]
        ax.plot(c["values"][:, ix], c["values"][:, iy], ls, color="k", lw=1.1,
                label="_nolegend_", gid=f"curve_{c['kind']}")
        if c["kind"] not in seen:
            seen.add(c["kind"])
            handles.append(Line2D([], [], color="k", lw=1.1, ls=ls, label=label))
        for kind, v in c["special"]:
            marker, text = SPECIAL_STYLE.get(kind, ("o", kind))
            ax.plot([v[ix]], [v[iy]], marker, color="tab:red", mec="k", mew=0.4, ms=4.5,
                    zorder=5, label="_nolegend_", gid=f"special_{kind}")
            if kind not in seen:
                seen.add(kind)
                handles.append(Line2D([], [], ls="", marker=marker, color="tab:red", mec="k",
                                      mew=0.4, ms=4.5, label=text))
    return handles


def off_curves(ds, boundary_kind: str, points: dict[str, np.ndarray]) -> np.ndarray:
    """Which of ``points`` (parameter -> values, the file's two parameters) lie on no curve of
    ``ds`` whose kind is a continuation's ``boundary_kind`` (its ``on_curve`` distance, each
    parameter scaled by the span of the curves' bounds): the per-row points a curve does not
    replace."""
    import json

    cfg = json.loads(ds.attrs["curves_config"])
    params = str(ds.attrs["curve_params"]).split()
    spans = [cfg["bounds"][p][1] - cfg["bounds"][p][0] for p in params]
    lines = [c["values"] for c in curve_lines(ds) if CURVE_STYLE[c["kind"]][0] == boundary_kind]
    pts = np.column_stack([np.asarray(points[p], dtype=float) for p in params])
    return np.array([not any(on_curve(pt, v, spans, float(cfg["on_curve"])) for v in lines)
                     for pt in pts], dtype=bool).reshape(len(pts))


__all__ = ["CURVE_STYLE", "SPECIAL_STYLE", "special_flag", "special_kind", "on_curve",
           "curve_lines", "draw_curves", "off_curves"]
