# The report's front page: results/report/key_numbers.rst, included at the top of
# workflow/report/workflow.rst (so `snakemake --report results/report.html`, the last step of
# `make paper`, opens with it): the Table I gait, the doubling locations, what reproduces, the
# claims one by one, links to the data files, the dsac version and commit
# (dsac.study.report.key_numbers_rst). Seconds: a local rule.


rule key_numbers:
    localrule: True
    input:
        claims=expand("results/reproduction/claims/shard~{i}.json",
                      i=range(int(REPRODUCTION["shards"]))),
    output:
        report(
            "results/report/key_numbers.rst",
            caption="../report/key_numbers.rst",
            category="Key numbers",
        ),
    params:
        setup=dsac.Reading(**config["model"]["reading"],
                           release=config["model"]["release"]).label(),
        data=key_numbers_data(),
        version=DSAC_VERSION,
        commit=DSAC_COMMIT,
    log:
        "results/logs/key_numbers.log",
    threads: 1
    conda:
        CONDA_ENV
    script:
        "../scripts/key_numbers.py"
