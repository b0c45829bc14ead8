#!/usr/bin/python3
"""docs/results.md's table: the measured runs beside the paper's Table 4.

Usage: /usr/bin/python3 bench/results_table.py out/paper/runs.csv [more runs.csv ...]
"""
import csv
import statistics
import sys

PAPER = {  # Table 4: ARL, LLR, NC (total over 10 runs), T (ms), per approach and experiment
    "proposed": {"1": (17, 36, 0, 670), "2": (34, 62, 0, 683), "3": (20, 47, 0, 642), "4": (36, 97, 0, 637)},
    "pso": {"1": (25, 49, 3, 949), "2": (54, 71, 1, 894), "3": (35, 53, 5, 932), "4": (34, 91, 5, 793)},
    "ga": {"1": (26, 47, 1, 600), "2": (53, 69, 0, 715), "3": (36, 56, 4, 714), "4": (34, 94, 4, 627)},
    "rrt": {"1": (16, 36, 2, 481), "2": (29, 58, 4, 598), "3": (20, 44, 7, 610), "4": (34, 86, 5, 599)},
    "rrtstar": {"1": (15, 29, 3, 612), "2": (27, 58, 4, 721), "3": (18, 37, 9, 738), "4": (30, 89, 13, 688)},
}


def main(paths):
    rows = []
    for p in paths:
        with open(p) as f:
            rows += list(csv.DictReader(f))
    groups = {}
    for r in rows:
        groups.setdefault((r["approach"], r["mode"], r["experiment"]), []).append(r)
    print("| approach | mode | exp. | seeds | ARL (paper) | LLR (paper) | NC (paper) | T ms (paper) | completion |"
          " LB ARL | LB LLR | U2UC/SOC/MOC | AHC | ABC* | CAT* ms | replans |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    # The approaches in the order the runs came (swarmgrid runs them in its registry's order).
    rank = {a: i for i, a in enumerate(dict.fromkeys(r["approach"] for r in rows))}
    for (approach, mode, exp), g in sorted(groups.items(), key=lambda kv: (rank.get(kv[0][0], 99), kv[0][1], kv[0][2])):
        def mean(k):
            return statistics.mean(float(r[k]) for r in g)
        def sd(k):
            return statistics.stdev(float(r[k]) for r in g) if len(g) > 1 else 0.0
        paper = PAPER.get(approach, {}).get(exp, ("-",) * 4)
        nc = sum(int(r["nc"]) for r in g)
        kinds = "/".join(str(sum(int(r[k]) for r in g)) for k in ("u2uc", "soc", "moc"))
        replans = sum(int(r.get("replans", 0) or 0) for r in g)
        print(f"| {approach} | {mode} | {exp} | {len(g)} | {mean('arl'):.1f} ±{sd('arl'):.1f} ({paper[0]}) |"
              f" {mean('llr'):.1f} ±{sd('llr'):.1f} ({paper[1]}) | {nc} ({paper[2]}) |"
              f" {mean('t_ms'):.1f} ±{sd('t_ms'):.1f} ({paper[3]}) | {mean('completion'):.3f} |"
              f" {mean('lb_arl'):.1f} | {mean('lb_llr'):.1f} | {kinds} | {mean('ahc'):.2f} | {mean('own_abc'):.2f} |"
              f" {mean('own_cat_ms'):.0f} | {replans} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: results_table.py runs.csv [runs.csv ...]")
    main(sys.argv[1:])
