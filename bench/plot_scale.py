#!/usr/bin/python3
"""A PNG of a `swarmgrid scale` run: drone-ticks/s against drones (log-log), one line per thread count,
with the raw CAS rate's scaling beside it; and each thread count's speedup over one thread, run and raw
CAS, against drones.

Usage: /usr/bin/python3 bench/plot_scale.py out/scale/scale.csv docs/scaling.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, png):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no cases")
    threads = sorted({int(r["threads"]) for r in rows})
    fig, (rate, speed) = plt.subplots(1, 2, figsize=(12, 4.5))
    for t in threads:
        mine = sorted((int(r["drones"]), r) for r in rows if int(r["threads"]) == t)
        xs = [d for d, _ in mine]
        rate.plot(xs, [float(r["drone_ticks_per_s"]) for _, r in mine], marker="o", label=f"{t} thread{'s' if t > 1 else ''}")
        if t > 1:
            speed.plot(xs, [float(r["speedup"]) for _, r in mine], marker="o", label=f"run, {t} threads")
            speed.plot(xs, [float(r["cas_speedup"]) for _, r in mine], marker="x", linestyle="--", label=f"raw CAS, {t} threads")
    rate.set_xscale("log")
    rate.set_yscale("log")
    rate.set_xlabel("drones")
    rate.set_ylabel("drone-ticks per second")
    rate.axhline(1e6, color="grey", linewidth=0.8, linestyle=":")
    rate.set_title("throughput, every phase on (lifelong workload)")
    rate.legend()
    speed.set_xscale("log")
    speed.set_xlabel("drones")
    speed.set_ylabel("speedup over 1 thread")
    speed.axhline(1.8, color="grey", linewidth=0.8, linestyle=":")
    speed.set_title("scaling: the run and the lock table's raw CAS")
    speed.legend()
    r0 = rows[0]
    fig.suptitle(f"swarmgrid scale {r0['version']}: {r0['cpu']}, scan kernel {r0['scan_kernel']}, {r0['mode']} mode, seed {r0['seed']}")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
