# The workflow profile: Snakemake loads this file on every run started from the repository
# root, ON TOP OF any --profile (profiles/local, profiles/slurm, ...), and a key set here
# replaces that key of the --profile as a whole. So it holds only what is true for every
# executor: the resources each rule needs. Cores, jobs, latency-wait, retries and
# default-resources are executor settings and live in profiles/<executor>/config.yaml (a
# default-resources here would silently replace the cluster profile's).
#
# Requests measured with the shard sizes of config/config.yaml (results/benchmarks/*, max_rss
# and wall time): sweep_shard peaks below ~350 MB and runs under a minute; merge_sweep and
# plot_figure below ~400 MB and a few seconds; the requests leave a wide margin. runtime is in
# minutes. The local executor ignores them unless run with --resources mem_mb=...
set-resources:
  sweep_shard:
    mem_mb: 1000
    runtime: 60
  merge_sweep:
    mem_mb: 2000
    runtime: 15
  plot_figure:
    mem_mb: 1500
    runtime: 15
  animate_climb:
    mem_mb: 1000
    runtime: 15
