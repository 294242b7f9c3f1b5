#!/usr/bin/env bash
# Evaluates a generated suite (`rassl generate`) in shards with GNU parallel,
# on this machine or over ssh, then merges the parts:
#
#   scripts/suite-parallel.sh SUITE_DIR OUT_DIR [--shards N] [--jobs J]
#       [--sshlogin LOGINS] [--rassl PATH] [-- EVALUATE_OPTIONS...]
#
# Shard I is `rassl evaluate --suite SUITE_DIR --shard I/N --out
# OUT_DIR.parts/part-I`; when every shard has run, `rassl evaluate --merge`
# joins the parts into OUT_DIR, the same bytes as one unsharded run.
#   --shards N      number of shards (default 2)
#   --jobs J        shards run at once per host (default 1: each rassl already
#                   uses every core of its host)
#   --sshlogin L    GNU parallel's --sshlogin (e.g. "host1,host2" or ":,host1"
#                   with ":" this machine); each host must see SUITE_DIR and
#                   OUT_DIR at the same paths (a shared file system) and have
#                   rassl at the same path. Default: this machine only.
#   --rassl PATH    the rassl program (default: build/release/tools/rassl
#                   beside this script, else `rassl` on PATH)
# Options after `--` go to every `rassl evaluate` (e.g. --orders 0,4).
# Exit status: 0 if every world of every shard was evaluated and merged; 1 if
# a world or a shard failed (the merge still runs when every part exists, so
# the failed worlds are listed in OUT_DIR/worlds.csv); 2 for bad usage.
set -uo pipefail

usage() {
  sed -n '2,24p' "$0" >&2
  exit 2
}

[ $# -ge 2 ] || usage
suite=$1
out=$2
shift 2
shards=2
jobs=1
sshlogin=""
here=$(cd "$(dirname "$0")" && pwd)
rassl="$here/../build/release/tools/rassl"
[ -x "$rassl" ] || rassl=$(command -v rassl || true)
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --sshlogin) sshlogin=$2; shift 2 ;;
    --rassl) rassl=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "suite-parallel.sh: unknown option $1" >&2; usage ;;
  esac
done
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "suite-parallel.sh: --shards must be a positive integer" >&2; exit 2; }
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "suite-parallel.sh: --jobs must be a positive integer" >&2; exit 2; }
command -v parallel >/dev/null || { echo "suite-parallel.sh: GNU parallel is not installed (scripts/install-deps.sh installs it)" >&2; exit 1; }
[ -n "$rassl" ] && [ -x "$rassl" ] || { echo "suite-parallel.sh: no rassl program (give --rassl PATH)" >&2; exit 1; }
[ -f "$suite/worlds.csv" ] || { echo "suite-parallel.sh: $suite/worlds.csv: not a generated suite" >&2; exit 1; }

# Absolute paths: ssh hosts start in their home folder.
rassl=$(realpath "$rassl")
suite=$(realpath "$suite")
mkdir -p "$(dirname "$out")"
out=$(realpath -m "$out")
parts="$out.parts"
mkdir -p "$parts"

# The shards. --halt never: a failed shard does not stop the others.
remote=()
[ -n "$sshlogin" ] && remote=(--sshlogin "$sshlogin")
parallel --will-cite -q --halt never --jobs "$jobs" "${remote[@]}" \
  "$rassl" evaluate --suite "$suite" --shard "{}/$shards" --out "$parts/part-{}" "${extra[@]}" \
  ::: $(seq 0 $((shards - 1)))
shard_status=$?

# The merge, when every part is there.
part_dirs=()
for i in $(seq 0 $((shards - 1))); do
  if [ ! -f "$parts/part-$i/shard.json" ]; then
    echo "suite-parallel.sh: shard $i/$shards left no part in $parts/part-$i; not merging" >&2
    exit 1
  fi
  part_dirs+=("$parts/part-$i")
done
"$rassl" evaluate --merge "${part_dirs[@]}" --out "$out"
merge_status=$?
[ $shard_status -eq 0 ] && [ $merge_status -eq 0 ] && exit 0
exit 1
