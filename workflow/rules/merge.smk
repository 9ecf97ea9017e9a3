# Merge the shards of a sweep; refuses when a cell is missing or duplicated, or when the shards
# disagree on the reading, release rule, tolerances, package version or sweep config. Takes
# seconds: a local rule (on a cluster it runs on the submit host, not as a batch job).


rule merge_sweep:
    localrule: True
    input:
        shard_files,
    output:
        "results/sweeps/{sweep}.nc",
    params:
        sweep=lambda wildcards: SWEEPS[wildcards.sweep],
        version=DSAC_VERSION,
    log:
        "results/logs/merge_sweep/{sweep}.log",
    benchmark:
        "results/benchmarks/merge_sweep/{sweep}.tsv"
    threads: 1
    resources:  # from the sweep's result size (dsac.study.grid.job_resources); set-resources wins
        mem_mb=job_resource("merge_sweep", "mem_mb"),
        runtime=job_resource("merge_sweep", "runtime"),
        disk_mb=job_resource("merge_sweep", "disk_mb"),
    conda:
        CONDA_ENV
    script:
        "../scripts/merge_sweep.py"
