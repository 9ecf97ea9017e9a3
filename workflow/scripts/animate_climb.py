"""rule animate_climb: the robot climbing between the walls -> results/figures/<name>.gif.

The config's ``model`` section with the ``animation.fixed`` overrides gives the Model; the
drawing is :func:`dsac.plots.animate.animate_model`.
"""

from dsac.plots.animate import Animation, animate_model
from dsac.study import base_model
from dsac.study.jobs import job


def _given(section: dict | None) -> dict:
    return {k: v for k, v in (section or {}).items() if v is not None}


def animation_model(model_cfg: dict, anim_cfg: dict):
    """The Model of the config's ``model`` section with ``animation.fixed`` on top (an omega or
    gamma there replaces both of the model section's)."""
    params = _given(model_cfg.get("params"))
    if params.get("omega") is not None:
        params.pop("gamma", None)
    over = _given(anim_cfg.get("fixed"))
    if {"omega", "gamma"} & set(over):
        params.pop("omega", None)
        params.pop("gamma", None)
    params.update(over)
    return base_model({"fixed": params, "reading": _given(model_cfg.get("reading")),
                       "release": model_cfg.get("release") or "paper",
                       "options": _given(model_cfg.get("options")),
                       "physical": _given(model_cfg.get("physical"))})


#: the animation settings passed on to animate_model (absent: its own defaults)
SETTINGS = ("n_leaps", "n_transient", "fps", "frames_per_leap", "dpi")


def animate_config(model_cfg: dict, anim_cfg: dict, path) -> Animation:
    """The workflow's animation of ``config["model"]`` and ``config["animation"]``, to ``path``."""
    kw = {k: int(anim_cfg[k]) for k in SETTINGS if anim_cfg.get(k) is not None}
    return animate_model(animation_model(model_cfg, anim_cfg), path, **kw)


if "snakemake" in globals():  # run by Snakemake (a test imports the functions above)
    snakemake = globals()["snakemake"]
    # the log is stderr too; the job ends with Snakemake; an OSError is one line
    # (dsac.study.jobs.job)
    with job(snakemake.log[0], "animate_climb") as log:
        info = animate_config(snakemake.params.model, snakemake.params.animation,
                              snakemake.output[0])
        log(f"wrote {snakemake.output[0]}: {info.to_dict()}")
