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


def panel(ax, series, curves, column, xlabel, ylabel, title):
    """One curve per (fault, label): `column` per run against the rate, from (0, 0)."""
    for fault, label in curves:
        pts = sorted(series[fault])
        ax.plot([0] + [p[0] for p in pts], [0] + [p[1][column] / p[2] for p in pts], marker="o", label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    series = defaultdict(list)
    for r in rows:
        series[r["fault"]].append((float(r["rate"]), {"moc": int(r["moc"]), "soc": int(r["soc"])}, int(r["runs"])))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    panel(left, series, [(f, f) for f in ["drop-mobs", "drop-loc", "delay-loc", "reorder", "noise"]], "moc",
          "fault rate (per event per tick)", "MOC per run", "collisions with birds (U2UC = 0 throughout)")
    panel(right, series, [("drop-sobs", "re-reported until known"), ("drop-sobs (reported once)", "reported once (--no-rereport)")], "soc",
          "drop-sobs rate (per report)", "SOC per run", "collisions with static obstacles")
    n = series["none"][0][2] if series["none"] else 0
    fig.suptitle(f"proposed, the paper's experiments 1-4, {n // 4} seeds each")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
