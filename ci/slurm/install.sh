#!/usr/bin/env bash
# Install SLURM and munge from Debian's packages, only what is missing (idempotent).
# Needs root and apt-get; exits 3 with one line when either is missing.
set -euo pipefail
need=()
for cmd in munged:munge slurmctld:slurmctld slurmd:slurmd sbatch:slurm-client; do
    command -v "${cmd%%:*}" > /dev/null || need+=("${cmd##*:}")
done
[ ${#need[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ] || ! command -v apt-get > /dev/null; then
    echo "ci/slurm/install.sh: needs root and apt-get to install ${need[*]}" >&2
    exit 3
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# slurm-wlm pulls slurmctld, slurmd and the client commands
apt-get install -y -qq --no-install-recommends slurm-wlm munge > /dev/null
