#!/usr/bin/env bash
# Joins a dexgrasp dataset's shards into $DEXGRASP_OUT/dataset.parquet:
#   $DEXGRASP_BIN dataset merge $DEXGRASP_OUT
# which fails (exit 1) naming what is missing unless every shard is complete.
# scripts/slurm/submit.sh submits it after the array with --dependency=afterok:<array>;
# by hand: DEXGRASP_OUT=/shared/ds sbatch scripts/slurm/merge.sbatch
# Environment: DEXGRASP_BIN (default: dexgrasp on PATH), DEXGRASP_OUT.
#SBATCH --job-name=dexgrasp-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
[ -n "${DEXGRASP_OUT:-}" ] || { echo "merge.sbatch: error: DEXGRASP_OUT is not set" >&2; exit 1; }
exec "${DEXGRASP_BIN:-dexgrasp}" dataset merge "$DEXGRASP_OUT"
