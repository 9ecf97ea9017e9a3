"""rule animate_climb: the robot climbing between the walls -> results/figures/<name>.gif."""

import sys

from dsac.animate import animate_config
from dsac.io import Tee

snakemake = globals()["snakemake"]  # injected by Snakemake
log = Tee(snakemake.log[0])
sys.stderr = log.f
info = animate_config(snakemake.params.model, snakemake.params.animation, snakemake.output[0])
log(f"wrote {snakemake.output[0]}: {info}")
log.close()
