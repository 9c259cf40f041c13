#!/usr/bin/env bash
#SBATCH --ntasks=1
# One task of a job array: shard I of N of `uvswarm sweep|campaign ARGS...` into SHARDS/shard-I/,
# with I = SLURM_ARRAY_TASK_ID. N is given, so one task can be rerun alone (--array=3).
#
#   sbatch --array=0-$((N - 1)) tools/slurm/shard.sbatch N SHARDS sweep|campaign ARGS...
#
# UVSWARM: the uvswarm binary (default: uvswarm on PATH). tools/slurm/submit does this and the merge.
set -euo pipefail
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "shard.sbatch: submit as a job array: sbatch --array=0-\$((N - 1)) shard.sbatch N SHARDS ..." >&2
  exit 2
fi
[ $# -ge 3 ] || { echo "shard.sbatch: usage: shard.sbatch N SHARDS sweep|campaign ARGS..." >&2; exit 2; }
n=$1 shards=$2
shift 2
exec "${UVSWARM:-uvswarm}" "$@" --shard "$SLURM_ARRAY_TASK_ID/$n" --out "$shards/shard-$SLURM_ARRAY_TASK_ID"
