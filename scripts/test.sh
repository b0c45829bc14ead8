#!/usr/bin/env bash
# Builds and runs every test: the release build (unit, stress, model), then the ThreadSanitizer build and
# the AddressSanitizer + UndefinedBehaviorSanitizer build (unit, stress; sanitizer canaries included), then
# the fuzz build (clang, libFuzzer: each target of fuzz/ for 60 s).
# Any failing test or any sanitizer report (each sanitizer halts with a non-zero exit) fails the script.
# Usage: scripts/test.sh [preset ...]   (default: release tsan asan fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."
presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(release tsan asan fuzz)
for preset in "${presets[@]}"; do
  echo "=== $preset: configure, build, test"
  cmake --preset "$preset" > /dev/null
  cmake --build --preset "$preset"
  ctest --preset "$preset"
done
echo "=== all tests passed: ${presets[*]}"
