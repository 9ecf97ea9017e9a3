#!/usr/bin/env bash
# Stop what start.sh started (slurmd, slurmctld, munged, by their pid files) and remove its
# folder. Safe to call when nothing runs.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/env.sh"
D="$DSAC_SLURM_DIR"
[ -d "$D" ] || exit 0
for pidfile in "$D/slurmd.pid" "$D/slurmctld.pid" "$D/munge/munged.pid"; do
    [ -f "$pidfile" ] || continue
    pid="$(cat "$pidfile")"
    kill "$pid" 2> /dev/null || continue
    for _ in $(seq 1 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null || true
done
[ "$(readlink "$DEFAULT_CONF" 2> /dev/null)" = "$SLURM_CONF" ] && rm -f "$DEFAULT_CONF"
rm -rf "$D"
