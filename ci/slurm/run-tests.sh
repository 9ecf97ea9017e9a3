#!/usr/bin/env bash
# make test-slurm: install SLURM when missing, start a single node on this host, run the tests
# marked slurm against it, stop it (always: also on a failure or Ctrl-C). Where that cannot be
# done (no root, no apt-get) it says so in one line: not an error, except in CI (CI=true).
set -euo pipefail
cd "$(dirname "$0")/../.."
PY="${PY:-python3}"
SECONDS=0
cannot() {
    echo "make test-slurm: not run: $1"
    [ "${CI:-}" = true ] && exit 1
    exit 0
}
[ "$(id -u)" -eq 0 ] || cannot "needs root (it starts munged, slurmctld and slurmd on this host)"
rc=0
err="$(ci/slurm/install.sh 2>&1 > /dev/null)" || rc=$?
[ $rc -eq 3 ] && cannot "SLURM is not installed and there is no apt-get to install it"
[ $rc -eq 0 ] || { echo "$err"; echo "make test-slurm: installing slurm-wlm, munge failed"; exit $rc; }
trap 'ci/slurm/stop.sh' EXIT
ci/slurm/start.sh
source ci/slurm/env.sh
"$PY" -m pytest -m slurm -s tests/workflow/test_slurm.py "$@"
echo "make test-slurm: ${SECONDS} s"
