"""The analysis of the Poincaré map (docs/MODEL.md §8): fixed points and their multipliers,
continuation, forward orbits, the classification into regimes, spectra, wall forces, basins.

Modules, each importing only those before it:

* :mod:`.maps`         -- the map as arrays: pad, diff (phase wrapped), P^k, k leaps at once
* :mod:`.jacobians`    -- finite-difference Jacobians, the least stable direction
* :mod:`.fixed_points` -- Newton on z - P^k(z), starting guesses, the period-1 and period-2 searches
* :mod:`.bifurcations` -- continuation: follow a fixed point along a parameter, locate where it
  changes stability (period doubling, fold, Neimark-Sacker) or ends
* :mod:`.curve_tests`  -- the test functions of bifurcation curves and their codimension-2
  points (det(J + I), det(J - I), the second compound, the NS angle)
* :mod:`.curve_results` -- :class:`Curve` and :class:`SpecialPoint`
* :mod:`.curves`       -- pseudo-arclength continuation of a PD, fold or NS curve of a fixed point
  of any smooth two-parameter map, with its codimension-2 points
* :mod:`.normal_forms` -- the criticality of a Neimark-Sacker bifurcation (first Lyapunov
  coefficient of its normal form)
* :mod:`.orbits`       -- forward orbits, period detection, Lyapunov exponents, climb rates
* :mod:`.regimes`      -- THE table of regimes (name, code, label, colour, meaning)
* :mod:`.classification` -- the regime of a parameter point
* :mod:`.spectra`      -- Welch spectra of the leg angle on the attractor
* :mod:`.forces`       -- the friction a periodic orbit needs, the wall force at the release
* :mod:`.basins`       -- the basin of attraction of a stable period-1 gait
* :mod:`.dsac_curves`  -- bifurcation curves of DSAC's gaits in two parameters

The kernels are reached only through :class:`dsac.Model` (``map``, ``iterate``, ``leap``,
``stance_profile``, ``wall_force``). This package re-exports every module's public names (its
``__all__``), in the order above; each module is imported when one of its names is first used
(PEP 562), so that ``dsac fixed-point`` loads the modules of fixed points only.
"""

from importlib import import_module

#: the modules, in the order above (a name is looked up in them in this order)
MODULES = ("maps", "jacobians", "fixed_points", "bifurcations", "curve_tests", "curve_results",
           "curves", "normal_forms", "orbits", "regimes", "classification", "spectra", "forces",
           "basins", "dsac_curves")


def _all() -> list[str]:
    return [name for module in MODULES for name in import_module(f"{__name__}.{module}").__all__]


def __getattr__(name: str):
    if name in MODULES:
        return import_module(f"{__name__}.{name}")
    if name == "__all__":
        globals()["__all__"] = names = _all()
        return names
    if not name.startswith("__"):
        for module in MODULES:
            m = import_module(f"{__name__}.{module}")
            if name in m.__all__:
                globals()[name] = value = getattr(m, name)
                return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *MODULES, *_all()})
