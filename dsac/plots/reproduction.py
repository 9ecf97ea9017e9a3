"""The reproduction study's figures (:mod:`dsac.reproduction`): the verdict matrix of the
claims per setup, the basin of attraction of the Table I gait, the friction the stable gaits
need and where the release rule changes the stability verdict over Fig. 3's plane.

Each function takes the study's rows or Dataset and returns a matplotlib Figure drawn in the
paper style; save it inside :func:`paper_style` (the style's dpi and PDF font type apply when
saving): ``with paper_style(): save(fig, png, pdf)``.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import BASIN_MEANING, BASIN_OUTCOMES
from ..reproduction import (
    CLAIM_ROWS,
    CONTACT_VERDICTS,
    OMEGA_TABLE_I,
    TABLE_I,
    VERDICTS,
    claim_of,
    scores,
)
from .style import (
    COL,
    OMEGA,
    PAGE,
    POINCARE,
    THETA,
    THETA_DOT,
    edges,
    paper_style,
    pyplot,
    save,
)

VERDICT_COLOURS = {"agree": "#74c476", "differ": "#fd8d3c", "not reproducible": "#d9d9d9",
                   "reproduced only by an inadmissible gait": "#9e9ac8"}


def _short_value(r: dict) -> str:
    """A few characters for a matrix cell."""
    c = claim_of(r["claim"])
    v = r.get("value")
    try:
        v = float(v)
    except (TypeError, ValueError):
        v = math.nan
    if r["verdict"] == "not reproducible":
        return ""
    if c == "table1_p1":
        return f"|λ| {v:.2f}"
    if c in ("pd_omega", "pd_A", "ls_pd"):
        return f"{v:.3g}" if math.isfinite(v) else "none"
    if c in ("qp_55", "p10_60", "exp_15_3", "exp_19"):
        if not math.isfinite(v):
            return ""
        return "QP/χ" if v == 0 else f"P{int(v)}"
    if c == "ls_cascade":
        return f"{int(v)}/5" if math.isfinite(v) else ""
    if c == "climb_jump":
        return f"{100 * v:+.1f}%" if math.isfinite(v) else ""
    if c == "feigenbaum":
        return f"δ {v:.2f}" if math.isfinite(v) else ""
    if c == "eq3":
        return f"λn {v:.2f}" if math.isfinite(v) else ""
    if c == "fig3_regions":
        return f"{int(v)} P1" if math.isfinite(v) else ""
    return ""


def short_setup(name: str) -> str:
    """``below/folded/s=+1/D=1/paper`` -> ``below folded +1 D1``; scales unchanged."""
    parts = name.split(" ", 1)
    bits = parts[0].split("/")
    if len(bits) != 5:
        return name
    leg, body, s, d, rel = bits
    out = f"{leg} {body} {s[2:]} D{d[2:]}" + ("" if rel == "paper" else f" {rel}")
    return out + (f" {parts[1]}" if len(parts) > 1 else "")


def fig_readings(rows: list[dict]):
    """Verdict matrix: setups (rows) x claims (columns), coloured by verdict, with our value."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    setups = list(dict.fromkeys(r["setup"] for r in rows))
    by = {(r["setup"], r["claim"]): r for r in rows}
    grid = np.full((len(setups), len(CLAIM_ROWS)), np.nan)
    with paper_style() as plt:
        fig, ax = plt.subplots(figsize=(PAGE, 0.17 * len(setups) + 1.6))
        for i, su in enumerate(setups):
            for j, c in enumerate(CLAIM_ROWS):
                r = by.get((su, c))
                if r is not None:
                    grid[i, j] = VERDICTS.index(r["verdict"])
        cmap = ListedColormap([VERDICT_COLOURS[v] for v in VERDICTS])
        ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, vmin=-0.5, vmax=2.5, aspect="auto",
                  interpolation="nearest")
        for i, su in enumerate(setups):
            for j, c in enumerate(CLAIM_ROWS):
                r = by.get((su, c))
                if r is not None:
                    ax.text(j, i, _short_value(r), ha="center", va="center", fontsize=4.2)
        sc = scores(rows)
        ax.set_yticks(range(len(setups)))
        ax.set_yticklabels([f"{short_setup(su)}  [{sc[su]['agree']}/{sc[su]['differ']}]"
                            for su in setups], fontsize=5)
        ax.set_xticks(range(len(CLAIM_ROWS)))
        ax.set_xticklabels([c.replace("[L_s_fixed]", " (L_s)").replace("[l_fixed]", " (l)")
                            for c in CLAIM_ROWS], rotation=40, ha="right", fontsize=5.5)
        ax.set_xticks(np.arange(len(CLAIM_ROWS) + 1) - 0.5, minor=True)
        ax.set_yticks(np.arange(len(setups) + 1) - 0.5, minor=True)
        ax.grid(which="minor", color="white", lw=0.6)
        ax.tick_params(which="both", length=0)
        ax.set_title("Paper claims per model reading and scale "
                     "[agree/differ]; cell: our value", fontsize=7)
        ax.legend(handles=[Patch(facecolor=VERDICT_COLOURS[v], label=v) for v in VERDICTS],
                  loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=6)
        fig.tight_layout(pad=1.5)
    return fig


BASIN_COLOURS = {"gait": "#6baed6", "other_attractor": "#e6550d", "not_settled": "#a1d99b",
                 "no_wall": "#bdbdbd", "blocked": "#f0f0f0", "fall": "#756bb1",
                 "nonfinite": "#000000", "flagged": "#fdd0a2", "step_limit": "#54278f"}


def fig_basin(ds):
    """Basin of attraction panels (one per blocked_depth) in the (theta, theta') section."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    names = list(BASIN_OUTCOMES)
    cmap = ListedColormap([BASIN_COLOURS[n] for n in names])
    norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    depths = ds.blocked_depth.values
    with paper_style() as plt:
        fig, axes = plt.subplots(1, len(depths), figsize=(PAGE, 2.9), squeeze=False,
                                 sharey=True)
        present = set()
        for k, bd in enumerate(depths):
            ax = axes[0, k]
            o = ds.outcome.isel(blocked_depth=k).values
            present |= {names[c] for c in np.unique(o)}
            ax.pcolormesh(edges(ds.theta.values), edges(ds.theta_dot.values), o, cmap=cmap,
                          norm=norm, shading="flat", rasterized=True)
            ax.plot([ds.attrs.get("gait_theta", np.nan)], [ds.attrs.get("gait_theta_dot", np.nan)],
                    ms=6, mew=1.2, **POINCARE)
            frac = float(np.mean(o == names.index("gait")))
            lab = "lifted (inf)" if not math.isfinite(bd) else f"{bd:g}"
            ax.set_title(f"blocked_depth {lab}: {100 * frac:.1f} % of the window reach the gait",
                         fontsize=7)
            ax.set_xlabel(THETA)
            if k == 0:
                ax.set_ylabel(THETA_DOT)
        handles = [Patch(facecolor=BASIN_COLOURS[n], edgecolor="0.5", lw=0.3,
                         label=BASIN_MEANING[n]) for n in names if n in present]
        fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=6,
                   bbox_to_anchor=(0.5, -0.02))
        fig.tight_layout(rect=(0, 0.12, 1, 1))
    return fig


def _mark_table1(ax) -> None:
    ax.plot([OMEGA_TABLE_I], [TABLE_I.A], marker="*", color="k", ms=6, ls="none",
            label="Table I")


def fig_friction(ds, vmin: float = 0.5, vmax: float = 20.0):
    """Friction coefficient the stable gaits need across the (omega, A) map (log colour,
    clipped to [vmin, vmax]); red crosses: stable gaits whose wall would have to pull."""
    from matplotlib.colors import LogNorm

    f = ds.friction_demand.transpose("A", "omega").values
    w, A = ds.omega.values, ds.A.values
    with paper_style() as plt:
        fig, ax = plt.subplots(figsize=(COL, 3.0))
        finite = np.where(np.isfinite(f), f, np.nan)
        ax.set_facecolor("0.85")  # no stable gait
        pm = ax.pcolormesh(edges(w), edges(A), np.ma.masked_invalid(finite), cmap="viridis",
                           norm=LogNorm(vmin, vmax), shading="flat", rasterized=True)
        tens = np.isinf(f)
        if np.any(tens):
            ii, jj = np.nonzero(tens)
            ax.plot(w[jj], A[ii], "x", color="red", ms=2.5, mew=0.6, ls="none",
                    label="tension: no friction suffices")
        try:
            cs = ax.contour(w, A, np.where(np.isfinite(finite), finite, np.nan),
                            levels=[1, 2, 4], colors="w", linewidths=0.6)
            ax.clabel(cs, fmt=lambda x: f"μ={x:g}", fontsize=5)
        except (ValueError, IndexError):
            pass
        _mark_table1(ax)
        cb = fig.colorbar(pm, ax=ax, extend="both")
        cb.set_label(r"friction needed $\max|\lambda_t|/|\lambda_n|$")
        ax.set_xlabel(OMEGA)
        ax.set_ylabel(r"$A$ (rad)")
        ax.set_title("friction the stable gait needs (P1 or P2); grey: no stable gait",
                     fontsize=6.5)
        ax.legend(loc="upper right", fontsize=5.5, framealpha=0.8, frameon=True)
        fig.tight_layout()
    return fig


CONTACT_COLOURS = {"same_stable": "#9ecae1", "same_unstable": "#fdd0a2",
                   "paper_only_stable": "#e6550d", "contact_only_stable": "#31a354",
                   "no_p1_paper": "#bcbddc", "no_p1_contact": "#969696", "no_p1": "#f0f0f0"}
CONTACT_LABELS = {"same_stable": "P1 stable with both releases",
                  "same_unstable": "P1 unstable with both",
                  "paper_only_stable": "stable with eq. (3) only",
                  "contact_only_stable": "stable with eq. (2) only",
                  "no_p1_paper": "P1 with eq. (2) only", "no_p1_contact": "P1 with eq. (3) only",
                  "no_p1": "no P1"}


def fig_contact(ds):
    """Where release "contact" (eq. 2) changes the stability verdict of Fig. 3's map."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    names = list(CONTACT_VERDICTS)
    v = ds.contact_vs_paper.transpose("A", "omega").values
    w, A = ds.omega.values, ds.A.values
    cmap = ListedColormap([CONTACT_COLOURS[n] for n in names])
    norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    with paper_style() as plt:
        fig, ax = plt.subplots(figsize=(COL, 3.1))
        ax.pcolormesh(edges(w), edges(A), np.ma.masked_less(v, 0), cmap=cmap, norm=norm,
                      shading="flat", rasterized=True)
        lam = ds.lambda_n_release.transpose("A", "omega").values
        if np.sum(np.isfinite(lam)) > 4:
            try:
                cs = ax.contour(w, A, lam, levels=[-0.4, -0.2, 0.0], colors="k",
                                linewidths=0.5, linestyles=["--", "--", "-"])
                ax.clabel(cs, fmt=lambda x: rf"$\lambda_n$={x:g}", fontsize=5)
            except (ValueError, IndexError):
                pass
        _mark_table1(ax)
        handles = [Patch(facecolor=CONTACT_COLOURS[n], edgecolor="0.5", lw=0.3,
                         label=CONTACT_LABELS[n]) for n in names if np.any(v == names.index(n))]
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                  fontsize=5.5)
        ax.set_xlabel(OMEGA)
        ax.set_ylabel(r"$A$ (rad)")
        ax.set_title(r"P1 stability, release eq. (2) vs eq. (3); lines: $\lambda_n(2\pi)$",
                     fontsize=6.5)
        fig.tight_layout()
    return fig


#: the warning every panel of the torus figure carries: its gaits are not admissible
WALL_PULL = "needs the wall to pull"


def torus_warning(ds) -> str:
    """One sentence per omega of :func:`dsac.reproduction.analogue.analogue_dataset`: how much
    the attractor needs the wall to pull (the stances with lambda_n >= 0, the largest)."""
    parts = []
    for i, w in enumerate(ds.omega.values):
        parts.append(f"{float(w):g} rad/s: λn ≥ 0 in {int(ds.pulled_stances.values[i])} of "
                     f"{min(int(ds.attrs['n_forces']), int(np.isfinite(ds.theta[i]).sum()))} "
                     f"stances, max λn = {float(ds.max_lambda_n.values[i]):+.3f}")
    return (f"NOT ADMISSIBLE: each of these gaits {WALL_PULL} (tension_landing, tension_stance; "
            "no friction coefficient suffices).\n" + "; ".join(parts))


def fig_torus_analogue(ds):
    """The leg_com 0.55 torus (:mod:`dsac.reproduction.analogue`), beside the paper's Fig. 6,
    not in its place: per omega, (a) the Poincaré points of the attractor with the unstable
    period-1 point, (b) its Welch spectrum; the wall-pull warning above both."""
    from matplotlib.lines import Line2D

    plt = pyplot()
    rows = ds.omega.size
    fig, axes = plt.subplots(rows, 2, figsize=(PAGE * 0.8, 1.7 * rows + 1.0), squeeze=False,
                             gridspec_kw={"width_ratios": [1.1, 1.0]})
    for r, w in enumerate(ds.omega.values):
        ax, axs = axes[r, 0], axes[r, 1]
        th, td = ds.theta.values[r], ds.theta_dot.values[r]
        ok = np.isfinite(th)
        k = int(ds.period.values[r])
        ax.plot(th[ok], td[ok], markersize=2.5 if k else 1.2, mew=0.5,
                rasterized=not k, **POINCARE)
        ax.plot(ds.p1_theta.values[r], ds.p1_theta_dot.values[r], "o", mfc="none", mec="k",
                ms=4, mew=0.7)
        kind = f"locked: period {k}" if k else "quasi-periodic: an invariant curve"
        mod, ang = float(ds.p1_modulus.values[r, 0]), float(ds.p1_angle.values[r, 0])
        ax.set_title(f"ω = {float(w):g} rad/s: {kind}, {WALL_PULL}\n({int(ok.sum())} points "
                     f"after {int(ds.attrs['n_transient'])} leaps; P1 |λ| = {mod:.4f} at "
                     f"{ang:.1f}°)", fontsize=6, loc="left")
        ax.set_ylabel(THETA_DOT if r == rows - 1 else r"$\theta'$")
        p = ds.psd.values[r]
        good = np.isfinite(p) & (p > 0)
        if good.any():
            axs.semilogy(ds.freq.values[good], p[good], "-", color="k", lw=0.6)
            axs.set_ylim(float(p[good].max()) * 1e-9, float(p[good].max()) * 30)
        else:
            axs.text(0.5, 0.5, "no spectrum", transform=axs.transAxes, ha="center")
        axs.set_xlim(0, float(ds.freq.values.max()))
        axs.set_ylabel("PSD (rad$^2$)")
        axs.set_title(f"ω = {float(w):g} rad/s: Welch spectrum of θ (map frame)",
                      fontsize=6)
    axes[-1, 0].set_xlabel(THETA + " (map frame)")
    axes[-1, 1].set_xlabel(r"frequency ($\omega/2\pi$)")
    fig.suptitle("Not the paper's model: the closest analogue of Fig. 6 in this model family. "
                 "Leg centre of mass 0.55 L from the tip,\nJ_Bs = 0, release eq. (3), "
                 f"A = {float(ds.attrs['A']):g} rad, no ω scale; a Neimark–Sacker torus of the "
                 "period-1 gait (no period doubling before it)", fontsize=6.5, y=0.995)
    fig.text(0.5, 0.925, torus_warning(ds), ha="center", va="top", fontsize=6, color="tab:red",
             bbox={"fc": "white", "ec": "tab:red", "lw": 0.6, "pad": 2})
    fig.legend(handles=[Line2D([], [], markersize=3, mew=0.6, label="Poincaré points "
                               "(attractor)", **POINCARE),
                        Line2D([], [], marker="o", ls="none", mfc="none", mec="k", ms=4,
                               label="unstable period-1 point (Newton)"),
                        Line2D([], [], color="k", lw=0.6, label="PSD on the attractor")],
               loc="lower center", ncol=3, fontsize=6, bbox_to_anchor=(0.5, 0.0))
    fig.tight_layout(rect=(0, 0.05, 1, 0.89), h_pad=0.8)
    return fig


__all__ = ["VERDICT_COLOURS", "BASIN_COLOURS", "CONTACT_COLOURS", "CONTACT_LABELS",
           "short_setup", "fig_readings", "fig_basin", "fig_friction", "fig_contact",
           "WALL_PULL", "torus_warning", "fig_torus_analogue", "paper_style", "save"]
