#!/usr/bin/python3
"""A PNG comparing the approaches of a runs.csv: ARL (with the lower bound), LLR, collisions, completion
and T (log scale) per experiment, means over the seeds with their standard deviation.

Usage: MPLBACKEND=Agg /usr/bin/python3 bench/plot_results.py out/paper-all/runs.csv docs/results.png
"""
import csv
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, png):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    # The approaches in the order the runs came (swarmgrid runs them in its registry's order).
    approaches = list(dict.fromkeys(r["approach"] for r in rows))
    experiments = sorted({r["experiment"] for r in rows})
    panels = [("arl", "ARL (moves)"), ("llr", "LLR (moves)"), ("nc", "NC (collisions, total)"),
              ("completion", "completion"), ("t_ms", "T (ms, log scale)")]
    fig, axes = plt.subplots(1, len(panels), figsize=(22, 4.5))
    width = 0.8 / len(approaches)
    for ax, (key, title) in zip(axes, panels):
        for k, a in enumerate(approaches):
            means, sds = [], []
            for e in experiments:
                vals = [float(r[key]) for r in rows if r["approach"] == a and r["experiment"] == e]
                if key == "nc":
                    means.append(sum(vals))
                    sds.append(0)
                else:
                    means.append(statistics.mean(vals) if vals else 0)
                    sds.append(statistics.stdev(vals) if len(vals) > 1 else 0)
            xs = [i + (k - (len(approaches) - 1) / 2) * width for i in range(len(experiments))]
            ax.bar(xs, means, width, yerr=sds, capsize=2, label=a)
        if key in ("arl", "llr"):
            bound = "lb_" + key
            # The bound over every drone: from runs in which every drone arrived (the baselines' bounds are
            # over their survivors only, and differ from run to run).
            lbs = []
            for e in experiments:
                full = [float(r[bound]) for r in rows if r["experiment"] == e and float(r["completion"]) == 1.0]
                some = full or [float(r[bound]) for r in rows if r["experiment"] == e]
                lbs.append(statistics.mean(some))
            ax.scatter(range(len(experiments)), lbs, marker="_", s=400, color="black", zorder=3,
                       label="lower bound (all drones)")
        if key == "t_ms":
            ax.set_yscale("log")
        else:
            ax.set_ylim(bottom=0, top=None if ax.get_ylim()[1] > 0.5 else 1)
        ax.set_xticks(range(len(experiments)))
        ax.set_xticklabels([f"exp. {e}" for e in experiments])
        ax.set_title(title)
    axes[0].legend()
    fig.suptitle(f"{path}: means over the seeds, ± one standard deviation")
    fig.tight_layout()
    fig.savefig(png, dpi=100)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_results.py runs.csv out.png")
    main(sys.argv[1], sys.argv[2])
