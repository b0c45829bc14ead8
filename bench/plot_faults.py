#!/usr/bin/env python3
"""docs/reliability.png from OUT/faults.csv (bench/fault_sweep.py): collisions with birds (MOC) against the
rate of each fault on the events, and collisions with static obstacles (SOC) against the rate of lost
obstacle reports, re-reported until known and reported once.

  /usr/bin/python3 bench/plot_faults.py out/faults/faults.csv docs/reliability.png
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    series = defaultdict(list)
    for r in rows:
        series[r["fault"]].append((float(r["rate"]), int(r["moc"]), int(r["soc"]), int(r["runs"])))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for fault in ["drop-mobs", "drop-loc", "delay-loc", "reorder", "noise"]:
        pts = sorted(series[fault])
        left.plot([0] + [p[0] for p in pts], [0] + [p[1] / p[3] for p in pts], marker="o", label=fault)
    left.set_xlabel("fault rate (per event per tick)")
    left.set_ylabel("MOC per run")
    left.set_title("collisions with birds (U2UC = 0 throughout)")
    left.legend()
    for fault, label in [("drop-sobs", "re-reported until known"), ("drop-sobs (reported once)", "reported once (--no-rereport)")]:
        pts = sorted(series[fault])
        right.plot([0] + [p[0] for p in pts], [0] + [p[2] / p[3] for p in pts], marker="o", label=label)
    right.set_xlabel("drop-sobs rate (per report)")
    right.set_ylabel("SOC per run")
    right.set_title("collisions with static obstacles")
    right.legend()
    n = series["none"][0][3] if series["none"] else 0
    fig.suptitle(f"proposed, the paper's experiments 1-4, {n // 4} seeds each")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
