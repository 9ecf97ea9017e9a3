#!/usr/bin/env bash
# Local stand-in for a batch scheduler, for tests/workflow/test_workflow.py: the cluster-generic
# profile with this as its submit command runs the job script given as the last argument in the
# background, detached, and prints its PID as the external job id. Snakemake learns that the job
# ended from the marker files its job script writes (no status command).
set -euo pipefail
jobscript="${@: -1}"
mkdir -p results/logs/cluster
out="results/logs/cluster/$(basename "$jobscript").out"
nohup bash "$jobscript" > "$out" 2>&1 < /dev/null &
echo "$!"
