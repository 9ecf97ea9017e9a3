"""Setups: a model reading plus a scale of the paper's (A, omega) onto the model's; the two
ways to vary l_s; the setups of the study; the ``"fit"`` scales.

**Setups.** A :class:`Setup` is a model reading (docs/MODEL.md §2, §6) plus an optional
*scale* that maps the paper's control values onto the model's: ``A_model = A_scale * A_paper``
and ``omega_model = omega_scale * omega_paper`` (so ``gamma_model = gamma_paper /
omega_scale**2``). Either scale may be ``"fit"``: then it is chosen so that the model's first
period doubling of the period-1 gait falls where the paper puts it (A = 0.8 at omega = 25 rad/s;
Figs. 3-4). :func:`default_setups` lists the 16 readings with release "paper", the default
reading with release "contact", and the scales of the study.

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from ..analysis import Continuation, follow, preferred_p1
from ..model import Model
from ..params import OPTION_PARAMS, PHYSICAL_PARAMS, Options, Params, Reading, gamma_from_omega

#: Table I (the paper) and the drive of Table I's gamma (rad/s)
TABLE_I = Params()
OMEGA_TABLE_I = PHYSICAL_PARAMS["omega"].default

LS_MODES = ("L_s_fixed", "l_fixed")


@dataclass(frozen=True)
class Setup:
    """A model reading plus a scale mapping the paper's (A, omega) onto the model's.

    ``A_scale`` / ``omega_scale``: numbers, or ``"fit"`` (see :meth:`resolved`).
    ``blocked_depth`` is the :class:`dsac.params.Options` field of the same name
    (docs/MODEL.md §7). ``leg_com`` and ``J_Bs`` override Table I's mass layout (the
    :data:`dsac.params.MODEL_PARAMS` of the same names: the leg's centre of mass as a fraction
    of L from the tip, the body's inertia; defaults = Table I as read so far). ``ls_mode``: the
    one way to vary l_s this setup is scored with (:data:`LS_MODES`), or None for both.
    """

    name: str
    reading: Reading = field(default_factory=Reading)
    A_scale: float | str = 1.0
    omega_scale: float | str = 1.0
    blocked_depth: float = OPTION_PARAMS["blocked_depth"].default
    note: str = ""
    leg_com: float = TABLE_I.leg_com
    J_Bs: float = TABLE_I.J_Bs
    ls_mode: str | None = None

    def __post_init__(self) -> None:
        if self.ls_mode is not None and self.ls_mode not in LS_MODES:
            raise ValueError(f"setup {self.name!r}: ls_mode = {self.ls_mode!r}; allowed: "
                             f"{', '.join(LS_MODES)} or None (both)")

    @property
    def ls_modes(self) -> tuple[str, ...]:
        """The ways to vary l_s the setup's l_s claims are checked with."""
        return LS_MODES if self.ls_mode is None else (self.ls_mode,)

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
            gamma = gamma_from_omega(float(self.omega_scale) * float(omega))
        p = TABLE_I.replace(A=a, gamma=gamma, leg_com=float(self.leg_com), J_Bs=float(self.J_Bs))
        if l_s is not None:
            p = ls_params(p, float(l_s), ls_mode)
        return Model(p, self.reading, self.options(**opts))

    def describe(self) -> dict[str, Any]:
        r = self.reading
        return {"setup": self.name, "leg": r.leg, "body": r.body, "phase_sign": r.phase_sign,
                "wall_gap": r.wall_gap, "release": r.release, "A_scale": self.A_scale,
                "omega_scale": self.omega_scale, "blocked_depth": self.blocked_depth,
                "leg_com": self.leg_com, "J_Bs": self.J_Bs,
                "ls_mode": self.ls_mode or "both", "note": self.note}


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


# --------------------------------------------------------------------------------------------
# the setups of the study
# --------------------------------------------------------------------------------------------
def reading_setups(lifted: bool = False) -> list[Setup]:
    """The 16 readings of docs/MODEL.md §2 with release "paper" (default first), then the
    default reading with release "contact"; ``lifted`` adds both with ``blocked_depth = inf``."""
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
        # the failure criterion of docs/MODEL.md §7 lifted (not a reading, but it decides which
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


# --------------------------------------------------------------------------------------------
# "fit" scales
# --------------------------------------------------------------------------------------------
def first_loss(cont: Continuation) -> dict | None:
    """The first boundary of a continuation where the orbit loses stability or ends."""
    for b in cont.boundaries:
        if b["direction"] in ("loses_stability", "ends"):
            return b
    return None


def gait_before(cont: Continuation, value: float) -> tuple[float, Any] | None:
    """(parameter value, FixedPoint) of the stable point of ``cont`` nearest ``value`` (the
    gait just before a boundary there), or None."""
    best = None
    for v, p in zip(cont.values, cont.points, strict=True):
        if p.ok and p.stable and (best is None or abs(v - value) < abs(best[0] - value)):
            best = (float(v), p)
    return best


def fit_scale(setup: Setup) -> Setup:
    """Resolve a ``"fit"`` scale: ``A_scale`` = A_pd(omega = 25) / 0.8, or ``omega_scale`` =
    omega_pd(A = 0.8) / 25, with the doubling of the stable period-1 gait of the unscaled
    axis. Falls back to 1.0 when there is no doubling to fit (``note`` says so)."""
    base = replace(setup, A_scale=1.0 if setup.A_scale == "fit" else setup.A_scale,
                   omega_scale=1.0 if setup.omega_scale == "fit" else setup.omega_scale)
    p1 = preferred_p1(base.model(), wide=True)
    k = math.nan
    if p1 is not None and p1.stable:
        if setup.A_scale == "fit":
            c = follow(lambda a: base.model(A=a), TABLE_I.A, 3.0 / base.A_scale, p1.z, 40, 1e-4)
            b = first_loss(c)
            if b is not None and b["kind"] == "period_doubling":
                k = b["value"] / TABLE_I.A * float(base.A_scale)
        else:
            c = follow(lambda w: base.model(omega=w), OMEGA_TABLE_I, 400.0, p1.z, 60, 1e-3)
            b = first_loss(c)
            if b is not None and b["kind"] == "period_doubling":
                k = b["value"] / OMEGA_TABLE_I * float(base.omega_scale)
    note = setup.note
    if not math.isfinite(k):
        k, note = 1.0, (note + "; no doubling to fit: scale 1").lstrip("; ")
    a = round(k, 5) if setup.A_scale == "fit" else base.A_scale
    w = round(k, 5) if setup.omega_scale == "fit" else base.omega_scale
    return replace(setup, A_scale=a, omega_scale=w, note=note)


__all__ = ["TABLE_I", "OMEGA_TABLE_I", "LS_MODES", "Setup", "ls_params",
           "reading_setups", "SCALES", "scale_setups", "default_setups",
           "first_loss", "gait_before", "fit_scale"]
