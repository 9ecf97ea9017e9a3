"""rule sweep_shard: one shard of a sweep -> results/sweeps/<sweep>/shard~<i>.nc."""

from dsac.io import write_dataset
from dsac.study import run_shard
from dsac.study.jobs import job

snakemake = globals()["snakemake"]  # injected by Snakemake
# the log is stderr too; the job ends with Snakemake; an OSError is one line (dsac.study.jobs.job)
with job(snakemake.log[0], "sweep_shard") as log:
    sweep = snakemake.params.sweep
    i = int(snakemake.wildcards.i)
    log(f"sweep {sweep['name']}: shard {i} of {sweep['shards']}")
    ds = run_shard(sweep, i, log=log)
    write_dataset(ds, snakemake.output[0])
    log(f"wrote {snakemake.output[0]} ({ds.attrs['cells_failed']} cells with an analysis error)")
