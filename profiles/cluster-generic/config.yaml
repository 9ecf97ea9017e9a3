# Every job submitted separately to SLURM through the cluster-generic executor plugin
# (snakemake-executor-plugin-cluster-generic), for a cluster where the SLURM plugin
# (profiles/slurm) cannot be installed; the same pattern fits another scheduler with its own
# submit line and scripts. The request of each job: its rule's own resources (a shard's memory
# and disk from its sweep's result size, dsac.study.grid.job_resources), else default-resources
# below; a set-resources added here replaces a rule's. runtime is in minutes; SLURM kills a job
# over its --time or --mem and status.sh reports it failed. sbatch does not create the --output
# folder, hence the mkdir. status.sh and cancel.sh sit beside this file (Snakemake resolves them
# against it).
executor: cluster-generic
cluster-generic-submit-cmd: >-
  mkdir -p results/logs/slurm &&
  sbatch --parsable --time={resources.runtime} --cpus-per-task={threads}
  --mem={resources.mem_mb} --output=results/logs/slurm/%x-%j.out
cluster-generic-status-cmd: status.sh
cluster-generic-cancel-cmd: cancel.sh
jobs: 100
latency-wait: 60
max-status-checks-per-second: 5
seconds-between-status-checks: 10
rerun-incomplete: true
show-failed-logs: true
default-resources:
  mem_mb: 1000
  runtime: 15
