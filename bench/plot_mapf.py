#!/usr/bin/env python3
"""The plot of docs/mapf.md from bench/mapf_sweep.py's mapf.csv: per map, the success rate and the sum of
costs over its lower bound (solved instances) against the agents, one line per approach and map knowledge.

  MPLBACKEND=Agg /usr/bin/python3 bench/plot_mapf.py out/mapf/mapf.csv docs/mapf.png
"""
import csv
import sys

import matplotlib.pyplot as plt


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    maps = sorted({r["map"] for r in rows})
    series = sorted({(r["approach"], r["knowledge"]) for r in rows})
    fig, axes = plt.subplots(2, len(maps), figsize=(4 * len(maps), 6.5), squeeze=False)
    for col, m in enumerate(maps):
        for approach, knowledge in series:
            pts = {}
            for r in rows:
                if r["map"] == m and r["approach"] == approach and r["knowledge"] == knowledge:
                    pts.setdefault(int(r["agents"]), []).append(r)
            if not pts:
                continue
            xs = sorted(pts)
            success = [sum(int(r["solved"]) for r in pts[x]) / len(pts[x]) for x in xs]
            soc = []
            for x in xs:
                solved = [int(r["soc"]) / int(r["lb_soc"]) for r in pts[x] if int(r["solved"])]
                soc.append(sum(solved) / len(solved) if solved else float("nan"))
            style = "-" if knowledge == "online" else "--"
            label = f"{approach} ({'map known' if knowledge == 'known' else 'online'})"
            axes[0][col].plot(xs, success, style, marker="o", label=label)
            axes[1][col].plot(xs, soc, style, marker="o", label=label)
        axes[0][col].set_title(m)
        axes[0][col].set_ylim(-0.05, 1.05)
        axes[0][col].set_ylabel("success rate")
        axes[1][col].set_ylabel("sum of costs / lower bound")
        axes[1][col].set_xlabel("agents")
        ticks = sorted({int(r["agents"]) for r in rows if r["map"] == m})
        for ax in (axes[0][col], axes[1][col]):
            ax.set_xscale("log")
            ax.set_xticks(ticks)
            ax.set_xticklabels([str(t) for t in ticks])
            ax.minorticks_off()
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
