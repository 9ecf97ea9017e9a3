"""rule key_numbers (workflow/rules/report.smk): the claim rows -> results/report/key_numbers.rst
(dsac.study.report.key_numbers_rst), the report's front page. No wall-clock time in it: the
same rows, config and commit give the same bytes."""

import json

from dsac.io import atomic_path
from dsac.study.jobs import job
from dsac.study.report import key_numbers_rst

snakemake = globals()["snakemake"]  # injected by Snakemake
with job(snakemake.log[0], "key_numbers") as log:
    rows = []
    for path in snakemake.input.claims:
        with open(path, encoding="utf-8") as f:
            rows += json.load(f)
    p = snakemake.params
    text = key_numbers_rst(rows, p.setup, list(p.data), p.version, p.commit)
    with atomic_path(snakemake.output[0]) as tmp:
        tmp.write_text(text, encoding="utf-8")
    log(f"key_numbers: {len(rows)} claim rows, reading {p.setup}, commit {p.commit}")
