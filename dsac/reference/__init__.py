"""Plain SciPy reference of the DSAC one-leap Poincaré map (docs/MODEL.md): the oracle the
numba kernels are tested against.

It is written to be *independent* of them: it imports only ``math``, ``numpy`` and ``scipy`` and
shares no code with the rest of the package. Clarity wins over speed throughout (one leap takes
a few tens of milliseconds). Modules: :mod:`.geometry` (constants of a reading, the robot's
geometry, the ODE integration), :mod:`.flight` (flight ODE, wall event, tip depth, impact,
flip), :mod:`.stance` (the Lagrangian stance equation, wall force, release), :mod:`.leap` (the
leap, the map, its fixed point).

The mass layout is general: the leg's mass at the fraction ``leg_com`` of the leg from the tip
with its inertia about that point, and the body's own inertia ``J_Bs`` about the body mass
(defaults 1 and 0: the model of docs/MODEL.md §1).

One leap, as composed in :func:`reference_leap`:

1. **release** -- the tip is at rest on the right wall ``x = +D/2``; the centre of mass ``C``
   and its velocity follow from ``(theta, theta_dot, tau)`` (docs/MODEL.md §2).
2. **flight** -- unlike the closed form of docs/MODEL.md §4, the flight is integrated as an ODE with
   ``solve_ivp(DOP853)``: ``C'' = -g' y``, and ``theta''`` from ``dH_c/dtau = 0`` with the
   phi-dependent inertia about the centre of mass (derived in :mod:`.flight`; with the leg's
   mass at the joint, ``theta'' = -mu l'^2 s phi'' / (J' + mu l'^2)``). The wall guard is the
   terminal event ``P_x + D/2 = 0`` (direction -1). No event within ``flight_limit`` -> ``no_wall``.
   The leap is ``blocked`` when the tip moves into the wall it leaves, ``P_x > D/2``, deeper than
   ``blocked_depth`` at any time of the flight (the largest depth is measured on the dense
   output, sampled every 0.01 tau and refined); ``blocked_depth = 0`` is docs/MODEL.md §7 read
   literally: blocked as soon as the tip's acceleration at release points into that wall (or it
   enters the wall later). The default, 0.1 d_wall, is the package's: at the Table I gait the tip
   dips ~0.006 d_wall into the wall it leaves during the first ~0.45 tau, which the literal rule
   would call blocked although docs/MODEL.md §10 reports that leap as ``ok``.
3. **impact** -- angular momentum about the new contact point is conserved (docs/MODEL.md §5).
4. **flip** -- ``x -> -x``, ``theta -> -theta``, ``theta' -> -theta'``, ``tau -> tau + pi``.
5. **stance** -- the Euler-Lagrange equation of docs/MODEL.md §3, integrated with DOP853 until the
   release guard: ``tau = 0 (mod 2 pi)`` (``release="paper"``) or ``lambda_n`` crossing zero
   upwards (``release="contact"``). No release within ``stance_limit`` -> ``fall``.
"""

from .leap import reference_fixed_point, reference_leap, reference_map

__all__ = ["reference_leap", "reference_map", "reference_fixed_point"]
