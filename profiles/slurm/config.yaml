# SLURM through the slurm executor plugin (pip install 'dsac[slurm]', i.e.
# snakemake-executor-plugin-slurm). Run from the repository root on a login node:
#
#   snakemake --profile profiles/slurm
#
# Each shard of each sweep is one SLURM job (1 CPU). Resources per rule, measured with the
# default shard sizes of config/config.yaml (results/benchmarks/*, max_rss): sweep_shard peaks
# below ~350 MB and runs under a minute; merge_sweep and plot_figure below ~400 MB and a few
# seconds; the requests below leave a wide margin. Set your account/partition here or with
# --default-resources slurm_account=... slurm_partition=...
executor: slurm
jobs: 200
latency-wait: 60
rerun-incomplete: true
show-failed-logs: true
retries: 1
default-resources:
  mem_mb: 1000
  runtime: 15          # minutes
  cpus_per_task: 1
  # slurm_account: my_account
  # slurm_partition: short
set-resources:
  sweep_shard:
    mem_mb: 1000
    runtime: 60
    cpus_per_task: 1
  merge_sweep:
    mem_mb: 2000
    runtime: 15
  plot_figure:
    mem_mb: 1500
    runtime: 15
  animate_climb:
    mem_mb: 1000
    runtime: 15
