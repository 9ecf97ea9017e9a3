"""A GIF of DSAC climbing between the walls (``dsac animate``, the workflow's ``animate_climb``).

:func:`animate_model` takes a :class:`dsac.Model`; building one from a config is the caller's
business (the workflow script ``workflow/scripts/animate_climb.py``, the command line). The
motion is :meth:`dsac.Model.trajectory` on the attractor
(:func:`dsac.analysis.orbits.state_on_attractor`: ``n_transient`` leaps from the default start
dropped), sampled at ``frames_per_leap`` frames per leap, drawn in the real
(unflipped) frame: the two walls, the leg (tip -> joint) and the body (joint -> body mass), with
the camera following the climb. Frames are rendered with matplotlib's Agg canvas and assembled
with Pillow, so no external encoder is needed.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from ..analysis.orbits import state_on_attractor
from ..io import atomic_path
from ..results import Result, Trajectory

#: the size of a frame in inches (its pixels: this times the dpi)
FIGSIZE = (3.4, 4.2)
#: frames of one GIF at most
MAX_FRAMES = 5000
#: memory the frames of one GIF may hold until it is written
MAX_GIF_BYTES = 2 * 2**30
#: bytes per pixel of every frame until the GIF is written: the palette image kept (1) and
#: Pillow's copy of it in the GIF writer (1); measured 1.9 at dpi 300 (20 against 80 frames)
GIF_BYTES_PER_PIXEL = 2
#: bytes per pixel of one frame held once whatever the count: the RGBA canvas, its RGB copy,
#: the quantizer's and the writer's working images (measured ~15)
GIF_FIXED_BYTES_PER_PIXEL = 16


@dataclass(frozen=True)
class Animation(Result):
    """A GIF written, :func:`render_gif` and :func:`animate_model`.

    Attributes
    ----------
    frames : int
        Frames drawn [1].
    fps : int
        Frames per second [1/s].
    climb : float
        How far the tip rose from the first frame to the last [d_wall].
    path : str
        The GIF [file path].
    leaps : int or None
        Leaps asked for [1] (:func:`animate_model`; None from :func:`render_gif`, left out of
        :meth:`to_dict`).
    """

    frames: int
    fps: int
    climb: float
    path: str
    leaps: int | None = None

    _omit_if_none: ClassVar[tuple[str, ...]] = ("leaps",)


def frame_pixels(dpi: int) -> tuple[int, int]:
    """(width, height) in pixels of one frame at ``dpi``."""
    return int(round(FIGSIZE[0] * dpi)), int(round(FIGSIZE[1] * dpi))


def frame_count(n_leaps: int, frames_per_leap: int) -> int:
    """The frames of an animation: ``frames_per_leap`` per leap and the last release (the
    uniform samples ``t = k dt`` include both ends: at most this many)."""
    return int(n_leaps) * int(frames_per_leap) + 1


def gif_nbytes(n_frames: int, dpi: int) -> int:
    """The memory an animation of ``n_frames`` frames at ``dpi`` holds until it is written."""
    w, h = frame_pixels(dpi)
    return (int(n_frames) * GIF_BYTES_PER_PIXEL + GIF_FIXED_BYTES_PER_PIXEL) * w * h


def animation_problem(n_leaps: int, frames_per_leap: int, dpi: int,
                      names: tuple[str, str, str] = ("n_leaps", "frames_per_leap", "dpi")
                      ) -> str | None:
    """Why an animation of these settings may not be made (one line naming the settings by
    ``names`` and what is allowed), or None: the real frame count against :data:`MAX_FRAMES`,
    its memory against :data:`MAX_GIF_BYTES`; computed before any work starts."""
    n = frame_count(n_leaps, frames_per_leap)
    if n > MAX_FRAMES:
        return (f"{names[0]} {n_leaps} x {names[1]} {frames_per_leap} + 1 = {n} frames; "
                f"allowed: at most {MAX_FRAMES}")
    need = gif_nbytes(n, dpi)
    if need > MAX_GIF_BYTES:
        w, h = frame_pixels(dpi)
        return (f"{n} frames of {w} x {h} pixels ({names[2]} {dpi}) would hold "
                f"{need / 2**30:.3g} GiB until the GIF is written; allowed: at most "
                f"{MAX_GIF_BYTES / 2**30:g} GiB (fewer {names[0]} or {names[1]}, or a lower "
                f"{names[2]})")
    return None


def frames(model, n_leaps: int = 6, n_transient: int = 300,
           frames_per_leap: int = 24) -> Trajectory:
    """The sampled motion for an animation, ``frames_per_leap`` samples per mean leap
    (:class:`dsac.analysis.orbits.NoGait`, a RuntimeError, where there is no gait)."""
    th, thd, tau = state_on_attractor(model, n_transient)
    probe = model.iterate(th, thd, tau, n=int(n_leaps))
    n_ok = probe.n_ok
    if n_ok < 1:
        raise RuntimeError("no gait to animate: the first leap fails")
    leap = float(probe.t_release[n_ok - 1]) / n_ok
    return model.trajectory(th, thd, tau, n_leaps=n_ok, dt=leap / int(frames_per_leap))


def render_gif(tr: Trajectory, path: str | os.PathLike, wall_gap: float = 1.0, fps: int = 20,
               dpi: int = 80, omega: float | None = None, title: str = "",
               progress: Callable[[int, int], None] | None = None) -> Animation:
    """Render a sampled motion to a GIF (written through :func:`dsac.io.atomic_path`);
    ``progress(done, total)`` after each frame. An :class:`Animation` (no ``leaps``)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    n = len(tr.t)
    if n > MAX_FRAMES or gif_nbytes(n, dpi) > MAX_GIF_BYTES:  # the real count, before drawing
        raise ValueError(f"render_gif: {n} frames at dpi {dpi}: "
                         f"{animation_problem(n - 1, 1, dpi, ('frames', 'one', 'dpi'))}")
    half = 0.5 * wall_gap
    fig = Figure(figsize=FIGSIZE, dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.02, 0.02, 0.96, 0.86))
    ax.set_aspect("equal")
    ax.axis("off")
    span = 3.2 * wall_gap
    xs = np.concatenate([tr.tip_x, tr.joint_x, tr.body_x])
    xmax = max(float(np.nanmax(np.abs(xs))), half) + 0.15 * wall_gap
    ax.set_xlim(-xmax, xmax)
    wall_l = ax.fill_betweenx([-1e3, 1e3], -xmax, -half, color="0.8", lw=0)
    wall_r = ax.fill_betweenx([-1e3, 1e3], half, xmax, color="0.8", lw=0)
    del wall_l, wall_r
    ax.axvline(-half, color="0.3", lw=1.0)
    ax.axvline(half, color="0.3", lw=1.0)
    (leg,) = ax.plot([], [], "-", color="k", lw=2.5, solid_capstyle="round")
    (body,) = ax.plot([], [], "-", color="tab:blue", lw=1.5)
    (bmass,) = ax.plot([], [], "o", color="tab:blue", ms=7)
    (joint,) = ax.plot([], [], "o", color="k", ms=3)
    (trail,) = ax.plot([], [], "-", color="tab:red", lw=0.6, alpha=0.6)
    label = ax.text(0.5, 1.01, "", transform=ax.transAxes, fontsize=6, va="bottom", ha="center")
    fig.suptitle(title, fontsize=6, y=0.995)
    images = []
    for k in range(n):
        tx, ty = tr.tip_x[k], tr.tip_y[k]
        jx, jy = tr.joint_x[k], tr.joint_y[k]
        bx, by = tr.body_x[k], tr.body_y[k]
        leg.set_data([tx, jx], [ty, jy])
        body.set_data([jx, bx], [jy, by])
        bmass.set_data([bx], [by])
        joint.set_data([jx], [jy])
        lo = max(0, k - 60)
        trail.set_data(tr.body_x[lo:k + 1], tr.body_y[lo:k + 1])
        yc = float(jy)
        ax.set_ylim(yc - 0.5 * span, yc + 0.5 * span)
        t = tr.t[k]
        secs = f", t = {t / omega:.3f} s" if omega else ""
        label.set_text(f"tau = {t:6.2f}{secs}\nclimbed {ty:5.2f} d_wall, "
                       f"{'stance' if tr.stance[k] > 0.5 else 'flight'}")
        canvas.draw()
        buf = np.asarray(canvas.buffer_rgba())[..., :3].copy()
        images.append(Image.fromarray(buf).quantize(colors=64, method=Image.Quantize.MEDIANCUT,
                                                    dither=Image.Dither.NONE))
        if progress is not None:
            progress(k + 1, n)
    with atomic_path(path) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=int(round(1000 / fps)), loop=0, optimize=False, disposal=1)
    return Animation(n, fps, float(tr.tip_y[-1] - tr.tip_y[0]), str(path))


def animate_model(model, path: str | os.PathLike, n_leaps: int = 6, n_transient: int = 300,
                  fps: int = 20, frames_per_leap: int = 24, dpi: int = 80,
                  progress: Callable[[int, int], None] | None = None) -> Animation:
    """Sample ``model`` on its attractor and write the GIF; an :class:`Animation`. Settings
    past the frame or memory budget (:func:`animation_problem`) are a ``ValueError`` before any
    work starts. ``progress(done, total)`` is called after each frame drawn."""
    why = animation_problem(n_leaps, frames_per_leap, dpi)
    if why:
        raise ValueError(f"animate_model: {why}")
    tr = frames(model, n_leaps, n_transient, frames_per_leap)
    p = model.params
    title = (f"DSAC: A = {p.A:g} rad, omega = {model.omega:.3g} rad/s, l_s = {p.l_s:g}\n"
             f"{model.reading.release} release, walls {model.reading.wall_gap:g} d_wall apart")
    info = render_gif(tr, path, wall_gap=model.reading.wall_gap, fps=fps, dpi=dpi,
                      omega=model.omega, title=title, progress=progress)
    return replace(info, leaps=int(n_leaps))


__all__ = ["Animation", "animate_model", "render_gif", "frames", "FIGSIZE", "MAX_FRAMES",
           "MAX_GIF_BYTES", "frame_pixels", "frame_count", "gif_nbytes", "animation_problem"]
