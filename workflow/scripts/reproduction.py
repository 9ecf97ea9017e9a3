"""Rules reproduction_{claims,table,basin,maps} (workflow/rules/readings.smk): thin glue over
dsac.reproduction (the study) and dsac.plots.reproduction (its figures) -- read
snakemake.params/input, call the package, write snakemake.output."""

import json
import time

from dsac import reproduction as R
from dsac.io import job, write_dataset
from dsac.plots import reproduction as P

snakemake = globals()["snakemake"]  # injected by Snakemake
rule = snakemake.rule
with job(snakemake.log[0], rule) as log:  # log = stderr; OSError: one line
    cfg = snakemake.params.cfg
    t0 = time.perf_counter()

    if rule == "reproduction_claims":
        i, n = int(snakemake.wildcards.i), int(cfg["shards"])
        setups = R.setups_from_config(cfg)[i::n]
        log(f"claims shard {i} of {n}: {len(setups)} setups")
        rows = []
        for su in setups:
            t = time.perf_counter()
            rows += R.check_setup(su)
            log(f"  {su.name}: {time.perf_counter() - t:.1f} s")
        with open(snakemake.output[0], "w") as f:
            f.write(R.dumps(rows))

    elif rule == "reproduction_table":
        rows = []
        for path in snakemake.input:
            with open(path) as f:
                rows += json.load(f)
        order = {su.name: k for k, su in enumerate(R.setups_from_config(cfg))}
        rows.sort(key=lambda r: order.get(r["setup"], len(order)))
        R.write_csv(rows, snakemake.output.csv)
        timings = {r["setup"]: float(r["seconds"]) for r in rows}
        with open(snakemake.output.md, "w") as f:
            f.write(R.markdown(rows, timings))
        with P.paper_style():  # its dpi and PDF font type apply when saving
            P.save(P.fig_readings(rows), snakemake.output.png, snakemake.output.pdf)
        for name, agree, differ in R.best_setups(rows)[:5]:
            log(f"  {name}: {agree} agree, {differ} differ")

    elif rule == "reproduction_basin":
        ds = R.basin_from_config(cfg["basin"])
        write_dataset(ds, snakemake.output.nc)
        with P.paper_style():
            P.save(P.fig_basin(ds), snakemake.output.png, snakemake.output.pdf)
        log(f"basin: {ds.attrs['leaps']} leaps in {ds.attrs['seconds']:.1f} s")

    elif rule == "reproduction_maps":
        ds = R.maps_from_config(cfg["maps"], progress=log)
        write_dataset(ds, snakemake.output.nc)
        with P.paper_style():
            P.save(P.fig_friction(ds), snakemake.output.friction_png, snakemake.output.friction_pdf)
            P.save(P.fig_contact(ds), snakemake.output.contact_png, snakemake.output.contact_pdf)

    else:
        raise ValueError(f"workflow/scripts/reproduction.py: unknown rule {rule!r}")

    log(f"{rule}: {time.perf_counter() - t0:.1f} s")
