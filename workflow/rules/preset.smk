# The paper's figures under each preset (dsac.reproduction.PRESETS, docs/REPRODUCTION.md §7),
# beside the literal model's: with reproduction.preset_figures, every sweep of config/config.yaml
# is run again with `preset: <name>` (the paper's values through the preset's scales) and every
# figure of the `figures` section is drawn from those sweeps by the same script
# (workflow/scripts/plot_figure.py), into results/figures/<preset>/. The caption of each says
# which of the paper's claims the figure shows and whether the preset reproduces them
# (dsac.reproduction.presets.figure_caption); the report lists them in category "Figures" next
# to the literal model's (label "model": "literal" / "preset <name>").
#
#   preset_sweep_shard   results/presets/<preset>/sweeps/<sweep>/shard~<i>.nc
#   preset_merge_sweep   results/presets/<preset>/sweeps/<sweep>.nc
#   preset_plot_<preset>_<figure>   results/figures/<preset>/<figure>.png, .pdf
import copy as _copy

from dsac.reproduction.presets import PRESETS as _PRESETS
from dsac.reproduction.presets import figure_caption as _figure_caption

#: the presets whose figures are drawn, and their sweeps resolved under them
PRESET_NAMES = list(_PRESETS) if REPRODUCTION["preset_figures"] else []
PRESET_SWEEPS = {}
for _p in PRESET_NAMES:
    _pc = _copy.deepcopy(config)
    _pc["preset"] = _p
    try:
        dsac_study.check_config(_pc, REPORT_DIR / ".." / "schemas" / "config.schema.yaml")
    except dsac_study.ConfigError as err:
        print(f"{err} (under preset {_p}: reproduction.preset_figures)", file=sys.stderr)
        sys.exit(1)
    PRESET_SWEEPS[_p] = {name: dsac_study.resolve_sweep(_pc, name) for name in config["sweeps"]}
#: what the preset's shard and merge jobs ask for, as for the literal model's (common.smk)
PRESET_RESOURCES = {p: {name: dsac_study.job_resources(sw) for name, sw in sweeps.items()}
                    for p, sweeps in PRESET_SWEEPS.items()}

#: what rule all requests of this file
PRESET_TARGETS = [f"results/figures/{p}/{fid}.{ext}" for p in PRESET_NAMES
                  for fid in config["figures"] for ext in ("png", "pdf")]


rule preset_sweep_shard:
    output:
        "results/presets/{preset}/sweeps/{sweep}/shard~{i}.nc",
    params:
        sweep=lambda wildcards: PRESET_SWEEPS[wildcards.preset][wildcards.sweep],
        version=DSAC_VERSION,
    log:
        "results/logs/presets/{preset}/sweep_shard/{sweep}/shard~{i}.log",
    benchmark:
        "results/benchmarks/presets/{preset}/sweep_shard/{sweep}/shard~{i}.tsv"
    wildcard_constraints:
        preset=_one_of(PRESET_NAMES),
    threads: 1
    resources:
        mem_mb=job_resource("sweep_shard", "mem_mb"),
        runtime=job_resource("sweep_shard", "runtime"),
        disk_mb=job_resource("sweep_shard", "disk_mb"),
    conda:
        CONDA_ENV
    script:
        "../scripts/sweep_shard.py"


rule preset_merge_sweep:
    localrule: True
    input:
        lambda w: [f"results/presets/{w.preset}/sweeps/{w.sweep}/shard~{i}.nc"
                   for i in range(PRESET_SWEEPS[w.preset][w.sweep]["shards"])],
    output:
        "results/presets/{preset}/sweeps/{sweep}.nc",
    params:
        sweep=lambda wildcards: PRESET_SWEEPS[wildcards.preset][wildcards.sweep],
        version=DSAC_VERSION,
    log:
        "results/logs/presets/{preset}/merge_sweep/{sweep}.log",
    benchmark:
        "results/benchmarks/presets/{preset}/merge_sweep/{sweep}.tsv"
    wildcard_constraints:
        preset=_one_of(PRESET_NAMES),
    threads: 1
    resources:
        mem_mb=job_resource("merge_sweep", "mem_mb"),
        runtime=job_resource("merge_sweep", "runtime"),
        disk_mb=job_resource("merge_sweep", "disk_mb"),
    conda:
        CONDA_ENV
    script:
        "../scripts/merge_sweep.py"


for _p in PRESET_NAMES:
    for _fid in config["figures"]:

        rule:
            name:
                f"preset_plot_{_p}_{_fid}"
            localrule: True
            input:
                # the curves are the literal model's only: a preset's figure has none
                **{role: f"results/presets/{_p}/sweeps/{name}.nc"
                   for role, name in config["figures"][_fid]["sweeps"].items()
                   if not reads_curves(_fid, role)},
            output:
                png=report(
                    f"results/figures/{_p}/{{figure}}.png",
                    caption="../report/preset_figure.rst",
                    # the same category and paper label as the literal figure: the report's
                    # table puts each figure's two versions on adjacent rows
                    category="Figures",
                    labels={"paper": dsac_study_report.figure_order(_fid), "figure": "{figure}",
                            "model": f"preset {_p}"},
                ),
                pdf=f"results/figures/{_p}/{{figure}}.pdf",
            params:
                figure=config["figures"][_fid],
                caption=_figure_caption(_p, _fid, config["figures"][_fid]),
            log:
                f"results/logs/presets/{_p}/plot_figure/{{figure}}.log",
            benchmark:
                f"results/benchmarks/presets/{_p}/plot_figure/{{figure}}.tsv"
            wildcard_constraints:
                figure=re.escape(_fid),
            threads: 1
            conda:
                CONDA_ENV
            script:
                "../scripts/plot_figure.py"
