# The configured figures (dsac.plots.paper.FIGURES: the paper's and the generic ones of
# dsac.plots.generic) and the animation, into results/figures/. They take
# seconds: local rules (on a cluster they run on the submit host, not as batch jobs).
#
# One plot rule per configured figure, plot_<figure>: report(caption=...) takes a fixed file, so
# this is how each figure gets its own caption, workflow/report/<figure>.rst. The caption is no
# params entry: editing it changes the report only and reruns no plot job.
for _fid in config["figures"]:
    # the figure's own caption, else its function's (the generic figures of a study:
    # report/regime_map.rst, ...), else the generic report/figure.rst
    _caption = figure_caption_file(_fid)
    if _caption == "../report/figure.rst":
        _caption = figure_caption_file(config["figures"][_fid].get("plot") or _fid)

    rule:
        name:
            f"plot_{_fid}"
        localrule: True
        input:
            unpack(figure_inputs),
        output:
            png=report(
                "results/figures/{figure}.png",
                caption=_caption,
                category="Figures",
                labels={"paper": dsac_study_report.figure_order(_fid), "figure": "{figure}",
                        "model": "literal"},
            ),
            pdf="results/figures/{figure}.pdf",
        params:
            figure=config["figures"][_fid],
            data=figure_data_text(_fid),
        log:
            "results/logs/plot_figure/{figure}.log",
        benchmark:
            "results/benchmarks/plot_figure/{figure}.tsv"
        wildcard_constraints:
            figure=re.escape(_fid),
        threads: 1
        conda:
            CONDA_ENV
        script:
            "../scripts/plot_figure.py"


rule animate_climb:
    localrule: True
    output:
        report(
            animation_file(),
            caption="../report/animation.rst",
            category="Animation",
        ),
    params:
        animation=config["animation"],
        model=config["model"],
    log:
        "results/logs/animate_climb.log",
    benchmark:
        "results/benchmarks/animate_climb.tsv"
    threads: 1
    conda:
        CONDA_ENV
    script:
        "../scripts/animate_climb.py"
