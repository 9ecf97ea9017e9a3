"""rule merge_sweep: the shards of a sweep -> results/sweeps/<sweep>.nc (refuses on a gap,
a duplicate, an unreadable shard or disagreeing shards: one line naming the shard, exit 1).

A readable shard the sweep config did not make (copied from another config, left from before a
config change Snakemake has no record of, cells never computed) is removed, one line each, and
the job fails: the next run recomputes the removed shards (refusing alone would repeat forever).
Shard files beyond the sweep's ``shards:`` (left by a larger value) are removed first.
"""

import sys
from pathlib import Path

from dsac.io import write_dataset
from dsac.study import MergeError, merge_shards, stale_shards
from dsac.study.jobs import job
from dsac.study.merge import leftover_shards

snakemake = globals()["snakemake"]  # injected by Snakemake
# the log is stderr too; the job ends with Snakemake; an OSError is one line (dsac.study.jobs.job)
with job(snakemake.log[0], "merge_sweep") as log:
    for old in leftover_shards(Path(snakemake.input[0]).parent, list(snakemake.input)):
        old.unlink(missing_ok=True)  # from a larger shards: value; no reader should see it
        log(f"merge_sweep: removed {old}, a shard of an earlier shards: value")
    stale = stale_shards(list(snakemake.input), snakemake.params.sweep)
    for err in stale:
        err.path.unlink(missing_ok=True)
        why = str(err).removesuffix("; recompute this shard")
        log(f"merge_sweep: {why}; removed it, the next run recomputes it")
    if stale:
        log(f"merge_sweep: {len(stale)} of {len(snakemake.input)} shards were not made by this "
            "sweep config and are removed; run the workflow again to recompute them")
        sys.exit(1)
    try:
        ds = merge_shards(list(snakemake.input), snakemake.params.sweep)
    except MergeError as e:
        log(f"merge_sweep: {e}")
        sys.exit(1)
    write_dataset(ds, snakemake.output[0])
    log(f"merged {len(snakemake.input)} shards into {snakemake.output[0]}: "
        f"{dict(ds.sizes)}, {ds.attrs['cells_failed']} cells not ok"
        + (f", {ds.attrs['cell_faults']} raised: {ds.attrs['cell_fault_reasons']}"
           if ds.attrs.get("cell_faults") else ""))
