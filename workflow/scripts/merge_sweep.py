"""rule merge_sweep: the shards of a sweep -> results/sweeps/<sweep>.nc (refuses on a gap,
a duplicate, an unreadable shard or disagreeing shards: one line naming the shard, exit 1)."""

import sys

from dsac.io import job, write_dataset
from dsac.study import MergeError, merge_shards

snakemake = globals()["snakemake"]  # injected by Snakemake
with job(snakemake.log[0], "merge_sweep") as log:  # log = stderr; OSError: one line
    try:
        ds = merge_shards(list(snakemake.input), snakemake.params.sweep)
    except MergeError as e:
        log(f"merge_sweep: {e}")
        sys.exit(1)
    write_dataset(ds, snakemake.output[0])
    log(f"merged {len(snakemake.input)} shards into {snakemake.output[0]}: "
        f"{dict(ds.sizes)}, {ds.attrs['cells_failed']} cells with an analysis error")
