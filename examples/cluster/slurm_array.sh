#!/bin/bash
# A dataset as a Slurm job array: one task per shard, each `epbr dataset run --shard K/N`.
#
#   sbatch --array=0-7 examples/cluster/slurm_array.sh JOB.toml OUT [extra epbr dataset run args]
#   sbatch --dependency=afterok:<array job id> --wrap "epbr dataset merge OUT"
#
# K is SLURM_ARRAY_TASK_ID and N the array's size, so --array=0-(N-1) makes N shards. A task
# that is requeued or rerun skips the views already complete and resumes the one it was
# rendering from its checkpoint; Slurm's SIGTERM before a time limit saves a checkpoint too.
# OUT must be visible to every node (a shared file system). Set EPBR to the binary's path if
# `epbr` is not on the PATH.
#SBATCH --job-name=epbr-dataset
#SBATCH --cpus-per-task=2
#SBATCH --output=epbr-dataset-%A_%a.log
set -euo pipefail
JOB=${1:?usage: sbatch --array=0-(N-1) slurm_array.sh JOB.toml OUT [args]}
OUT=${2:?usage: sbatch --array=0-(N-1) slurm_array.sh JOB.toml OUT [args]}
shift 2
K=${SLURM_ARRAY_TASK_ID:?not running as a Slurm array task}
N=$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))
K=$((K - SLURM_ARRAY_TASK_MIN))
exec "${EPBR:-epbr}" dataset run "$JOB" --out "$OUT" --shard "$K/$N" \
    --threads "${SLURM_CPUS_PER_TASK:-0}" -q "$@"
