# The paper's figures (dsac.figures.FIGURES) and the animation, into results/figures/.


rule plot_figure:
    input:
        unpack(figure_inputs),
    output:
        png=report(
            "results/figures/{figure}.png",
            caption="../report/figure.rst",
            category="Figures",
            labels={"figure": "{figure}"},
        ),
        pdf="results/figures/{figure}.pdf",
    params:
        figure=lambda wildcards: config["figures"][wildcards.figure],
        caption=figure_caption,
    log:
        "results/logs/plot_figure/{figure}.log",
    benchmark:
        "results/benchmarks/plot_figure/{figure}.tsv"
    threads: 1
    conda:
        CONDA_ENV
    script:
        "../scripts/plot_figure.py"


rule animate_climb:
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
