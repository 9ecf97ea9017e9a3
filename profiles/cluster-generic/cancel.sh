#!/usr/bin/env bash
# Cancel SLURM jobs for the cluster-generic executor (Snakemake passes one or more ids, as
# `sbatch --parsable` printed them: "1234" or "1234;cluster"); called on Ctrl-C.
set -euo pipefail
ids=()
for id in "$@"; do ids+=("${id%%;*}"); done
[ ${#ids[@]} -eq 0 ] || scancel "${ids[@]}"
