#!/usr/bin/env bash
# Status of one SLURM job for the cluster-generic executor: prints running, success or failed
# (one line) and always exits 0 (any other exit stops Snakemake). The id is what
# `sbatch --parsable` printed ("1234" or "1234;cluster"). Without an accounting database
# (no sacct) squeue and scontrol are the only sources, and they forget a job MinJobAge seconds
# after it ended (slurm.conf; 300 by default): keep that well above the status-check interval.
# A failed query (controller busy or restarting) answers "running" so Snakemake asks again.
set -uo pipefail
id="${1%%;*}"

state_of() {  # prints the job's state or nothing; $? != 0 when the controller did not answer
    local out
    if out="$(squeue -h -j "$id" -o %T --states=all 2>&1)"; then
        [ -n "$out" ] && { echo "${out%%$'\n'*}"; return 0; }
    elif ! grep -qi "invalid job id" <<< "$out"; then
        return 1
    fi
    if out="$(scontrol show job "$id" 2> /dev/null)"; then
        sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<< "$out" | head -n 1
        return 0
    fi
    if command -v sacct > /dev/null && out="$(sacct -n -X -P -j "$id" -o State 2> /dev/null)"; then
        echo "${out%%[ $'\n']*}"   # "CANCELLED by 0" -> CANCELLED
        return 0
    fi
    return 0
}

if ! state="$(state_of)"; then
    echo "status.sh: no answer from SLURM about job $id; asking again later" >&2
    echo running
    exit 0
fi
case "$state" in
    COMPLETED) echo success ;;
    PENDING | CONFIGURING | RUNNING | COMPLETING | SUSPENDED | REQUEUED | REQUEUE_HOLD \
        | REQUEUE_FED | RESIZING | SIGNALING | STAGE_OUT | STOPPED | RESV_DEL_HOLD)
        echo running ;;
    "")  # SLURM forgot the job (it ended more than MinJobAge ago): failed rather than a guess
        echo "status.sh: SLURM no longer knows job $id (ended > MinJobAge ago)" >&2
        echo failed ;;
    *)  # FAILED, TIMEOUT, OUT_OF_MEMORY, CANCELLED, NODE_FAIL, PREEMPTED, BOOT_FAIL, DEADLINE
        echo "status.sh: job $id $state" >&2
        echo failed ;;
esac
