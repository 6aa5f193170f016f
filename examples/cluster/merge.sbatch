#!/usr/bin/env bash
# Joins the shards that sweep.sbatch wrote into one sweep's output files.
#
#   sbatch --dependency=afterok:<array job id> merge.sbatch EXPERIMENT OUT [VEHICLES]
#
# Runs `vehicles merge EXPERIMENT --out OUT OUT/shard-*`. OUT then holds exactly the files a
# one-machine `vehicles sweep EXPERIMENT --out OUT` writes (timing.csv and manifest.json aside,
# which hold wall-clock figures). The arguments fall back to the environment as in
# sweep.sbatch: VEHICLES_EXPERIMENT, VEHICLES_OUT, VEHICLES (default: `vehicles` on PATH).
# The merge is a single thread: it reads the journals and writes the tables.
#SBATCH --job-name=vehicles-merge
set -euo pipefail

experiment=${1:-${VEHICLES_EXPERIMENT:-}}
out=${2:-${VEHICLES_OUT:-}}
vehicles=${3:-${VEHICLES:-vehicles}}
if [ -z "$experiment" ] || [ -z "$out" ]; then
  echo "usage: sbatch merge.sbatch EXPERIMENT OUT [VEHICLES]" >&2
  exit 2
fi

# Without nullglob an empty match would reach vehicles as the literal "OUT/shard-*".
shopt -s nullglob
shards=("$out"/shard-*)
if ((${#shards[@]} == 0)); then
  echo "merge.sbatch: no shard folders in $out (expected $out/shard-0 ...)" >&2
  exit 1
fi

echo "merge.sbatch: ${#shards[@]} shard folder(s) of $experiment into $out on $(hostname)"
# vehicles checks that the shards are of this experiment and that together they hold every
# run; a missing shard is an error naming the runs it lacks, not a partial result.
exec "$vehicles" merge "$experiment" --out "$out" "${shards[@]}"
