"""rule plot_figure: merged sweep files -> results/figures/<figure>.png and .pdf."""

from dsac.io import open_results
from dsac.plots.paper import draw
from dsac.study.jobs import job

snakemake = globals()["snakemake"]  # injected by Snakemake
# the log is stderr too; the job ends with Snakemake; an OSError is one line (dsac.study.jobs.job)
with job(snakemake.log[0], "plot_figure") as log:
    fig = snakemake.params.figure
    datasets = {role: open_results(path) for role, path in snakemake.input.items()}
    draw(snakemake.wildcards.figure, datasets, fig.get("options", {}), plot=fig.get("plot"),
         png=snakemake.output.png, pdf=snakemake.output.pdf)
    log(f"wrote {snakemake.output.png} and {snakemake.output.pdf}")
