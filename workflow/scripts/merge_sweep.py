"""rule merge_sweep: the shards of a sweep -> results/sweeps/<sweep>.nc (refuses on a gap,
a duplicate or disagreeing shards)."""

import sys

from dsac.sweep import Tee, merge_shards, write_dataset

snakemake = globals()["snakemake"]  # injected by Snakemake
log = Tee(snakemake.log[0], echo=True)
sys.stderr = log.f
ds = merge_shards(list(snakemake.input), snakemake.params.sweep)
write_dataset(ds, snakemake.output[0])
log(f"merged {len(snakemake.input)} shards into {snakemake.output[0]}: "
    f"{dict(ds.sizes)}, {ds.attrs['cells_failed']} cells with an analysis error")
log.close()
