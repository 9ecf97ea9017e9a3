# DSAC workflow: parameter sweeps -> NetCDF -> every figure of the paper (Snakemake Workflow
# Catalog layout; README "Workflow"). The science is in config/config.yaml (validated against
# workflow/schemas/config.schema.yaml on load), the execution in profiles/<name>/config.yaml:
#
#   snakemake --profile profiles/default --cores 2          # what `make paper` runs
#   snakemake --profile profiles/default --report results/report.html
#   snakemake --profile profiles/cluster-generic            # each job submitted separately
from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/sweep.smk"
include: "workflow/rules/merge.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/readings.smk"


rule all:
    default_target: True
    input:
        all_targets(),
        rules.readings.input,
