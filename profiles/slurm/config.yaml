# SLURM through the slurm executor plugin (pip install 'dsac[slurm]', i.e.
# snakemake-executor-plugin-slurm). Run from the repository root on a login node:
#
#   snakemake --profile profiles/slurm
#
# Each shard of each sweep is one SLURM job (1 CPU); the merges and plots take seconds and run
# on the login node (localrules). A shard job asks for what its rule's resources say (memory
# and disk from its sweep's result size, dsac.study.grid.job_resources), every other job for
# default-resources below; a set-resources added here replaces a rule's (README "On a
# cluster"). Set your account/partition here or with --default-resources slurm_account=...
# slurm_partition=...
# Without an accounting database (sacct says accounting is disabled) add
# --slurm-status-command squeue, with MinJobAge in slurm.conf well above the status-check
# interval (README "On a cluster"; tests/workflow/test_slurm.py runs this profile on such a SLURM).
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
