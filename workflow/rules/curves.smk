# The bifurcation curves of a sweep's plane (its `curves` section): one job per sweep, after the
# continuation sweep whose boundary points seed them (dsac.study.curves). The file depends on
# the config and that merged sweep only, never on a shard count.


rule sweep_curves:
    input:
        curves_seed_files,
    output:
        "results/sweeps/{sweep}.curves.nc",
    params:
        sweep=lambda wildcards: CURVES[wildcards.sweep],
        version=DSAC_VERSION,
    log:
        "results/logs/sweep_curves/{sweep}.log",
    benchmark:
        "results/benchmarks/sweep_curves/{sweep}.tsv"
    wildcard_constraints:
        sweep=_one_of(CURVES),
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/sweep_curves.py"
