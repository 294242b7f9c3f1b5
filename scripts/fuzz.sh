#!/usr/bin/env bash
# Builds the fuzz preset (clang; libFuzzer harnesses with the whole library
# instrumented for coverage, ASan and UBSan) and runs every harness of
# tests/fuzz/ for SECONDS each (default 60), starting from its corpus in
# tests/fuzz/corpus/<harness>/ and keeping what it finds in
# build/fuzz/corpus/<harness>/. Prints, per harness, executions per second,
# the edges covered and whether it found anything (crash-*, timeout-*, leak-*
# files in build/fuzz/findings/<harness>/). Exit status 1 if any harness
# found something.
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"

# clang and libFuzzer's runtime, only for fuzzing (the normal build is gcc).
if ! command -v clang++ >/dev/null || \
   [ ! -f "$(clang++ -print-file-name=libclang_rt.fuzzer-x86_64.a 2>/dev/null)" ]; then
  echo "rassl: installing clang for fuzzing"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends clang
fi
scripts/install-deps.sh

cmake --preset fuzz >/dev/null
harnesses=()
for source in tests/fuzz/*_fuzz.cpp; do
  name="$(basename "$source" _fuzz.cpp)"
  harnesses+=("$name")
done
cmake --build build/fuzz -j"$(nproc)" --target "${harnesses[@]/%/_fuzzer}"

status=0
printf '%-20s %10s %8s %8s  %s\n' harness exec/s cov ft findings
for name in "${harnesses[@]}"; do
  corpus="build/fuzz/corpus/$name"
  findings="build/fuzz/findings/$name"
  mkdir -p "$corpus" "$findings"
  log="build/fuzz/$name.log"
  # -timeout: an input taking longer is a hang (a finding); -rss_limit_mb:
  # one using more memory is unbounded growth (a finding).
  build/fuzz/tests/fuzz/"${name}_fuzzer" "$corpus" "tests/fuzz/corpus/$name" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" >"$log" 2>&1 || true
  done_line="$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 || true)"
  cov="$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$done_line")"
  ft="$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$done_line")"
  execs="$(sed -n 's/.*exec\/s: \([0-9]*\).*/\1/p' <<<"$done_line")"
  found="$(find "$findings" -type f | wc -l)"
  printf '%-20s %10s %8s %8s  %s\n' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" \
    "$([ "$found" -eq 0 ] && echo none || echo "$found in $findings (log $log)")"
  [ "$found" -eq 0 ] || status=1
done
exit "$status"
