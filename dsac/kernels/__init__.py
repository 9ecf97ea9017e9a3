"""Numba kernels of the DSAC hybrid model (docs/MODEL.md §2-§7); :mod:`dsac.model` is their
one reader.

Modules, in the order one leap runs through them (:func:`dsac.kernels.leap._leap`):

* :mod:`.intrinsics` -- explicit fused multiply-add and 4-wide Horner (LLVM), Python stand-ins
* :mod:`.table_nodes` -- the coefficient table's fixed numbers (intervals, Chebyshev nodes and
  fit, node sin/cos, exact interval integration), computed once at import
* :mod:`.equations`  -- stance equation, wall force, the table of time-only coefficients
* :mod:`.flight`     -- closed-form flight, wall guard, impact, flip
* :mod:`.dop853`     -- the DOP853 tableau and the unrolled step generated from it
* :mod:`.stance`     -- stance integration, step control, release guard
* :mod:`.leap`       -- one leap, N leaps, the trajectory sampler and the stance record
* :mod:`.jacobian`   -- the exact Jacobian of one leap (flight, wall hit, impact, flip, the
  stance's variational equations on the same DOP853 steps, release), N leaps and orbits with it
* :mod:`.newton`     -- Newton for fixed points of P^k and the Jacobian of P^k (:mod:`.linalg`:
  the small solve and condition number it needs)
* :mod:`.lyapunov`   -- the largest Lyapunov exponent along an orbit

Two modules serve them all: :mod:`.numba_start` (imported first: a cached kernel loads without
numba's compiler registries; ``NUMBA_NUM_THREADS`` checked before numba is imported) and
:mod:`.cache` (every kernel's on-disk cache stamped with a digest of all kernel files and each
cache file sealed with a sha256, checked before numba unpickles it).

Kernels use numba's "numpy" error model: a division by zero gives inf/nan (then status
``nonfinite``), never an exception inside a sweep. Every kernel takes the parameter vector
``q`` of :func:`dsac.params.pack` (indices ``Q_*``); nothing is read from module globals but
constants. A leap never raises: it returns a status code and a flag bit set
(``dsac.params.STATUS`` / ``FLAG``).
"""

# What dsac.model (the kernels' only reader in the package) and the tests use.
from . import numba_start  # noqa: F401, I001  (cached kernels load without the compiler)
from . import cache  # noqa: F401  (before any kernel: it stamps the numba cache of each)
from .dop853 import _rk_step
from .equations import (
    OK,
    _stage_rhs,
    _stance_observe,
    _table_coefficients,
    build_table,
    stance_accel,
    stance_force,
    time_coefficients,
    wall_force,
)
from .flight import flight, flight_points, flight_state
from .jacobian import (
    iterate_jacobian_kernel,
    leap_jacobian,
    leap_jacobian_kernel,
    leap_many_jacobian_kernel,
)
from .leap import (
    LEAP_FIELDS,
    LEAP_KERNEL_FIELDS,
    N_TRAJ_FIELDS,
    REC_ROWS,
    TRAJ_FIELDS,
    Leap,
    _hermite5,
    _leap,
    iterate_kernel,
    leap_kernel,
    leap_many_kernel,
    map_kernel,
    record_forces,
    sample_kernel,
)
from .lyapunov import lyapunov_along_kernel, lyapunov_kernel
from .newton import (
    JACOBIANS,
    NEWTON_STATUSES,
    map_jacobian_kernel,
    newton_first_kernel,
    newton_kernel,
)
from .stance import stance

__all__ = ["JACOBIANS", "NEWTON_STATUSES", "lyapunov_along_kernel", "lyapunov_kernel",
           "map_jacobian_kernel", "newton_first_kernel", "newton_kernel", "LEAP_FIELDS",
           "LEAP_KERNEL_FIELDS", "N_TRAJ_FIELDS", "OK", "REC_ROWS", "TRAJ_FIELDS", "Leap",
           "_hermite5", "_leap",
           "_rk_step", "_stage_rhs", "_stance_observe", "_table_coefficients", "build_table",
           "flight", "flight_points", "flight_state", "iterate_jacobian_kernel", "iterate_kernel",
           "leap_jacobian", "leap_jacobian_kernel", "leap_kernel", "leap_many_jacobian_kernel",
           "leap_many_kernel", "map_kernel", "record_forces", "sample_kernel", "stance",
           "stance_accel", "stance_force", "time_coefficients", "wall_force"]
