#!/usr/bin/env bash
# The main job: builds the release preset and runs the paper's four experiments (10 seeds each) for every
# approach (proposed, guided, pso, ga, rrt, rrtstar, pibt), printing a table shaped like the paper's Table 4 and
# writing out/paper/runs.csv and out/paper/runs.json, then the plot out/paper/results.png. About 4-5
# minutes on 2 cores, RRT* most of it. Extra arguments go to `swarmgrid experiment paper` (see --help),
# e.g. --approaches proposed for the paper's system alone. Exits 3 if `proposed` collides.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > /dev/null
cmake --build --preset release --target swarmgrid
approaches=(--approaches all)
for arg in "$@"; do [[ "$arg" == --approaches* ]] && approaches=(); done  # the caller's list replaces `all`
build/release/app/swarmgrid experiment paper "${approaches[@]}" --seed 1 --seeds 10 --out out/paper "$@"
MPLBACKEND=Agg /usr/bin/python3 bench/plot_results.py out/paper/runs.csv out/paper/results.png
echo "wrote out/paper/results.png"
