"""Bifurcation curves on a figure: reading a sweep's curves file, drawing its curves.

A curves file (``results/sweeps/<sweep>.curves.nc``, :mod:`dsac.study.curves`) holds curves
over two parameters (its ``curve_params``); :func:`curve_lines` reads them as plain dicts,
:func:`draw_curves` draws them over the axes of a regime map of the same plane (a line per
curve, its stretches through gaits that are not gaits grey and thinner and its codimension-2
points there hollow, one legend entry per kind and one saying "not a gait" when any), and
:func:`on_curve` says whether a point lies on one (a seed already continued, a per-row
boundary point the curve replaces on the map).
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


def _admissible(ds, i: int, n: int) -> np.ndarray:
    """The curve ``i``'s points' admissibility (n booleans); a file without the variable or a
    point without a value (-1) counts as admissible (nothing says it is not)."""
    if "admissible" not in ds:
        return np.ones(n, dtype=bool)
    return np.asarray(ds["admissible"].values[i, :n]) != 0


def curve_lines(ds) -> list[dict[str, Any]]:
    """The curves of a curves file as plain dicts, in the file's order: ``kind`` (pd, ns,
    fold), ``status``, ``values`` (n x 2, in the order of ``params``), ``params`` (the file's
    ``curve_params``), ``admissible`` (n booleans: the gait at each point is one), ``special``
    (a list of (kind, (v1, v2), admissible): a point between two curve points is at a gait
    only if both are)."""
    params = str(ds.attrs["curve_params"]).split()
    kinds, stats = _meanings(ds.curve_kind), _meanings(ds.curve_status)
    sk = [special_kind(m) for m in _meanings(ds.special_kind)]
    out = []
    for i in range(ds.sizes["curve"]):
        n = int(ds.point_count.values[i])
        vals = np.column_stack([ds[p].values[i, :n] for p in params])
        adm = _admissible(ds, i, n)
        special = []
        for j in range(int(ds.special_count.values[i])):
            k = int(ds.special_index.values[i, j]) if "special_index" in ds else -1
            near = adm[max(k, 0):k + 2] if 0 <= k < n else adm
            special.append((sk[int(ds.special_kind.values[i, j])],
                            tuple(float(ds[f"special_{p}"].values[i, j]) for p in params),
                            bool(np.all(near))))
        out.append({"kind": kinds[int(ds.curve_kind.values[i])],
                    "status": stats[int(ds.curve_status.values[i])], "values": vals,
                    "params": params, "admissible": adm, "special": special})
    return out


#: how an inadmissible stretch of a curve is drawn: the curve's line style in this colour and
#: width (thinner and grey beside the admissible stretches' black, 1.1)
INADMISSIBLE_STYLE = {"color": "0.5", "lw": 0.8}
#: the legend text of the inadmissible stretches (:data:`dsac.params.MU_MAX` filled in)
INADMISSIBLE_LABEL = "not a gait: needs the wall to pull or friction > μ = {mu:g}"
#: what a special point's legend text gains when one of its kind is drawn hollow
HOLLOW_NOTE = " (hollow: not a gait)"


def _runs(xy: np.ndarray, good: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The polyline ``xy`` (n x 2) as two lines, NaN rows between their pieces: the segments
    whose two ends are both ``good``, and the others (each segment in exactly one)."""
    seg = good[:-1] & good[1:]
    parts: tuple[list, list] = ([], [])
    start = 0
    for j in range(1, len(seg) + 1):  # a piece ends where the kind of segment changes
        if j == len(seg) or seg[j] != seg[start]:
            parts[0 if seg[start] else 1].append(xy[start:j + 1])
            start = j
    gap = np.full((1, 2), np.nan)
    join = lambda ps: (np.concatenate([r for p in ps for r in (p, gap)][:-1])  # noqa: E731
                       if ps else np.empty((0, 2)))
    return join(parts[0]), join(parts[1])


def draw_curves(ax, ds, x: str, y: str, kinds=("pd",)) -> list:
    """The curves of ``kinds`` of the curves file ``ds`` on ``ax`` (``x`` across, ``y`` up:
    the file's two parameters): a line per curve (its stretches through inadmissible gaits
    in :data:`INADMISSIBLE_STYLE`, gid ``curve_<kind>_inadmissible``), every codimension-2
    point marked (hollow at an inadmissible gait); returns the legend handles (one per curve
    kind, one per kind of point drawn, one for the inadmissible stretches if any)."""
    from matplotlib.lines import Line2D

    from ..params import MU_MAX

    handles, seen, hollow, bad_line = [], {}, set(), False
    for c in curve_lines(ds):
        if c["kind"] not in kinds or len(c["values"]) == 0:
            continue
        ix, iy = c["params"].index(x), c["params"].index(y)
        _b, ls, label = CURVE_STYLE[c["kind"]]
        xy, adm = c["values"][:, [ix, iy]], c["admissible"]
        good, bad = (xy, np.empty((0, 2))) if adm.all() else _runs(xy, adm)
        if len(good):
            ax.plot(good[:, 0], good[:, 1], ls, color="k", lw=1.1, label="_nolegend_",
                    gid=f"curve_{c['kind']}")
        if len(bad):
            bad_line = True
            ax.plot(bad[:, 0], bad[:, 1], ls, **INADMISSIBLE_STYLE, label="_nolegend_",
                    gid=f"curve_{c['kind']}_inadmissible")
        if c["kind"] not in seen:
            seen[c["kind"]] = len(handles)
            handles.append(Line2D([], [], color="k", lw=1.1, ls=ls, label=label))
        for kind, v, ok in c["special"]:
            marker, text = SPECIAL_STYLE.get(kind, ("o", kind))
            face = {} if ok else {"mfc": "none", "mec": "tab:red", "mew": 0.9}
            ax.plot([v[ix]], [v[iy]], marker, **{"color": "tab:red", "mec": "k", "mew": 0.4,
                                                 **face}, ms=4.5, zorder=5,
                    label="_nolegend_", gid=f"special_{kind}")
            if kind not in seen:
                seen[kind] = len(handles)
                handles.append(None)
            if not ok:
                hollow.add(kind)
            h = {"mfc": "none", "mec": "tab:red", "mew": 0.9} if kind in hollow else {}
            handles[seen[kind]] = Line2D(
                [], [], ls="", marker=marker, **{"color": "tab:red", "mec": "k", "mew": 0.4,
                                                 **h}, ms=4.5,
                label=text + (HOLLOW_NOTE if kind in hollow else ""))
    if bad_line:
        handles.append(Line2D([], [], ls="-", **INADMISSIBLE_STYLE,
                              label=INADMISSIBLE_LABEL.format(mu=MU_MAX)))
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


__all__ = ["CURVE_STYLE", "SPECIAL_STYLE", "INADMISSIBLE_STYLE", "INADMISSIBLE_LABEL",
           "HOLLOW_NOTE", "special_flag", "special_kind", "on_curve", "curve_lines",
           "draw_curves", "off_curves"]
