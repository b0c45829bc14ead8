#!/usr/bin/env bash
# The main job: builds the release preset and runs the paper's four experiments (10 seeds each) with the
# paper's approach, printing a table shaped like the paper's Table 4 and writing out/paper/runs.csv and
# out/paper/runs.json. Extra arguments go to `swarmgrid experiment paper` (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > /dev/null
cmake --build --preset release --target swarmgrid
build/release/app/swarmgrid experiment paper --seed 1 --seeds 10 --out out/paper "$@"
