#!/usr/bin/python3
"""docs/results.md's table: the measured runs beside the paper's Table 4.

Usage: /usr/bin/python3 bench/results_table.py out/paper/runs.csv [more runs.csv ...]
"""
import csv
import statistics
import sys

PAPER = {  # Table 4, proposed: ARL, LLR, NC, T (ms)
    "1": (17, 36, 0, 670), "2": (34, 62, 0, 683), "3": (20, 47, 0, 642), "4": (36, 97, 0, 637)}


def main(paths):
    rows = []
    for p in paths:
        with open(p) as f:
            rows += list(csv.DictReader(f))
    groups = {}
    for r in rows:
        groups.setdefault((r["approach"], r["mode"], r["experiment"]), []).append(r)
    print("| approach | mode | exp. | seeds | ARL (paper) | LLR (paper) | NC (paper) | T ms (paper) | completion |"
          " LB ARL | LB LLR | AHC | ABC | CAT ms | U2UD | SOD | MOD |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (approach, mode, exp), g in sorted(groups.items()):
        def mean(k):
            return statistics.mean(float(r[k]) for r in g)
        def sd(k):
            return statistics.stdev(float(r[k]) for r in g) if len(g) > 1 else 0.0
        paper = PAPER.get(exp, ("-",) * 4)
        nc = sum(int(r["nc"]) for r in g)
        print(f"| {approach} | {mode} | {exp} | {len(g)} | {mean('arl'):.1f} ±{sd('arl'):.1f} ({paper[0]}) |"
              f" {mean('llr'):.1f} ±{sd('llr'):.1f} ({paper[1]}) | {nc} ({paper[2]}) |"
              f" {mean('t_ms'):.1f} ±{sd('t_ms'):.1f} ({paper[3]}) | {mean('completion'):.3f} |"
              f" {mean('lb_arl'):.1f} | {mean('lb_llr'):.1f} | {mean('ahc'):.2f} | {mean('abc'):.2f} | {mean('cat_ms'):.0f} |"
              f" {mean('u2ud'):.0f} | {mean('sod'):.0f} | {mean('mod'):.0f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: results_table.py runs.csv [runs.csv ...]")
    main(sys.argv[1:])
