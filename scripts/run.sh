#!/usr/bin/env bash
# The README's main command: installs what is missing, builds the release
# preset, and runs the paper's benchmarks on the synthetic classroom
# (stationary, intermittent, moving with an obstacle, hidden behind it) and
# three rooms with no line of sight (an L-room, a partition, four obstacles):
# simulate + localize + score for 3 seeds and maximum orders 0-4, printing
# the table and writing metrics and pictures to out/evaluation/. Both front
# ends run: the direction-level `paper` model, and the audio chain (rendered
# microphone signals through rassl's own direction finder). It also installs
# the Python module for Debian's python3.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release
scripts/install-python.sh release  # `import rassl` for /usr/bin/python3
build/release/tools/rassl evaluate \
  scenes/classroom/stationary.toml scenes/classroom/intermittent.toml \
  scenes/classroom/moving.toml scenes/classroom/hidden.toml \
  scenes/l_room/around_corner.toml scenes/hidden/behind_partition.toml \
  scenes/obstacles/hidden_obstacles.toml \
  --seeds 3 --orders 0,1,2,3,4 --front-end both --out out/evaluation
