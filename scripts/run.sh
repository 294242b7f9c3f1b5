#!/usr/bin/env bash
# The README's main command: installs what is missing, builds the release
# preset, and simulates the default classroom scene, printing a summary of
# what it rendered (into out/classroom/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release
build/release/tools/rassl simulate scenes/classroom/stationary.toml --out out/classroom
