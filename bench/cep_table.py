#!/usr/bin/python3
"""The table of docs/cep-speed.md from a bench_cep JSON run.

Usage: /usr/bin/python3 bench/cep_table.py cep.json
"""
import json
import re
import sys


def main(path):
    with open(path) as f:
        data = json.load(f)
    # With --benchmark_repetitions, the median of each case; otherwise its one run.
    rate, mpe, label, phase, from_median = {}, {}, {}, {}, set()
    for b in data["benchmarks"]:
        m = re.match(r"([\w/]+?)/(\d+)(/min_time:[\d.]+)?(/iterations:\d+)?(_median|_mean|_stddev|_cv)?$", b["name"])
        if not m:
            continue
        case, n = m.group(1), int(m.group(2))
        median = b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"
        if b.get("run_type") == "aggregate" and not median:
            continue
        if (case, n) in from_median and not median:
            continue
        if median:
            from_median.add((case, n))
        rate[(case, n)] = b["items_per_second"]
        if b.get("label"):
            label[(case, n)] = b["label"]
        if "matches_per_event" in b:
            mpe[(case, n)] = b["matches_per_event"]
        phase[(case, n)] = {k[3:]: b[k] for k in b if k.startswith("ns_")}
    sizes = sorted({n for (_, n) in rate})
    print("| live drones | Stage/PaperQueries (M events/s) | Stage/Listing1 (M events/s) | Listing1 matches per event |"
          " Reference/Listing1 (events/s) | Stage / Reference, Listing1 | Ingest (M events/s) |")
    print("|---|---|---|---|---|---|---|")
    for n in sizes:
        def get(case, scale=1e6, fmt="{:.2f}"):
            v = rate.get((case, n))
            return fmt.format(v / scale) if v else "—"
        ratio = "—"
        if ("Reference/Listing1", n) in rate and ("Stage/Listing1", n) in rate:
            ratio = "{:,.0f}x".format(rate[("Stage/Listing1", n)] / rate[("Reference/Listing1", n)])
        m = mpe.get(("Stage/Listing1", n))
        m = f"{m:.1f}" if m is not None else "—"
        print(f"| {n:,} | {get('Stage/PaperQueries')} | {get('Stage/Listing1')} | {m} | "
              f"{get('Reference/Listing1', 1, '{:,.0f}')} | {ratio} | {get('Ingest')} |")
    # The scan kernels side by side (Stage/PaperQueries runs the best one the CPU has, named in its label).
    for n in sizes:
        best = rate.get(("Stage/PaperQueries", n))
        others = [(k, rate.get((f"Stage/PaperQueries{k}Scan", n))) for k in ("Avx2", "Portable")]
        others = [(k, v) for k, v in others if v]
        if best and others:
            text = ", ".join(f"{k.lower()} {v / 1e6:.2f} M/s (best {best / v:.2f}x)" for k, v in others)
            print(f"\nStage/PaperQueries at {n:,}: {label.get(('Stage/PaperQueries', n), 'best')} kernel {best / 1e6:.2f} M/s; {text}")
    # Matches handed to the sinks in batches (StageConfig::sink_batch, the default) against one call per tick.
    for n in sizes:
        batched, whole = rate.get(("Stage/PaperQueries", n)), rate.get(("Stage/PaperQueriesWholeTickSink", n))
        if batched and whole:
            print(f"\nStage/PaperQueries at {n:,}: sink batches of 8,192 {batched / 1e6:.2f} M/s; one sink call per tick"
                  f" {whole / 1e6:.2f} M/s (batches {batched / whole:.2f}x)")
    # The indexes rebuilt in steps between the probes (StageConfig::rebuild_chunk, the default) against whole first.
    for n in sizes:
        steps, whole = rate.get(("Stage/PaperQueries", n)), rate.get(("Stage/PaperQueriesWholeRebuild", n))
        if steps and whole:
            print(f"\nStage/PaperQueries at {n:,}: indexes rebuilt in steps of 256 blocks while matching {steps / 1e6:.2f} M/s;"
                  f" rebuilt whole first {whole / 1e6:.2f} M/s (steps {steps / whole:.2f}x)")
    # The arrivals in the stage's bands (StageConfig::band_rows = 0: bands of 16 rows at 10^6) against one band.
    for n in sizes:
        banded, one = rate.get(("Stage/PaperQueries", n)), rate.get(("Stage/PaperQueriesOneBand", n))
        if banded and one:
            print(f"\nStage/PaperQueries at {n:,}: arrivals in the stage's bands {banded / 1e6:.2f} M/s;"
                  f" in one band {one / 1e6:.2f} M/s (bands {banded / one:.2f}x)")
    # Sinks that read every match (both events) against sinks that count them.
    for n in sizes:
        counting, reading = rate.get(("Stage/PaperQueries", n)), rate.get(("Stage/PaperQueriesReadingSink", n))
        if counting and reading:
            print(f"\nStage/PaperQueries at {n:,}: sinks counting the matches {counting / 1e6:.2f} M/s;"
                  f" sinks reading both events of every match {reading / 1e6:.2f} M/s")
    # The prediction sinks and their publish() (the stage in real use) against sinks that count.
    for n in sizes:
        counting, predicting = rate.get(("Stage/PaperQueries", n)), rate.get(("Stage/PaperQueriesPredictionSinks", n))
        if counting and predicting:
            print(f"\nStage/PaperQueries at {n:,}: sinks counting the matches {counting / 1e6:.2f} M/s;"
                  f" the prediction sinks, publish() included {predicting / 1e6:.2f} M/s")
    # Flatness: the most expensive size's cost per event over the cheapest's, across all sizes.
    for case in ("Stage/PaperQueries", "Stage/Listing1"):
        rates = {n: rate[(case, n)] for n in sizes if (case, n) in rate}
        if len(rates) > 1:
            fast, slow = max(rates, key=rates.get), min(rates, key=rates.get)
            print(f"\n{case}: cost per event varies {rates[fast] / rates[slow]:.2f}x over {min(rates):,} to {max(rates):,} live drones"
                  f" (cheapest at {fast:,}, dearest at {slow:,})")
    # Where an event's time went (the stage's own phase timers, ns per event; the rest is the push).
    names = ("drain", "admit", "order", "insert", "index", "match", "sink")
    for case in ("Stage/PaperQueries", "Stage/Listing1"):
        rows = [(n, phase[(case, n)]) for n in sizes if phase.get((case, n))]
        if not rows:
            continue
        print(f"\n{case}, where an event's time went (ns per event; total = 1 / rate, the rest of it is the push):\n")
        print("| live drones | total | " + " | ".join(names) + " |")
        print("|---|---|" + "---|" * len(names))
        for n, p in rows:
            print(f"| {n:,} | {1e9 / rate[(case, n)]:.0f} | " + " | ".join(f"{p.get(k, 0):.0f}" for k in names) + " |")
    if from_median:
        print("\n(medians of the repetitions)")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: cep_table.py BENCH_JSON")
    main(sys.argv[1])
