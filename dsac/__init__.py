"""DSAC: reference dynamics of the Dynamic Single Actuated Climber (Degani, Choset, Mason 2010).

The package's layers, in order: a module imports only from its own layer and those listed
before it (``tests/docs/test_layering.py`` reads every import, lazy ones included, and checks):

1. :mod:`dsac.params`       -- the one parameter table, readings, options, statuses and flags,
                               physical -> nondimensional
2. :mod:`dsac.results`      -- the one family of result types (frozen dataclasses, statuses
                               and flags by name, ``to_dict``)
3. :mod:`dsac.kernels`      -- numba: the equations, flight + wall guard + impact + flip, stance
                               (DOP853) + release guard, one leap and its loops
4. :mod:`dsac.model`        -- :class:`Model`, the public API over the kernels (their only reader)
5. :mod:`dsac.analysis`     -- the Poincaré map's analysis: fixed points, Jacobians,
                               continuation, orbits, the regime table, classification, spectra,
                               wall forces, basins (reaches the kernels only through a Model)
6. :mod:`dsac.io`           -- NetCDF files, checksums, atomic writes, :func:`open_results`
7. :mod:`dsac.reproduction` -- which of the paper's claims this model reproduces, per setup
8. :mod:`dsac.plots`        -- style, the paper's figures, the reproduction figures, animation
9. :mod:`dsac.study`        -- a sweep: config validation, grid and shards, the registry of
                               per-cell analyses, merge
10. :mod:`dsac.cli`         -- the ``dsac`` command

:mod:`dsac.reference`, the plain-SciPy oracle the kernels are tested against, stands apart: it
shares no code with them (it imports only numpy and scipy). :mod:`dsac.__main__` makes
``python -m dsac`` the ``dsac`` command.
"""

from importlib import import_module

#: the public names and the module each comes from; loaded on first use (PEP 562), so that
#: ``import dsac.params`` does not load numba and ``import dsac.io`` does not load the kernels
#: (``__version__`` too: read from the installed metadata on first use)
_PUBLIC = {
    "Model": "model", "NewtonResult": "model",
    "Result": "results", "LeapResult": "results", "MapResult": "results", "Leaps": "results",
    "Iteration": "results", "Trajectory": "results", "StanceProfile": "results",
    "Params": "params", "Reading": "params", "Options": "params", "Physical": "params",
    "ParameterError": "params", "STATUSES": "params", "FLAGS": "params",
    "open_results": "io", "open_shards": "study",
}

__all__ = [*_PUBLIC, "__version__"]


def _version() -> str:
    """The installed package's version (importlib.metadata costs ~50 ms: read when asked)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("dsac")
    except PackageNotFoundError:  # running from a source tree
        return "0.0.0+unknown"


def __getattr__(name: str):
    if name == "__version__":
        globals()["__version__"] = v = _version()
        return v
    if name in _PUBLIC:
        return getattr(import_module(f"{__name__}.{_PUBLIC[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_PUBLIC, "__version__"])
