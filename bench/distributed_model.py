#!/usr/bin/python3
"""The distributed runtime on paper (docs/distributed.md): what N drones need, from measured inputs.

Inputs, measured on this machine:
  SCALE_JSON  a `swarmgrid scale` run holding the 10^6-drone cases on 1 and 2 threads (their per-core rate,
              bytes per drone, the zone's density of drones and of the tick's events)
  BENCH_TXT   the output of `mpirun -np 2 bench_lock_exchange` (the grant exchange's cost per round and per
              operation)
For N drones at the same density (default 10^8), the paper's interval of 50 ms a tick, and C cores a
rank, it prints the cells and whether their indices fit 32 bits, the cores and ranks the measured rate
needs, the memory a rank holds, and for slabs of z and for cubic boxes the halo's planes against a rank's
own, the halo's bytes per tick and link, and the lock operations that cross a rank's border.

Usage: /usr/bin/python3 bench/distributed_model.py SCALE_JSON BENCH_TXT [--drones N] [--cores-per-rank C]
"""
import argparse
import json
import re

INTERVAL_S = 0.05  # the paper's tick
EVENT_BYTES = 32   # cep::Event
HALO_PLANES = 2    # the paper's queries reach 2 cells (cep/shards.hpp)
# A shard's zone starts on the stage's grid of 4-plane blocks (cep/shards.hpp), so its halo reaches 2 planes
# up and 2 to 5 down (3.5 on average): a face carries 2 planes of events one way and 3.5 the other
# (bench_halo_exchange measures it: 4 planes below a cut at plane 64 or 128).
HALO_BELOW = HALO_PLANES + 1.5
HALO_FACE = (HALO_PLANES + HALO_BELOW) / 2  # per face and direction, on average
GRANT_BYTES = 16   # an operation and its grant (GrantExchange, measured)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scale_json")
    ap.add_argument("bench_txt")
    ap.add_argument("--drones", type=float, default=1e8)
    ap.add_argument("--cores-per-rank", type=int, default=16)
    a = ap.parse_args()
    cases = {c["threads"]: c for c in json.load(open(a.scale_json))["cases"] if c["drones"] == 1000000}
    one, two = cases[1], cases[2]
    cells_per_drone = one["cells"] / one["drones"]
    events_per_cell_tick = one["stage"]["events"] / one["ticks"] / one["cells"]
    drones_per_cell = one["drones"] / one["cells"]
    rate_core = two["drone_ticks_per_s"] / 2  # per core, on two threads (the slower of the two per core)
    rows = [line.split() for line in open(a.bench_txt) if re.match(r"\s*\d+\s+[\d.]+\s+[\d.]+\s", line)]
    grant_round_us = float(rows[0][3])          # one drone: the exchange's two rounds
    grant_op_us = float(rows[-1][4])            # the most drones: the cost per operation
    n, c = a.drones, a.cores_per_rank
    cells = n * cells_per_drone
    side = cells ** (1 / 3)
    print(f"inputs: {one['drones']:.0f} drones in {one['cells']:.0f} cells ({one['zone']}), {events_per_cell_tick:.4f} events a cell a tick,")
    print(f"        {rate_core:,.0f} drone-ticks/s a core (2 threads), {one['bytes_per_drone']:,.0f} bytes a drone (peak RSS, 1 thread),")
    print(f"        grant exchange {grant_round_us:.1f} us a round alone, {grant_op_us:.3f} us an operation in bulk (2 ranks, loopback)")
    print(f"{n:.0e} drones at that density: {cells:.3e} cells, a cube of side {side:,.0f}; cell indices "
          f"{'need more than 32 bits' if cells >= 2 ** 32 else 'fit 32 bits'} (2^32 = {2 ** 32:.3e})")
    cores = n / (rate_core * INTERVAL_S)
    ranks = cores / c
    per_rank = n / ranks
    print(f"cores for a tick in {INTERVAL_S * 1000:.0f} ms: {cores:,.0f}; at {c} a rank, {ranks:,.0f} ranks of {per_rank:,.0f} drones, "
          f"{per_rank * one['bytes_per_drone'] / 2 ** 30:.2f} GiB each")
    slab = side / ranks
    halo_planes = HALO_PLANES + HALO_BELOW
    print(f"slabs of z: {slab:.1f} planes a rank, a halo of {halo_planes:.1f} more ({halo_planes / slab:.0%} of its own: the stage's work done again)"
          + ("; fewer planes than the halo: slabs cannot hold it" if slab < halo_planes else ""))
    box = side / ranks ** (1 / 3)
    halo = ((box + halo_planes) ** 3 - box ** 3) / box ** 3
    face_cells = box * box
    halo_bytes = face_cells * HALO_FACE * events_per_cell_tick * EVENT_BYTES
    crossing = face_cells * drones_per_cell / 6  # drones on a face plane stepping across it, one in six
    print(f"cubic boxes: side {box:,.0f}, a halo of {halo:.1%} of its cells; per face and tick {halo_bytes / 1024:,.0f} KiB of events "
          f"({halo_bytes / INTERVAL_S / 2 ** 20:,.1f} MiB/s each way), ~{crossing:,.0f} lock operations across it "
          f"({crossing * GRANT_BYTES / 1024:,.1f} KiB, {2 * grant_round_us + crossing * grant_op_us:,.0f} us of exchange at the loopback's cost)")


if __name__ == "__main__":
    main()
