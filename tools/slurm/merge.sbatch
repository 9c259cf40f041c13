#!/usr/bin/env bash
#SBATCH --ntasks=1
# Joins the shards in SHARDS/shard-*/ into OUT (uvswarm merge checks that all N are there, of one run).
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID tools/slurm/merge.sbatch SHARDS OUT
set -euo pipefail
[ $# -eq 2 ] || { echo "merge.sbatch: usage: merge.sbatch SHARDS OUT" >&2; exit 2; }
exec "${UVSWARM:-uvswarm}" merge "$1"/shard-* --out "$2"
