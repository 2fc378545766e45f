#!/usr/bin/env bash
# Run a pneushield exploration as a Slurm job array (one shard per array task), then merge.
#
#   experiments/slurm_explore.sh submit CONFIG OUT SHARDS [sbatch options...]
#       submits the array (tasks 0..SHARDS-1, each `pneushield explore --shard i/SHARDS` into
#       OUT/shard-i) and a merge job that starts when every task has finished (afterok), writing
#       OUT/merged. Extra arguments go to both sbatch calls (e.g. --partition=short --account=abc).
#   experiments/slurm_explore.sh shard CONFIG OUT      (what each array task runs)
#   experiments/slurm_explore.sh merge OUT             (what the merge job runs)
#
# Environment: PNEUSHIELD = the pneushield binary (default: `pneushield` on PATH); the script runs
# from the folder it was submitted in (configs name their data relative to the repository).
# A task that is preempted, requeued or killed resumes from the journal in its shard folder: the same
# command continues where it stopped and ends with the same table. Exit code 2 of pneushield (some
# points did not converge; their rows say so) counts as success here, so the merge still runs.
#
#SBATCH --job-name=pneushield-explore
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=1G
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail

PNEUSHIELD="${PNEUSHIELD:-pneushield}"
SCRIPT="$(readlink -f "${BASH_SOURCE[0]}")"

usage() {
  sed -n '2,14p' "$SCRIPT" >&2
  exit 1
}

# Runs pneushield; exit code 2 (outputs written, some points marked as failed) is not a job failure.
run_pneushield() {
  local rc=0
  "$PNEUSHIELD" "$@" || rc=$?
  if [ "$rc" -eq 2 ]; then
    echo "slurm_explore: some points did not converge (see summary.json failures_by_cause)" >&2
    return 0
  fi
  return "$rc"
}

mode="${1:-}"
[ -n "$mode" ] || usage
shift

case "$mode" in
  submit)
    [ $# -ge 3 ] || usage
    config="$1" out="$2" shards="$3"
    shift 3
    [[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_explore: SHARDS must be a positive integer, got '$shards'" >&2; exit 1; }
    "$PNEUSHIELD" validate --config "$config"
    mkdir -p "$out"
    array_id=$(sbatch --parsable --array="0-$((shards - 1))" "$@" "$SCRIPT" shard "$config" "$out")
    array_id="${array_id%%;*}"
    merge_id=$(sbatch --parsable --dependency="afterok:${array_id}" --job-name=pneushield-merge \
      --cpus-per-task=1 "$@" "$SCRIPT" merge "$out")
    echo "submitted shards as job ${array_id} (${shards} tasks), merge as job ${merge_id%%;*}"
    echo "results: $out/merged/results.csv"
    ;;
  shard)
    [ $# -eq 2 ] || usage
    config="$1" out="$2"
    : "${SLURM_ARRAY_TASK_ID:?run this mode inside a Slurm job array (use: submit)}"
    count="${SLURM_ARRAY_TASK_COUNT:?}"
    index=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
    run_pneushield explore --config "$config" --out "$out/shard-$index" --shard "$index/$count" \
      --threads "${SLURM_CPUS_PER_TASK:-1}" --progress jsonl
    ;;
  merge)
    [ $# -eq 1 ] || usage
    out="$1"
    run_pneushield merge --out "$out/merged" "$out"/shard-*
    ;;
  *)
    usage
    ;;
esac
