#!/usr/bin/env bash
# The screenshots of docs/viewer.md: experiment 4 (seed 1) at tick 25, `guided` on MovingAI's
# room-64-64-8 (scenario 1, 100 agents) at tick 60, and our PIBT's result file on warehouse-10-20-10-2-1
# (scenario 1, 200 agents) at timestep 60, each written by `swarmgrid view` and shot by headless Chromium
# (SwiftShader) at 1000 x 700.
# Usage: scripts/viewer_screenshots.sh [build/release/app/swarmgrid]
set -euo pipefail
cd "$(dirname "$0")/.."
swarmgrid=${1:-build/release/app/swarmgrid}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shoot() {  # shoot PAGE TICK PNG
  chromium --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$work/profile-$2" --allow-file-access-from-files \
    --hide-scrollbars --window-size=1000,700 --screenshot="$3" "file://$(realpath "$1")#tick=$2" 2> /dev/null
  echo "wrote $3"
}
"$swarmgrid" run --experiment 4 --seed 1 --trajectories "$work/e4.jsonl" > /dev/null
"$swarmgrid" view "$work/e4.jsonl" -o "$work/e4.html"
shoot "$work/e4.html" 25 docs/viewer-experiment4.png
"$swarmgrid" run --map data/movingai/room-64-64-8.map --scen data/movingai/room-64-64-8-random-1.scen --agents 100 --approach guided \
  --trajectories "$work/room.jsonl" > /dev/null
"$swarmgrid" view "$work/room.jsonl" -o "$work/room.html"
shoot "$work/room.html" 60 docs/viewer-room.png
"$swarmgrid" run --map data/movingai/warehouse-10-20-10-2-1.map --scen data/movingai/warehouse-10-20-10-2-1-random-1.scen --agents 200 \
  --approach pibt --known-map --result "$work/wh.txt" > /dev/null
"$swarmgrid" view "$work/wh.txt" --map data/movingai/warehouse-10-20-10-2-1.map -o "$work/wh.html"
shoot "$work/wh.html" 60 docs/viewer-warehouse.png
