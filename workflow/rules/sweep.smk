# One shard of a sweep: a contiguous block of rows of the outer grid dimension (the shards tile
# the grid, so xr.open_mfdataset combines them), every cell computed
# independently (no warm start across cells), so the numbers do not depend on the shard count.


rule sweep_shard:
    output:
        "results/sweeps/{sweep}/shard~{i}.nc",
    params:
        sweep=lambda wildcards: SWEEPS[wildcards.sweep],
        version=DSAC_VERSION,
    log:
        "results/logs/sweep_shard/{sweep}/shard~{i}.log",
    benchmark:
        "results/benchmarks/sweep_shard/{sweep}/shard~{i}.tsv"
    threads: 1
    resources:  # from the sweep's result size (dsac.study.grid.job_resources); set-resources wins
        mem_mb=job_resource("sweep_shard", "mem_mb"),
        runtime=job_resource("sweep_shard", "runtime"),
        disk_mb=job_resource("sweep_shard", "disk_mb"),
    conda:
        CONDA_ENV
    script:
        "../scripts/sweep_shard.py"
