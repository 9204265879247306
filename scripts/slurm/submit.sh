#!/usr/bin/env bash
# Submits a dexgrasp dataset to Slurm: a job array of shards (dataset.sbatch, one
# task per shard) and a merge job (merge.sbatch) that runs once every task
# succeeded (--dependency=afterok:<array>, --kill-on-invalid-dep=yes).
#
#   scripts/slurm/submit.sh --objects FILE --grasps N --seed S --out DIR --shards N
#       [--bin PATH] [--tasks LIST] [--logs DIR] [--wait] [--timeout SECS] [-- SBATCH_OPTION...]
#
#   --bin PATH      the dexgrasp binary the jobs run (default: dexgrasp on PATH)
#   --tasks LIST    the shards to submit, as sbatch --array takes them (default 0-(N-1));
#                   resubmitting a failed or killed shard K is `--tasks K` (it resumes)
#   --logs DIR      the jobs' stdout/stderr (default DIR/slurm): dataset-<array>_<K>.out, merge-<job>.out
#   --wait          wait for the merge job to end; exit 0 if it completed, else its exit
#                   code (1 if it was cancelled because a shard failed), naming the failed shards
#   --timeout SECS  with --wait, give up after SECS seconds (exit 1; the jobs stay queued)
#   -- …            further options for both sbatch calls (--partition, --account, --time, …)
# Prints `array_job=<id>` and `merge_job=<id>` on stdout. Paths are made absolute,
# since the jobs may start in another folder; DIR must be on storage all nodes share.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd -P)
die() { printf 'submit: error: %s\n' "$*" >&2; exit 1; }
usage() { sed -n '6,7p' "$0" | sed 's/^# *//' >&2; exit 2; }
say() { printf 'submit: %s\n' "$*" >&2; }
abs() { case "$1" in /*) printf '%s' "$1" ;; *) printf '%s/%s' "$PWD" "$1" ;; esac; }
uint() { [[ "$2" =~ ^[0-9]+$ ]] || die "$1 must be a whole number, got '$2'"; }

bin="" objects="" grasps="" seed="" out="" shards="" tasks="" logs="" wait=0 timeout=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bin | --objects | --grasps | --seed | --out | --shards | --tasks | --logs | --timeout)
      [ $# -ge 2 ] || { echo "submit: $1 needs a value" >&2; usage; }
      v=$2
      case "$1" in
        --bin) bin=$v ;; --objects) objects=$v ;; --grasps) grasps=$v ;; --seed) seed=$v ;;
        --out) out=$v ;; --shards) shards=$v ;; --tasks) tasks=$v ;; --logs) logs=$v ;;
        --timeout) timeout=$v ;;
      esac
      shift 2 ;;
    --wait) wait=1; shift ;;
    --) shift; extra=("$@"); break ;;
    -h | --help) usage ;;
    *) echo "submit: unknown argument '$1'" >&2; usage ;;
  esac
done
for v in objects grasps seed out shards; do
  [ -n "${!v}" ] || { echo "submit: --$v is required" >&2; usage; }
done
uint --grasps "$grasps"; uint --seed "$seed"; uint --shards "$shards"; uint --timeout "$timeout"
[ "$shards" -ge 1 ] || die "--shards must be at least 1"
[ -f "$objects" ] || die "no objects file $objects"
if [ -z "$bin" ]; then
  bin=$(command -v dexgrasp) || die "no dexgrasp on PATH; pass --bin PATH"
fi
[ -x "$bin" ] || die "$bin is not an executable"
command -v sbatch >/dev/null || die "sbatch not found (is this a Slurm login node? scripts/setup.sh installs slurm-wlm)"
tasks=${tasks:-0-$((shards - 1))}
out=$(abs "$out")
logs=$(abs "${logs:-$out/slurm}")
mkdir -p "$out" "$logs"

export DEXGRASP_BIN DEXGRASP_OBJECTS DEXGRASP_GRASPS="$grasps" DEXGRASP_SEED="$seed" \
  DEXGRASP_OUT="$out" DEXGRASP_SHARDS="$shards"
DEXGRASP_BIN=$(abs "$bin")
DEXGRASP_OBJECTS=$(abs "$objects")

array=$(sbatch --parsable --array="$tasks" --output="$logs/dataset-%A_%a.out" \
  "${extra[@]}" "$here/dataset.sbatch") || die "sbatch of the shards failed"
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$logs/merge-%j.out" "${extra[@]}" "$here/merge.sbatch") || die "sbatch of the merge failed (array job $array is queued)"
merge=${merge%%;*}
say "array job $array: shards $tasks of $shards into $out (logs $logs/dataset-${array}_<K>.out)"
say "merge job $merge after array job $array succeeds: $out/dataset.parquet (log $logs/merge-$merge.out)"
echo "array_job=$array"
echo "merge_job=$merge"
[ "$wait" -eq 1 ] || exit 0

# field NAME LINE: the value of NAME=… in one line of `scontrol show job -o`.
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<" $2"; }
ended() {
  case "$1" in
    PENDING | RUNNING | CONFIGURING | COMPLETING | REQUEUED | REQUEUE_FED | REQUEUE_HOLD | RESIZING | SUSPENDED | SIGNALING | STAGE_OUT | "") return 1 ;;
    *) return 0 ;;
  esac
}
start=$SECONDS
while :; do
  m=$(scontrol show job -o "$merge" 2>&1) || die "merge job $merge: $m"
  m_state=$(field JobState "$m")
  done_tasks=1
  a=$(scontrol show job -o "$array" 2>/dev/null) || a=""
  while read -r line; do
    [ -n "$line" ] || continue
    ended "$(field JobState "$line")" || done_tasks=0
  done <<<"$a"
  if ended "$m_state" && [ "$done_tasks" -eq 1 ]; then break; fi
  if [ "$timeout" -gt 0 ] && [ $((SECONDS - start)) -ge "$timeout" ]; then
    die "timed out after $timeout s: merge job $merge is $m_state (the jobs stay queued; scancel $array $merge to drop them)"
  fi
  sleep 1
done
code=$(field ExitCode "$m")
if [ "$m_state" = COMPLETED ]; then
  say "merge job $merge completed in $((SECONDS - start)) s: $out/dataset.parquet"
  exit 0
fi
failed=()
while read -r line; do
  [ -n "$line" ] || continue
  st=$(field JobState "$line")
  [ "$st" = COMPLETED ] || failed+=("$(field ArrayTaskId "$line") ($st, exit $(field ExitCode "$line"))")
done <<<"$a"
if [ ${#failed[@]} -gt 0 ]; then
  printf 'submit: error: merge job %s %s: shards not completed: %s; logs in %s; resubmit them with --tasks (they resume)\n' \
    "$merge" "$m_state" "${failed[*]}" "$logs" >&2
else
  printf 'submit: error: merge job %s %s (exit %s); log %s\n' "$merge" "$m_state" "$code" "$logs/merge-$merge.out" >&2
fi
status=${code%%:*}
[ "${status:-0}" -gt 0 ] 2>/dev/null && exit "$status"
exit 1
