# Sourced by the scripts beside this file: where the single-node cluster lives. Everything
# (config, munge key and socket, state, spool, logs) sits in one temporary folder, so nothing
# under /etc is changed and stop.sh removes it all. Clients (sbatch, squeue, Snakemake's SLURM
# plugin, the tests) find the cluster through SLURM_CONF.
DSAC_SLURM_DIR="${DSAC_SLURM_DIR:-${TMPDIR:-/tmp}/dsac-slurm}"
export DSAC_SLURM_DIR
export SLURM_CONF="$DSAC_SLURM_DIR/slurm.conf"
# where SLURM's commands look when SLURM_CONF is unset: start.sh links it to the file above
DEFAULT_CONF=/etc/slurm/slurm.conf
