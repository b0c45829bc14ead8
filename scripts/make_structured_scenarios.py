#!/usr/bin/env python3
"""Writes the structured scenarios of scenarios/ (a wall with gaps, a corridor, rooms with doors): missions
whose shortest routes need a detour, which the paper's random instances never do. Deterministic: the same
files every time (python3 scripts/make_structured_scenarios.py scenarios/)."""
import json
import random
import sys
from pathlib import Path


def scenario(name, zone, walls, starts, destinations, birds, max_ticks):
    return {
        "name": name,
        "zone": list(zone),
        "drones": [{"start": list(s), "destination": list(d)} for s, d in zip(starts, destinations)],
        "static_obstacles": [list(c) for c in sorted(walls)],
        "moving_obstacles": {"count": birds, "move_every": 5},
        "seed": 1,
        "max_ticks": max_ticks,
    }


def free_cells(zone, walls, pred):
    X, Y, Z = zone
    return [(x, y, z) for z in range(Z) for y in range(Y) for x in range(X) if (x, y, z) not in walls and pred(x, y, z)]


def pick(rng, cells, n):
    return rng.sample(cells, n)


def crossing(seed, zone, walls, west_of, east_of, n):
    """n drones each way between the cells with x < west_of and those with x > east_of: starts and
    destinations (the westerners' destinations in the east, the easterners' in the west)."""
    rng = random.Random(seed)
    west = free_cells(zone, walls, lambda x, y, z: x < west_of)
    east = free_cells(zone, walls, lambda x, y, z: x > east_of)
    ws, wd = pick(rng, west, n), pick(rng, west, n)
    es, ed = pick(rng, east, n), pick(rng, east, n)
    return ws + es, ed + wd


def wall_with_gaps():
    # 20 x 20 x 6, split at x = 10 by a wall with three one-cell gaps; 40 drones cross it, 20 each way.
    zone = (20, 20, 6)
    gaps = {(10, 3, 1), (10, 10, 4), (10, 16, 2)}
    walls = {(10, y, z) for y in range(20) for z in range(6)} - gaps
    starts, destinations = crossing(1, zone, walls, 8, 12, 20)
    return scenario("a wall with three gaps", zone, walls, starts, destinations, 4, 3000)


def corridor():
    # 31 x 9 x 3: two halls joined by a corridor two cells wide and high (x = 10..20, y = 4..5, z = 0..1);
    # 16 drones cross, 8 each way. No birds: a bird in a corridor this narrow cannot always be evaded.
    zone = (31, 9, 3)
    bore = {(x, y, z) for x in range(10, 21) for y in (4, 5) for z in (0, 1)}
    walls = {(x, y, z) for x in range(10, 21) for y in range(9) for z in range(3)} - bore
    starts, destinations = crossing(2, zone, walls, 8, 22, 8)
    return scenario("two halls and a corridor", zone, walls, starts, destinations, 0, 3000)


def rooms():
    # 25 x 25 x 4: four rooms (walls at x = 12 and y = 12, floor to ceiling) with a door of one cell, two
    # high, in each wall; 32 drones, each to the room across the diagonal.
    zone = (25, 25, 4)
    walls = {(12, y, z) for y in range(25) for z in range(4)} | {(x, 12, z) for x in range(25) for z in range(4)}
    doors = {(12, 5, 0), (12, 5, 1), (12, 19, 0), (12, 19, 1), (5, 12, 0), (5, 12, 1), (19, 12, 0), (19, 12, 1)}
    walls -= doors
    rng = random.Random(3)
    room = [
        free_cells(zone, walls, lambda x, y, z: x < 11 and y < 11),
        free_cells(zone, walls, lambda x, y, z: x > 13 and y < 11),
        free_cells(zone, walls, lambda x, y, z: x < 11 and y > 13),
        free_cells(zone, walls, lambda x, y, z: x > 13 and y > 13),
    ]
    starts, destinations = [], []
    for r in range(4):
        starts += pick(rng, room[r], 8)
    across = [pick(rng, room[3 - r], 8) for r in range(4)]
    for r in range(4):
        destinations += across[r]
    return scenario("four rooms with doors", zone, walls, starts, destinations, 4, 3000)


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "scenarios")
    out.mkdir(parents=True, exist_ok=True)
    for file, s in (("wall-gaps.json", wall_with_gaps()), ("corridor.json", corridor()), ("rooms.json", rooms())):
        (out / file).write_text(json.dumps(s, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main()
