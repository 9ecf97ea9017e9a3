# Every job submitted separately through the cluster-generic executor plugin
# (snakemake-executor-plugin-cluster-generic). The submit command is a local stand-in for a
# batch scheduler: submit.sh (beside this file; Snakemake resolves the path against the profile
# directory) runs the job script in the background and prints its process id as the job id.
# For a real scheduler put e.g. "sbatch --parsable --mem={resources.mem_mb}" here instead.
# Per-rule resources: workflow/profiles/default/config.yaml (added to this profile).
executor: cluster-generic
cluster-generic-submit-cmd: submit.sh
jobs: 4
latency-wait: 10
max-status-checks-per-second: 5
seconds-between-status-checks: 2   # a local stand-in answers fast; use 10+ on a real scheduler
rerun-incomplete: true
show-failed-logs: true
default-resources:
  mem_mb: 1000
  runtime: 10
