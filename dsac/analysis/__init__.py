"""The analysis of the Poincaré map (docs/MODEL.md §8): fixed points and their multipliers,
continuation, forward orbits, the classification into regimes, spectra, wall forces, basins.

Modules, each importing only those before it:

* :mod:`.maps`         -- the map as arrays: pad, diff (phase wrapped), P^k, k leaps at once
* :mod:`.jacobians`    -- finite-difference Jacobians, the least stable direction
* :mod:`.fixed_points` -- Newton on z - P^k(z), starting guesses, the period-1 and period-2 searches
* :mod:`.bifurcations` -- continuation: follow a fixed point along a parameter, locate where it
  changes stability (period doubling, fold, Neimark-Sacker) or ends
* :mod:`.orbits`       -- forward orbits, period detection, Lyapunov exponents, climb rates
* :mod:`.regimes`      -- THE table of regimes (name, code, label, colour, meaning)
* :mod:`.classification` -- the regime of a parameter point
* :mod:`.spectra`      -- Welch spectra of the leg angle on the attractor
* :mod:`.forces`       -- the friction a periodic orbit needs, the wall force at the release
* :mod:`.basins`       -- the basin of attraction of a stable period-1 gait

The kernels are reached only through :class:`dsac.Model` (``map``, ``iterate``, ``leap``,
``stance_profile``, ``wall_force``).
"""

from .basins import BASIN_MEANING, BASIN_OUTCOMES, basin
from .bifurcations import BOUNDARY_KINDS, NONSMOOTH_JUMP, Continuation, continuation, follow
from .classification import CLASSIFY_P2_OFFSETS, LYAP_ZERO, Classification, cell_regime, classify
from .fixed_points import (
    FIXED_POINT_STATUSES,
    P2_OFFSETS,
    SAME_POINT,
    TABLE_I_GAIT,
    FixedPoint,
    attractor_start,
    default_guesses,
    failed_fixed_point,
    find_fixed_points,
    find_p1,
    first_p1,
    fixed_point,
    grid_candidates,
    nudge,
    p2_near,
)
from .forces import friction_demand, release_force
from .jacobians import jacobian, leap_jacobian, least_stable_direction, orbit_jacobians
from .maps import TWO_PI, canon, diff, iterate_map, leaps, norm, pad, power_map
from .orbits import (
    PERIOD_TOL,
    NoGait,
    climb_rate,
    detect_period,
    lyapunov,
    lyapunov_along,
    orbit,
    state_on_attractor,
)
from .regimes import (
    CELL_REGIME_MEANING,
    CELL_REGIMES,
    REGIME,
    REGIME_CODE,
    REGIME_COLOUR,
    REGIME_LABEL,
    REGIME_MEANING,
    REGIMES,
    Regime,
)
from .spectra import find_peaks_in_spectrum, power_spectrum, signal_spectrum

__all__ = [
    # maps
    "TWO_PI", "pad", "diff", "norm", "canon", "leaps", "iterate_map", "power_map",
    # jacobians
    "jacobian", "orbit_jacobians", "leap_jacobian", "least_stable_direction",
    # fixed points
    "FixedPoint", "FIXED_POINT_STATUSES", "SAME_POINT", "TABLE_I_GAIT", "P2_OFFSETS",
    "fixed_point", "failed_fixed_point", "find_fixed_points", "grid_candidates", "first_p1",
    "default_guesses", "nudge", "attractor_start", "find_p1", "p2_near",
    # continuation
    "Continuation", "BOUNDARY_KINDS", "NONSMOOTH_JUMP", "continuation", "follow",
    # orbits
    "PERIOD_TOL", "NoGait", "orbit", "state_on_attractor", "detect_period", "lyapunov", "lyapunov_along", "climb_rate",
    # regimes
    "Regime", "REGIME", "REGIMES", "REGIME_CODE", "REGIME_MEANING", "REGIME_LABEL",
    "REGIME_COLOUR", "CELL_REGIMES", "CELL_REGIME_MEANING",
    # classification
    "Classification", "classify", "cell_regime", "LYAP_ZERO", "CLASSIFY_P2_OFFSETS",
    # spectra
    "power_spectrum", "signal_spectrum", "find_peaks_in_spectrum",
    # forces
    "friction_demand", "release_force",
    # basin
    "BASIN_OUTCOMES", "BASIN_MEANING", "basin",
]
