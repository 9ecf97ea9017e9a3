#!/usr/bin/env bash
# Configure and start a single-node SLURM on this host: munged, slurmctld, slurmd, all state in
# $DSAC_SLURM_DIR (env.sh). Waits until sinfo shows the node idle. Run as root. Settings that
# work without cgroups and without an accounting database (no slurmdbd): linuxproc process
# tracking, no task plugin; memory limits are enforced by jobacct_gather/linux polling each job's
# RSS every second (OverMemoryKill), time limits by slurmctld itself.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/env.sh"
D="$DSAC_SLURM_DIR"
if [ -f "$D/slurmctld.pid" ] && kill -0 "$(cat "$D/slurmctld.pid")" 2> /dev/null; then
    echo "ci/slurm/start.sh: already running ($D)" >&2
    exit 0
fi
rm -rf "$D"
mkdir -p "$D"/{state,spool,log}
chmod 755 "$D"

# munge: its own key (random, owned by munge, 0400), socket and files under $D/munge
M="$D/munge"
# the socket's directory must be reachable (x) by every client: sbatch, squeue, the jobs
install -d -o munge -g munge -m 711 "$M"
dd if=/dev/urandom of="$M/munge.key" bs=1 count=1024 status=none
chown munge:munge "$M/munge.key"
chmod 400 "$M/munge.key"
runuser -u munge -- munged --key-file="$M/munge.key" --socket="$M/munge.socket" \
    --pid-file="$M/munged.pid" --log-file="$M/munged.log" --seed-file="$M/munged.seed"

host="$(hostname -s)"
# the node as slurmd itself sees it (a larger value in slurm.conf would drain the node)
node="$(slurmd -C | head -n 1)"
cpus="$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<< "$node")"
mem_mb="$(sed -n 's/.* RealMemory=\([0-9]*\).*/\1/p' <<< "$node")"
# addresses given: the host name need not resolve (a CI container's often does not)
cat > "$SLURM_CONF" <<CONF
# single-node cluster for the DSAC tests (ci/slurm/start.sh)
ClusterName=dsac
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$M/munge.socket
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/log/slurmctld.log
SlurmdLogFile=$D/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobAcctGatherParams=OverMemoryKill
MpiDefault=none
SchedulerType=sched/backfill
ReturnToService=2
# finished jobs stay visible to squeue/scontrol for an hour: with no accounting database they
# are the only status source (Snakemake's --slurm-status-command squeue, status.sh)
MinJobAge=3600
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

# The jobs' own srun (snakemake-executor-plugin-slurm-jobstep) drops every SLURM_* variable,
# SLURM_CONF too, so the file must also be where SLURM looks by default. A file there that is
# not ours belongs to a real installation: leave it and stop.
if [ -e "$DEFAULT_CONF" ] && [ "$(readlink "$DEFAULT_CONF")" != "$SLURM_CONF" ]; then
    echo "ci/slurm/start.sh: $DEFAULT_CONF exists and is not ours; not replacing it" >&2
    exit 1
fi
mkdir -p "$(dirname "$DEFAULT_CONF")"
ln -sfn "$SLURM_CONF" "$DEFAULT_CONF"

slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 1 60); do
    state="$(sinfo -h -N -o %t 2> /dev/null || true)"
    if [ "$state" = "idle" ]; then
        echo "SLURM up: node $host ($cpus CPUs, $mem_mb MB), SLURM_CONF=$SLURM_CONF"
        exit 0
    fi
    sleep 0.5
done
echo "ci/slurm/start.sh: node not idle after 30 s (state '${state:-none}'); logs in $D/log" >&2
tail -n 20 "$D"/log/*.log >&2 || true
exit 1
