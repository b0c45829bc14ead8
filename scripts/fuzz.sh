#!/usr/bin/env bash
# Runs one libFuzzer target (fuzz/: scenario, epl, recording, movingai) for SECONDS, from its seed corpus
# (fuzz/corpus/TARGET) and its regression inputs (tests/fuzz/TARGET), with the limits CI uses: 2 GB of RSS,
# 10 s per input. New inputs go to build/fuzz/fuzz/work/TARGET, anything that breaks the target to
# build/fuzz/fuzz/artifacts/TARGET-*: copy such a file into tests/fuzz/TARGET/ once it is fixed, so that
# every build replays it (label unit). Exits non-zero on a crash, a leak, a timeout or running out of memory.
# Usage: scripts/fuzz.sh TARGET SECONDS [libFuzzer flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then
  echo "usage: scripts/fuzz.sh TARGET SECONDS [libFuzzer flags...]   (TARGET: scenario, epl, recording, movingai)" >&2
  exit 2
fi
target=$1 seconds=$2
shift 2
case $target in scenario | epl | recording | movingai) ;; *) echo "fuzz.sh: unknown target '$target'" >&2; exit 2 ;; esac
[[ $seconds =~ ^[0-9]+$ ]] && [ "$seconds" -gt 0 ] || { echo "fuzz.sh: SECONDS must be a positive integer, not '$seconds'" >&2; exit 2; }
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz --target "${target}_fuzz"
dir=build/fuzz/fuzz
mkdir -p "$dir/work/$target" "$dir/artifacts"
# ASan keeps freed memory rather than returning it to the system (fuzz/CMakeLists.txt says why).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_release_to_os_interval_ms=-1}
exec "$dir/${target}_fuzz" -rss_limit_mb=2048 -timeout=10 -max_len=4096 -max_total_time="$seconds" -print_final_stats=1 \
  -artifact_prefix="$dir/artifacts/$target-" "$@" "$dir/work/$target" "fuzz/corpus/$target" "tests/fuzz/$target"
