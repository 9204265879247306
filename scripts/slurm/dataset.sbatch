#!/usr/bin/env bash
# One shard of a dexgrasp dataset, as one task of a Slurm job array: task K runs
#   $DEXGRASP_BIN dataset run --objects $DEXGRASP_OBJECTS --grasps $DEXGRASP_GRASPS \
#     --seed $DEXGRASP_SEED --out $DEXGRASP_OUT --shard K/$DEXGRASP_SHARDS
# scripts/slurm/submit.sh exports the variables and submits it; by hand:
#   export DEXGRASP_BIN=$PWD/target/release/dexgrasp DEXGRASP_OBJECTS=objects.txt \
#     DEXGRASP_GRASPS=100 DEXGRASP_SEED=0 DEXGRASP_OUT=/shared/ds DEXGRASP_SHARDS=64
#   sbatch --array=0-63 scripts/slurm/dataset.sbatch
# Environment (sbatch passes the submitting shell's to the job):
#   DEXGRASP_BIN      the dexgrasp binary (default: dexgrasp on PATH)
#   DEXGRASP_OBJECTS  the objects file, one object spec per line
#   DEXGRASP_GRASPS   grasps per object
#   DEXGRASP_SEED     the dataset's seed
#   DEXGRASP_OUT      the dataset folder, on storage every node shares
#   DEXGRASP_SHARDS   the number of shards N, not the array's size: a task resubmitted
#                     alone (sbatch --array=K) is still shard K of N
# A killed or failed task can be resubmitted as it is: the shard resumes from its
# last written chunk. Threads: RAYON_NUM_THREADS follows --cpus-per-task.
#SBATCH --job-name=dexgrasp-dataset
#SBATCH --cpus-per-task=1
set -euo pipefail
die() { printf 'dataset.sbatch: error: %s\n' "$*" >&2; exit 1; }
for v in DEXGRASP_OBJECTS DEXGRASP_GRASPS DEXGRASP_SEED DEXGRASP_OUT DEXGRASP_SHARDS; do
  [ -n "${!v:-}" ] || die "$v is not set (see the top of this script)"
done
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || die "not a job array task (submit with sbatch --array=0-$((DEXGRASP_SHARDS - 1)))"
[ "$SLURM_ARRAY_TASK_ID" -lt "$DEXGRASP_SHARDS" ] || die "task $SLURM_ARRAY_TASK_ID is not a shard of $DEXGRASP_SHARDS"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
echo "dataset.sbatch: shard $SLURM_ARRAY_TASK_ID/$DEXGRASP_SHARDS of $DEXGRASP_OUT on $(hostname)"
exec "${DEXGRASP_BIN:-dexgrasp}" dataset run --objects "$DEXGRASP_OBJECTS" \
  --grasps "$DEXGRASP_GRASPS" --seed "$DEXGRASP_SEED" --out "$DEXGRASP_OUT" \
  --shard "$SLURM_ARRAY_TASK_ID/$DEXGRASP_SHARDS"
