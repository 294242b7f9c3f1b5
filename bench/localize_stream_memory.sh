#!/usr/bin/env bash
# Peak memory of `rassl localize` reading a live stream (--observations -,
# --out -), at 10^4 and 10^6 frames: it must not grow with the stream
# (issue 14's target: flat). The frames are the tiny scenario's, repeated
# with increasing frame numbers and times; one in PERIOD carries its
# signals, the others are silent (so 10^6 frames take minutes, not the
# hours that 10^6 localized frames would).
#   bench/localize_stream_memory.sh [RASSL] [PERIOD]
set -euo pipefail
cd "$(dirname "$0")/.."
rassl="${1:-build/release/tools/rassl}"
command -v /usr/bin/time >/dev/null || { echo "needs GNU time (apt-get install time)" >&2; exit 1; }
period="${2:-100}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$rassl" simulate scenes/classroom/tiny.toml --out "$work/sim" --seed 1 >/dev/null
template="$(head -1 "$work/sim/observations.jsonl")"

# N frames on standard output, frame k at time 0.25 k s. The template's
# pieces around its frame and time are cut once; each line is one printf.
frames() {
  awk -v n="$1" -v period="$period" -v line="$template" 'BEGIN {
    i = index(line, "\"time\":"); j = index(line, ",\"array\"")
    rest = substr(line, j)
    silent = rest; sub(/"signals":\[.*\]/, "\"signals\":[]", silent)
    for (k = 0; k < n; ++k) {
      printf "{\"schema\":\"rassl.observation/1\",\"frame\":%d,\"time\":%.2f%s\n", k, 0.25 * k, (k % period == 0) ? rest : silent
    }
  }'
}

printf '%10s %12s %10s %12s\n' frames peak_rss_MB seconds estimates
for n in 10000 1000000; do
  start="$(date +%s.%N)"
  lines="$(frames "$n" | /usr/bin/time -f '%M' -o "$work/rss" \
    "$rassl" localize --map "$work/sim/map.bt" --observations - --out - 2>/dev/null | wc -l)"
  end="$(date +%s.%N)"
  rss_kb="$(tail -1 "$work/rss")"
  printf '%10d %12.1f %10.1f %12d\n' "$n" "$(awk -v k="$rss_kb" 'BEGIN { print k / 1024 }')" \
    "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" "$lines"
done
