"""Fig. 3's (A, omega) plane past the paper: the friction coefficient the stable gaits need,
and where release "contact" (eq. 2, lambda_n = 0) changes the stability verdict of release
"paper" (eq. 3, tau = 2 pi)."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..analysis import (
    CELL_REGIMES,
    TABLE_I_GAIT,
    cell_regime,
    friction_demand,
    preferred_p1,
    release_force,
)
from ..io import cf_units
from ..model import Model
from ..params import D_WALL, Reading
from .setups import Setup
from .tables import json_default

#: the stability of the period-1 point with release "contact" vs release "paper", per cell
CONTACT_VERDICTS = ("same_stable", "same_unstable", "paper_only_stable", "contact_only_stable",
                    "no_p1_paper", "no_p1_contact", "no_p1")


def stability_maps(A_values: Sequence[float], omega_values: Sequence[float],
                   setup: Setup | None = None, progress: Callable[[str], None] | None = None):
    """Fig. 3's (A, omega) grid for one setup (default reading), release "paper" and "contact".

    Per cell: the paper-release regime (:func:`dsac.analysis.cell_regime`, codes
    :data:`dsac.analysis.CELL_REGIMES`), the friction coefficient its stable gait needs
    (:func:`dsac.analysis.friction_demand`, max over the P1 or P2 orbit; +inf where the wall
    would have to pull), lambda_n at tau = 2 pi of the paper P1, the contact-release period-1
    point (3-D map, warm-started from the paper one) and its stability, and the comparison
    code :data:`CONTACT_VERDICTS`. Returns an ``xarray.Dataset`` (dims A, omega), no
    wall-clock time in it (``progress`` gets the time per column).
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
    gait = preferred_p1(su.model(), [TABLE_I_GAIT], wide=True)
    prev_p: list[Any] = [None] * A.size
    prev_c: list[Any] = [None] * A.size
    for j, w in enumerate(W):
        last_p = last_c = None
        for i, a in enumerate(A):
            m = su.model(A=a, omega=w)
            warm = [x.z for x in (last_p, prev_p[i], gait) if x is not None]
            cell = cell_regime(m, warm)
            r, p1, p2 = cell.regime, cell.p1, cell.p2
            reg[i, j] = CELL_REGIMES.index(r)
            if p1 is not None:
                mod_p[i, j] = p1.max_modulus
                climb_p[i, j] = p1.climb_per_leap
                lam_rel[i, j] = release_force(m, p1.z).lambda_n
            gaitorb = p1.orbit if r == "stable_p1" else (p2.orbit if r == "p2" else None)
            if gaitorb is not None:
                need = friction_demand(m, gaitorb)
                fric[i, j], lam_top[i, j] = need.friction_demand, need.max_lambda_n
            mc = Model(m.params, m.reading.replace(release="contact"), m.options)
            cwarm = [x.z for x in (last_c, prev_c[i]) if x is not None]
            if p1 is not None:
                rl = mc.leap(float(p1.z[0]), float(p1.z[1]), 0.0)
                if rl.ok:
                    cwarm.append(np.array([rl.theta, rl.theta_dot, rl.tau]))
            pc = preferred_p1(mc, cwarm)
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
        # a setup converts omega with footnote 1's d_wall: the length unit's scale
        attrs = {"long_name": long, **cf_units(units, D_WALL), **kw}
        if x.dtype.kind == "i":  # -1: no value, below valid_min (no _FillValue: stays integer)
            attrs.update(valid_min=x.dtype.type(0), comment="-1: no value")
        return (dims, x, attrs)

    ds = xr.Dataset(
        {
            "regime": var(reg, "Fig. 3 regime of the paper release (fixed points only)",
                          flag_values=np.arange(len(CELL_REGIMES), dtype=np.int8),
                          flag_meanings=" ".join(CELL_REGIMES)),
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
               "setup": su.name,
               "model": json.dumps(su.model().describe(), default=json_default)},
    )
    return ds


__all__ = ["CONTACT_VERDICTS", "stability_maps"]
