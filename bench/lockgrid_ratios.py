#!/usr/bin/python3
"""Ratios from a bench_lockgrid JSON run: LockGrid against the raw CAS loop and the striped-mutex reference.

Usage: /usr/bin/python3 bench/lockgrid_ratios.py lockgrid.json
Reads the `_mean` aggregates when the run used --benchmark_repetitions, the single runs otherwise.
"""
import json
import re
import sys


def main(path):
    with open(path) as f:
        data = json.load(f)
    rates = {}
    for b in data["benchmarks"]:
        name = b["name"]
        has_aggregates = any(x.get("run_type") == "aggregate" for x in data["benchmarks"])
        if has_aggregates and b.get("aggregate_name") != "mean":
            continue
        m = re.match(r"(\w+)/([^/]+)/real_time/threads:(\d+)", name)
        if not m:
            continue
        impl, pattern, threads = m.group(1), m.group(2), int(m.group(3))
        rates[(pattern, threads, impl)] = b["items_per_second"] / 1e6
    print("| pattern | threads | RawCas (M/s) | LockGrid (M/s) | StripedMutex (M/s) | LockGrid / RawCas | LockGrid / StripedMutex |")
    print("|---|---|---|---|---|---|---|")
    for (pattern, threads) in sorted({(p, t) for (p, t, _) in rates}, key=lambda k: (k[0], k[1])):
        raw = rates.get((pattern, threads, "RawCas"))
        lg = rates.get((pattern, threads, "LockGrid"))
        mu = rates.get((pattern, threads, "StripedMutex"))
        if None in (raw, lg, mu):
            continue
        print(f"| {pattern} | {threads} | {raw:.1f} | {lg:.1f} | {mu:.1f} | {lg / raw:.0%} | {lg / mu:.1f}x |")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: lockgrid_ratios.py BENCH_JSON")
    main(sys.argv[1])
