#!/usr/bin/env bash
# Local "scheduler" for the cluster-generic profile: run the job script given as the last
# argument in the background, detached, and print its PID as the external job id. Snakemake
# learns that the job ended from the marker files its job script writes.
set -euo pipefail
jobscript="${@: -1}"
mkdir -p results/logs/cluster
out="results/logs/cluster/$(basename "$jobscript").out"
nohup bash "$jobscript" > "$out" 2>&1 < /dev/null &
echo "$!"
