#!/usr/bin/python3
"""A scenario file beyond the paper's sizes: a cubic zone, unique random starts, destinations and static
obstacles (none on another), and birds drawn by the World from the seed.

Usage: /usr/bin/python3 bench/make_scale_scenario.py SIDE DRONES STATICS BIRDS SEED > scenario.json
e.g.   /usr/bin/python3 bench/make_scale_scenario.py 60 4000 2000 1000 3 > out/scale4000.json
"""
import json
import random
import sys


def main(side, drones, statics, birds, seed):
    rng = random.Random(seed)
    if drones * 2 + statics > side ** 3:
        sys.exit(f"{drones} drones and {statics} obstacles do not fit {side}^3 cells")
    used = set()

    def draw():
        while True:
            c = (rng.randrange(side), rng.randrange(side), rng.randrange(side))
            if c not in used:
                used.add(c)
                return list(c)

    obstacles = [draw() for _ in range(statics)]
    starts = [draw() for _ in range(drones)]
    destinations = [draw() for _ in range(drones)]
    json.dump({"name": f"scale{drones}", "zone": [side, side, side],
               "drones": [{"start": s, "destination": d} for s, d in zip(starts, destinations)],
               "static_obstacles": obstacles, "moving_obstacles": {"count": birds, "move_every": 5},
               "seed": seed, "max_ticks": 2000}, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(*(int(a) for a in sys.argv[1:]))
