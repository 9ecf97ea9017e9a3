"""The cell analysis trajectory -- the sampled motion on the attractor."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...analysis import sampled_start, state_on_attractor
from ...model import Model
from ...params import Options
from .registry import ORBIT_STATUSES, Dim, Var, cell_analysis, code, defaults_of, limit


def _n_samples(cfg: dict, options: Options) -> int:
    """Samples of ``n_leaps`` leaps every ``dt``: each leap lasts at most the flight and
    stance limits."""
    return int(math.floor(cfg["n_leaps"] * (options.flight_limit + options.stance_limit)
                          / cfg["dt"])) + 1


def _trajectory_vars(cfg: dict, dim: int) -> list[Var]:
    return [
        Var("traj_t", ("sample",), "f8", "1",
            "time tau = omega t since the first sampled release", coord=True),
        Var("traj_theta", ("sample",), "f8", "rad", "leg angle theta (real frame)"),
        Var("traj_theta_dot", ("sample",), "f8", "1", "d theta / d tau (real frame)"),
        Var("traj_phi", ("sample",), "f8", "rad", "joint angle phi (real frame)"),
        Var("traj_theta_frame", ("sample",), "f8", "rad",
            "leg angle theta in the flipped frame of the map"),
        Var("traj_theta_dot_frame", ("sample",), "f8", "1",
            "d theta / d tau in the flipped frame of the map"),
        Var("traj_tip_x", ("sample",), "f8", "d_wall",
            "x of the leg tip (real frame, walls at +-wall_gap/2)"),
        Var("traj_tip_y", ("sample",), "f8", "d_wall", "height of the leg tip"),
        Var("traj_joint_x", ("sample",), "f8", "d_wall", "x of the joint (real frame)"),
        Var("traj_joint_y", ("sample",), "f8", "d_wall", "height of the joint"),
        Var("traj_body_x", ("sample",), "f8", "d_wall", "x of the body point mass (real frame)"),
        Var("traj_body_y", ("sample",), "f8", "d_wall", "height of the body point mass"),
        Var("traj_stance", ("sample",), "i1", "1", "phase of the motion", ("flight", "stance")),
        Var("traj_leap", ("sample",), "i2", "1", "index of the leap a sample belongs to"),
        Var("traj_n", (), "i4", "1", "number of valid samples"),
        Var("traj_status", (), "i1", "1", "ok: samples on the attractor; else the orbit's "
            "end, the samples its last leaps before it", ORBIT_STATUSES),
        Var("traj_n_ok", (), "i4", "1", "ok leaps before the samples end (the transient)"),
        Var("release_t", ("release",), "f8", "1",
            "time tau of each release (Poincare section)", coord=True),
        Var("release_theta", ("release",), "f8", "rad", "theta at each release (real frame)"),
        Var("release_theta_dot", ("release",), "f8", "1",
            "d theta / d tau at each release (real frame)"),
    ]


def _trajectory_dims(cfg: dict, options: Options, dim: int) -> dict[str, Dim]:
    return {"sample": Dim(_n_samples(cfg, options), "index of the trajectory sample"),
            "release": Dim(int(cfg["n_leaps"]) + 1,
                           "index of the release on the sampled trajectory")}


@cell_analysis("trajectory", {**defaults_of(Model.trajectory, "n_leaps", "dt"),
                              **defaults_of(state_on_attractor, "n_transient")},
               _trajectory_vars, _trajectory_dims)
def _cell_trajectory(model, cfg: dict, dim: int, out: dict[str, Any]) -> None:
    n_samples = _n_samples(cfg, model.options)
    (th, thd, tau), status, n_ok = sampled_start(model, cfg["n_transient"], cfg["n_leaps"],
                                                 jacobian=cfg["jacobian"])
    out["traj_status"], out["traj_n_ok"] = code(ORBIT_STATUSES, status, "no_ok_leap"), n_ok
    limit(out, "trajectory", status)
    n_leaps = int(cfg["n_leaps"]) if status == "ok" else min(int(cfg["n_leaps"]), n_ok)
    out["traj_n"] = 0
    if n_leaps == 0:  # no gait, and no ok leap before the failure to show
        return
    tr = model.trajectory(th, thd, tau, n_leaps=n_leaps, dt=float(cfg["dt"]))
    if status == "ok":  # the trajectory's own leaps may end early: why
        limit(out, "trajectory", tr.status)
    n = min(len(tr.t), n_samples)
    # flips so far (the leap index in its flight, one more in its stance): real -> map frame
    sign = (-1.0) ** (tr.leap[:n] + tr.stance[:n])
    cols = {"traj_t": tr.t[:n], "traj_theta": tr.theta[:n],
            "traj_theta_dot": tr.theta_dot[:n], "traj_phi": tr.phi[:n],
            "traj_theta_frame": sign * tr.theta[:n],
            "traj_theta_dot_frame": sign * tr.theta_dot[:n],
            "traj_tip_x": tr.tip_x[:n], "traj_tip_y": tr.tip_y[:n],
            "traj_joint_x": tr.joint_x[:n], "traj_joint_y": tr.joint_y[:n],
            "traj_body_x": tr.body_x[:n], "traj_body_y": tr.body_y[:n]}
    for k, v in cols.items():
        out[k] = np.concatenate([np.asarray(v, dtype=float), np.full(n_samples - n, np.nan)])
    for k, typ, key in (("traj_stance", np.int8, "stance"), ("traj_leap", np.int16, "leap")):
        a = np.full(n_samples, -1, typ)
        a[:n] = getattr(tr, key)[:n]
        out[k] = a
    out["traj_n"] = n
    m = int(cfg["n_leaps"]) + 1
    for k in ("release_t", "release_theta", "release_theta_dot"):
        v = np.asarray(getattr(tr, k), dtype=float)[:m]
        out[k] = np.concatenate([v, np.full(m - v.size, np.nan)])
