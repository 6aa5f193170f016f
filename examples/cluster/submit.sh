#!/usr/bin/env bash
# Submits a sweep to Slurm: an array of N shards (sweep.sbatch) and a merge (merge.sbatch)
# that starts only when every shard has succeeded.
#
#   submit.sh [--shards N] [--cpus C] [--max-running M] [--vehicles BIN] EXPERIMENT OUT
#             [-- SBATCH_OPTION...]
#
#   --shards N       array tasks, one shard each (default 4)
#   --cpus C         --cpus-per-task of each shard, which runs C threads (default 1)
#   --max-running M  at most M tasks at once (--array=0-(N-1)%M; default: as many as fit)
#   --vehicles BIN   the vehicles binary (default: $VEHICLES, else `vehicles` on PATH); it is
#                    resolved to an absolute path here, which every node must see
#   SBATCH_OPTION    passed to both sbatch calls: --partition, --time, --account, ...
#
# Prints the job ids as `sweep_job=<id>` and `merge_job=<id>` on stdout (so
# `eval "$(submit.sh ...)"` sets them), and what it submitted on stderr. The jobs' logs go to
# OUT/logs/. Relative EXPERIMENT and OUT are resolved by the jobs from this directory (sbatch's
# default working directory), so run it where they are valid on every node.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage="usage: submit.sh [--shards N] [--cpus C] [--max-running M] [--vehicles BIN] EXPERIMENT OUT
       [-- SBATCH_OPTION...]"

shards=4
cpus=1
max_running=""
vehicles=${VEHICLES:-vehicles}
positional=()
while (($#)); do
  case "$1" in
    --shards) shards=${2:?$usage}; shift 2 ;;
    --cpus) cpus=${2:?$usage}; shift 2 ;;
    --max-running) max_running=${2:?$usage}; shift 2 ;;
    --vehicles) vehicles=${2:?$usage}; shift 2 ;;
    --) shift; break ;;
    -h | --help) echo "$usage"; exit 0 ;;
    -*) echo "submit.sh: unknown option $1" >&2; echo "$usage" >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
extra=("$@")
if ((${#positional[@]} != 2)); then
  echo "$usage" >&2
  exit 2
fi
experiment=${positional[0]}
out=${positional[1]}
for value in "$shards" "$cpus" ${max_running:+"$max_running"}; do
  if ! [[ "$value" =~ ^[1-9][0-9]*$ ]]; then
    echo "submit.sh: --shards, --cpus and --max-running take a positive integer, not '$value'" >&2
    exit 2
  fi
done
# Fail here, not in N jobs later: a missing experiment or binary would fail every task.
if [ ! -f "$experiment" ]; then
  echo "submit.sh: no experiment file $experiment" >&2
  exit 2
fi
if ! bin=$(command -v "$vehicles"); then
  echo "submit.sh: no vehicles binary '$vehicles' (give --vehicles or set VEHICLES)" >&2
  exit 2
fi
bin=$(realpath "$bin")

# Slurm opens the --output files before the job starts, so their folder must exist already.
mkdir -p "$out/logs"

# --parsable prints "id" or "id;cluster".
array=$(sbatch --parsable --array="0-$((shards - 1))${max_running:+%$max_running}" \
  --cpus-per-task="$cpus" \
  --output="$out/logs/sweep-%A_%a.out" "${extra[@]}" \
  "$here/sweep.sbatch" "$experiment" "$out" "$bin")
array=${array%%;*}
echo "submit.sh: sweep array job $array: $shards shard(s) of $experiment, $cpus CPU(s) each" >&2
# Printed at once: if the merge cannot be submitted, the array is still queued under this id.
echo "sweep_job=$array"

# afterok: the merge runs only if every array task exits 0. --kill-on-invalid-dep: if one
# fails the merge is cancelled instead of pending forever (DependencyNeverSatisfied).
if ! merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$out/logs/merge-%j.out" "${extra[@]}" \
  "$here/merge.sbatch" "$experiment" "$out" "$bin"); then
  echo "submit.sh: the merge was not submitted; array job $array is queued (scancel $array," \
    "or submit merge.sbatch after it)" >&2
  exit 1
fi
merge=${merge%%;*}
echo "submit.sh: merge job $merge into $out, after job $array succeeds" >&2
echo "merge_job=$merge"
