#!/usr/bin/env python3
"""The MovingAI sweep of docs/mapf.md: `swarmgrid run --map --scen --agents N [--known-map] --result` for
every map, agent count, scenario, approach and map knowledge asked for, each run's MAPF result file read
back for its figures. Writes OUT/mapf.csv (one row a run) and prints the table of docs/mapf.md (per map,
agents, approach and knowledge: success rate, sum of costs / lower bound and makespan / lower bound over
the solved instances, time per step).

  /usr/bin/python3 bench/mapf_sweep.py build/release/app/swarmgrid data/movingai out/mapf \\
      [--maps random-32-32-20,...] [--agents 50,100,...] [--scens 1,2,3,4,5] [--approaches guided,pibt,proposed]
"""
import argparse
import csv
import subprocess
import sys
from pathlib import Path

MAPS = ["random-32-32-20", "room-64-64-8", "maze-32-32-2", "warehouse-10-20-10-2-1"]


def free_cells(map_path):
    rows = map_path.read_text().splitlines()[4:]
    return sum(c in ".GS" for row in rows for c in row)


def read_result(path):
    fields = {}
    for line in path.read_text().splitlines():
        if line.startswith("solution="):
            break
        key, _, value = line.partition("=")
        fields[key] = value
    return fields


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("swarmgrid")
    ap.add_argument("data")
    ap.add_argument("out")
    ap.add_argument("--maps", default=",".join(MAPS))
    ap.add_argument("--agents", default="50,100,200,400,1000")
    ap.add_argument("--scens", default="1,2,3,4,5")
    ap.add_argument("--approaches", default="guided,pibt,proposed")
    ap.add_argument("--knowledge", default="online,known")
    a = ap.parse_args()
    data, out = Path(a.data), Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for m in a.maps.split(","):
        room = free_cells(data / f"{m}.map")
        for n in map(int, a.agents.split(",")):
            if n > room // 4:  # where the map has room: at most a quarter of its free cells
                continue
            for scen in a.scens.split(","):
                for approach in a.approaches.split(","):
                    for knowledge in a.knowledge.split(","):
                        result = out / f"{m}-{scen}-{n}-{approach}-{knowledge}.txt"
                        cmd = [a.swarmgrid, "run", "--map", str(data / f"{m}.map"), "--scen", str(data / f"{m}-random-{scen}.scen"),
                               "--agents", str(n), "--approach", approach, "--result", str(result), "--fail-on-collision", "none"]
                        if knowledge == "known":
                            cmd.append("--known-map")
                        p = subprocess.run(cmd, capture_output=True, text=True)
                        if p.returncode != 0:
                            sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stderr}")
                        f = read_result(result)
                        steps = max(1, int(f["makespan"]))
                        rows.append({"map": m, "agents": n, "scen": scen, "approach": approach, "knowledge": knowledge,
                                     "solved": int(f["solved"]), "soc": int(f["soc"]), "lb_soc": int(f["lb_soc"]),
                                     "makespan": int(f["makespan"]), "lb_makespan": int(f["lb_makespan"]),
                                     "comp_time_ms": int(f["comp_time"]), "ms_per_step": int(f["comp_time"]) / steps})
                        print(f"{m} x{n} scen {scen} {approach} {knowledge}: solved {f['solved']} soc {f['soc']} / {f['lb_soc']}",
                              file=sys.stderr)
    with open(out / "mapf.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print_table(rows)


def print_table(rows):
    groups = {}
    for r in rows:
        groups.setdefault((r["map"], r["agents"], r["approach"], r["knowledge"]), []).append(r)
    print("| map | agents | approach | map known | instances | success | SOC / LB (solved) | makespan / LB (solved) | ms per step |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (m, n, approach, knowledge), g in groups.items():
        solved = [r for r in g if r["solved"]]
        soc = sum(r["soc"] / r["lb_soc"] for r in solved) / len(solved) if solved else float("nan")
        mk = sum(r["makespan"] / r["lb_makespan"] for r in solved) / len(solved) if solved else float("nan")
        ms = sum(r["ms_per_step"] for r in g) / len(g)
        print(f"| {m} | {n} | {approach} | {'yes' if knowledge == 'known' else 'no'} | {len(g)} | {len(solved) / len(g):.2f} | "
              f"{soc:.2f} | {mk:.2f} | {ms:.3f} |")


if __name__ == "__main__":
    main()
