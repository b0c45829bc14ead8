#!/usr/bin/env bash
# The main job: builds the release preset and runs the lock table benchmark (until the runtime exists,
# this is what the project does; later issues replace it with `swarmgrid experiment paper`).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > /dev/null
cmake --build --preset release --target bench_lockgrid
mkdir -p out
build/release/bench/bench_lockgrid --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_format=json --benchmark_out=out/lockgrid.json --benchmark_out_format=json --benchmark_format=console
/usr/bin/python3 bench/lockgrid_ratios.py out/lockgrid.json
