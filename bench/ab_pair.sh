#!/bin/bash
# ab_pair.sh: compares two bench_cep binaries (say, two commits' builds) by running them AT THE SAME TIME,
# one on each of the machine's first two cores, swapping the cores every round, so that both see the same
# interference from the rest of the machine (on a shared VM it moves whole runs by 20-30%, and one core can
# be 25% slower than the other for minutes). Average a counter over the rounds, not one round.
#
#   bench/ab_pair.sh FILTER ROUNDS BIN_A BIN_B [COUNTER]
#   e.g. bench/ab_pair.sh 'Stage/PaperQueries/(1000|100000)/' 4 /tmp/a/bench_cep /tmp/b/bench_cep ns_match
#
# Prints per round and case: A's items_per_second and COUNTER (default ns_match) | B's; at the end, per case,
# B's rate / A's in each round and the median of those ratios. Needs taskset (util-linux), /usr/bin/python3
# and at least two cores. MIN_TIME (seconds, default 0.5) is passed as --benchmark_min_time.
# SERIAL=1 runs them one after the other on core 0 instead (alternating which runs first), for a machine
# whose two cores differ when both are busy (a VM whose core 1 runs ~0.7x core 0 so: the rounds' ratios
# then alternate), and to keep the other core idle.
set -euo pipefail
if [[ $# -lt 4 ]]; then
  sed -n '2,14p' "$0" >&2
  exit 2
fi
filter=$1 rounds=$2 a=$3 b=$4 counter=${5:-ns_match}
for bin in "$a" "$b"; do
  [[ -x $bin ]] || { echo "ab_pair.sh: $bin is not an executable" >&2; exit 2; }
done
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "ab_pair.sh: ROUNDS must be a positive integer, not '$rounds'" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # bin core out
  taskset -c "$2" "$1" --benchmark_filter="$filter" --benchmark_min_time="${MIN_TIME:-0.5}" 2>/dev/null |
    awk -v c="$counter" '/^(Stage|Ingest|Reference)/ {
      ips = "-"; m = "-";
      for (i = 1; i <= NF; i++) { if ($i ~ /^items_per_second=/) ips = $i; if ($i ~ "^" c "=") m = $i }
      sub("/min_time:[0-9.]*", "", $1); print $1, ips, m }' > "$3"
}
for ((i = 1; i <= rounds; i++)); do
  if [[ ${SERIAL:-0} == 1 ]]; then
    # One after the other on core 0, A first in odd rounds and B first in even ones (a drift of the
    # machine then favours each in turn).
    if ((i % 2)); then run "$a" 0 "$work/a"; run "$b" 0 "$work/b"; else run "$b" 0 "$work/b"; run "$a" 0 "$work/a"; fi
    echo "round $i (A and B one after the other on core 0, $( ((i % 2)) && echo A || echo B) first)"
  else
    if ((i % 2)); then ca=0 cb=1; else ca=1 cb=0; fi
    run "$a" "$ca" "$work/a" &
    run "$b" "$cb" "$work/b" &
    wait
    echo "round $i (A on core $ca, B on core $cb)"
  fi
  paste -d' ' "$work/a" "$work/b" | awk '{print "  " $1, "A:", $2, $3, "| B:", $5, $6}'
  paste -d' ' "$work/a" "$work/b" | awk '{print $1, $2, $5}' >> "$work/rates"
done
# Per case: B's rate / A's in each round, and their median (the rounds' interference is shared by A and B).
/usr/bin/python3 -c '
import re, statistics, sys
scale = {"": 1.0, "k": 1e3, "M": 1e6, "G": 1e9}
def rate(field):
    m = re.match(r"items_per_second=([0-9.]+)([kMG]?)/s", field)
    return float(m.group(1)) * scale[m.group(2)] if m else None
ratios = {}
for line in open(sys.argv[1]):
    name, a, b = line.split()
    ra, rb = rate(a), rate(b)
    if ra and rb:
        ratios.setdefault(name, []).append(rb / ra)
for name, r in ratios.items():
    print("%s B / A per round: %s; median %.3f" % (name, " ".join("%.3f" % x for x in r), statistics.median(r)))' "$work/rates"
