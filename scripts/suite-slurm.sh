#!/usr/bin/env bash
# Submits the evaluation of a generated suite (`rassl generate`) to Slurm:
# one job array with a task per shard, and a merge job that waits for it.
#
#   scripts/suite-slurm.sh SUITE_DIR OUT_DIR --shards N [--partition P]
#       [--time T] [--cpus C] [--rassl PATH] [--dry-run] [-- EVALUATE_OPTIONS...]
#
# Task I runs `rassl evaluate --suite SUITE_DIR --shard I/N --out
# OUT_DIR.parts/part-I`; the merge job (`--dependency=afterany`, so it runs
# even when a task had failed worlds, and names a missing part if a task
# died) runs `rassl evaluate --merge OUT_DIR.parts/part-0 ... --out OUT_DIR`.
# Every node must see SUITE_DIR, OUT_DIR and rassl at the same paths.
#   --partition P   sbatch --partition (default: the cluster's default)
#   --time T        sbatch --time per task (default 01:00:00)
#   --cpus C        sbatch --cpus-per-task (default 2)
#   --rassl PATH    the rassl program (default: build/release/tools/rassl
#                   beside this script, else `rassl` on PATH)
#   --dry-run       print the two sbatch commands instead of submitting, then
#                   the jobs' shell commands ("task: ...", "merge: ...")
# Prints the job ids of the array and of the merge.
set -euo pipefail

usage() {
  sed -n '2,22p' "$0" >&2
  exit 2
}

[ $# -ge 2 ] || usage
suite=$1
out=$2
shift 2
shards=""
partition=""
time_limit="01:00:00"
cpus=2
dry_run=0
here=$(cd "$(dirname "$0")" && pwd)
rassl="$here/../build/release/tools/rassl"
[ -x "$rassl" ] || rassl=$(command -v rassl || true)
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --time) time_limit=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --rassl) rassl=$2; shift 2 ;;
    --dry-run) dry_run=1; shift ;;
    --) shift; extra=("$@"); break ;;
    *) echo "suite-slurm.sh: unknown option $1" >&2; usage ;;
  esac
done
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "suite-slurm.sh: --shards N is required (a positive integer)" >&2; exit 2; }
[ -n "$rassl" ] || { echo "suite-slurm.sh: no rassl program (give --rassl PATH)" >&2; exit 1; }
[ -f "$suite/worlds.csv" ] || { echo "suite-slurm.sh: $suite/worlds.csv: not a generated suite" >&2; exit 1; }
[ $dry_run -eq 1 ] || command -v sbatch >/dev/null || { echo "suite-slurm.sh: sbatch not found (Debian: slurm-client)" >&2; exit 1; }

rassl=$(realpath "$rassl")
suite=$(realpath "$suite")
out=$(realpath -m "$out")
parts="$out.parts"
mkdir -p "$parts"

# The shell words of each job, quoted for the job's shell; the task id is
# left for the job's shell to expand.
q() {
  local words=""
  for word in "$@"; do words+="$(printf '%q' "$word") "; done
  printf '%s' "${words% }"
}
task_command="$(q "$rassl" evaluate --suite "$suite") --shard \${SLURM_ARRAY_TASK_ID}/$shards --out $(q "$parts/part-")\${SLURM_ARRAY_TASK_ID}"
[ ${#extra[@]} -gt 0 ] && task_command+=" $(q "${extra[@]}")"
part_dirs=()
for i in $(seq 0 $((shards - 1))); do part_dirs+=("$parts/part-$i"); done
merge_command="$(q "$rassl" evaluate --merge "${part_dirs[@]}" --out "$out")"

common=(--parsable --time "$time_limit" --cpus-per-task "$cpus")
[ -n "$partition" ] && common+=(--partition "$partition")
array=(sbatch "${common[@]}" --job-name rassl-suite --array "0-$((shards - 1))"
       --output "$parts/slurm-%A_%a.out" --wrap "$task_command")
if [ $dry_run -eq 1 ]; then
  q "${array[@]}"; echo
  q sbatch "${common[@]}" --job-name rassl-merge --dependency "afterany:ARRAY_JOB_ID" \
    --output "$parts/slurm-merge-%j.out" --wrap "$merge_command"; echo
  echo "task: $task_command"
  echo "merge: $merge_command"
  exit 0
fi
array_job=$("${array[@]}")
array_job=${array_job%%;*}
merge_job=$(sbatch "${common[@]}" --job-name rassl-merge --dependency "afterany:$array_job" \
  --output "$parts/slurm-merge-%j.out" --wrap "$merge_command")
echo "array job $array_job ($shards tasks), merge job ${merge_job%%;*}; parts in $parts, result in $out"
