"""rule plot_figure: merged sweep files -> results/figures/<figure>.png and .pdf."""

import sys

from dsac.figures import draw
from dsac.io import Tee, open_results

snakemake = globals()["snakemake"]  # injected by Snakemake
log = Tee(snakemake.log[0])
sys.stderr = log.f
fig = snakemake.params.figure
datasets = {role: open_results(path) for role, path in snakemake.input.items()}
draw(snakemake.wildcards.figure, datasets, fig.get("options", {}), plot=fig.get("plot"),
     png=snakemake.output.png, pdf=snakemake.output.pdf)
log(f"wrote {snakemake.output.png} and {snakemake.output.pdf}")
log.close()
