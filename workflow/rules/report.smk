# The report's front page: results/report/key_numbers.rst, included at the top of
# workflow/report/workflow.rst (so `snakemake --report results/report.html`, the last step of
# `make paper`, opens with it): the Table I gait, the doubling locations, what reproduces, the
# claims one by one, links to the data files, the dsac version and commit
# (dsac.study.report.key_numbers_rst). Seconds: a local rule.


#: the commit checked out, read once at parse time (a params entry: a new commit redoes this
#: page, only this page)
DSAC_COMMIT = dsac_study_report.git_commit(Path(workflow.basedir))


def key_numbers_data():
    """The data files the page links to, relative to results/ (where the report is)."""
    out = [f"sweeps/{name}.nc" for name in config["sweeps"]]
    out += [t.removeprefix("results/") for t in REPRODUCTION_TARGETS if not t.endswith((".png", ".pdf"))]
    out += [f"reproduction/{n}" for n in ("basin.nc", "maps.nc")]
    return out


rule key_numbers:
    localrule: True
    input:
        claims=expand("results/reproduction/claims/shard~{i}.json", i=range(int(REPRODUCTION["shards"]))),
    output:
        report(
            "results/report/key_numbers.rst",
            caption="../report/key_numbers.rst",
            category="Key numbers",
        ),
    params:
        setup=dsac.Reading(**config["model"]["reading"], release=config["model"]["release"]).label(),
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
