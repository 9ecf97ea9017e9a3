"""rule sweep_shard: one shard of a sweep -> results/sweeps/<sweep>/shard~<i>.nc."""

import sys

from dsac.io import Tee, write_dataset
from dsac.study import run_shard

snakemake = globals()["snakemake"]  # injected by Snakemake
log = Tee(snakemake.log[0])
sys.stderr = log.f  # warnings and tracebacks into the rule's log too
sweep = snakemake.params.sweep
i = int(snakemake.wildcards.i)
log(f"sweep {sweep['name']}: shard {i} of {sweep['shards']}")
ds = run_shard(sweep, i, log=log)
write_dataset(ds, snakemake.output[0])
log(f"wrote {snakemake.output[0]} ({ds.attrs['cells_failed']} cells with an analysis error)")
log.close()
