#!/bin/bash
# ab_alternate.sh: compares two bench_cep binaries (say, two commits' builds) by running them one after the
# other on one core (taskset -c 0), A then B, round after round, and prints each run's items_per_second and
# phase counters and, at the end, the median over the rounds of B's rate / A's rate. Where ab_pair.sh runs
# the two at the same time on two cores, this keeps the other core idle (the stage's memory traffic then
# does not meet the other binary's); a slow stretch of the shared VM still moves whole rounds, which the
# per-round ratio and its median absorb.
#
#   bench/ab_alternate.sh FILTER ROUNDS BIN_A BIN_B
#   e.g. MIN_TIME=0.3 bench/ab_alternate.sh 'Stage/PaperQueries/100000/' 8 /tmp/a/bench_cep /tmp/b/bench_cep
#
# FILTER must select one case. MIN_TIME (seconds, default 0.5) is passed as --benchmark_min_time. Needs
# taskset (util-linux) and /usr/bin/python3.
set -euo pipefail
if [[ $# -ne 4 ]]; then
  sed -n '2,13p' "$0" >&2
  exit 2
fi
filter=$1 rounds=$2 a=$3 b=$4
for bin in "$a" "$b"; do
  [[ -x $bin ]] || { echo "ab_alternate.sh: $bin is not an executable" >&2; exit 2; }
done
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "ab_alternate.sh: ROUNDS must be a positive integer, not '$rounds'" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # bin -> "rate phases"
  taskset -c 0 "$1" --benchmark_filter="$filter" --benchmark_min_time="${MIN_TIME:-0.5}" --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c '
import json, sys
runs = [b for b in json.load(sys.stdin)["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
if len(runs) != 1:
    sys.exit("ab_alternate.sh: the filter selected %d cases, not one" % len(runs))
d = runs[0]
phases = [k for k in ("ns_drain", "ns_admit", "ns_order", "ns_insert", "ns_index", "ns_match") if k in d]
print("%.3f" % (d["items_per_second"] / 1e6), " ".join("%s=%.1f" % (k[3:], d[k]) for k in phases))'
}
: > "$work/ratios"
for ((i = 1; i <= rounds; ++i)); do
  ra=$(run "$a") rb=$(run "$b")
  echo "round $i A $ra"
  echo "round $i B $rb"
  echo "${ra%% *} ${rb%% *}" >> "$work/ratios"
done
/usr/bin/python3 -c '
import statistics, sys
r = [float(b) / float(a) for a, b in (l.split() for l in open(sys.argv[1]) if l.strip())]
print("B / A per round:", " ".join("%.3f" % x for x in r))
print("median B / A: %.3f" % statistics.median(r))' "$work/ratios"
