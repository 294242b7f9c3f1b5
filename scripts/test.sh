#!/usr/bin/env bash
# The README's test command: installs what is missing, builds the ci preset
# and runs the whole test suite. Pass a label regex to run a part, e.g.
#   scripts/test.sh --quick   (everything but the tests labelled slow)
#   scripts/test.sh --sanitize (the dev preset: ASan + UBSan)
set -euo pipefail
cd "$(dirname "$0")/.."
preset=ci
ctest_args=()
for arg in "$@"; do
  case "$arg" in
    --quick) ctest_args+=(-LE slow) ;;
    --sanitize) preset=dev ;;
    *) echo "usage: scripts/test.sh [--quick] [--sanitize]" >&2; exit 2 ;;
  esac
done
scripts/build.sh "$preset"
ctest --preset "$preset" "${ctest_args[@]}"
