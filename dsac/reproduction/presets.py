"""Named presets: a scored setup of the search (:mod:`.search`) under a name, for the command
line (``--preset paper_fit``) and the workflow config (``preset: paper_fit``).

A preset is a fit, not a reading of the paper: its :class:`Setup` (release, leg mass position,
body inertia, the omega scale, the way l_s is varied) scored best under the search's rule
(docs/REPRODUCTION.md §6), and ``score``/``wrong`` say how well and what it still gets wrong.

**What a preset does to the paper's values** (:meth:`Preset.params`, :meth:`Preset.physical`):
the paper's omega maps to the model's ``omega_scale * omega`` -- carried as the physical set's
``g / omega_scale**2``, so that every omega -> gamma conversion (a flag, a grid, a continuation
in omega) goes through it -- and a gamma given directly (Table I's 0.03486 when none is) to
``gamma / omega_scale**2``; A is the paper's (the search scales gamma only). ``leg_com`` and
``J_Bs`` are the preset's unless given. With ``ls_mode = "l_fixed"`` a link ratio l_s given
without L_s keeps the body length: ``L_s = l_s0 L_s0 / l_s`` (Table I: 4/3 / l_s).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..params import Params, Physical, Reading
from .setups import TABLE_I, Setup, ls_params


@dataclass(frozen=True)
class Preset:
    """A named setup: ``setup`` (numbers only, one l_s mode), its ``score`` under the search's
    rule, the claims it reproduces (``agrees``) and what it gets wrong (``wrong``)."""

    name: str
    setup: Setup
    score: str
    #: (claim, verdict, what the preset gives) for each claim, as check_setup found them
    claims: tuple[tuple[str, str, str], ...]
    wrong: str

    @property
    def agrees(self) -> tuple[str, ...]:
        return tuple(c for c, v, _o in self.claims if v == "agree")

    def __post_init__(self) -> None:
        s = self.setup
        if s.A_scale != 1.0 or isinstance(s.omega_scale, str) or s.ls_mode is None:
            raise ValueError(f"preset {self.name!r}: a preset scales omega only, by a number, "
                             "and names one ls_mode")

    @property
    def k(self) -> float:
        return float(self.setup.omega_scale)

    def physical(self, phys: Physical | None = None) -> Physical:
        """The physical set whose omega -> gamma conversion maps the paper's omega."""
        p = phys or Physical()
        return p.replace(g=p.g / self.k**2)

    def params(self, given: dict[str, float] | None = None) -> Params:
        """The model's parameters from the paper's ``given`` values (names of
        :data:`dsac.params.MODEL_PARAMS`; the rest Table I's; module docstring)."""
        g = dict(given or {})
        base = TABLE_I.replace(leg_com=self.setup.leg_com, J_Bs=self.setup.J_Bs)
        p = base.replace(**{k: v for k, v in g.items() if k != "l_s"})
        p = p.replace(gamma=p.gamma / self.k**2)
        if "l_s" in g:
            p = p.replace(l_s=g["l_s"]) if "L_s" in g else ls_params(p, g["l_s"],
                                                                      self.setup.ls_mode, p)
        return p

    def body_length(self, p: Params) -> float | None:
        """l / d_wall held when l_s varies (``l_fixed``), or None (``L_s_fixed``)."""
        return p.l_s * p.L_s if self.setup.ls_mode == "l_fixed" else None

    def model(self, A: float | None = None, omega: float | None = None,
              l_s: float | None = None, **opts):
        """The preset's model at the paper's A, omega (rad/s), l_s (Table I where None)."""
        return self.setup.model(A=A, omega=omega, l_s=l_s, ls_mode=self.setup.ls_mode, **opts)

    def describe(self) -> dict:
        return {"preset": self.name, **self.setup.describe(), "score": self.score}


class PresetFamily:
    """A model family for :func:`dsac.analysis.continuation` under a preset: ``replace`` maps
    the paper's gamma (``/ omega_scale**2``) and, with ``l_fixed``, l_s at the body length
    ``l`` (L_s = l / l_s); the rest is :meth:`dsac.Model.replace`."""

    def __init__(self, model, preset: Preset, l_body: float | None) -> None:
        self.model = model
        self.preset = preset
        self.l_body = l_body
        self.state_dim = model.state_dim

    def __getattr__(self, name: str):  # the rest (params, physical, ...) is the model's
        return getattr(self.model, name)

    def replace(self, **kw):
        kw = dict(kw)
        if "gamma" in kw:
            kw["gamma"] = float(kw["gamma"]) / self.preset.k**2
        if "l_s" in kw and self.l_body is not None and "L_s" not in kw:
            kw["L_s"] = self.l_body / float(kw["l_s"])
        return self.model.replace(**kw)


def preset_sweep(sweep: dict, own: dict, preset: Preset, own_release: str | None = None) -> dict:
    """A resolved sweep (:func:`dsac.study.resolve_sweep`) under ``preset``: the paper's values
    of the config through the preset's scales, as the command line's flags (module docstring),
    and the preset's release rule. ``own``, ``own_release``: the sweep's own ``fixed`` and
    ``release`` (what it sets itself wins over the preset). Sets
    ``preset`` (the name) and, with ``l_fixed`` and l_s on the grid, ``l_body``: the body
    length at which each cell's L_s = l_body / l_s (:func:`dsac.study.grid.cell_model`)."""
    out = dict(sweep)
    fixed, grid = dict(sweep["fixed"]), sweep["grid"]
    for k in ("leg_com", "J_Bs"):
        if k not in own and k not in grid:
            fixed[k] = getattr(preset.setup, k)
    if "gamma" in fixed:
        fixed["gamma"] = float(fixed["gamma"]) / preset.k**2
    base = TABLE_I.replace(**{k: v for k, v in fixed.items() if k in ("l_s", "L_s")
                              and k not in own})
    l_body = preset.body_length(base)
    if l_body is not None and "L_s" not in own and "L_s" not in grid:
        if "l_s" in own:
            fixed["L_s"] = l_body / float(own["l_s"])
        if "l_s" in grid:
            out["l_body"] = l_body
    phys = Physical(**sweep.get("physical", {}))
    out.update({"fixed": fixed, "physical": {**sweep.get("physical", {}),
                                             "g": preset.physical(phys).g},
                "release": own_release or preset.setup.reading.release, "preset": preset.name})
    return out


def preset_problem(config: dict) -> str | None:
    """What is wrong with a workflow config's ``preset`` (one line), or None: a name of
    :data:`PRESETS`; under it the sweeps give omega, not gamma, on a grid or to a continuation
    (the preset maps omega; a gamma per cell would not be mapped), and no continuation along
    l_s when the preset keeps the body length."""
    name = config.get("preset")
    if not name:
        return None
    try:
        preset = get_preset(name)
    except ValueError as e:
        return str(e)
    for sname, sw in config.get("sweeps", {}).items():
        cont = (sw.get("analysis") or {}).get("continuation") or {}
        grid = {k for k, v in (sw.get("grid") or {}).items() if v is not None}
        bad = (["grid.gamma"] if "gamma" in grid else []) + (
            ["analysis.continuation.param = 'gamma'"] if cont.get("param") == "gamma" else []) + (
            ["analysis.continuation.param = 'l_s'"] if cont.get("param") == "l_s"
            and preset.setup.ls_mode == "l_fixed" else [])
        if bad:
            return (f"sweeps.{sname}.{bad[0]} under preset {name!r}; allowed: omega instead of "
                    "gamma, and no continuation along l_s (the preset maps omega and the grid's "
                    "l_s, not these)")
    return None


#: the presets, by name (one declaration each); ``paper_fit`` is the search's best setup
PRESETS: dict[str, Preset] = {
    p.name: p
    for p in [
        Preset(
            "paper_fit",
            # rank 1 of the search (results/reproduction/search.csv): the omega scale is its
            # "fit" (the doubling at A = 0.8 put at 25 rad/s) resolved to 5 digits
            Setup("paper_fit", Reading(release="contact"), 1.0, 1.2198, leg_com=1.0, J_Bs=0.1,
                  ls_mode="L_s_fixed", note="the search's best setup (docs/REPRODUCTION.md §7)"),
            score="7 of 13 claims agree (partial 1/5 of the l_s cascade; rank 1 of 560 scored "
                  "setups)",
            claims=(
                ("table1_p1", "agree", "stable P1 (theta, theta', tau) = (-0.2575, 0.1301, "
                 "0.2316), |lambda| = 0.9996 (on its doubling), climbs 0.4989 per leap"),
                ("fig3_regions", "agree", "5 no-fp / 15 stable P1 / 3 P2 / 11 unstable, no P2 "
                 "/ 2 descending of the 36 check cells, in the paper's order"),
                ("pd_omega", "agree", "period doubling at omega = 25.00 rad/s (by the fit)"),
                ("pd_A", "agree", "period doubling at A = 0.800 (it follows from the fit)"),
                ("qp_55", "not reproducible", "no gait: the orbit is blocked (the tip digs "
                 "into the wall it leaves)"),
                ("p10_60", "not reproducible", "no gait: blocked"),
                ("climb_jump", "agree", "mean climb 0.4986 at 0.99 omega_pd, 0.6952 at 1.01 "
                 "omega_pd (+39.4 %); the two P2 leaps climb 71 % apart at 1.05 omega_pd"),
                ("ls_cascade", "differ", "P1 at 0.9 and 0.8, no gait (blocked) at 0.73, 0.715, "
                 "0.69 (1/5)"),
                ("ls_pd", "agree", "P1 stable at l_s = 1, doubles at l_s = 0.800 as l_s "
                 "decreases (Table I sits on it, as in the paper)"),
                ("feigenbaum", "not reproducible", "one doubling along A (0.80004), then the "
                 "P2 is lost: no cascade"),
                ("eq3", "not reproducible", "the preset releases by eq. (2) itself"),
                ("exp_15_3", "agree", "P1"),
                ("exp_19", "differ", "P1 (the paper's experiment: P2)"),
            ),
            wrong="it releases by eq. (2) (lambda_n = 0), not by the paper's eq. (3), and gives "
                  "the body an inertia (J_Bs = 0.1) the paper does not state; its omega scale "
                  "1.22 is fitted, so the doublings at (25 rad/s, 0.8) and l_s = 0.8 are placed "
                  "there by construction, not predicted. Past the doubling the P2 gait soon "
                  "digs into the wall it leaves (blocked): nothing is left at omega = 55 and 60 "
                  "(Fig. 6's quasi-periodic motion and period 10) nor below l_s = 0.8 (Fig. 9's "
                  "P4, P8 and chaos), and there is no Feigenbaum cascade; the experiment's P2 "
                  "at 19 rad/s is a P1.",
        ),
    ]
}


#: the claims each paper figure shows (by the figure's plot function, dsac.plots.paper)
FIGURE_CLAIMS: dict[str, tuple[str, ...]] = {
    "fig2_cycle": ("table1_p1",),
    "fig3_stability_map": ("fig3_regions", "pd_A"),
    "fig4_bifurcation_omega": ("pd_omega",),
    "fig5_omega_15_30": ("exp_15_3",),
    "fig5b_omega_doubling": ("pd_omega",),
    "fig6_omega_55_60": ("qp_55", "p10_60"),
    "fig7_climb_rate": ("climb_jump",),
    "fig8_bifurcation_ls": ("ls_pd",),
    "fig9_ls_cases": ("ls_cascade",),
    "fig9b_ls_doubling": ("ls_pd",),
    "fig12_time_series": ("exp_15_3", "exp_19"),
}


def figure_caption(name: str, fid: str, figure: dict | None = None) -> str:
    """The report caption (reStructuredText) of figure ``fid`` drawn under preset ``name``:
    the fit, its score, and for each claim the figure shows whether the preset reproduces it."""
    p = get_preset(name)
    s = p.setup
    plot = (figure or {}).get("plot") or fid
    by = {c: (v, o) for c, v, o in p.claims}
    lines = [f"**{fid} under preset {name}** (a fit, not a reading of the paper: "
             f"docs/REPRODUCTION.md §7). The paper's figure at the paper's parameter values, "
             f"mapped through the preset: omega_model = {s.omega_scale:.4g} x omega_paper "
             f"(gamma / {s.omega_scale**2:.4g}), leg_com = {s.leg_com:g}, J_Bs = {s.J_Bs:g}, "
             f"release {s.reading.release}, l_s varied with {s.ls_mode}. Score: {p.score}.", ""]
    shown = FIGURE_CLAIMS.get(plot, ())
    from .claims import CLAIMS  # the titles

    for c in shown:
        v, o = by.get(c, ("not checked", ""))
        word = "**reproduced**" if v == "agree" else f"**not reproduced** ({v})"
        lines.append(f"* {CLAIMS[c]['title']}: {word}. Under the preset: {o}.")
    if not shown:
        lines.append("* The paper states no claim for this figure alone.")
    lines += ["", f"What the preset gets wrong overall: {p.wrong}"]
    # a bar is reStructuredText's substitution mark: |lambda| must stay text
    return "\n".join(lines).replace("|", "\\|") + "\n"


def get_preset(name: str, where: str = "preset") -> Preset:
    """The preset ``name``; an unknown name is a ValueError of one line listing the presets."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"{where} = {name!r}: unknown preset; allowed: "
                         f"{', '.join(PRESETS)}") from None


__all__ = ["Preset", "PresetFamily", "PRESETS", "FIGURE_CLAIMS", "get_preset", "preset_sweep",
           "preset_problem", "figure_caption"]
