"""The one declaration of every DSAC parameter, model reading and solver option.

Everything else (the dataclasses' fields and defaults, CLI flags, the workflow's config schema,
NetCDF attributes) is generated from the tables below, so a parameter's name, unit, meaning,
default and valid range live in exactly one place. Also here: the statuses and flags of a leap, the
kernel parameter vector ``q`` and physical -> nondimensional (:func:`gamma_from_omega`).

Nondimensional units (docs/MODEL.md §1): length ``d_wall``, mass ``m + M``, time ``1/omega``
(``tau = omega t``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, make_dataclass, replace
from typing import Any, ClassVar, TypeVar

import numpy as np


class ParameterError(ValueError):
    """A user-supplied value is outside its declared range (one-line message)."""


@dataclass(frozen=True)
class Spec:
    """Declaration of one scalar parameter."""

    name: str
    meaning: str
    unit: str
    default: float | None
    lo: float
    hi: float
    lo_open: bool = True
    hi_open: bool = False
    allow_inf: bool = False  # +inf is a meaningful value ("never")

    def range_text(self) -> str:
        lb = "(" if self.lo_open else "["
        rb = ")" if self.hi_open else "]"
        hi = "inf" if math.isinf(self.hi) else f"{self.hi:g}"
        return f"{lb}{self.lo:g}, {hi}{rb}"

    def check(self, value: Any, where: str = "") -> float:
        label = f"{where}{self.name}"
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ParameterError(
                f"{label} = {value!r} is not a number; allowed range {self.range_text()}"
            ) from None
        if not math.isfinite(v) and not (self.allow_inf and v == math.inf):
            raise ParameterError(f"{label} = {value!r} is not finite; allowed range "
                                 f"{self.range_text()}")
        ok_lo = v > self.lo if self.lo_open else v >= self.lo
        ok_hi = v < self.hi if self.hi_open else v <= self.hi
        if not (ok_lo and ok_hi):
            raise ParameterError(f"{label} = {v:g} is out of range; allowed {self.range_text()}")
        return v


INF = math.inf


@dataclass(frozen=True)
class Count:
    """Declaration of one integer setting: a count in [lo, hi] (a Python or numpy integer, never
    a bool or a float such as 2.7: an int() that truncates would run another count)."""

    name: str
    meaning: str
    lo: int
    hi: int

    def range_text(self) -> str:
        return f"an integer in [{self.lo}, {self.hi}]"

    def check(self, value: Any, where: str = "") -> int:
        label = f"{where}{self.name}"
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
            raise ParameterError(f"{label} = {value!r} is not an integer; allowed "
                                 f"{self.range_text()}")
        v = int(value)
        if not self.lo <= v <= self.hi:
            raise ParameterError(f"{label} = {v} is out of range; allowed {self.range_text()}")
        return v

#: Nondimensional model parameters (Table I of the paper). ``gamma`` is g/(d_wall omega^2).
MODEL_PARAMS: dict[str, Spec] = {
    s.name: s
    for s in [
        Spec("A", "amplitude of the joint angle phi(tau) = A sin(tau)", "rad", 0.8, 0.0, math.pi),
        Spec("gamma", "nondimensional gravity g/(d_wall omega^2)", "1", 0.03486, 0.0, 100.0),
        Spec("l_s", "link length ratio l/L (body over leg)", "1", 0.8, 0.0, 20.0),
        Spec("m_s", "mass ratio m/(m+M) (body point mass share)", "1", 0.7, 0.0, 1.0, hi_open=True),
        Spec("L_s", "leg length over wall gap unit L/d_wall", "1", 5.0 / 3.0, 0.0, 100.0),
        Spec("J_Ls", "leg inertia about the leg's centre of mass J_L/(L^2 (m+M))", "1", 0.00355,
             0.0, 10.0, lo_open=False),
        Spec("leg_com", "where the leg's mass sits: its centre of mass as a fraction of L from the "
             "tip (1: at the joint)", "1", 1.0, 0.0, 1.0, lo_open=False),
        Spec("J_Bs", "body inertia about the body mass J_B/(L^2 (m+M)) (0: a point mass)", "1", 0.0,
             0.0, 10.0, lo_open=False),
    ]
}

#: Footnote 1's physical parameter set (SI units).
PHYSICAL_PARAMS: dict[str, Spec] = {
    s.name: s
    for s in [
        Spec("M", "leg mass", "kg", 0.3, 0.0, INF),
        Spec("m", "body point mass", "kg", 0.7, 0.0, INF),
        Spec("L", "leg length", "m", 0.075, 0.0, INF),
        Spec("l", "body length", "m", 0.06, 0.0, INF),
        Spec("J_L", "leg moment of inertia about the leg's centre of mass", "kg m2", 2e-5, 0.0, INF,
             lo_open=False),
        Spec("leg_com", "the leg's centre of mass as a fraction of L from the tip "
             "(1: at the joint)", "1", 1.0, 0.0, 1.0, lo_open=False),
        Spec("J_B", "body moment of inertia about the body mass", "kg m2", 0.0, 0.0, INF,
             lo_open=False),
        Spec("omega", "angular frequency of the joint oscillation", "rad s-1", 25.0, 0.0, 10000.0),
        Spec("g", "(effective) gravitational acceleration", "m s-2", 0.98, 0.0, INF),
        Spec("d_wall", "length unit: half the distance of the paper's walls from the centre line",
             "m", 0.045, 0.0, INF),
    ]
}
#: Footnote 1's g and d_wall: the defaults of every omega <-> gamma conversion.
G: float = PHYSICAL_PARAMS["g"].default
D_WALL: float = PHYSICAL_PARAMS["d_wall"].default

#: Solver options and limits (docs/MODEL.md §4, §6, §7).
OPTION_PARAMS: dict[str, Spec] = {
    s.name: s
    for s in [
        Spec("rtol", "relative tolerance of the stance integrator", "1", 1e-10, 1e-15, 1e-2),
        Spec("atol", "absolute tolerance of the stance integrator", "1", 1e-12, 1e-18, 1e-2),
        Spec("flight_limit", "longest flight before status no_wall", "1 (tau)", 4 * math.pi,
             0.0, 1000.0),
        Spec("stance_limit", "longest stance before status fall", "1 (tau)", 4 * math.pi, 0.0,
             1000.0),
        Spec("flight_grid", "step of the grid that brackets the wall hit", "1 (tau)", 0.05,
             1e-5, 1.0),
        Spec("max_step", "largest stance step (also the spacing of the lambda_n samples)",
             "1 (tau)", 0.1, 1e-6, 10.0),
        Spec("blocked_depth", "how far the tip may move into the wall it leaves before the leap is "
             "blocked (0: any motion into it, docs/MODEL.md's literal wording; inf: never)",
             "d_wall", 0.1, 0.0, INF, lo_open=False, allow_inf=True),
    ]
}

#: A release state's domain: |theta|, |theta'|, |tau| <= STATE_BOUND (NaN or inf: status nonfinite,
#: docs/MODEL.md §7). Beyond it a leap is lost below the float spacing (1.1e-13 at 1e3, under the
#: stance atol 1e-12; 1.6e4 rad at 1e20); no robot state lies there (theta' is a few units).
STATE_BOUND = 1000.0
STATE: dict[str, Spec] = {name: Spec(name, meaning, unit, None, -STATE_BOUND, STATE_BOUND,
                                      lo_open=False) for name, meaning, unit in (
    ("theta", "leg angle at release", "rad"), ("theta_dot", "d theta / d tau at release", "1"),
    ("tau", "frame phase at release", "rad"))}

#: The most leaps one count may ask for and the longest period: far above any use, low enough
#: that a typo (an extra zero or three) is an error, not a MemoryError or a run of days.
MAX_LEAPS = 1_000_000
MAX_PERIOD = 1000
#: The most memory of a sampled trajectory (samples x 14 fields x 8 bytes): the CLI's spectrum
#: bound (leaps x samples per drive period) stays inside it.
MAX_TRAJECTORY_BYTES = 2**30


def _count(name: str, meaning: str, lo: int, hi: int = MAX_LEAPS) -> Count:
    return Count(name, meaning, lo, hi)


def _real(name: str, meaning: str, lo: float, hi: float = INF, lo_open: bool = True) -> Spec:
    return Spec(name, meaning, "1", None, lo, hi, lo_open=lo_open)


_TRANSIENT = _count("n_transient", "leaps dropped first", 0)
_PERIOD = _count("period", "period k of P^k", 1, MAX_PERIOD)

#: The analysis settings' allowed ranges, by the function (or the config's per-cell analysis)
#: that takes them: read by the library's checks, the CLI's flags (dsac.cli.args.setting) and
#: the workflow's config schema (dsac.study.schema.table_bounds). Floats are finite.
SETTINGS: dict[str, dict[str, Spec | Count]] = {
    section: {s.name: s for s in specs}
    for section, specs in {
        "classify": [_TRANSIENT, _count("n_keep", "attractor points examined", 2, 100_000),
                     _count("max_period", "longest period looked for", 1, MAX_PERIOD),
                     _count("chunk", "leaps between two period checks", 1, 100_000)],
        "orbit": [_count("n_maps", "maps (leaps) kept", 1), _TRANSIENT],
        "climb": [_count("n", "leaps averaged", 1), _TRANSIENT],
        "lyapunov": [_count("n", "one-leap Jacobians multiplied", 1), _TRANSIENT],
        "spectrum": [_count("n_leaps", "leaps sampled", 2, 100_000), _TRANSIENT,
                     _count("samples_per_drive_period", "samples per drive period", 8, 4096),
                     _count("n_freq", "points of the stored frequency axis", 2),
                     _count("n_peaks", "strongest peaks listed", 1, 1000)],
        "trajectory": [_count("n_leaps", "leaps sampled per cell", 1, 10_000), _TRANSIENT,
                       _real("dt", "sampling step in tau per cell", 1e-4, lo_open=False)],
        "continuation": [_count("n_steps", "continuation steps", 1, 100_000),
                         _real("tol", "bisection tolerance on the parameter", 1e-12,
                               lo_open=False), _PERIOD,
                         _count("max_boundaries", "boundaries stored per cell", 1, 1000)],
        "newton": [_PERIOD, _real("tol", "Newton tolerance on |z - P^k(z)|", 0.0, 1.0),
                   _count("max_iter", "Newton iterations at most", 1, 10_000),
                   _real("step", "finite-difference step", 0.0, 1.0),
                   _real("same_point", "distance of a repeated orbit point", 0.0, lo_open=False),
                   _real("avoid_tol", "distance of an iterate from avoid", 0.0, lo_open=False)],
        "basin": [_count("n_max", "leaps at most per initial state", 1, 100_000),
                  _count("chunk", "leaps between two convergence checks", 1, 100_000),
                  _real("radius", "distance of convergence in the gait's eigenbasis", 0.0)],
        "Model.iterate": [_count("n", "leaps", 1, 2 * MAX_LEAPS)],  # an orbit's transient + kept
        "Model.trajectory": [_count("n_leaps", "leaps sampled", 1),
                             _real("dt", "sampling step in tau", 0.0)],
        "Model.stance_profile": [_count("n", "uniform samples of the stance", 1)],
    }.items()
}


def setting(section: str, name: str, value: Any) -> Any:
    """``value`` of the setting ``name`` of ``section`` (:data:`SETTINGS`), checked: an int for
    a count, a float otherwise; else a one-line :class:`ParameterError`."""
    return SETTINGS[section][name].check(value)


def state_value(spec: Spec, value: Any, where: str = "", nonfinite: bool = True) -> float:
    """One component of a release state as a float, checked against :data:`STATE`'s ``spec``:
    a finite value inside the domain, or (``nonfinite``) a NaN or an infinity, which the leap
    reports as its status nonfinite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return spec.check(value, where)  # the one-line "is not a number"
    return v if nonfinite and not math.isfinite(v) else spec.check(v, where)


def check_state(value: Any, dim: int, name: str = "z", nonfinite: bool = True) -> np.ndarray:
    """A release state (theta, theta'[, tau]) of a map of dimension ``dim`` as a contiguous
    float array: ``dim`` components inside :data:`STATE`'s domain (or, with ``nonfinite``, not
    finite: a status), else a :class:`ParameterError` naming ``name``."""
    tail = ", tau)" if dim == 3 else ")"
    try:
        z = np.ascontiguousarray(np.asarray(value, dtype=float).ravel())
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} is not a state; allowed {dim} numbers "
                             f"(theta, theta_dot{tail}") from None
    if z.size != dim:
        raise ParameterError(f"{name} has {z.size} components; the map of release "
                             f"{RELEASES[dim - 2]!r} has {dim} (theta, theta_dot{tail}")
    for spec, x in zip(STATE.values(), z, strict=False):
        state_value(spec, x, f"{name}: ", nonfinite)
    return z


#: Discrete model readings (docs/MODEL.md §2) and release rules (§6); first entry is the default.
READINGS: dict[str, tuple[Any, ...]] = {
    "leg": ("below", "above"),
    "body": ("folded", "straight"),
    "phase_sign": (1, -1),
    "wall_gap": (1.0, 2.0),
}
RELEASES: tuple[str, ...] = ("paper", "contact")
READING_MEANING = {
    "leg": "leg hangs below its tip (alpha_L = theta + pi) or stands above it (alpha_L = theta)",
    "body": "body folded back toward the tip (alpha_B = alpha_L + pi + s phi) or straight "
            "(alpha_L + s phi)",
    "phase_sign": "sign s of phi in the body angle",
    "wall_gap": "distance between the walls in d_wall",
    "release": "paper: release at tau = 0 mod 2 pi (eq. 3); contact: when lambda_n crosses zero "
               "(eq. 2)",
}
WALL_GAP = Spec("wall_gap", READING_MEANING["wall_gap"], "d_wall", READINGS["wall_gap"][0], 0.0,
                100.0)

#: Status codes of a leap (docs/MODEL.md §7); ``flagged`` ends a leap only in strict mode,
#: ``not_run`` marks an orbit's unused tail, ``step_limit`` a stance that used up its step
#: budget (numerical, never physical). Stored in data files: never reorder, only append.
STATUSES: tuple[str, ...] = ("ok", "no_wall", "blocked", "fall", "nonfinite", "flagged", "not_run",
                             "step_limit")
#: how a Jacobian of the Poincaré map is formed (docs/MODEL.md §8): the exact derivative of the
#: map the kernels compute, or forward (the paper's) / central finite differences
JACOBIANS: tuple[str, ...] = ("exact", "forward", "central")
STATUS = {name: i for i, name in enumerate(STATUSES)}
#: Flag bits of a leap (docs/MODEL.md §7).
FLAGS: tuple[str, ...] = ("tension_landing", "tension_stance", "body_crosses_wall",
                          "joint_crosses_wall", "tip_into_wall")
FLAG = {name: 1 << i for i, name in enumerate(FLAGS)}


#: Which gaits count as physical (docs/MODEL.md §7, "Admissible gaits"): the one table of it.
#: A gait (every leap of a periodic orbit, or of the attractor's kept leaps) is inadmissible
#: when one leap raises a flag listed with ``True`` or needs more friction than
#: :data:`MU_MAX`; the flags listed with ``False`` are recorded and admitted, each said why.
ADMISSIBILITY: dict[str, tuple[bool, str]] = {
    "tension_landing": (True, "lambda_n > 0 at landing: the wall would have to pull the tip "
                              "onto it; a real tip bounces off"),
    "tension_stance": (True, "lambda_n > 0 in stance: the wall would have to pull; a real tip "
                             "lets go"),
    "friction": (True, "friction demand |lambda_t|/|lambda_n| above MU_MAX (release eq. (3) "
                       "only: under eq. (2) lambda_n -> 0 at release makes it unbounded for "
                       "every gait, the paper's own exact section included)"),
    "body_crosses_wall": (False, "the paper assumes the body does not collide with the walls; "
                                 "its own Table I gait needs it"),
    "joint_crosses_wall": (False, "the flag has no depth (a graze of 1e-12 sets it); recorded "
                                  "in each row, not judged"),
    "tip_into_wall": (False, "its depth is judged by the status blocked (blocked_depth); a "
                             "shallower dip, as at Table I (0.0061 d_wall), is admitted"),
}
#: the most friction an admissible gait may need: 2.5 times the Table I gait's 3.955 (the paper's
#: "high friction"); it rejects the tens to 10^4 near a tension flag (rubber on rock: ~1)
MU_MAX: float = 10.0
#: the flags of :data:`ADMISSIBILITY` that make a gait inadmissible
INADMISSIBLE_FLAGS: tuple[str, ...] = tuple(k for k, (bad, _w) in ADMISSIBILITY.items()
                                            if bad and k in FLAGS)


def flag_names(bits: int) -> list[str]:
    """Names of the flags set in ``bits``."""
    return [name for name, b in FLAG.items() if int(bits) & b]


class _Checked:
    """What the parameter dataclasses share: each field named in ``_SPECS`` is checked against
    its :class:`Spec` on construction; ``replace`` and ``as_dict``."""

    _SPECS: ClassVar[dict[str, Spec]] = {}

    def __post_init__(self) -> None:
        for name, spec in self._SPECS.items():
            object.__setattr__(self, name, spec.check(getattr(self, name)))

    def replace(self: _T, **kw: Any) -> _T:
        return replace(self, **kw)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


_T = TypeVar("_T", bound=_Checked)


def _table_fields(name: str, table: dict[str, Spec]) -> type:
    """A frozen dataclass with one float field per entry of ``table``, in table order, each
    defaulting to the entry's default and checked against it: the table is the one declaration
    of the fields of :class:`Params`, :class:`Options` and :class:`Physical`."""
    return make_dataclass(name, [(s.name, float, field(default=s.default)) for s in table.values()],
                          bases=(_Checked,), frozen=True, namespace={"_SPECS": table})


@dataclass(frozen=True)
class Params(_table_fields("_ParamsFields", MODEL_PARAMS)):
    """Nondimensional parameters of one DSAC: a field per ``MODEL_PARAMS`` entry (A, gamma, l_s,
    m_s, L_s, J_Ls), Table I defaults."""


@dataclass(frozen=True)
class Reading(_Checked):
    """A model reading (docs/MODEL.md §2) and release rule (§6); defaults are docs/MODEL.md's."""

    _SPECS: ClassVar[dict[str, Spec]] = {"wall_gap": WALL_GAP}

    leg: str = READINGS["leg"][0]
    body: str = READINGS["body"][0]
    phase_sign: int = READINGS["phase_sign"][0]
    wall_gap: float = READINGS["wall_gap"][0]
    release: str = RELEASES[0]

    def __post_init__(self) -> None:
        for key in ("leg", "body"):
            v = getattr(self, key)
            if v not in READINGS[key]:
                raise ParameterError(f"{key} = {v!r} is not allowed; choose one of "
                                     f"{list(READINGS[key])}")
        try:
            s = int(self.phase_sign)
        except (TypeError, ValueError):
            s = 0
        if s not in (1, -1) or float(self.phase_sign) != s:
            raise ParameterError(f"phase_sign = {self.phase_sign!r} is not allowed; choose 1 or -1")
        object.__setattr__(self, "phase_sign", s)
        super().__post_init__()  # wall_gap
        if self.release not in RELEASES:
            raise ParameterError(f"release = {self.release!r} is not allowed; choose one of "
                                 f"{list(RELEASES)}")

    def label(self) -> str:
        return f"{self.leg}/{self.body}/s={self.phase_sign:+d}/D={self.wall_gap:g}/{self.release}"


@dataclass(frozen=True)
class Options(_table_fields("_OptionsFields", OPTION_PARAMS)):
    """Solver tolerances and limits: a field per ``OPTION_PARAMS`` entry, and ``strict``, the
    flags that end a leap (status flagged)."""

    strict: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        super().__post_init__()
        if isinstance(self.strict, str | bytes):  # tuple() would read its letters as flags
            raise ParameterError(f"strict = {self.strict!r} is not a list of flags; give a "
                                 f"tuple such as ({self.strict!r},) of {list(FLAGS)}")
        strict = tuple(self.strict)
        for name in strict:
            if name not in FLAG:
                raise ParameterError(f"strict = {name!r} is not a flag; choose from {list(FLAGS)}")
        object.__setattr__(self, "strict", strict)

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "strict": list(self.strict)}


# --- the kernel parameter vector ------------------------------------------------------------
# Kernels take one float64 array ``q`` (never module globals: numba freezes globals). Its layout
# is this table, in order: entry i is q[i], named Q_<NAME> (made below as module-level ints,
# which numba folds as compile-time constants), with what it holds and how pack() fills it from
# (params p, reading r, options o). The leg's centre of mass (docs/MODEL.md §1): r = leg_com.
Q_TABLE: tuple[tuple[str, str, Any], ...] = (
    ("A", "amplitude A of phi (rad)", lambda p, r, o: p.A),
    ("S", "phase sign s of phi in the body angle", lambda p, r, o: r.phase_sign),
    ("A0", "leg offset a0: alpha_L = theta + a0 (pi: below)",
     lambda p, r, o: math.pi if r.leg == "below" else 0.0),
    ("B0", "body offset b0: alpha_B = alpha_L + b0 + s phi (pi: folded)",
     lambda p, r, o: math.pi if r.body == "folded" else 0.0),
    ("MJ", "leg mass M' = 1 - m_s", lambda p, r, o: 1.0 - p.m_s),
    ("MB", "body mass m' = m_s", lambda p, r, o: p.m_s),
    ("L", "leg length L'", lambda p, r, o: p.L_s),
    ("LB", "body length l' = l_s L'", lambda p, r, o: p.l_s * p.L_s),
    ("J", "leg inertia J_L' = J_Ls L'^2", lambda p, r, o: p.J_Ls * p.L_s**2),
    ("GAMMA", "nondimensional gravity gamma", lambda p, r, o: p.gamma),
    ("MU", "reduced mass M' m'", lambda p, r, o: p.m_s * (1.0 - p.m_s)),
    ("WALL_GAP", "distance between the walls (d_wall)", lambda p, r, o: r.wall_gap),
    ("REL", "release rule: index in RELEASES", lambda p, r, o: RELEASES.index(r.release)),
    ("RTOL", "stance rtol", lambda p, r, o: o.rtol),
    ("ATOL", "stance atol", lambda p, r, o: o.atol),
    ("FLIM", "flight_limit", lambda p, r, o: o.flight_limit),
    ("SLIM", "stance_limit", lambda p, r, o: o.stance_limit),
    ("FLIGHT_GRID", "step of the grid that brackets the wall hit", lambda p, r, o: o.flight_grid),
    ("STRICT", "flag bits that end a leap", lambda p, r, o: sum(FLAG[n] for n in o.strict)),
    ("HMAX", "max_step", lambda p, r, o: o.max_step),
    ("BDEPTH", "blocked_depth", lambda p, r, o: o.blocked_depth),
    ("COS_A0", "cos(a0) = +-1", lambda p, r, o: -1.0 if r.leg == "below" else 1.0),
    ("COS_B0", "cos(b0) = +-1", lambda p, r, o: -1.0 if r.body == "folded" else 1.0),
    ("NTAB", "intervals of the stance coefficient table after NQ (0: none)", lambda p, r, o: 0.0),
    ("R", "leg_com r", lambda p, r, o: p.leg_com),
    ("DL", "distance d = (1 - r) L' of the leg's centre of mass from the joint",
     lambda p, r, o: (1.0 - p.leg_com) * p.L_s),
    # M' r + m': (M' + m') = 1 at r = 1, bit for bit
    ("M1", "first moment of the masses about the tip over L'",
     lambda p, r, o: (1.0 - p.m_s) * p.leg_com + p.m_s),
    ("M2", "second moment of the masses about the tip over L'^2",
     lambda p, r, o: (1.0 - p.m_s) * p.leg_com * p.leg_com + p.m_s),
    ("LE", "lever L' - M' d from the centre of mass's leg term to the tip",
     lambda p, r, o: p.L_s - (1.0 - p.m_s) * ((1.0 - p.leg_com) * p.L_s)),
    ("JB", "body inertia J_B' = J_Bs L'^2", lambda p, r, o: p.J_Bs * p.L_s**2),
    ("FK", "kappa = F(2 pi)/(2 pi) of the flight table (docs/MODEL.md §4); set with the table",
     lambda p, r, o: 0.0),
)
NQ = len(Q_TABLE)
globals().update({f"Q_{name}": i for i, (name, _meaning, _value) in enumerate(Q_TABLE)})


def pack(params: Params | None = None, reading: Reading | None = None,
         options: Options | None = None) -> np.ndarray:
    """Kernel parameter vector ``q`` from validated parameters, reading and options: entry i is
    :data:`Q_TABLE`'s i-th value."""
    p, r, o = params or Params(), reading or Reading(), options or Options()
    return np.array([value(p, r, o) for _name, _meaning, value in Q_TABLE], dtype=float)


# --- physical <-> nondimensional ---------------------------------------------------------------
@dataclass(frozen=True)
class Physical(_table_fields("_PhysicalFields", PHYSICAL_PARAMS)):
    """Footnote 1's physical set (SI): a field per ``PHYSICAL_PARAMS`` entry (M, m, L, l, J_L,
    omega, g, d_wall)."""

    def to_params(self, A: float = 0.8) -> Params:
        """Nondimensional parameters (docs/MODEL.md §1); reproduces Table I for the defaults."""
        mass = self.m + self.M
        if not self.L**2 * mass > 0.0:  # underflows: J_Ls and J_Bs would divide by zero
            raise ParameterError(f"L = {self.L:g}: L^2 (m + M) = {self.L:g}^2 x {mass:g} "
                                 "underflows to 0; allowed: L^2 (m + M) > 0 kg m2")
        return Params(A=A, gamma=gamma_from_omega(self.omega, self.g, self.d_wall),
                      l_s=self.l / self.L, m_s=self.m / mass, L_s=self.L / self.d_wall,
                      J_Ls=self.J_L / (self.L**2 * mass), leg_com=self.leg_com,
                      J_Bs=self.J_B / (self.L**2 * mass))

    def matching(self, p: Params) -> Physical:
        """The physical set of the nondimensional parameters ``p``: this set's g, d_wall, omega
        and total mass M + m (kg) kept, and M, m, L, l (m), J_L, J_B (kg m2) and leg_com derived
        so that ``to_params`` gives ``p``'s l_s, m_s, L_s, J_Ls, leg_com and J_Bs (to rounding).
        The caller keeps omega consistent with ``p.gamma`` (gamma = g/(d_wall omega^2))."""
        mass = self.M + self.m
        L = p.L_s * self.d_wall
        return self.replace(M=(1.0 - p.m_s) * mass, m=p.m_s * mass, L=L, l=p.l_s * L,
                            J_L=p.J_Ls * L**2 * mass, leg_com=p.leg_com,
                            J_B=p.J_Bs * L**2 * mass)


def gamma_from_omega(omega: float | np.ndarray, g: float = G, d_wall: float = D_WALL):
    """gamma = g/(d_wall omega^2) (docs/MODEL.md §1): footnote 1's g and d_wall unless given.

    A scalar gives a float, +inf where d_wall omega^2 underflows to 0 (then out of gamma's
    range, a ParameterError where it is checked, not a ZeroDivisionError); an array an array.
    """
    # a float squared by pow(), an array by multiplication: the bits of the stored results and
    # the tests' values (the two differ in the last bit for ~1 omega in 1000)
    if np.ndim(omega) == 0:
        denom = d_wall * float(omega) ** 2
        return g / denom if denom > 0.0 else math.inf
    return g / (d_wall * np.asarray(omega, dtype=float) ** 2)


def omega_from_gamma(gamma: float | np.ndarray, g: float = G, d_wall: float = D_WALL):
    """Inverse of :func:`gamma_from_omega`. A scalar gives a float, sqrt(g / d_wall / gamma) (in
    this order: d_wall gamma underflows to 0 for the tiniest admissible gamma);
    an array an array, sqrt(g / (d_wall gamma)) (as the sweeps' omega coordinate), +inf where
    d_wall gamma underflows. The two orders may differ in the last bit."""
    if np.ndim(gamma) == 0:
        return math.sqrt(g / d_wall / float(gamma))
    with np.errstate(divide="ignore", over="ignore"):
        return np.sqrt(g / (d_wall * np.asarray(gamma, dtype=float)))
