"""DSAC: reference dynamics of the Dynamic Single Actuated Climber (Degani, Choset, Mason 2010).

The package's layers (each imports only those above it):

* :mod:`dsac.params`  -- the one parameter table, model readings, physical -> nondimensional
* :mod:`dsac.kernels` -- numba kernels: flight, impact, flip, stance (DOP853), one leap, N leaps
* :mod:`dsac.model`   -- :class:`Model`, the public API over the kernels
* :mod:`dsac.reference` -- an independent plain-SciPy map the kernels are tested against
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("dsac")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0+unknown"

from .io import open_results  # noqa: E402
from .model import LeapResult, Model  # noqa: E402
from .params import (  # noqa: E402
    FLAGS,
    STATUSES,
    Options,
    ParameterError,
    Params,
    Physical,
    Reading,
)

__all__ = ["Model", "LeapResult", "Params", "Reading", "Options", "Physical", "ParameterError",
           "STATUSES", "FLAGS", "open_results", "__version__"]
