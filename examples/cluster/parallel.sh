#!/usr/bin/env bash
# Runs a sweep as N shards with GNU parallel, on this machine or on several over ssh, then
# merges them: what submit.sh does with Slurm, without a scheduler.
#
#   parallel.sh [--shards N] [--jobs J] [--cpus C] [--hosts LOGINS] [--vehicles BIN]
#               EXPERIMENT OUT
#
#   --shards N      shards (default 4); shard i is written to OUT/shard-i
#   --cpus C        threads per shard (default 1)
#   --jobs J        shards run at once on each machine (default: this machine's cores / C)
#   --hosts LOGINS  GNU parallel sshlogins, comma-separated (e.g. "node1,node2,:"; ":" is this
#                   machine). Every host needs passwordless ssh and must see EXPERIMENT, OUT
#                   and the binary at the same paths (a shared file system); each shard runs
#                   in this directory there.
#   --vehicles BIN  the vehicles binary (default: $VEHICLES, else `vehicles` on PATH)
#
# Every shard runs with --resume, so running the same command again after a failure (a
# machine lost, a shard killed) reruns only what is missing; finished shards are kept. The
# merge runs only when every shard succeeded. Each shard's exit status and command are logged
# to OUT/logs/parallel.joblog.
set -euo pipefail

usage="usage: parallel.sh [--shards N] [--jobs J] [--cpus C] [--hosts LOGINS] [--vehicles BIN]
       EXPERIMENT OUT"

shards=4
cpus=1
jobs=""
hosts=""
vehicles=${VEHICLES:-vehicles}
positional=()
while (($#)); do
  case "$1" in
    --shards) shards=${2:?$usage}; shift 2 ;;
    --jobs) jobs=${2:?$usage}; shift 2 ;;
    --cpus) cpus=${2:?$usage}; shift 2 ;;
    --hosts) hosts=${2:?$usage}; shift 2 ;;
    --vehicles) vehicles=${2:?$usage}; shift 2 ;;
    -h | --help) echo "$usage"; exit 0 ;;
    -*) echo "parallel.sh: unknown option $1" >&2; echo "$usage" >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
if ((${#positional[@]} != 2)); then
  echo "$usage" >&2
  exit 2
fi
experiment=${positional[0]}
out=${positional[1]}
[ -n "$jobs" ] || jobs=$(($(nproc) / cpus > 0 ? $(nproc) / cpus : 1))
for value in "$shards" "$cpus" "$jobs"; do
  if ! [[ "$value" =~ ^[1-9][0-9]*$ ]]; then
    echo "parallel.sh: --shards, --jobs and --cpus take a positive integer, not '$value'" >&2
    exit 2
  fi
done
if ! command -v parallel >/dev/null; then
  echo "parallel.sh: GNU parallel is not installed (Debian: apt-get install parallel)" >&2
  exit 2
fi
if [ ! -f "$experiment" ]; then
  echo "parallel.sh: no experiment file $experiment" >&2
  exit 2
fi
if ! bin=$(command -v "$vehicles"); then
  echo "parallel.sh: no vehicles binary '$vehicles' (give --vehicles or set VEHICLES)" >&2
  exit 2
fi
# Absolute, so that it names the same file from any host's working directory.
bin=$(realpath "$bin")

mkdir -p "$out/logs"
options=(--jobs "$jobs" --joblog "$out/logs/parallel.joblog" --tagstring "shard {}")
if [ -n "$hosts" ]; then
  # A remote job starts in the login's home directory; run it where the paths were given.
  options+=(--sshlogin "$hosts" --workdir "$PWD")
fi

echo "parallel.sh: $shards shard(s) of $experiment, $jobs at a time per machine," \
  "$cpus thread(s) each${hosts:+, on $hosts}" >&2
# --quote: each word below reaches vehicles as one argument, spaces in paths included (GNU
# parallel would otherwise hand the joined line to a shell). {} is the shard index. Its exit
# status is the number of shards that failed; all of them are run regardless, since each
# finished one is work kept for the next attempt.
status=0
parallel --quote "${options[@]}" \
  "$bin" sweep "$experiment" --out "$out/shard-{}" --shard "{}/$shards" --jobs "$cpus" \
  --resume --quiet ::: $(seq 0 $((shards - 1))) || status=$?
if ((status != 0)); then
  # GNU parallel's status: 1-100 is the number of failed jobs, 101 more than 100, 255 its own
  # error.
  what="$status shard(s) failed"
  ((status <= 100)) || what="GNU parallel failed (status $status)"
  echo "parallel.sh: $what (see $out/logs/parallel.joblog); not merging." \
    "Run the same command again: the finished shards are kept" >&2
  exit 1
fi

# The shards of this run by name, not OUT/shard-*: a folder left by an earlier run with
# another --shards would make the merge refuse the set.
folders=()
for ((i = 0; i < shards; i++)); do folders+=("$out/shard-$i"); done
"$bin" merge "$experiment" --out "$out" "${folders[@]}"
