"""rule sweep_curves: a sweep's bifurcation curves -> results/sweeps/<sweep>.curves.nc.

An exception inside a curve's continuation (a software fault) fails the job with one line
naming the seed, and nothing is written (unless the sweep's ``on_cell_error`` is ``record``:
then the curve's status says so); a continuation that ends numerically is the curve's status."""

import sys

from dsac.io import open_results, write_dataset
from dsac.study.curves import CurveFault, run_curves
from dsac.study.jobs import job

snakemake = globals()["snakemake"]  # injected by Snakemake
# the log is stderr too; the job ends with Snakemake; an OSError is one line (dsac.study.jobs.job)
with job(snakemake.log[0], "sweep_curves") as log:
    sweep = snakemake.params.sweep
    seeds = open_results(snakemake.input[0], decorate=False) if snakemake.input else None
    log(f"sweep {sweep['name']}: curves {', '.join(sweep['curves']['kinds'])} in "
        f"{', '.join(sweep['curves']['params'])}")
    try:
        ds = run_curves(sweep, seeds, log=log)
    except CurveFault as e:
        log(f"sweep_curves: error: {e}")
        sys.exit(1)
    write_dataset(ds, snakemake.output[0])
    log(f"wrote {snakemake.output[0]}: {ds.sizes['curve']} curves, "
        f"{ds.attrs['seeds_skipped']} seeds on a computed curve skipped")
