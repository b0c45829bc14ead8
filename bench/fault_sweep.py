#!/usr/bin/env python3
"""The fault sweep of docs/reliability.md: the paper's four experiments flown by `proposed` under each
injected fault (`swarmgrid run --experiment E --fault KIND=RATE`) at each rate, seeds S..S+N-1, and once more
with --no-rereport for the lost obstacle reports; then slow-worker in concurrent mode on the wall clock
(--mode concurrent --real-time, 2 seeds: each run takes its ticks' 50 ms). Writes OUT/faults.csv (one row per fault, rate and
variant: the sums over experiments and seeds) and prints the table of docs/reliability.md.

  /usr/bin/python3 bench/fault_sweep.py build/release/app/swarmgrid out/faults [--seeds 10] [--rates 0.05,0.1,0.3,0.5]
"""
import argparse
import csv
import subprocess
import sys
import tempfile
from pathlib import Path

FAULTS = ["drop-loc", "delay-loc", "dup-loc", "reorder", "drop-sobs", "drop-mobs", "noise", "stall", "fail"]
# A drone dies at the fault's rate per tick: rates a tenth of the others keep most of the swarm alive.
SCALE = {"fail": 0.1}
SUMMED = ["drones", "arrived", "failed", "nc", "u2uc", "soc", "moc", "soc_known", "lock_violations", "injected", "refused",
          "late", "duplicates", "out_of_range", "ticks", "overruns"]


def fly(swarmgrid, experiment, seed, seeds, extra):
    with tempfile.TemporaryDirectory() as out:
        cmd = [swarmgrid, "run", "--experiment", str(experiment), "--seed", str(seed), "--seeds", str(seeds),
               "--fail-on-collision", "none", "--out", out] + extra
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"{' '.join(cmd)}: exit {done.returncode}\n{done.stderr}")
        with open(Path(out) / "runs.csv") as f:
            return list(csv.DictReader(f))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("swarmgrid")
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--rates", default="0.05,0.1,0.3,0.5")
    ap.add_argument("--faults", default=",".join(FAULTS), help="comma list, or none for the unfaulted runs alone")
    ap.add_argument("--slow-worker", type=float, default=0.1, help="its rate; 0 to leave it out")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [("none", 0.0, [], a.seeds)]
    for fault in [f for f in a.faults.split(",") if f and f != "none"]:  # "none": the unfaulted runs alone
        for rate in (float(r) for r in a.rates.split(",")):
            r = rate * SCALE.get(fault, 1.0)
            cases.append((fault, r, ["--fault", f"{fault}={r:g}"], a.seeds))
            if fault == "drop-sobs":
                cases.append((fault + " (reported once)", r, ["--fault", f"{fault}={r:g}", "--no-rereport"], a.seeds))
    if a.slow_worker > 0:
        cases.append(("slow-worker (concurrent, real time)", a.slow_worker,
                      ["--fault", f"slow-worker={a.slow_worker:g}", "--mode", "concurrent", "--real-time"], 2))
    rows = []
    for name, rate, extra, seeds in cases:
        sums = dict.fromkeys(SUMMED, 0)
        for e in range(1, 5):
            for run in fly(a.swarmgrid, e, a.seed, seeds, extra):
                for k in SUMMED:
                    sums[k] += int(run[k])
        alive = sums["drones"] - sums["failed"]
        rows.append({"fault": name, "rate": rate, "runs": 4 * seeds, **sums,
                     "completion_alive": round(sums["arrived"] / alive, 4) if alive else 0})
        print(f"{name} {rate:g}: NC {sums['nc']} (U2UC {sums['u2uc']}, SOC {sums['soc']}, MOC {sums['moc']})", file=sys.stderr)
    with open(out / "faults.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print("| fault | rate | runs | injected | U2UC | SOC (known) | MOC | lock violations | late | duplicates | out of range | overruns | completion (alive) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['fault']} | {r['rate']:g} | {r['runs']} | {r['injected']} | {r['u2uc']} | {r['soc']} ({r['soc_known']}) | {r['moc']} | "
              f"{r['lock_violations']} | {r['late']} | {r['duplicates']} | {r['out_of_range']} | {r['overruns']} | {r['completion_alive']:.3f} |")
    print(f"wrote {out / 'faults.csv'}", file=sys.stderr)


if __name__ == "__main__":
    main()
