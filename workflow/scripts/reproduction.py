"""Rules reproduction_{claims,table,basin,maps,ns,resonance,resonance_curves,analogue}
(workflow/rules/readings.smk):
thin glue over dsac.reproduction (the study) and dsac.plots.reproduction (its figures) -- read
snakemake.params/input, call the package, write snakemake.output (every file through
dsac.io.atomic_path). No wall-clock time goes into an output: the same config gives the same
bytes; the times are in the rule's log and benchmark file."""

import json
import time

from dsac import reproduction as R
from dsac.io import atomic_path, write_dataset
from dsac.plots import reproduction as P
from dsac.reproduction import analogue as AN
from dsac.reproduction import neimark as NS
from dsac.reproduction import resonance as RS
from dsac.reproduction import resonance_curves as RC
from dsac.reproduction import search as S
from dsac.study.jobs import job

snakemake = globals()["snakemake"]  # injected by Snakemake
rule = snakemake.rule
# the log is stderr too; the job ends with Snakemake; an OSError is one line (dsac.study.jobs.job)
with job(snakemake.log[0], rule) as log:
    cfg = snakemake.params.cfg
    t0 = time.perf_counter()

    if rule == "reproduction_claims":
        i, n = int(snakemake.wildcards.i), int(cfg["shards"])
        setups = R.setups_from_config(cfg)[i::n]
        log(f"claims shard {i} of {n}: {len(setups)} setups")
        rows = []
        for su in setups:
            t = time.perf_counter()
            rows += R.check_setup(su, progress=log)
            log(f"  {su.name}: {time.perf_counter() - t:.1f} s")
        with atomic_path(snakemake.output[0]) as tmp:
            tmp.write_text(R.dumps(rows), encoding="utf-8")

    elif rule == "reproduction_table":
        rows = []
        for path in snakemake.input:
            with open(path, encoding="utf-8") as f:
                rows += json.load(f)
        order = {su.name: k for k, su in enumerate(R.setups_from_config(cfg))}
        rows.sort(key=lambda r: order.get(r["setup"], len(order)))
        with atomic_path(snakemake.output.csv) as tmp:
            R.write_csv(rows, tmp)
        with atomic_path(snakemake.output.md) as tmp:
            tmp.write_text(R.markdown(rows), encoding="utf-8")
        with P.paper_style():  # its dpi and PDF font type apply when saving
            # the matrix of the readings and scales; the search's setups are in search.md
            P.save(P.fig_readings([r for r in rows if not S.is_search(r["setup"])]),
                   snakemake.output.png, snakemake.output.pdf)
        for name, agree, differ in R.best_setups(rows)[:5]:
            log(f"  {name}: {agree} agree, {differ} differ")
        table = S.search_table(rows)  # one row per scored setup (grid point x l_s mode)
        with atomic_path(snakemake.output.search_csv) as tmp:
            S.write_table(table, tmp)
        with atomic_path(snakemake.output.search_md) as tmp:
            tmp.write_text(S.search_markdown(table), encoding="utf-8")
        for t in table[:5]:
            log(f"  search #{t['rank']}: {t['setup']} {t['ls_mode']}: {t['agree']} agree, "
                f"partial {t['partial']}, pd error {t['pd_error']:.3f}")

    elif rule == "reproduction_ns":
        rows = NS.ns_scan(progress=log)
        with atomic_path(snakemake.output[0]) as tmp:
            S.write_table(rows, tmp, NS.NS_COLUMNS)
        found = [r for r in rows if r["ns_direction"]]
        log(f"Neimark-Sacker: {len(found)} of {len(rows)} branches; {len(rows)} rows")

    elif rule == "reproduction_resonance":
        rows = RS.resonance_table(progress=log)
        with atomic_path(snakemake.output[0]) as tmp:
            S.write_table(rows, tmp, RS.RESONANCE_COLUMNS)
        log(f"1:2 resonance: {sum(r['status'] == 'ok' for r in rows)} of {len(rows)} solved")

    elif rule == "reproduction_resonance_curves":
        rows = RC.resonance_curves_table(progress=log)
        with atomic_path(snakemake.output[0]) as tmp:
            S.write_table(rows, tmp, RC.CURVE_COLUMNS)
        log(f"1:2 on the curves: {sum(r['status'] == 'ok' for r in rows)} of {len(rows)} found")

    elif rule == "reproduction_analogue":
        ds = AN.analogue_dataset(progress=log)
        write_dataset(ds, snakemake.output.nc)
        with P.paper_style():
            P.save(P.fig_torus_analogue(ds), snakemake.output.png, snakemake.output.pdf)

    elif rule == "reproduction_basin":
        ds = R.basin_from_config(cfg["basin"])
        log(f"basin: {ds.attrs['leaps']} leaps in {time.perf_counter() - t0:.1f} s")
        write_dataset(ds, snakemake.output.nc)
        with P.paper_style():
            P.save(P.fig_basin(ds), snakemake.output.png, snakemake.output.pdf)

    elif rule == "reproduction_maps":
        ds = R.maps_from_config(cfg["maps"], progress=log)
        write_dataset(ds, snakemake.output.nc)
        with P.paper_style():
            P.save(P.fig_friction(ds), snakemake.output.friction_png, snakemake.output.friction_pdf)
            P.save(P.fig_contact(ds), snakemake.output.contact_png, snakemake.output.contact_pdf)

    else:
        raise ValueError(f"workflow/scripts/reproduction.py: unknown rule {rule!r}")

    log(f"{rule}: {time.perf_counter() - t0:.1f} s")
