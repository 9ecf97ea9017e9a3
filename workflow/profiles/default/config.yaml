# The workflow profile. Snakemake loads it on every run (it is found beside workflow/Snakefile)
# ON TOP OF any --profile (profiles/local, profiles/slurm, ...), and a key set here replaces
# that key of the --profile as a whole. So it holds only what is true for every executor: the
# resources a rule needs. Cores, jobs, latency-wait, retries and default-resources are
# executor settings and live in profiles/<name>/config.yaml (a default-resources here would
# silently replace the cluster profile's); tests/test_workflow.py checks this.
#
# Measured with the shard sizes of config/config.yaml (results/benchmarks/*, max_rss and wall
# time): sweep_shard peaks below ~350 MB and runs under a minute, merge_sweep below ~400 MB and
# a few seconds; the requests leave a wide margin (runtime in minutes). The merge, plot and
# animation rules are local rules (workflow/rules/*.smk): on a cluster they run on the submit
# host. Every other rule gets the --profile's default-resources. The local executor enforces
# none of this unless run with --resources mem_mb=...
set-resources:
  sweep_shard:
    mem_mb: 1000
    runtime: 60
  merge_sweep:
    mem_mb: 2000
    runtime: 15
