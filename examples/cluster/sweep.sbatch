#!/usr/bin/env bash
# One shard of a `vehicles sweep` per Slurm array task.
#
#   sbatch --array=0-(N-1) [--cpus-per-task=C] sweep.sbatch EXPERIMENT OUT [VEHICLES]
#
# Task i runs `vehicles sweep EXPERIMENT --out OUT/shard-i --shard i/N`: the run ids with
# id % N == i, recorded in OUT/shard-i/journal.jsonl. merge.sbatch then joins the shards into
# OUT. submit.sh submits both, the merge depending on the array.
#
# Arguments, or else the environment (sbatch passes the submitting shell's environment on):
#   EXPERIMENT  VEHICLES_EXPERIMENT  the experiment JSON
#   OUT         VEHICLES_OUT         the output folder; the shards go to OUT/shard-<i>
#   VEHICLES    VEHICLES             the vehicles binary (default: `vehicles` on PATH)
#               VEHICLES_SHARDS      the number of shards N (default: the array's task count;
#                                    set it when resubmitting only some tasks, e.g.
#                                    VEHICLES_SHARDS=8 sbatch --array=3 sweep.sbatch ...)
# Relative paths are taken from the job's working directory: the directory sbatch was run in,
# unless --chdir says otherwise. Every node must see them at the same path (a shared file
# system).
#
# The shard uses --cpus-per-task threads (1 when not given). It always passes --resume: a task
# that Slurm requeues (node failure, preemption), or that is resubmitted after a failure,
# continues from the runs its journal already holds instead of being refused; a finished shard
# is left as it is. A journal of another experiment or another shard is still refused.
#SBATCH --job-name=vehicles-sweep
set -euo pipefail

experiment=${1:-${VEHICLES_EXPERIMENT:-}}
out=${2:-${VEHICLES_OUT:-}}
vehicles=${3:-${VEHICLES:-vehicles}}
if [ -z "$experiment" ] || [ -z "$out" ]; then
  echo "usage: sbatch --array=0-(N-1) sweep.sbatch EXPERIMENT OUT [VEHICLES]" >&2
  exit 2
fi
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "sweep.sbatch: not an array task (submit it with sbatch --array=0-(N-1))" >&2
  exit 2
fi

task=$SLURM_ARRAY_TASK_ID
shards=${VEHICLES_SHARDS:-}
if [ -z "$shards" ]; then
  # The array's task count is the shard count only when the array is exactly 0..N-1: an array
  # like --array=3 or --array=0-9:2 would silently split the sweep another way.
  count=${SLURM_ARRAY_TASK_COUNT:?}
  if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] ||
    [ "${SLURM_ARRAY_TASK_MAX:-}" != "$((count - 1))" ]; then
    echo "sweep.sbatch: the array is not 0-$((count - 1)) (min ${SLURM_ARRAY_TASK_MIN:-?}," \
      "max ${SLURM_ARRAY_TASK_MAX:-?}); set VEHICLES_SHARDS to the number of shards" >&2
    exit 2
  fi
  shards=$count
fi
threads=${SLURM_CPUS_PER_TASK:-1}

echo "sweep.sbatch: shard $task/$shards of $experiment on $(hostname), $threads thread(s)," \
  "job ${SLURM_ARRAY_JOB_ID:-?}_$task"
# exec: a scancel or time-limit signal reaches vehicles itself; what it has recorded stays in
# the journal for --resume.
exec "$vehicles" sweep "$experiment" --out "$out/shard-$task" --shard "$task/$shards" \
  --jobs "$threads" --resume --quiet
