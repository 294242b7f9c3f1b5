#!/usr/bin/env bash
# Configures and builds rassl with a CMake preset (default: release).
# Usage: scripts/build.sh [release|ci|dev]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
scripts/install-deps.sh
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j 2
