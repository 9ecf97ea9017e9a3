"""The paper's figures from the workflow's datasets: one function per figure, in a registry.

Each function takes ``data`` (role -> ``xarray.Dataset`` opened by
:func:`dsac.io.open_results`; the roles are the figure's ``sweeps`` in ``config/config.yaml``)
and keyword options, and returns a ``matplotlib.figure.Figure`` styled like the paper
(:mod:`dsac.plots.style`: IEEE two-column sizes, serif type, Poincaré points as red crosses)
with every axis labelled with its unit. :func:`draw` looks a figure up in :data:`FIGURES` and
writes PNG and PDF atomically (:func:`dsac.plots.style.save`).

Adding a figure: one function here (decorated with ``@figure(role=Needs(...))``: what it reads
from the sweep of each role, checked against the config on load with its keyword options, by
:func:`dsac.study.check_config`), one entry under ``figures:`` in the config, one caption
``workflow/report/<id>.rst``.

Units: angles in rad; ``θ′ = dθ/dτ`` with ``τ = ωt`` the nondimensional time (rad per unit τ);
ω in rad/s; climbs in ``d_wall`` (the wall unit); frequencies in units of the drive frequency
ω/2π; real time in s (``t = τ/ω``).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ..params import omega_from_gamma
from . import generic
from .generic import draw_bifurcation, draw_climb_rate, draw_regime_map
from .panels import (
    FigureValueError,
    cell,
    cells,
    grid_dim,
    no_gait,
    period_text,
    phase_spectra,
    values_text,
)
from .registry import FIGURES, Needs, draw, figure
from .style import (
    COL,
    POINCARE,
    THETA,
    THETA_DOT,
    pyplot,
    value_label,
)


# ============================================================================================
# data helpers
# ============================================================================================
def _json_attr(ds, key: str) -> dict:
    try:
        return json.loads(ds.attrs.get(key, "{}"))
    except (ValueError, TypeError):
        return {}



# ============================================================================================
# Fig. 2: one cycle with the flip
# ============================================================================================
def _cartoon(ax, c, k: int, sign: float, half: float, label: str, reach: float) -> None:
    """A small drawing of the robot at sample ``k`` in the map frame: walls, leg, body."""
    def frame_x(name):
        return sign * float(c[name].values[k])

    tip = (frame_x("traj_tip_x"), float(c.traj_tip_y.values[k]))
    joint = (frame_x("traj_joint_x"), float(c.traj_joint_y.values[k]))
    body = (frame_x("traj_body_x"), float(c.traj_body_y.values[k]))
    y0 = 0.5 * (max(tip[1], joint[1], body[1]) + min(tip[1], joint[1], body[1]))
    for x in (-half, half):
        ax.axvline(x, color="0.4", lw=0.8)
    ax.plot([tip[0], joint[0]], [tip[1] - y0, joint[1] - y0], "-", color="k", lw=1.4,
            solid_capstyle="round")
    ax.plot([joint[0], body[0]], [joint[1] - y0, body[1] - y0], "-", color="tab:blue", lw=0.9)
    ax.plot([body[0]], [body[1] - y0], "o", color="tab:blue", ms=2.5)
    ax.plot([joint[0]], [joint[1] - y0], "o", color="k", ms=1.2)
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for sp in ax.spines.values():
        sp.set_linewidth(0.3)
        sp.set_color("0.6")
    ax.set_title(label, fontsize=5.5, pad=1.5)


@figure(cycle=Needs(("trajectory",)))
def fig2_cycle(data: dict[str, Any], value: float | None = None, cartoons: bool = True):
    """Fig. 2: phase plot (θ, θ′) of one climbing cycle in the map's frame, with the flip."""
    plt = pyplot()
    from matplotlib.patches import ConnectionPatch

    ds = data["cycle"]
    dim = grid_dim(ds)
    c = ds.isel({dim: 0}) if value is None else cell(ds, dim, value)
    n = int(c.traj_n)
    n = int(np.sum(np.asarray(c.traj_leap.values[:n]) == 0))  # the first leap: one cycle
    th = np.asarray(c.traj_theta_frame.values[:n])
    td = np.asarray(c.traj_theta_dot_frame.values[:n])
    st = np.asarray(c.traj_stance.values[:n])
    sign = (-1.0) ** (np.asarray(c.traj_leap.values[:n]) + st)
    fig, ax = plt.subplots(figsize=(COL, 3.4))
    fl = st == 0
    sta = st == 1
    ax.plot(th[fl], td[fl], "-", color="k", label="flight")
    ax.plot(th[sta], td[sta], "-", color="0.45", lw=1.4, label="stance")
    i_fl, i_st = np.nonzero(fl)[0], np.nonzero(sta)[0]
    if i_fl.size and i_st.size:
        pre = (th[i_fl[-1]], td[i_fl[-1]])
        j0 = i_st[0]
        post = (-th[j0], -td[j0])  # just after the impact, before the flip
        ax.plot([pre[0], post[0]], [pre[1], post[1]], ":", color="k", lw=0.8, label="impact")
        ax.plot([post[0], th[j0]], [post[1], td[j0]], "--", color="tab:blue", lw=0.8,
                label=r"flip $(\theta, \theta') \to (-\theta, -\theta')$")
    z = (float(c.theta_star), float(c.theta_dot_star)) if "theta_star" in c else (th[0], td[0])
    ax.plot(*z, markersize=6, mew=1.2, label="release (Poincaré point)", **POINCARE)
    ax.set_xlabel(THETA + " (map frame)")
    ax.set_ylabel(THETA_DOT)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize=5.5,
              handlelength=1.6, columnspacing=1.0)
    yl = ax.get_ylim()
    ax.set_ylim(yl[0], yl[1] + 0.6 * (yl[1] - yl[0]))  # room for the cartoons
    if cartoons and "traj_tip_x" in c and i_fl.size and i_st.size:
        half = 0.5 * float(_json_attr(ds, "model_reading").get("wall_gap", 1.0))
        picks = [(0, "release"), (int(i_fl[len(i_fl) // 2]), "flight"),
                 (int(i_fl[-1]), "impact"), (int(i_st[len(i_st) // 2]), "stance")]
        ys = np.concatenate([c.traj_tip_y.values[:n] - c.traj_joint_y.values[:n],
                             c.traj_body_y.values[:n] - c.traj_joint_y.values[:n]])
        xs = np.concatenate([np.abs(c.traj_body_x.values[:n]), np.abs(c.traj_joint_x.values[:n])])
        reach = 1.05 * max(0.5 * float(np.nanmax(ys) - np.nanmin(ys)), float(np.nanmax(xs)), half)
        for j, (k, label) in enumerate(picks):
            inset = ax.inset_axes((0.01 + 0.25 * j, 0.62, 0.23, 0.37))
            _cartoon(inset, c, k, sign[k], half, label, reach)
            con = ConnectionPatch(xyA=(0.5, 0.0), coordsA=inset.transAxes, xyB=(th[k], td[k]),
                                  coordsB=ax.transData, color="0.6", lw=0.4, arrowstyle="-|>",
                                  mutation_scale=5)
            ax.add_artist(con)
    fig.tight_layout()
    return fig


# ============================================================================================
# Fig. 3: the A-omega stability map
# ============================================================================================
@figure(check=generic._check_regime_map,
        map=Needs(("classify",), ndim=2, dims=("A", "omega")),
        boundary=Needs(("continuation",), dims=("A", "omega"), optional=True),
        curves=Needs(ndim=None, optional=True, curves=True))
def fig3_stability_map(data: dict[str, Any]):
    """Fig. 3: regimes over (ω, A) with the period-doubling boundary: the continued curve of
    the map sweep's ``curves`` (role ``curves``), and the continuation's per-row points where
    no curve passes (role ``boundary``) (the generic regime map,
    :func:`dsac.plots.generic.regime_map`, on the paper's axes)."""
    return draw_regime_map(data["map"], data.get("boundary"), "omega", "A",
                           kinds=("period_doubling",), curves=data.get("curves"))


# ============================================================================================
# Figs. 4 and 8: bifurcation diagrams
# ============================================================================================
@figure(bif=Needs(("orbit",), dims=("omega",)))
def fig4_bifurcation_omega(data: dict[str, Any], n_points: int | None = None):
    """Fig. 4: bifurcation diagram, θ at release against ω (forward orbits, transients dropped)."""
    return draw_bifurcation(data["bif"], "omega", n_points=n_points)


@figure(bif=Needs(("orbit",), dims=("l_s",)))
def fig8_bifurcation_ls(data: dict[str, Any], n_points: int | None = None):
    """Fig. 8: bifurcation diagram, θ at release against the link ratio l_s."""
    return draw_bifurcation(data["bif"], "l_s", n_points=n_points)


# ============================================================================================
# Fig. 7: climb rate
# ============================================================================================
@figure(bif=Needs(("climb",)))
def fig7_climb_rate(data: dict[str, Any]):
    """Fig. 7: average climb per leap (N maps after transients) against ω."""
    ds = data["bif"]
    return draw_climb_rate(ds, grid_dim(ds))


#: Figs. 5, 6, 9: phase plots (trajectory), Poincaré points (orbit), spectra, one row per value
CASES = Needs(("trajectory", "orbit", "spectrum"))


@figure(cases=CASES)
def fig5_omega_15_30(data: dict[str, Any], values=(15.0, 30.0), closeup=False, f_max=None):
    """Fig. 5: phase plots with Poincaré points and Welch spectra at ω = 15 and 30 rad/s."""
    return phase_spectra(data["cases"], values, closeup, f_max)


def doubling_cases(ds, dim: str, n: int = 3) -> list[float]:
    """``n`` values of a sweep around its first period doubling (:func:`generic.doublings`):
    the last stable period-1 value, then the period-2 ones past it (the stable period-1 ones
    before it when the period-2 band is shorter); :class:`FigureValueError` when the sweep's
    cells hold no doubling."""
    found = generic.doublings(ds, dim)
    if not found:
        raise FigureValueError(f"no period doubling among the cells of {dim} = "
                               f"{values_text(ds[dim].values)}: give options.values")
    v, way = found[0]
    grid = sorted(float(x) for x in ds[dim].values)
    if way == "decreases":
        grid = grid[::-1]
    i = grid.index(float(v))
    lo = max(0, min(i - 1, len(grid) - n))
    out = grid[lo:lo + n]
    return sorted(out) if way == "increases" else sorted(out, reverse=True)


@figure(cases=CASES)
def fig5b_omega_doubling(data: dict[str, Any], values=None, closeup=False, f_max=None):
    """Fig. 5b (not in the paper): as Fig. 5 across the model's own period doubling at A = 0.8:
    ``values`` (default: the cells around the first doubling of the sweep,
    :func:`doubling_cases`, so that a preset shows its own doubling)."""
    ds = data["cases"]
    values = values if values is not None else doubling_cases(ds, grid_dim(ds))
    return phase_spectra(ds, values, closeup, f_max)


@figure(cases=CASES)
def fig6_omega_55_60(data: dict[str, Any], values=(55.0, 60.0), closeup=True, f_max=None):
    """Fig. 6: phase plots, spectra and close-ups of the Poincaré points at ω = 55 and 60 rad/s."""
    return phase_spectra(data["cases"], values, closeup, f_max)


@figure(cases=CASES)
def fig9_ls_cases(data: dict[str, Any], values=(0.9, 0.8, 0.73, 0.715, 0.69), closeup=True,
                  f_max=None):
    """Fig. 9: phase plots, spectra and close-ups at l_s = 0.9, 0.8, 0.73, 0.715, 0.69."""
    return phase_spectra(data["cases"], values, closeup, f_max)


@figure(cases=CASES)
def fig9b_ls_doubling(data: dict[str, Any], values=(1.2, 1.0, 0.9), closeup=False, f_max=None):
    """Fig. 9b (not in the paper): as Fig. 9 across this model's period doubling in l_s."""
    return phase_spectra(data["cases"], values, closeup, f_max)


# ============================================================================================
# Fig. 12: theta and phi against time
# ============================================================================================
@figure(cases=Needs(("trajectory",), dims=("omega", "gamma")))
def fig12_time_series(data: dict[str, Any], values=(15.3, 19.0), n_leaps: int | None = None):
    """Fig. 12 (simulated): θ and ϕ against time at ω = 15.3 and 19 rad/s, releases marked ×."""
    plt = pyplot()
    ds = data["cases"]
    dim = grid_dim(ds)
    values = list(values) if values is not None else list(ds[dim].values)
    sel = cells(ds, dim, values)
    fig, axes = plt.subplots(len(values), 1, figsize=(COL, 1.5 * len(values) + 0.3), squeeze=False)
    for r, c in enumerate(sel):
        w = float(c.omega) if "omega" in c.coords else float(omega_from_gamma(float(c.gamma)))
        n = int(c.traj_n)
        if n_leaps is not None:
            n = int(np.sum(np.asarray(c.traj_leap.values[:n]) < int(n_leaps)))
        t = c.traj_t.values[:n] / w
        ax = axes[r, 0]
        ax.plot(t, c.traj_theta.values[:n], "-", color="k", label=r"$\theta$")
        ax.plot(t, c.traj_phi.values[:n], "--", color="0.5", label=r"$\phi$")
        rt = c.release_t.values
        ok = np.isfinite(rt)
        if n_leaps is not None:
            ok &= np.arange(rt.size) <= int(n_leaps)
        ax.plot(rt[ok] / w, c.release_theta.values[ok], markersize=4, mew=0.8,
                label="Poincaré points (with flip)", **POINCARE)
        ax.set_ylabel("angle (rad)")
        tag = "abcdefgh"[r] if r < 8 else str(r)
        why = no_gait(c)  # no gait: the samples are the transient's last leaps before it fails
        ax.set_title(f"({tag}) {value_label(dim, float(c[dim]))}: {period_text(c)}"
                     + (f"\n{why}; shown: its last leaps before the failure" if why else ""),
                     loc="left",
                     fontsize=7, pad=2)
        ax.set_xlim(t.min(), t.max())
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=3, fontsize=6, bbox_to_anchor=(0.5, 1.0))
    axes[-1, 0].set_xlabel("time $t$ (s)")
    fig.tight_layout(h_pad=0.3, rect=(0, 0, 1, 0.95))
    return fig


#: the paper's figures (the registry also holds the generic ones, dsac.plots.generic.GENERIC)
PAPER = tuple(f for f in FIGURES if f not in generic.GENERIC)

__all__ = ["FIGURES", "PAPER", "Needs", "figure", "draw", *PAPER]
