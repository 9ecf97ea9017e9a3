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
``stance_profile``, ``wall_force``). This package re-exports every module's public names (its
``__all__``), in the order above.
"""

from . import (
    basins,
    bifurcations,
    classification,
    fixed_points,
    forces,
    jacobians,
    maps,
    orbits,
    regimes,
    spectra,
)
from .basins import *  # noqa: F403
from .bifurcations import *  # noqa: F403
from .classification import *  # noqa: F403
from .fixed_points import *  # noqa: F403
from .forces import *  # noqa: F403
from .jacobians import *  # noqa: F403
from .maps import *  # noqa: F403
from .orbits import *  # noqa: F403
from .regimes import *  # noqa: F403
from .spectra import *  # noqa: F403

__all__ = [name for module in (maps, jacobians, fixed_points, bifurcations, orbits, regimes,
                                classification, spectra, forces, basins)
           for name in module.__all__]
