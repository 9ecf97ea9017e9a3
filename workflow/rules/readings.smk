# Reproduction study (docs/REPRODUCTION.md): every claim of the paper checked per model
# reading and scale, then three analyses past the paper. Target: `snakemake readings`.
#
#   reproduction_claims   shard~{i} of the setups (readings x scales)  -> claims/shard~{i}.json
#   reproduction_table    the shards -> readings.csv, readings.md, reproduction_readings.png/pdf,
#                         search.csv/.md (the search's setups scored and ranked, §6)
#   reproduction_ns       Neimark-Sacker scan: P1, P2 continued along A, omega, l_s, leg_com,
#                         J_Bs                                  -> neimark_sacker.csv
#   reproduction_resonance  the 1:2 resonance of P1 (both multipliers -1) per omega, and the
#                         P2's Neimark-Sacker next to it        -> resonance_1to2.csv
#   reproduction_resonance_curves  the same 1:2 point read off the P1's doubling and
#                         Neimark-Sacker curves in (A, leg_com)  -> resonance_curves.csv
#   reproduction_analogue the leg_com 0.55 torus (invariant curve, period-5 lock; the gaits
#                         need the wall to pull), with the scan    -> torus.nc + figure
#   reproduction_basin    basin of attraction of the Table I gait     -> basin.nc + figure
#   reproduction_maps     friction demand, release rule over Fig. 3   -> maps.nc + two figures
#
# Every knob is in config["reproduction"] (config/README.md; the schema fills the defaults):
# REPRODUCTION in common.smk. The jobs are independent, one core each: with 2 cores the two
# claim shards, then basin and maps, run side by side.


rule readings:
    input:
        REPRODUCTION_TARGETS,


rule reproduction_claims:
    output:
        "results/reproduction/claims/shard~{i}.json",
    params:
        cfg=REPRODUCTION,
        version=DSAC_VERSION,
    log:
        "results/logs/reproduction/claims~{i}.log",
    benchmark:
        "results/benchmarks/reproduction/claims~{i}.tsv"
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"


rule reproduction_table:
    localrule: True  # a CSV, a Markdown table and one figure from the claims: seconds
    input:
        expand("results/reproduction/claims/shard~{i}.json", i=range(int(REPRODUCTION["shards"]))),
    output:
        csv="results/reproduction/readings.csv",
        md="results/reproduction/readings.md",
        search_csv="results/reproduction/search.csv",
        search_md="results/reproduction/search.md",
        png=report(
            "results/figures/reproduction_readings.png",
            caption="../report/reproduction_readings.rst",
            category="Reproduction",
        ),
        pdf="results/figures/reproduction_readings.pdf",
    params:
        cfg=REPRODUCTION,
    log:
        "results/logs/reproduction/table.log",
    benchmark:
        "results/benchmarks/reproduction/table.tsv"
    threads: 1
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"


rule reproduction_basin:
    output:
        nc="results/reproduction/basin.nc",
        png=report(
            "results/figures/reproduction_basin.png",
            caption="../report/reproduction_basin.rst",
            category="Reproduction",
        ),
        pdf="results/figures/reproduction_basin.pdf",
    params:
        cfg=REPRODUCTION,
        version=DSAC_VERSION,
    log:
        "results/logs/reproduction/basin.log",
    benchmark:
        "results/benchmarks/reproduction/basin.tsv"
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"


rule reproduction_maps:
    output:
        nc="results/reproduction/maps.nc",
        friction_png=report(
            "results/figures/reproduction_friction_map.png",
            caption="../report/reproduction_friction_map.rst",
            category="Reproduction",
        ),
        friction_pdf="results/figures/reproduction_friction_map.pdf",
        contact_png=report(
            "results/figures/reproduction_contact_map.png",
            caption="../report/reproduction_contact_map.rst",
            category="Reproduction",
        ),
        contact_pdf="results/figures/reproduction_contact_map.pdf",
    params:
        cfg=REPRODUCTION,
        version=DSAC_VERSION,
    log:
        "results/logs/reproduction/maps.log",
    benchmark:
        "results/benchmarks/reproduction/maps.tsv"
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"


rule reproduction_ns:
    output:
        "results/reproduction/neimark_sacker.csv",
    params:
        cfg=REPRODUCTION,
        version=DSAC_VERSION,
    log:
        "results/logs/reproduction/neimark_sacker.log",
    benchmark:
        "results/benchmarks/reproduction/neimark_sacker.tsv"
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"


rule reproduction_resonance:
    output:
        "results/reproduction/resonance_1to2.csv",
    params:
        cfg=REPRODUCTION,
        version=DSAC_VERSION,
    log:
        "results/logs/reproduction/resonance_1to2.log",
    benchmark:
        "results/benchmarks/reproduction/resonance_1to2.tsv"
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"


rule reproduction_resonance_curves:
    output:
        "results/reproduction/resonance_curves.csv",
    params:
        cfg=REPRODUCTION,
        version=DSAC_VERSION,
    log:
        "results/logs/reproduction/resonance_curves.log",
    benchmark:
        "results/benchmarks/reproduction/resonance_curves.tsv"
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"


rule reproduction_analogue:
    output:
        nc="results/reproduction/torus.nc",
        png=report(
            "results/figures/reproduction_torus_analogue.png",
            caption="../report/reproduction_torus_analogue.rst",
            category="Reproduction",
        ),
        pdf="results/figures/reproduction_torus_analogue.pdf",
    params:
        cfg=REPRODUCTION,
        version=DSAC_VERSION,
    log:
        "results/logs/reproduction/analogue.log",
    benchmark:
        "results/benchmarks/reproduction/analogue.tsv"
    threads: 1
    resources:
        disk_mb=SMALL_JOB_DISK_MB,
    conda:
        CONDA_ENV
    script:
        "../scripts/reproduction.py"
