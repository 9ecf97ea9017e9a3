"""The reproduction study (issue #7): the paper's claims checked per model reading and scale,
and three analyses past the paper (basin of attraction, friction demand, release rule).

Everything here is built on the public analysis layer (:mod:`dsac.poincare`, :mod:`dsac.orbits`)
and returns plain lists of dicts (tables) or ``xarray.Dataset`` (maps); the figure functions at
the end take those and return a matplotlib Figure.

**Setups.** A :class:`Setup` is a model reading (MODEL.md §2, §6) plus an optional *scale* that
maps the paper's control values onto the model's: ``A_model = A_scale * A_paper`` and
``omega_model = omega_scale * omega_paper`` (so ``gamma_model = gamma_paper / omega_scale**2``).
Either scale may be ``"fit"``: then it is chosen so that the model's first period doubling of
the period-1 gait falls where the paper puts it (A = 0.8 at omega = 25 rad/s; Figs. 3-4).
:func:`default_setups` lists the 16 readings with release "paper", the default reading with
release "contact", and the scales of the study.

**Two ways to vary l_s** (:data:`LS_MODES`):

``L_s_fixed``
    Table I read literally: ``l_s = l/L`` changes and every other nondimensional parameter is
    kept (L/d_wall = 5/3), i.e. the *body* length l changes at fixed leg length.
``l_fixed``
    The paper's wording ("when the leg length L is elongated"): the body length l is kept at
    its Table I value ``l = l_s0 L_s0 d_wall = (4/3) d_wall`` and the leg is lengthened, so
    ``L_s = l_s0 L_s0 / l_s`` changes with ``l_s``. The leg keeps its mass (``m_s`` fixed) and its
    mass distribution scales with its length (``J_L ∝ M L²``), so ``J_Ls = J_L/(L²(m+M))`` is
    kept at 0.00355. (Holding the physical J_L fixed instead, ``J_Ls ∝ 1/L_s²``, moves the
    results by less than the checks resolve: ``test_ls_mode_sensitivity_to_the_leg_inertia``.)
    ``gamma`` and ``m_s`` do not change (d_wall and omega do not).

**Claims** (:data:`CLAIMS`): one check per claim of the paper; :func:`check_setup` runs them all
for one setup and returns one row per claim with the paper's value, ours, a verdict
(:data:`VERDICTS`) and where to see it.
"""

from __future__ import annotations

import csv
import json
import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import analysis as OR
from . import analysis as PC
from . import kernels as K
from .model import Model
from .params import STATUSES, Options, Params, Physical, Reading

TWO_PI = 2.0 * math.pi
#: Table I (the paper), the drive of Table I's gamma, and footnote 1's g and d_wall
TABLE_I = Params()
OMEGA_TABLE_I = 25.0
_PHYS = Physical()

LS_MODES = ("L_s_fixed", "l_fixed")
LS_MODE_MEANING = {
    "L_s_fixed": "l_s = l/L varied at fixed L_s = L/d_wall (Table I read literally: the body "
                 "length changes)",
    "l_fixed": "body length l = l_s0 L_s0 d_wall fixed, leg lengthened: L_s = l_s0 L_s0 / l_s; "
               "m_s, J_Ls (leg inertia scaling as M L^2), gamma unchanged",
}
VERDICTS = ("agree", "differ", "not reproducible")
#: the paper's l_s cascade (Figs. 8-9): l_s -> period (0: chaos)
PAPER_LS_CASCADE = ((0.9, 1), (0.8, 2), (0.73, 4), (0.715, 8), (0.69, 0))
#: where the paper's first l_s doubling lies: between its P1 (0.9) and P2 (0.8) samples, +-0.01
LS_PD_WINDOW = (0.79, 0.91)
#: Feigenbaum's constant, and the ratio the paper's l_s sample values imply
FEIGENBAUM = 4.669201609
PAPER_LS_RATIO = (0.8 - 0.73) / (0.73 - 0.715)

#: claim id -> what the paper says and where; "evidence" is where ours is shown
CLAIMS: dict[str, dict[str, str]] = {
    "table1_p1": {
        "title": "stable period-1 gait at Table I",
        "paper": "stable, climbing P1 (Fig. 2; Table I itself lies at the first doubling: "
                 "Fig. 4 doubles at omega~25, Fig. 9 shows P2 at l_s=0.8)",
        "evidence": "dsac fixed-point; results/figures/fig2_cycle.png",
    },
    "fig3_regions": {
        "title": "Fig. 3: no fixed point (low A, low omega) / stable P1 / unstable P1 + stable P2 "
                 "(high A, high omega)",
        "paper": "three regions in that order",
        "evidence": "results/figures/fig3_stability_map.png (60x60, default reading); "
                    "coarse grid per setup here",
    },
    "pd_omega": {
        "title": "first period doubling along omega at A = 0.8 (Fig. 4)",
        "paper": "omega ~ 25 rad/s",
        "evidence": "dsac continue --param omega --from 10 --to 120; "
                    "results/figures/fig4_bifurcation_omega.png",
    },
    "pd_A": {
        "title": "period doubling along A at omega = 25 rad/s (implied by Figs. 3-4)",
        "paper": "A ~ 0.8",
        "evidence": "dsac continue --param A --from 0.3 --to 1.5; "
                    "results/figures/fig3_stability_map.png",
    },
    "qp_55": {
        "title": "quasi-periodic motion at omega = 55 rad/s, A = 0.8 (Fig. 6)",
        "paper": "quasi-periodic (closed curve)",
        "evidence": "dsac classify --omega 55; results/figures/fig6_omega_55_60.png",
    },
    "p10_60": {
        "title": "period-10 at omega = 60 rad/s, A = 0.8 (Fig. 6)",
        "paper": "period 10 (two clusters of five)",
        "evidence": "dsac classify --omega 60; results/figures/fig6_omega_55_60.png",
    },
    "climb_jump": {
        "title": "climb-rate jump at the period doubling (Fig. 7)",
        "paper": "discontinuous jump P1 -> P2; the large-theta leap climbs much more",
        "evidence": "dsac climb --omega W; results/figures/fig7_climb_rate.png",
    },
    "ls_cascade": {
        "title": "l_s cascade P1 0.9, P2 0.8, P4 0.73, P8 0.715, chaos 0.69 (Figs. 8-9)",
        "paper": "periods 1, 2, 4, 8, chaos",
        "evidence": "dsac classify --l-s X; results/figures/fig9_ls_cases.png (L_s fixed)",
    },
    "ls_pd": {
        "title": "P1 stable at l_s ~ 1, first doubling as l_s decreases (Fig. 8)",
        "paper": "doubling between l_s = 0.9 and 0.8",
        "evidence": "dsac continue --param l_s; results/figures/fig8_bifurcation_ls.png",
    },
    "feigenbaum": {
        "title": "Feigenbaum ratio of the cascade",
        "paper": f"(0.8-0.73)/(0.73-0.715) = {PAPER_LS_RATIO:.2f} from the l_s sample values "
                 f"(Feigenbaum delta = {FEIGENBAUM:.3f})",
        "evidence": "dsac continue --param A --period K --blocked-depth inf (K = 1, 2, 4, 8)",
    },
    "eq3": {
        "title": "eq. (3) release 'nearly correct' (vs eq. (2), lambda_n = 0)",
        "paper": "nearly correct in most climbing scenarios",
        "evidence": "dsac fixed-point --release contact; "
                    "results/figures/reproduction_contact_map.png",
    },
    "exp_15_3": {
        "title": "experiment: period-1 at omega = 15.3 rad/s (Fig. 12; A = 0.8 assumed)",
        "paper": "period 1",
        "evidence": "dsac classify --omega 15.3; results/figures/fig12_time_series.png",
    },
    "exp_19": {
        "title": "experiment: period-2 at omega = 19 rad/s (Fig. 12; A = 0.8 assumed)",
        "paper": "period 2",
        "evidence": "dsac classify --omega 19; results/figures/fig12_time_series.png",
    },
}
#: the row ids of one setup, in table order (the l_s claims once per l_s mode)
CLAIM_ROWS: tuple[str, ...] = (
    "table1_p1", "fig3_regions", "pd_omega", "pd_A", "qp_55", "p10_60", "climb_jump",
    "ls_cascade[L_s_fixed]", "ls_cascade[l_fixed]", "ls_pd[L_s_fixed]", "ls_pd[l_fixed]",
    "feigenbaum", "eq3", "exp_15_3", "exp_19",
)


def claim_of(row_id: str) -> str:
    """``"ls_pd[l_fixed]"`` -> ``"ls_pd"``."""
    return row_id.split("[", 1)[0]


# ============================================================================================
# setups: a reading plus a scale of the paper's (A, omega) onto the model's
# ============================================================================================
def gamma_of(omega: float) -> float:
    """gamma = g/(d_wall omega^2) with footnote 1's g and d_wall."""
    return _PHYS.g / (_PHYS.d_wall * float(omega) ** 2)


@dataclass(frozen=True)
class Setup:
    """A model reading plus a scale mapping the paper's (A, omega) onto the model's.

    ``A_scale`` / ``omega_scale``: numbers, or ``"fit"`` (see :meth:`resolve`). ``blocked_depth``
    is the :class:`dsac.params.Options` field of the same name (MODEL.md §7).
    """

    name: str
    reading: Reading = field(default_factory=Reading)
    A_scale: float | str = 1.0
    omega_scale: float | str = 1.0
    blocked_depth: float = 0.1
    note: str = ""

    @property
    def is_scaled(self) -> bool:
        return not (self.A_scale == 1.0 and self.omega_scale == 1.0)

    def resolved(self) -> Setup:
        """A copy with ``"fit"`` scales replaced by numbers (see :func:`fit_scale`)."""
        if self.A_scale != "fit" and self.omega_scale != "fit":
            return self
        if self.A_scale == "fit" and self.omega_scale == "fit":
            raise ValueError(f"setup {self.name!r}: only one of A_scale, omega_scale may be 'fit'")
        return fit_scale(self)

    def options(self, **kw: Any) -> Options:
        return Options(blocked_depth=kw.pop("blocked_depth", self.blocked_depth), **kw)

    def model(self, A: float | None = None, omega: float | None = None, l_s: float | None = None,
              ls_mode: str = "L_s_fixed", **opts: Any) -> Model:
        """The model at the paper's ``A``, ``omega`` (rad/s) and ``l_s`` (Table I if None).

        ``omega=None`` is Table I's gamma (0.03486, omega = 25 rad/s), divided by
        ``omega_scale**2``; a given omega is scaled, then converted with footnote 1's g, d_wall.
        """
        if isinstance(self.A_scale, str) or isinstance(self.omega_scale, str):
            raise ValueError(f"setup {self.name!r} has a 'fit' scale: call resolved() first")
        a = float(self.A_scale) * (TABLE_I.A if A is None else float(A))
        if omega is None:
            gamma = TABLE_I.gamma / float(self.omega_scale) ** 2
        else:
            gamma = gamma_of(float(self.omega_scale) * float(omega))
        p = TABLE_I.replace(A=a, gamma=gamma)
        if l_s is not None:
            p = ls_params(p, float(l_s), ls_mode)
        return Model(p, self.reading, self.options(**opts))

    def describe(self) -> dict[str, Any]:
        r = self.reading
        return {"setup": self.name, "leg": r.leg, "body": r.body, "phase_sign": r.phase_sign,
                "wall_gap": r.wall_gap, "release": r.release, "A_scale": self.A_scale,
                "omega_scale": self.omega_scale, "blocked_depth": self.blocked_depth,
                "note": self.note}


def ls_params(p: Params, l_s: float, mode: str = "L_s_fixed", base: Params = TABLE_I) -> Params:
    """Parameters at link ratio ``l_s`` for one of :data:`LS_MODES` (module docstring).

    ``l_fixed``: ``L_s = base.l_s * base.L_s / l_s``; m_s, J_Ls and gamma kept.
    """
    if mode == "L_s_fixed":
        return p.replace(l_s=l_s)
    if mode == "l_fixed":
        return p.replace(l_s=l_s, L_s=base.l_s * base.L_s / l_s)
    if mode == "l_fixed_JL":  # sensitivity variant: the physical J_L fixed, J_Ls ~ 1/L^2
        L_s = base.l_s * base.L_s / l_s
        return p.replace(l_s=l_s, L_s=L_s, J_Ls=base.J_Ls * (base.L_s / L_s) ** 2)
    raise ValueError(f"ls_mode = {mode!r}: choose one of {LS_MODES}")


def reading_setups(lifted: bool = False) -> list[Setup]:
    """The 16 readings of MODEL.md §2 with release "paper" (default first), then the default
    reading with release "contact"; ``lifted`` adds both with ``blocked_depth = inf``."""
    out = []
    for leg in ("below", "above"):
        for body in ("folded", "straight"):
            for s in (1, -1):
                for gap in (1.0, 2.0):
                    r = Reading(leg, body, s, gap)
                    out.append(Setup(r.label(), r))
    out.sort(key=lambda su: su.reading != Reading())
    rc = Reading(release="contact")
    out.append(Setup(rc.label(), rc))
    if lifted:
        # the failure criterion of MODEL.md §7 lifted (not a reading, but it decides which
        # orbits count as gaits: the A-cascade of the default reading needs it)
        for r in (Reading(), rc):
            out.append(Setup(r.label() + " bd=inf", r, blocked_depth=math.inf,
                             note="blocked_depth lifted"))
    return out


#: the scales of the study, on the default reading (name, A_scale, omega_scale, note)
SCALES: tuple[tuple[str, float | str, float | str, str], ...] = (
    ("A x fit", "fit", 1.0, "A scaled so that the doubling at omega = 25 falls at A = 0.8"),
    ("gamma/2 (omega x sqrt2)", 1.0, math.sqrt(2.0), "gamma with the half gap as length unit"),
    ("gamma/4 (omega x 2)", 1.0, 2.0, "omega vs omega/2 (a leap is half a drive period)"),
    ("gamma/8 (omega x 2 sqrt2)", 1.0, 2.0 * math.sqrt(2.0), "both of the above"),
    ("omega x fit", 1.0, "fit", "omega scaled so that the doubling at A = 0.8 falls at 25"),
    ("gamma x 4 (omega / 2)", 1.0, 0.5, "the other direction of omega vs omega/2"),
)


def scale_setups(reading: Reading | None = None) -> list[Setup]:
    r = reading or Reading()
    return [Setup(name, r, a, w, note=note) for name, a, w, note in SCALES]


def default_setups(lifted: bool = False) -> list[Setup]:
    """All setups of the study: :func:`reading_setups` then :func:`scale_setups`."""
    return reading_setups(lifted) + scale_setups()


def setups_from_config(cfg: dict | None) -> list[Setup]:
    """Setups from the ``reproduction`` config section (``readings: all|default``,
    ``scales: true|false``, ``lifted``, ``blocked_depth``); defaults: all readings and scales."""
    cfg = cfg or {}
    out = reading_setups(bool(cfg.get("lifted", False))) if cfg.get("readings", "all") == "all" else [
        Setup(Reading().label(), Reading())]
    if cfg.get("scales", True):
        out += scale_setups()
    bd = float(cfg.get("blocked_depth", 0.1))
    return [Setup(s.name, s.reading, s.A_scale, s.omega_scale,
                  s.blocked_depth if math.isinf(s.blocked_depth) else bd, s.note) for s in out]


# ============================================================================================
# workflow glue: the config section and the targets (workflow/rules/readings.smk)
# ============================================================================================
#: defaults of ``config["reproduction"]``; a given key overrides (nested dicts merged)
WORKFLOW_DEFAULTS: dict[str, Any] = {
    "shards": 2,  # jobs the setups are split into
    "readings": "all",  # "all": the 16 readings + contact; "default": the default one
    "scales": True,  # also the scales of the paper's (A, omega) onto the model's
    "lifted": False,  # also the default reading and contact with blocked_depth = inf
    "blocked_depth": 0.1,  # MODEL.md §7 (the bd=inf setups keep inf)
    "basin": {
        "theta": [-1.0, 0.2],
        "theta_dot": [-0.2, 1.1],
        "n_theta": 120,
        "n_theta_dot": 120,
        "n_max": 200,  # leaps at most per initial state
        "chunk": 10,  # leaps per Model.iterate call between convergence checks
        "radius": 0.05,  # converged: this close to the gait in its eigenbasis
        "blocked_depths": [0.1, math.inf],  # one panel each
    },
    "maps": {  # Fig. 3's ranges (config sweeps.stability_map), coarser
        "A": {"start": 0.05, "stop": 1.25, "num": 25},
        "omega": {"start": 5.0, "stop": 80.0, "num": 25},
    },
}
WORKFLOW_FIGURES = ("reproduction_readings", "reproduction_basin", "reproduction_friction_map",
                    "reproduction_contact_map")


def workflow_config(section: dict | None = None) -> dict[str, Any]:
    """:data:`WORKFLOW_DEFAULTS` updated with a ``reproduction`` config section (nested dicts
    merged); an unknown key or a bad ``readings``/``shards`` value raises ``ValueError``."""
    import copy

    def merge(base: dict, over: dict, where: str) -> dict:
        for k, v in over.items():
            if k not in base:
                raise ValueError(f"config {where}{k}: unknown key; allowed: {', '.join(base)}")
            if isinstance(base[k], dict):
                if not isinstance(v, dict):
                    raise ValueError(f"config {where}{k} = {v!r}: expected a mapping")
                merge(base[k], v, f"{where}{k}.")
            else:
                check_leaf(f"{where}{k}", base[k], v)
                base[k] = copy.deepcopy(v)
        return base

    def number(v) -> bool:
        return isinstance(v, int | float) and not isinstance(v, bool) and not math.isnan(v)

    def check_leaf(key: str, default, v) -> None:
        """A value of the default's kind: bool, integer >= 1 (counts), number, list of numbers."""
        if isinstance(default, bool):
            if not isinstance(v, bool):
                raise ValueError(f"config {key} = {v!r}: allowed: true or false")
        elif isinstance(default, int):
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"config {key} = {v!r}: allowed: an integer >= 1")
        elif isinstance(default, float):
            if not number(v):
                raise ValueError(f"config {key} = {v!r}: allowed: a number")
        elif isinstance(default, list | tuple):
            if not isinstance(v, list | tuple) or not all(number(x) for x in v):
                raise ValueError(f"config {key} = {v!r}: allowed: a list of numbers")

    cfg = merge(copy.deepcopy(WORKFLOW_DEFAULTS), section or {}, "reproduction.")
    if cfg["readings"] not in ("all", "default"):
        raise ValueError(f"config reproduction.readings = {cfg['readings']!r}: choose all or default")
    if int(cfg["shards"]) < 1:
        raise ValueError(f"config reproduction.shards = {cfg['shards']!r}: must be >= 1")
    return cfg


def workflow_targets() -> list[str]:
    """Every output of the study: what ``rule readings`` (and ``rule all``) request."""
    out = ["results/reproduction/readings.csv", "results/reproduction/readings.md"]
    for f in WORKFLOW_FIGURES:
        out += [f"results/figures/{f}.png", f"results/figures/{f}.pdf"]
    return out


# ============================================================================================
# small analysis helpers
# ============================================================================================
class _Family:
    """A one-parameter family for :func:`dsac.poincare.continuation`: ``replace(v=x)`` returns
    ``make(x)``, a real :class:`Model` (continuation only ever calls ``replace``)."""

    def __init__(self, make: Callable[[float], Model]) -> None:
        self.make = make

    def replace(self, **kw: float) -> Model:
        (v,) = kw.values()
        return self.make(float(v))


def follow(make: Callable[[float], Model], start: float, stop: float, guess, n_steps: int = 30,
           tol: float = 1e-3, period: int = 1) -> PC.Continuation:
    """Continuation of a fixed point of P^period along ``v`` in ``make(v)`` (any family)."""
    return PC.continuation(_Family(make), "v", start, stop, n_steps, guess=guess, tol=tol,
                           period=period)


_SCAN_THETA = np.linspace(-1.5, 1.5, 25)
_SCAN_THETA_DOT = np.linspace(-1.5, 1.5, 25)


def _scan_candidates(model: Model, n_best: int = 10) -> list[np.ndarray]:
    """The points of a wide (theta, theta') grid with the smallest one-leap residual."""
    cand = []
    for a in _SCAN_THETA:
        for b in _SCAN_THETA_DOT:
            pz, _c, st = model.map(np.array([a, b]))
            if st == 0:
                d = PC.diff(pz, np.array([a, b, 0.0][: pz.size]))
                cand.append((float(np.max(np.abs(d[:2]))), a, b))
    cand.sort(key=lambda c: c[0])
    return [np.array(c[1:]) for c in cand[:n_best]]


def _rank(fp: PC.FixedPoint) -> tuple:
    """Preference among period-1 points: stable and climbing first."""
    return (not fp.stable, not fp.climb_per_leap > 0, fp.max_modulus)


def find_p1(model: Model, warm: Iterable = (), wide: bool = False,
            max_iter: int = 15) -> PC.FixedPoint | None:
    """The preferred period-1 point (stable and climbing first) reached from ``warm`` guesses,
    then the default guesses, then (``wide``) a 25 x 25 grid over [-1.5, 1.5]^2. None if none."""
    found: list[PC.FixedPoint] = []

    def tryg(gs):
        for g in gs:
            g = np.asarray(g, dtype=float).ravel()
            if any(np.max(np.abs(PC.diff(g[: f.z.size], f.z[: g.size])[:2])) < 1e-6
                   for f in found):
                continue
            fp = PC.fixed_point(model, g[: model.state_dim] if g.size > model.state_dim else g,
                                1, max_iter=max_iter)
            if fp.ok and fp.period == 1 and not any(
                    np.max(np.abs(PC.diff(fp.z, f.z))) < 1e-6 for f in found):
                found.append(fp)
                if fp.stable and fp.climb_per_leap > 0:
                    return True
        return False

    warm = [w for w in warm if w is not None]
    if tryg(warm):
        return min(found, key=_rank)
    if not found and tryg(PC.default_guesses(model, 1, n_grid=0)):
        return min(found, key=_rank)
    if wide and not any(f.stable and f.climb_per_leap > 0 for f in found):
        tryg(_scan_candidates(model))
    return min(found, key=_rank) if found else None


def p2_near(model: Model, p1: PC.FixedPoint) -> PC.FixedPoint | None:
    """A stable period-2 orbit born at a period doubling of ``p1`` (multiplier < -1), found
    along the critical eigenvector (as :func:`dsac.orbits.classify` does); None if none."""
    if p1 is None or p1.jacobian is None or p1.stable:
        return None
    lam = p1.multipliers[0]
    if not (abs(lam.imag) < 1e-9 and lam.real < -1.0):
        return None
    w, v = np.linalg.eig(p1.jacobian)
    vec = np.real(v[:, int(np.argmin(np.abs(w - lam)))])
    vec /= max(float(np.linalg.norm(vec)), 1e-300)
    for c in (0.02, -0.02, 0.06, -0.06):
        f2 = PC.fixed_point(model, p1.z + c * vec, 2, max_iter=12)
        if f2.ok and f2.period == 2 and f2.stable:
            return f2
    return None


def cell_regime(model: Model, warm: Iterable = (), attractor: bool = True
                ) -> tuple[str, PC.FixedPoint | None, PC.FixedPoint | None]:
    """Fig. 3's verdict of one (A, omega) cell: ``"no_fp"``, ``"stable_p1"``, ``"p2"`` (P1
    unstable, a stable period-2 orbit: looked for along the critical eigenvector of a doubling,
    then, with ``attractor``, by :func:`dsac.orbits.classify` from the P1) or ``"unstable"``
    (P1 unstable, no stable P2). Returns (regime, P1, P2)."""
    p1 = find_p1(model, warm)
    if p1 is None:
        return "no_fp", None, None
    if p1.stable:
        return "stable_p1", p1, None
    p2 = p2_near(model, p1)
    if p2 is None and attractor:
        cl = OR.classify(model, n_transient=200, n_keep=100, warm=p1)
        if cl.attractor is not None and cl.attractor.period == 2 and cl.attractor.stable:
            p2 = cl.attractor
    return ("p2" if p2 is not None else "unstable"), p1, p2


def _first_loss(cont: PC.Continuation) -> dict | None:
    for b in cont.boundaries:
        if b["direction"] in ("loses_stability", "ends"):
            return b
    return None


def _climbs(cl: OR.Classification) -> bool:
    """The attractor climbs (mean climb per leap > 0): the paper's gaits all climb."""
    return bool(cl.climb_rate > 0)


def _regime_text(cl: OR.Classification) -> str:
    if cl.regime in ("stable_p1", "unstable_p1_stable_p2", "stable_pk"):
        return f"P{cl.period}" + ("" if _climbs(cl) else " (descending)")
    if cl.regime == "quasi_periodic":
        return "quasi-periodic"
    if cl.regime == "chaotic":
        return "chaos"
    if cl.regime == "unstable_no_attractor":
        return f"no gait ({cl.orbit_status})"
    if cl.regime == "no_fixed_point":
        return "no fixed point"
    return cl.regime


def _period_of(cl: OR.Classification) -> int | None:
    """Attractor period (0 for chaos or quasi-periodic), None without an attractor."""
    if cl.regime in ("stable_p1", "unstable_p1_stable_p2", "stable_pk"):
        return int(cl.period)
    if cl.regime in ("quasi_periodic", "chaotic"):
        return 0
    return None


def _classify(model: Model, warm=None) -> OR.Classification:
    return OR.classify(model, n_transient=300, n_keep=200, warm=warm)


def stance_profile(model: Model, z, n: int = 120) -> dict[str, np.ndarray]:
    """The wall force along the stance of the leap from ``z``: ``tau`` (frame phase, from the
    landing), ``lambda_n``, ``lambda_t`` on the RK steps plus ``n`` uniform points (quintic
    Hermite between steps), and ``status``. Empty arrays when the leap fails."""
    z = np.asarray(z, dtype=float)
    tau0 = float(z[2]) if z.size > 2 else 0.0
    rec = np.empty((4096, 4))
    r = K._leap(float(z[0]), float(z[1]), tau0, model._q, rec)  # type: ignore[attr-defined]
    nrec = int(r[13])
    empty = np.array([])
    if r[8] != 0 or nrec < 1:
        return {"tau": empty, "lambda_n": empty, "lambda_t": empty, "status": STATUSES[r[8]]}
    q = model._q  # type: ignore[attr-defined]
    ts = rec[:nrec, 0]
    grid = np.unique(np.concatenate([ts, np.linspace(ts[0], ts[-1], n)])) if nrec > 1 else ts
    lam = np.empty(grid.size)
    lt = np.empty(grid.size)
    j = 0
    for i, tt in enumerate(grid):
        while j < nrec - 2 and rec[j + 1, 0] < tt:
            j += 1
        if nrec >= 2:
            y, yd = K._hermite5(tt, rec[j, 0], rec[j + 1, 0], rec[j, 1], rec[j, 2], rec[j, 3],
                                rec[j + 1, 1], rec[j + 1, 2], rec[j + 1, 3])
        else:
            y, yd = rec[0, 1], rec[0, 2]
        ydd = K.stance_accel(tt, y, yd, q)
        lam[i], lt[i] = K.wall_force(tt, y, yd, ydd, q)
    return {"tau": grid, "lambda_n": lam, "lambda_t": lt, "status": "ok"}


def friction_demand(model: Model, orbit) -> tuple[float, float]:
    """(friction coefficient needed, largest lambda_n) over the stances of a periodic orbit.

    The demand is max |lambda_t| / |lambda_n| over every stance (MODEL.md §3). Where lambda_n
    reaches 0 or above (the wall would have to pull: ``tension_landing`` / ``tension_stance``)
    no friction coefficient suffices and the demand is +inf.
    """
    need, top = 0.0, -math.inf
    for z in np.atleast_2d(orbit):
        pr = stance_profile(model, z)
        if pr["status"] != "ok" or pr["lambda_n"].size == 0:
            return math.nan, math.nan
        lam, lt = pr["lambda_n"], pr["lambda_t"]
        top = max(top, float(np.max(lam)))
        if np.any(lam >= 0.0):
            need = math.inf
        else:
            need = max(need, float(np.max(np.abs(lt) / np.abs(lam))))
    return need, top


def release_force(model: Model, z) -> tuple[float, float]:
    """(lambda_n, lambda_t) at the paper's release tau = 2 pi of a stance ending in ``z``."""
    q = model._q  # type: ignore[attr-defined]
    thdd = K.stance_accel(TWO_PI, float(z[0]), float(z[1]), q)
    lam, lt = K.wall_force(TWO_PI, float(z[0]), float(z[1]), thdd, q)
    return float(lam), float(lt)


def _wrap(x: float) -> float:
    return (x + math.pi) % TWO_PI - math.pi


def _fmt(x: float | None, nd: int = 3) -> str:
    if x is None or not math.isfinite(x):
        return "-" if x is None or math.isnan(x) else ("inf" if x > 0 else "-inf")
    return f"{x:.{nd}g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"


# ============================================================================================
# the claims of one setup
# ============================================================================================
#: Fig. 3's coarse grid for the region check (paper units)
REGION_A = (0.15, 0.4, 0.65, 0.85, 1.0, 1.2)
REGION_OMEGA = (6.0, 10.0, 18.0, 30.0, 50.0, 80.0)
#: omega values (paper units) at A = 0.8 where a stable P1 is looked for before continuation
OMEGA_SCAN = (8.0, 12.0, 15.0, 19.0, 25.0, 30.0, 40.0, 55.0, 70.0, 90.0)


def fit_scale(setup: Setup) -> Setup:
    """Resolve a ``"fit"`` scale: ``A_scale`` = A_pd(omega = 25) / 0.8, or ``omega_scale`` =
    omega_pd(A = 0.8) / 25, with the doubling of the stable period-1 gait of the unscaled
    axis. Falls back to 1.0 when there is no doubling to fit (``note`` says so)."""
    base = Setup(setup.name, setup.reading,
                 1.0 if setup.A_scale == "fit" else setup.A_scale,
                 1.0 if setup.omega_scale == "fit" else setup.omega_scale,
                 setup.blocked_depth, setup.note)
    p1 = find_p1(base.model(), wide=True)
    k = math.nan
    if p1 is not None and p1.stable:
        if setup.A_scale == "fit":
            c = follow(lambda a: base.model(A=a), TABLE_I.A, 3.0 / base.A_scale, p1.z, 40, 1e-4)
            b = _first_loss(c)
            if b is not None and b["kind"] == "period_doubling":
                k = b["value"] / TABLE_I.A * float(base.A_scale)
        else:
            c = follow(lambda w: base.model(omega=w), OMEGA_TABLE_I, 400.0, p1.z, 60, 1e-3)
            b = _first_loss(c)
            if b is not None and b["kind"] == "period_doubling":
                k = b["value"] / OMEGA_TABLE_I * float(base.omega_scale)
    note = setup.note
    if not math.isfinite(k):
        k, note = 1.0, (note + "; no doubling to fit: scale 1").lstrip("; ")
    a = round(k, 5) if setup.A_scale == "fit" else base.A_scale
    w = round(k, 5) if setup.omega_scale == "fit" else base.omega_scale
    return Setup(setup.name, setup.reading, a, w, setup.blocked_depth, note)


def _row(setup: Setup, rid: str, ours: str, verdict: str, value: float | None = None,
         data: dict | None = None) -> dict[str, Any]:
    c = CLAIMS[claim_of(rid)]
    row = setup.describe()
    row.update({"claim": rid, "title": c["title"], "paper": c["paper"], "ours": ours,
                "verdict": verdict, "value": value if value is not None else math.nan,
                "evidence": c["evidence"], "data": data or {}})
    return row


def check_setup(setup: Setup, progress: Callable[[str], None] | None = None) -> list[dict]:
    """Run every claim check (:data:`CLAIM_ROWS`) for one setup; one row dict per claim.

    Row keys: :meth:`Setup.describe` plus ``claim``, ``title``, ``paper``, ``ours``,
    ``verdict`` (:data:`VERDICTS`), ``value`` (the main number, NaN if none), ``evidence``,
    ``data`` (numbers behind ``ours``) and ``seconds``.
    """
    t0 = time.perf_counter()
    s = setup.resolved()
    log = progress or (lambda _m: None)
    rows: list[dict] = []
    ctx: dict[str, Any] = {}

    def add(rows_or_row):
        rows.extend(rows_or_row if isinstance(rows_or_row, list) else [rows_or_row])

    for name, fn in (("table1_p1", _check_table1), ("fig3_regions", _check_regions),
                     ("pd_omega", _check_pd_omega), ("pd_A", _check_pd_A),
                     ("fig6", _check_fig6), ("climb_jump", _check_climb_jump),
                     ("ls", _check_ls), ("feigenbaum", _check_feigenbaum),
                     ("eq3", _check_eq3), ("experiment", _check_experiment)):
        t = time.perf_counter()
        add(fn(s, ctx))
        log(f"  {s.name}: {name} {time.perf_counter() - t:.2f} s")
    order = {rid: i for i, rid in enumerate(CLAIM_ROWS)}
    rows.sort(key=lambda r: order[r["claim"]])
    dt = time.perf_counter() - t0
    for r in rows:
        r["seconds"] = dt
    return rows


def _check_table1(s: Setup, ctx: dict) -> dict:
    m = s.model()
    p1 = find_p1(m, wide=True)
    ctx["p1"] = p1
    if p1 is None:
        return _row(s, "table1_p1", "no period-1 point found", "not reproducible")
    mult = [complex(v) for v in p1.multipliers]
    data = {"z": [float(x) for x in p1.z], "moduli": [float(x) for x in p1.moduli],
            "multipliers": [[v.real, v.imag] for v in mult], "climb": p1.climb_per_leap,
            "stable": bool(p1.stable)}
    txt = (f"{'stable' if p1.stable else 'unstable'} P1 at theta={p1.z[0]:.4f}, "
           f"theta'={p1.z[1]:.4f}, |lambda|={p1.max_modulus:.4f}, climb {p1.climb_per_leap:.4f}")
    ok = p1.stable and p1.climb_per_leap > 0
    return _row(s, "table1_p1", txt, "agree" if ok else "differ", p1.max_modulus, data)


def _check_regions(s: Setup, ctx: dict) -> dict:
    grid = np.empty((len(REGION_A), len(REGION_OMEGA)), dtype=object)
    p1t = ctx.get("p1")
    prev_col: list[Any] = [None] * len(REGION_A)
    for j, w in enumerate(REGION_OMEGA):
        prev = None
        for i, a in enumerate(REGION_A):
            warm = [x.z for x in (prev, prev_col[i], p1t) if x is not None]
            reg, p1, p2 = cell_regime(s.model(A=a, omega=w), warm)
            gait = p1 if reg == "stable_p1" else p2
            if gait is not None and not gait.climb_per_leap > 0:
                reg = "descending"  # the paper's regions are of climbing gaits
            grid[i, j] = reg
            prev = p1
            prev_col[i] = p1
    counts = {k: int(np.sum(grid == k))
              for k in ("no_fp", "stable_p1", "p2", "unstable", "descending")}
    ii, jj = np.indices(grid.shape)
    rank = ii / (grid.shape[0] - 1) + jj / (grid.shape[1] - 1)

    def mean_rank(k):
        sel = grid == k
        return float(np.mean(rank[sel])) if np.any(sel) else math.nan

    ranks = {k: mean_rank(k) for k in ("no_fp", "stable_p1", "p2")}
    data = {"A": list(REGION_A), "omega": list(REGION_OMEGA), "grid": grid.tolist(),
            "counts": counts, "mean_rank": ranks}
    txt = (f"{counts['no_fp']} no-fp / {counts['stable_p1']} stable P1 / {counts['p2']} P2 / "
           f"{counts['unstable']} unstable-no-P2 / {counts['descending']} descending of "
           f"{grid.size} cells")
    present = all(counts[k] > 0 for k in ("no_fp", "stable_p1", "p2"))
    ordered = present and ranks["no_fp"] < ranks["stable_p1"] < ranks["p2"]
    if ordered:
        verdict = "agree"
    elif counts["stable_p1"] > 0:
        verdict = "differ"
        txt += "; regions " + ("out of order" if present else "missing")
    else:
        verdict = "not reproducible"
    ctx["regions"] = grid
    return _row(s, "fig3_regions", txt, verdict, float(counts["stable_p1"]), data)


def _pd_along(s: Setup, ctx: dict, make: Callable[[float], Model], values: Sequence[float],
              stop: float, tol: float, target: float, key: str, unit: str) -> dict:
    """First loss of stability of a stable P1 along one control, from the first scanned value
    where it is stable; verdict against ``target`` (agree within 20 %)."""
    p1t = ctx.get("p1")
    start, fp = None, None
    prev = None
    for v in values:
        fp = find_p1(make(v), [x.z for x in (prev, p1t) if x is not None], wide=p1t is None)
        if fp is not None and fp.stable and fp.climb_per_leap > 0:
            start = v
            break
        prev = fp
    if start is None:
        ctx[key] = None
        return _row(s, key, f"no stable climbing period-1 gait at the scanned {unit} values",
                    "not reproducible")
    c = follow(make, start, stop, fp.z, 40, tol)
    b = _first_loss(c)
    ctx[key] = {"start": start, "boundary": b, "p1": fp}
    if b is None:
        return _row(s, key, f"stable P1 from {start:g} to {stop:g} {unit}: no loss of stability",
                    "differ", math.nan, {"start": start})
    v = float(b["value"])
    data = {"start": start, "value": v, "kind": b["kind"], "direction": b["direction"],
            "multipliers": b["multipliers"], "leap_status": b.get("leap_status")}
    if b["kind"] == "period_doubling" and b["direction"] == "loses_stability":
        rel = v / target - 1.0
        txt = f"period doubling at {v:.4g} {unit} ({rel:+.0%} vs paper)"
        return _row(s, key, txt, "agree" if abs(rel) <= 0.2 else "differ", v, data)
    what = "branch ends" if b["direction"] == "ends" else f"{b['kind']}"
    return _row(s, key, f"P1 (stable from {start:g}) loses stability by {what} at {v:.4g} {unit}",
                "differ", v, data)


def _check_pd_omega(s: Setup, ctx: dict) -> dict:
    return _pd_along(s, ctx, lambda w: s.model(omega=w), OMEGA_SCAN, 200.0, 0.01, 25.0,
                     "pd_omega", "rad/s")


def _check_pd_A(s: Setup, ctx: dict) -> dict:
    a_max = 3.0 / float(s.A_scale)
    return _pd_along(s, ctx, lambda a: s.model(A=a, omega=OMEGA_TABLE_I),
                     (0.8, 0.6, 0.4, 0.3, 0.2), a_max, 1e-4, 0.8, "pd_A", "rad")


def _check_fig6(s: Setup, ctx: dict) -> list[dict]:
    out = []
    for rid, w, want in (("qp_55", 55.0, "quasi_periodic"), ("p10_60", 60.0, 10)):
        cl = _classify(s.model(omega=w))
        txt = _regime_text(cl)
        per = _period_of(cl)
        if per is None:
            verdict = "not reproducible"
        elif want == "quasi_periodic":
            verdict = "agree" if cl.regime == "quasi_periodic" and _climbs(cl) else "differ"
        else:
            verdict = "agree" if per == want and _climbs(cl) else "differ"
        data = {"regime": cl.regime, "period": int(cl.period), "lyapunov": cl.lyapunov,
                "climb": cl.climb_rate}
        if math.isfinite(cl.lyapunov):
            txt += f" (Lyapunov {_fmt(cl.lyapunov)} per leap)"
        out.append(_row(s, rid, txt, verdict,
                        float(per) if per is not None else math.nan, data))
    return out


def _check_climb_jump(s: Setup, ctx: dict) -> dict:
    pd = ctx.get("pd_omega")
    if not pd or pd["boundary"] is None or pd["boundary"]["kind"] != "period_doubling":
        return _row(s, "climb_jump", "no period doubling along omega to test", "not reproducible")
    w0 = float(pd["boundary"]["value"])
    res = {}
    for tag, f in (("below", 0.99), ("above", 1.01), ("above5", 1.05)):
        cl = _classify(s.model(omega=w0 * f))
        res[tag] = (cl.climb_rate, _period_of(cl), cl)
    c_lo, c_hi = res["below"][0], res["above"][0]
    jump = (c_hi - c_lo) / abs(c_lo) if math.isfinite(c_lo) and c_lo != 0 else math.nan
    split = math.nan
    cl5 = res["above5"][2]
    if cl5.attractor is not None and cl5.attractor.period == 2:
        _st, climbs, _s, n_ok = PC.iterate_map(s.model(omega=w0 * 1.05), cl5.attractor.z, 2)
        if n_ok == 2:
            split = float(abs(climbs[0] - climbs[1]) / np.mean(np.abs(climbs)))
    data = {"omega_pd": w0, "climb_below": c_lo, "climb_above": c_hi, "relative_jump": jump,
            "p2_leap_split_at_1.05": split}
    if not math.isfinite(jump):
        txt = (f"mean climb {_fmt(c_lo, 4)} at 0.99 omega_pd; no gait past the doubling "
               f"({_regime_text(res['above'][2])} at 1.01 omega_pd)")
        return _row(s, "climb_jump", txt, "not reproducible", jump, data)
    txt = (f"mean climb {_fmt(c_lo, 4)} at 0.99 omega_pd, {_fmt(c_hi, 4)} at 1.01 omega_pd "
           f"({jump:+.2%}{': continuous' if abs(jump) <= 0.02 else ''})")
    if math.isfinite(split):
        txt += f"; the two P2 leaps climb {100 * split:.0f} % apart at 1.05 omega_pd"

    return _row(s, "climb_jump", txt, "agree" if abs(jump) > 0.02 else "differ", jump, data)


def _check_ls(s: Setup, ctx: dict) -> list[dict]:
    out = []
    p1t = ctx.get("p1")
    for mode in LS_MODES:
        periods, texts, climbs = [], [], []
        warm = None
        for ls, _want in PAPER_LS_CASCADE:
            cl = _classify(s.model(l_s=ls, ls_mode=mode), warm)
            warm = cl if cl.regime not in ("failed",) else None
            periods.append(_period_of(cl))
            climbs.append(_climbs(cl))
            texts.append(f"{ls:g}: {_regime_text(cl)}")
        hits = sum(1 for (_ls, want), got, up in zip(PAPER_LS_CASCADE, periods, climbs,
                                                    strict=True) if got == want and up)
        if all(p is None for p in periods):
            verdict = "not reproducible"
        else:
            verdict = "agree" if hits == len(PAPER_LS_CASCADE) else "differ"
        out.append(_row(s, f"ls_cascade[{mode}]", "; ".join(texts) + f" ({hits}/5 match)",
                        verdict, float(hits), {"periods": periods, "l_s": [c[0] for c in
                                                                            PAPER_LS_CASCADE]}))
        # first doubling as l_s decreases from 1.0 (the paper's direction), and increasing
        make = (lambda mode_: (lambda v: s.model(l_s=v, ls_mode=mode_)))(mode)
        p1 = find_p1(make(1.0), [p1t.z] if p1t is not None else [], wide=True)
        if p1 is None:
            out.append(_row(s, f"ls_pd[{mode}]", "no period-1 point at l_s = 1", "not reproducible"))
            continue
        down = follow(make, 1.0, 0.6, p1.z, 40, 1e-4)
        up = follow(make, 1.0, 1.3, p1.z, 30, 1e-4)
        bd = [(b["kind"], round(b["value"], 4), b["direction"]) for b in down.boundaries]
        bu = [(b["kind"], round(b["value"], 4), b["direction"]) for b in up.boundaries]
        data = {"p1_at_1_stable": bool(p1.stable), "decreasing": bd, "increasing": bu}
        first = down.boundaries[0] if down.boundaries else None

        def desc(bl, sign):
            return ", ".join(f"{k.replace('_', ' ')} at {v:g} ({'loses' if d == 'loses_stability' else 'gains' if d == 'gains_stability' else 'ends'}{sign})"
                             for k, v, d in bl) or "none"
        txt = (f"P1 at l_s=1 {'stable' if p1.stable else 'unstable'}"
               f"{'' if p1.climb_per_leap > 0 else ' (descending)'}; as l_s decreases: "
               f"{desc(bd, '')}; as l_s increases: {desc(bu, '')}")
        ok = (p1.stable and p1.climb_per_leap > 0 and first is not None and first["kind"] == "period_doubling"
              and first["direction"] == "loses_stability"
              and LS_PD_WINDOW[0] <= first["value"] <= LS_PD_WINDOW[1])
        val = float(first["value"]) if first is not None else math.nan
        out.append(_row(s, f"ls_pd[{mode}]", txt, "agree" if ok else "differ", val, data))
    return out


def cascade_along_A(s: Setup, omega: float = OMEGA_TABLE_I, n_max: int = 4,
                    blocked_depth: float = math.inf, a_stop: float = 2.0,
                    guess=None, a_start: float = TABLE_I.A) -> list[float]:
    """Period-doubling points A_1 < A_2 < ... of the P1 -> P2 -> P4 ... cascade along A at
    ``omega`` (paper units), by continuation of each orbit and bisection (tolerance shrinking
    with the spacing); ``blocked_depth`` lifted by default (MODEL.md §7: with 0.1 the P2 orbit
    digs into the wall before it doubles again). Stops when an orbit is lost."""

    def make(a):
        return s.model(A=a, omega=omega, blocked_depth=blocked_depth)

    p1 = find_p1(make(a_start), [guess] if guess is not None else [], wide=guess is None)
    if p1 is None or not p1.stable:
        return []
    pts: list[float] = []
    start, z, k, tol = a_start, p1.z, 1, 1e-4
    stop = a_stop
    while len(pts) < n_max:
        c = follow(make, start, stop, z, 30 if k == 1 else 25, tol, period=k)
        b = _first_loss(c)
        if b is None or b["kind"] != "period_doubling" or b["direction"] != "loses_stability":
            break
        pts.append(float(b["value"]))
        gap = pts[-1] - pts[-2] if len(pts) > 1 else 0.2
        a_next = pts[-1] + 0.1 * gap
        cl = OR.classify(make(a_next), n_transient=400, n_keep=200)
        if cl.attractor is None or cl.attractor.period != 2 * k:
            break
        # small steps: the next doubling is expected within ~gap / 4.7 (Feigenbaum)
        start, z, k, tol = a_next, cl.attractor.z, 2 * k, max(gap * 1e-4, 1e-8)
        stop = min(a_stop, pts[-1] + (1.5 if len(pts) > 1 else 2.0) * gap)
    return pts


def _check_feigenbaum(s: Setup, ctx: dict) -> dict:
    pd = ctx.get("pd_A")
    if not pd or pd["boundary"] is None or pd["boundary"]["kind"] != "period_doubling":
        return _row(s, "feigenbaum", "no period doubling along A to start a cascade",
                    "not reproducible")
    pts = cascade_along_A(s, guess=pd["p1"].z, a_start=pd["start"],
                          a_stop=min(2.0, 3.0 / float(s.A_scale)))
    deltas = [(pts[i + 1] - pts[i]) / (pts[i + 2] - pts[i + 1]) for i in range(len(pts) - 2)]
    data = {"A_pd": pts, "deltas": deltas, "blocked_depth": "inf"}
    txt = ("no cascade along l_s; along A at omega=25 (blocked_depth lifted): "
           + ("doublings at A = " + ", ".join(f"{a:.5f}" for a in pts) if pts
              else "no doubling found")
           + ("; delta = " + ", ".join(f"{d:.2f}" for d in deltas) if deltas else ""))
    if not deltas:
        return _row(s, "feigenbaum", txt, "not reproducible", math.nan, data)
    return _row(s, "feigenbaum", txt, "differ", deltas[-1], data)


def _check_eq3(s: Setup, ctx: dict) -> dict:
    p1 = ctx.get("p1")
    if s.reading.release != "paper":
        return _row(s, "eq3", "this setup is the eq. (2) release itself", "not reproducible")
    if p1 is None:
        return _row(s, "eq3", "no period-1 point to compare", "not reproducible")
    m = s.model()
    lam, lt = release_force(m, p1.z)
    pr = stance_profile(m, p1.z)
    lam_min = float(np.min(pr["lambda_n"])) if pr["lambda_n"].size else math.nan
    mc = Model(m.params, m.reading.replace(release="contact"), m.options)
    r = mc.leap(float(p1.z[0]), float(p1.z[1]), 0.0)
    dtau = _wrap(r.tau) if r.ok else math.nan
    fc = PC.fixed_point(mc, (r.theta, r.theta_dot, r.tau)) if r.ok else None
    if fc is None or not fc.ok:
        fcs = PC.find_fixed_points(mc, 1)
        fc = fcs[0] if fcs else None
    data = {"lambda_n_2pi": lam, "lambda_t_2pi": lt, "lambda_n_min": lam_min,
            "release_delay": dtau, "paper_stable": bool(p1.stable)}
    txt = (f"lambda_n(2pi) = {lam:.3f} (stance min {lam_min:.3f}); lambda_n = 0 is "
           f"{dtau:+.3f} rad later")
    if fc is None:
        txt += "; no period-1 point with release at lambda_n = 0"
        return _row(s, "eq3", txt, "differ", lam, data)
    dz = PC.diff(fc.z[:2], p1.z[:2])
    data.update({"contact_z": [float(x) for x in fc.z], "contact_stable": bool(fc.stable),
                 "contact_moduli": [float(x) for x in fc.moduli],
                 "contact_climb": fc.climb_per_leap, "shift": [float(x) for x in dz]})
    txt += (f"; contact P1 ({fc.z[0]:.3f}, {fc.z[1]:.3f}, tau={fc.z[2]:.3f}) "
            f"{'stable' if fc.stable else 'unstable'} |lambda|={fc.max_modulus:.3f}, "
            f"climb {fc.climb_per_leap:.3f} vs {p1.climb_per_leap:.3f}")
    near = (abs(lam) <= 0.1 * abs(lam_min) and fc.stable == p1.stable
            and float(np.max(np.abs(dz))) < 0.05)
    return _row(s, "eq3", txt, "agree" if near else "differ", lam, data)


def _check_experiment(s: Setup, ctx: dict) -> list[dict]:
    out = []
    for rid, w, want in (("exp_15_3", 15.3, 1), ("exp_19", 19.0, 2)):
        cl = _classify(s.model(omega=w))
        per = _period_of(cl)
        verdict = ("not reproducible" if per is None
                   else "agree" if per == want and _climbs(cl) else "differ")
        out.append(_row(s, rid, _regime_text(cl), verdict, float(per) if per is not None
                        else math.nan, {"regime": cl.regime, "period": int(cl.period),
                                        "climb": cl.climb_rate}))
    return out


# ============================================================================================
# tables: csv, markdown, scores
# ============================================================================================
CSV_COLUMNS = ("setup", "leg", "body", "phase_sign", "wall_gap", "release", "A_scale",
               "omega_scale", "blocked_depth", "claim", "verdict", "value", "ours", "paper",
               "title", "evidence", "seconds")


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, complex):
        return [o.real, o.imag]
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def dumps(rows: list[dict]) -> str:
    """Rows as JSON (NaN kept as NaN; numpy scalars converted)."""
    return json.dumps(rows, default=_json_default, indent=1)


def write_csv(rows: list[dict], path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            rr = dict(r)
            for k in ("value", "seconds"):
                v = rr.get(k)
                rr[k] = "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.6g}"
            w.writerow(rr)


def read_csv(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def scores(rows: list[dict]) -> dict[str, dict[str, int]]:
    """setup -> {verdict: count}, in the order the setups appear."""
    out: dict[str, dict[str, int]] = {}
    for r in rows:
        d = out.setdefault(r["setup"], dict.fromkeys(VERDICTS, 0))
        d[r["verdict"]] += 1
    return out


def best_setups(rows: list[dict], scaled: bool | None = None) -> list[tuple[str, int, int]]:
    """(setup, agree, differ) sorted by agreements then by fewer 'not reproducible'.
    ``scaled``: only unscaled (False) or scaled (True) setups; None: all."""
    sc = scores(rows)
    scaled_of = {r["setup"]: (str(r["A_scale"]) not in ("1", "1.0")
                              or str(r["omega_scale"]) not in ("1", "1.0")) for r in rows}
    out = [(k, v["agree"], v["differ"]) for k, v in sc.items()
           if scaled is None or scaled_of[k] == scaled]
    out.sort(key=lambda t: (-t[1], -t[2]))
    return out


def _md_escape(s: str) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def markdown(rows: list[dict], timings: dict[str, float] | None = None) -> str:
    """The generated comparison: a verdict matrix (setups x claims), scores, then every row."""
    short = {"agree": "✔", "differ": "✗", "not reproducible": "–"}
    setups = list(dict.fromkeys(r["setup"] for r in rows))
    by = {(r["setup"], r["claim"]): r for r in rows}
    lines = ["# Reproduction: claims x readings (generated)", "",
             "Generated by `snakemake readings` (`dsac.reproduction`). ✔ agree, ✗ differ, "
             "– not reproducible (nothing to test under that setup). Claims: see "
             "`docs/REPRODUCTION.md`.", ""]
    head = "| setup | " + " | ".join(CLAIM_ROWS) + " | agree | differ | n/r |"
    lines += [head, "|" + "---|" * (len(CLAIM_ROWS) + 4)]
    sc = scores(rows)
    for su in setups:
        cells = [short.get(by[(su, c)]["verdict"], "?") if (su, c) in by else " "
                 for c in CLAIM_ROWS]
        v = sc[su]
        lines.append(f"| {_md_escape(su)} | " + " | ".join(cells)
                     + f" | {v['agree']} | {v['differ']} | {v['not reproducible']} |")
    lines += ["", "## Scales", ""]
    for r in rows:
        if r["claim"] == "table1_p1" and (str(r["A_scale"]) not in ("1", "1.0")
                                          or str(r["omega_scale"]) not in ("1", "1.0")):
            lines.append(f"* {r['setup']}: A_model = {float(r['A_scale']):.5g} A_paper, "
                         f"omega_model = {float(r['omega_scale']):.5g} omega_paper. {r['note']}")
    lines += ["", "## Every check", ""]
    for su in setups:
        lines += [f"### {su}", "", "| claim | paper | ours | verdict |", "|---|---|---|---|"]
        for c in CLAIM_ROWS:
            r = by.get((su, c))
            if r is None:
                continue
            lines.append(f"| {c} | {_md_escape(r['paper'])} | {_md_escape(r['ours'])} | "
                         f"{r['verdict']} |")
        lines.append("")
    if timings:
        lines += ["## Timings", ""] + [f"* {k}: {v:.1f} s" for k, v in timings.items()] + [""]
    return "\n".join(lines)


# ============================================================================================
# past the paper: basin of attraction
# ============================================================================================
BASIN_OUTCOMES = ("gait", "other_attractor", "not_settled", "no_wall", "blocked", "fall",
                  "nonfinite", "flagged")
BASIN_MEANING = {
    "gait": "converges to the Table I gait",
    "other_attractor": "every leap ok, settles on another periodic orbit",
    "not_settled": "every leap ok for n_max leaps, neither at the gait nor periodic",
    "no_wall": "a leap ends: the tip does not reach the other wall",
    "blocked": "a leap ends: at release the tip would move into the wall it leaves",
    "fall": "a leap ends: stance longer than its limit",
    "nonfinite": "a leap ends: non-finite state",
    "flagged": "a leap ends: a strict-mode flag",
}


def _contraction_basis(fp: PC.FixedPoint) -> np.ndarray:
    """Inverse of the real eigenbasis at a stable fixed point: in these coordinates the
    linearised map is a rotation-and-scaling (complex pair) or diagonal (real pair), so the
    Euclidean norm there shrinks every leap near the fixed point."""
    w, v = np.linalg.eig(fp.jacobian)
    if abs(w[0].imag) > 1e-12:
        basis = np.column_stack([v[:, 0].real, v[:, 0].imag])
    else:
        basis = np.real(v)
    return np.linalg.inv(basis)


def basin(model: Model, fp: PC.FixedPoint, theta: Sequence[float], theta_dot: Sequence[float],
          n_max: int = 200, chunk: int = 10, radius: float = 0.05):
    """Basin of attraction of the stable period-1 point ``fp`` in the (theta, theta') section
    (release "paper", tau = 0): each grid state is iterated with :meth:`Model.iterate` in
    chunks of ``chunk`` leaps, up to ``n_max``, and ends as one of :data:`BASIN_OUTCOMES`.

    Convergence: the state is within ``radius`` of ``fp`` in its real eigenbasis (where the
    linearised map contracts every leap). Returns an ``xarray.Dataset`` with ``outcome``
    (codes, ``flag_meanings``), ``n_leaps`` (leaps to converge or to the failing leap) and
    ``period`` (of an other attractor, else 0), dims (theta_dot, theta).
    """
    import xarray as xr

    if model.state_dim != 2:
        raise ValueError("basin: the (theta, theta') section needs release 'paper'")
    if not fp.stable:
        raise ValueError("basin: the fixed point is not stable")
    th = np.asarray(theta, dtype=float)
    td = np.asarray(theta_dot, dtype=float)
    vi = _contraction_basis(fp)
    zs = fp.z[:2]
    out = np.zeros((td.size, th.size), dtype=np.int8)
    nl = np.zeros((td.size, th.size), dtype=np.int32)
    per = np.zeros((td.size, th.size), dtype=np.int16)
    code = {n: i for i, n in enumerate(BASIN_OUTCOMES)}
    t0 = time.perf_counter()
    total = 0
    for i, b in enumerate(td):
        for j, a in enumerate(th):
            z0, z1, k = float(a), float(b), 0
            res = None
            if float(np.linalg.norm(vi @ (np.array([z0, z1]) - zs))) < radius:
                res = "gait"
            while res is None and k < n_max:
                n = min(chunk, n_max - k)
                it = model.iterate(z0, z1, 0.0, n)
                n_ok = int(it["n_ok"])
                total += n_ok + (n_ok < n)
                k += n_ok
                if n_ok < n:
                    st = STATUSES[int(it["status"][n_ok])]
                    res = st if st in code else "nonfinite"
                    k += 1
                    break
                z0, z1 = float(it["theta"][-1]), float(it["theta_dot"][-1])
                if float(np.linalg.norm(vi @ (np.array([z0, z1]) - zs))) < radius:
                    res = "gait"
            if res is None:
                it = model.iterate(z0, z1, 0.0, 64)
                total += 64
                pts = np.column_stack([it["theta"], it["theta_dot"]])
                p = OR.detect_period(pts, tol=1e-6, max_period=16) if int(it["n_ok"]) == 64 else 0
                res = "other_attractor" if p else "not_settled"
                per[i, j] = p
            out[i, j] = code[res]
            nl[i, j] = k
    dt = time.perf_counter() - t0
    ds = xr.Dataset(
        {
            "outcome": (("theta_dot", "theta"), out, {
                "long_name": "fate of the release state under forward iteration",
                "flag_values": np.arange(len(BASIN_OUTCOMES), dtype=np.int8),
                "flag_meanings": " ".join(BASIN_OUTCOMES)}),
            "n_leaps": (("theta_dot", "theta"), nl, {
                "long_name": "leaps to converge or to the failing leap", "units": "1"}),
            "period": (("theta_dot", "theta"), per, {
                "long_name": "period of another attractor (0: none)", "units": "1"}),
        },
        coords={"theta": ("theta", th, {"long_name": "leg angle at release", "units": "rad"}),
                "theta_dot": ("theta_dot", td, {"long_name": "d theta / d tau at release",
                                                "units": "rad"})},
        attrs={"title": "basin of attraction of the stable period-1 gait (tau = 0 section)",
               "gait_theta": float(zs[0]), "gait_theta_dot": float(zs[1]),
               "gait_max_modulus": float(fp.max_modulus), "n_max": int(n_max),
               "radius": float(radius), "leaps": int(total), "seconds": float(dt),
               "model": json.dumps(model.describe(), default=_json_default)},
    )
    return ds


def basin_from_config(cfg: dict | None = None, setup: Setup | None = None):
    """The basin panels of the ``reproduction.basin`` config: one Dataset per
    ``blocked_depth`` (default 0.1 and inf), concatenated along ``blocked_depth``."""
    import xarray as xr

    cfg = {**WORKFLOW_DEFAULTS["basin"], **(cfg or {})}
    su = setup or Setup(Reading().label(), Reading())
    th = np.linspace(*cfg["theta"], int(cfg["n_theta"]))
    td = np.linspace(*cfg["theta_dot"], int(cfg["n_theta_dot"]))
    panels = []
    depths = [float(x) for x in cfg["blocked_depths"]]
    for bd in depths:
        m = su.model(blocked_depth=bd)
        fp = find_p1(m, [PC.TABLE_I_GAIT])
        if fp is None or not fp.stable:
            raise RuntimeError(f"basin: no stable period-1 gait at Table I ({su.name})")
        panels.append(basin(m, fp, th, td, int(cfg["n_max"]), int(cfg["chunk"]),
                            float(cfg["radius"])))
    ds = xr.concat(panels, dim="blocked_depth", combine_attrs="drop_conflicts")
    ds = ds.assign_coords(blocked_depth=("blocked_depth", np.array(depths), {
        "long_name": "how far the tip may move into the wall it leaves", "units": "d_wall"}))
    ds.attrs["leaps"] = int(sum(p.attrs["leaps"] for p in panels))
    ds.attrs["seconds"] = float(sum(p.attrs["seconds"] for p in panels))
    return ds


# ============================================================================================
# past the paper: friction demand and release rule across Fig. 3's (A, omega) map
# ============================================================================================
MAP_REGIMES = ("no_fp", "stable_p1", "p2", "unstable")
CONTACT_VERDICTS = ("same_stable", "same_unstable", "paper_only_stable", "contact_only_stable",
                    "no_p1_paper", "no_p1_contact", "no_p1")


def stability_maps(A_values: Sequence[float], omega_values: Sequence[float],
                   setup: Setup | None = None, progress: Callable[[str], None] | None = None):
    """Fig. 3's (A, omega) grid for one setup (default reading), release "paper" and "contact".

    Per cell: the paper-release regime (:func:`cell_regime`), the friction coefficient its
    stable gait needs (:func:`friction_demand`, max over the P1 or P2 orbit; +inf where the
    wall would have to pull), lambda_n at tau = 2 pi of the paper P1, the contact-release
    period-1 point (3-D map, warm-started from the paper one) and its stability, and the
    comparison code :data:`CONTACT_VERDICTS`. Returns an ``xarray.Dataset`` (dims A, omega).
    """
    import xarray as xr

    su = setup or Setup(Reading().label(), Reading())
    A = np.asarray(A_values, dtype=float)
    W = np.asarray(omega_values, dtype=float)
    shape = (A.size, W.size)
    reg = np.full(shape, -1, dtype=np.int8)
    fric = np.full(shape, np.nan)
    lam_top = np.full(shape, np.nan)
    lam_rel = np.full(shape, np.nan)
    mod_p = np.full(shape, np.nan)
    mod_c = np.full(shape, np.nan)
    climb_p = np.full(shape, np.nan)
    climb_c = np.full(shape, np.nan)
    tau_c = np.full(shape, np.nan)
    cmp_ = np.full(shape, -1, dtype=np.int8)
    t0 = time.perf_counter()
    gait = find_p1(su.model(), [PC.TABLE_I_GAIT], wide=True)
    prev_p: list[Any] = [None] * A.size
    prev_c: list[Any] = [None] * A.size
    for j, w in enumerate(W):
        last_p = last_c = None
        for i, a in enumerate(A):
            m = su.model(A=a, omega=w)
            warm = [x.z for x in (last_p, prev_p[i], gait) if x is not None]
            r, p1, p2 = cell_regime(m, warm)
            reg[i, j] = MAP_REGIMES.index(r)
            if p1 is not None:
                mod_p[i, j] = p1.max_modulus
                climb_p[i, j] = p1.climb_per_leap
                lam_rel[i, j] = release_force(m, p1.z)[0]
            gaitorb = p1.orbit if r == "stable_p1" else (p2.orbit if r == "p2" else None)
            if gaitorb is not None:
                fric[i, j], lam_top[i, j] = friction_demand(m, gaitorb)
            mc = Model(m.params, m.reading.replace(release="contact"), m.options)
            cwarm = [x.z for x in (last_c, prev_c[i]) if x is not None]
            if p1 is not None:
                rl = mc.leap(float(p1.z[0]), float(p1.z[1]), 0.0)
                if rl.ok:
                    cwarm.append(np.array([rl.theta, rl.theta_dot, rl.tau]))
            pc = find_p1(mc, cwarm)
            if pc is not None:
                mod_c[i, j] = pc.max_modulus
                climb_c[i, j] = pc.climb_per_leap
                tau_c[i, j] = pc.z[2]
            if p1 is None and pc is None:
                v = "no_p1"
            elif p1 is None:
                v = "no_p1_paper"
            elif pc is None:
                v = "no_p1_contact"
            elif p1.stable and pc.stable:
                v = "same_stable"
            elif not p1.stable and not pc.stable:
                v = "same_unstable"
            else:
                v = "paper_only_stable" if p1.stable else "contact_only_stable"
            cmp_[i, j] = CONTACT_VERDICTS.index(v)
            last_p, last_c = p1, pc
            prev_p[i], prev_c[i] = p1, pc
        if progress:
            progress(f"  omega = {w:g}: column {j + 1}/{W.size}, {time.perf_counter() - t0:.1f} s")
    dims = ("A", "omega")

    def var(x, long, units="1", **kw):
        return (dims, x, {"long_name": long, "units": units, **kw})

    ds = xr.Dataset(
        {
            "regime": var(reg, "Fig. 3 regime of the paper release (fixed points only)",
                          flag_values=np.arange(len(MAP_REGIMES), dtype=np.int8),
                          flag_meanings=" ".join(MAP_REGIMES)),
            "friction_demand": var(fric, "friction coefficient the stable gait needs, max "
                                         "|lambda_t|/|lambda_n| over its stances (inf: tension)"),
            "max_lambda_n": var(lam_top, "largest lambda_n over the stable gait's stances"),
            "lambda_n_release": var(lam_rel, "lambda_n at tau = 2 pi of the paper P1"),
            "max_modulus_paper": var(mod_p, "largest multiplier modulus of the paper-release P1"),
            "max_modulus_contact": var(mod_c, "largest multiplier modulus of the "
                                              "contact-release P1"),
            "climb_paper": var(climb_p, "climb per leap of the paper-release P1", "d_wall"),
            "climb_contact": var(climb_c, "climb per leap of the contact-release P1", "d_wall"),
            "tau_contact": var(tau_c, "release phase of the contact-release P1", "rad"),
            "contact_vs_paper": var(cmp_, "stability verdict of P1, contact vs paper release",
                                    flag_values=np.arange(len(CONTACT_VERDICTS), dtype=np.int8),
                                    flag_meanings=" ".join(CONTACT_VERDICTS)),
        },
        coords={"A": ("A", A, {"long_name": "amplitude of phi", "units": "rad"}),
                "omega": ("omega", W, {"long_name": "drive frequency", "units": "rad s-1"})},
        attrs={"title": "friction demand and release rule across the A-omega map",
               "setup": su.name, "seconds": float(time.perf_counter() - t0),
               "model": json.dumps(su.model().describe(), default=_json_default)},
    )
    return ds


def maps_from_config(cfg: dict | None = None, progress=None):
    """:func:`stability_maps` on the grid of the ``reproduction.maps`` config section."""
    cfg = {**WORKFLOW_DEFAULTS["maps"], **(cfg or {})}
    a, w = cfg["A"], cfg["omega"]
    return stability_maps(np.linspace(a["start"], a["stop"], int(a["num"])),
                          np.linspace(w["start"], w["stop"], int(w["num"])), progress=progress)


# ============================================================================================
# figures
# ============================================================================================
def save_figure(fig, png=None, pdf=None) -> None:
    """:func:`dsac.figures.save` inside the paper style (so PNGs get its 200 dpi), then close."""
    from .plots.style import paper_style, save

    with paper_style() as plt:
        save(fig, png, pdf)
        plt.close(fig)


VERDICT_COLOURS = {"agree": "#74c476", "differ": "#fd8d3c", "not reproducible": "#d9d9d9"}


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

    from .plots.style import PAGE, paper_style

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
                 "nonfinite": "#000000", "flagged": "#fdd0a2"}


def fig_basin(ds):
    """Basin of attraction panels (one per blocked_depth) in the (theta, theta') section."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    from .plots.style import PAGE, POINCARE, THETA, THETA_DOT, paper_style
    from .plots.style import edges as _edges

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
            ax.pcolormesh(_edges(ds.theta.values), _edges(ds.theta_dot.values), o, cmap=cmap,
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

    from .plots.style import COL, OMEGA, paper_style
    from .plots.style import edges as _edges

    f = ds.friction_demand.transpose("A", "omega").values
    w, A = ds.omega.values, ds.A.values
    with paper_style() as plt:
        fig, ax = plt.subplots(figsize=(COL, 3.0))
        finite = np.where(np.isfinite(f), f, np.nan)
        ax.set_facecolor("0.85")  # no stable gait
        pm = ax.pcolormesh(_edges(w), _edges(A), np.ma.masked_invalid(finite), cmap="viridis",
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

    from .plots.style import COL, OMEGA, paper_style
    from .plots.style import edges as _edges

    names = list(CONTACT_VERDICTS)
    v = ds.contact_vs_paper.transpose("A", "omega").values
    w, A = ds.omega.values, ds.A.values
    cmap = ListedColormap([CONTACT_COLOURS[n] for n in names])
    norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    with paper_style() as plt:
        fig, ax = plt.subplots(figsize=(COL, 3.1))
        ax.pcolormesh(_edges(w), _edges(A), np.ma.masked_less(v, 0), cmap=cmap, norm=norm,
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


__all__ = ["Setup", "LS_MODES", "CLAIMS", "CLAIM_ROWS", "VERDICTS", "default_setups",
           "reading_setups", "scale_setups", "setups_from_config", "ls_params", "check_setup",
           "find_p1", "cell_regime", "friction_demand", "stance_profile", "release_force",
           "cascade_along_A", "basin", "basin_from_config", "stability_maps", "maps_from_config",
           "markdown", "write_csv", "read_csv", "scores", "best_setups", "fig_readings",
           "fig_basin", "fig_friction", "fig_contact", "follow", "fit_scale", "save_figure",
           "workflow_config", "workflow_targets", "WORKFLOW_DEFAULTS"]
