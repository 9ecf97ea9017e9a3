"""rule sweep_shard: one shard of a sweep -> results/sweeps/<sweep>/shard~<i>.nc.

An exception inside a cell (a software fault) fails the job with one line naming the cell and
the exception, and nothing is written: the next run computes the shard again (unless the
sweep's ``on_cell_error`` is ``record``: then the cell's status says so)."""

import sys

from dsac.io import write_dataset
from dsac.study import CellFault, run_shard
from dsac.study.jobs import job

snakemake = globals()["snakemake"]  # injected by Snakemake
# the log is stderr too; the job ends with Snakemake; an OSError is one line (dsac.study.jobs.job)
with job(snakemake.log[0], "sweep_shard") as log:
    sweep = snakemake.params.sweep
    i = int(snakemake.wildcards.i)
    log(f"sweep {sweep['name']}: shard {i} of {sweep['shards']}")
    try:
        ds = run_shard(sweep, i, log=log)
    except CellFault as e:
        log(f"sweep_shard: error: {e}")
        sys.exit(1)
    write_dataset(ds, snakemake.output[0])
    faults = ds.attrs.get("cell_faults")
    log(f"wrote {snakemake.output[0]} ({ds.attrs['cells_failed']} cells not ok"
        + (f", {faults} of them raised: {ds.attrs['cell_fault_reasons']})" if faults else ")"))
