#!/usr/bin/python3
"""The replay page in a real browser (label browser): headless Chromium (SwiftShader's WebGL) loads pages that
`swarmgrid view` wrote from real recordings and reports, from the page's own drawn state (#check=...), what it
drew at chosen ticks; this test compares that with the recordings:

- experiment 4: the drones, birds and obstacles drawn at three ticks, and where two chosen drones are drawn
  and in which state, against the recording's lines; a screenshot that is not blank (pixel statistics);
- experiment 3 without the lock table: a tick with a collision shows the collision marker;
- a MAPF result file (our PIBT on MovingAI's room-64-64-8, 100 agents): the agents and the map's blocked
  cells drawn at three timesteps, two agents where the file puts them; the same file with two agents put
  in one cell shows the collision marker at that timestep;
- a swarm of 10^4 drones (12,000 entities): everything drawn, and the frame time (printed, as docs/viewer.md reports it;
  never asserted).

Skipped (exit 77) with a message where chromium is missing: scripts/install-deps.sh installs it.
Usage: viewer_test.py path/to/swarmgrid
       viewer_test.py path/to/swarmgrid --layers   the 10^4-drone page's frame time, whole and layer by layer
"""
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
         "--allow-file-access-from-files", "--hide-scrollbars", "--window-size=1000,700"]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode not in (0, 3):
        sys.exit(f"{' '.join(map(str, cmd))}: exit {done.returncode}\n{done.stderr}")
    return done


def browse(page, fragment, work, extra):
    profile = tempfile.mkdtemp(dir=work)
    cmd = [CHROMIUM] + FLAGS + [f"--user-data-dir={profile}"] + extra + [f"file://{page}#{fragment}"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def page_state(page, fragment, work):
    done = browse(page, fragment, work, ["--dump-dom"])
    m = re.search(r'<pre id="check">([^<]*)</pre>', done.stdout)
    if not m or not m.group(1):
        sys.exit(f"{page}: the page reported nothing\n{done.stderr[-2000:]}")
    return json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))


def recording(path):
    lines = [json.loads(l) for l in Path(path).read_text().splitlines() if l]
    return lines[0], lines[1:]


def parse_cells(text):
    return [[int(v) for v in c.split(",")] + [0] * (3 - len(c.split(","))) for c in re.findall(r"\(([^)]*)\)", text)]


def mapf_result(path):
    fields, steps = {}, []
    lines = Path(path).read_text().splitlines()
    for i, line in enumerate(lines):
        key, _, value = line.partition("=")
        fields[key] = value
        if key == "solution":
            steps = [parse_cells(l.split(":", 1)[1]) for l in lines[i + 1:] if l]
            break
    return fields, steps


def inside(cell, zone):
    return all(0 <= cell[k] < zone[k] for k in range(3))


def compare(name, page, rec, indices, chosen, work):
    header, ticks = recording(rec)
    state = page_state(page, "check=" + ",".join(map(str, indices)) + "&drones=" + ",".join(map(str, chosen)) + "&frames=20", work)
    for entry, index in zip(state["ticks"], indices):
        line = ticks[index]
        drones = sum(1 for d in line["drones"] if d is not None)
        birds = sum(1 for b in line["birds"] if inside(b["at"], header["zone"]))
        check(entry["tick"] == line["tick"], f"{name}: tick index {index} is tick {line['tick']}")
        check(entry["drones"] == drones, f"{name}, tick {line['tick']}: {entry['drones']} drones drawn, {drones} flying")
        check(entry["birds"] == birds, f"{name}, tick {line['tick']}: {entry['birds']} birds drawn, {birds} in the zone")
        check(entry["statics"] == len(header["static_obstacles"]), f"{name}: {entry['statics']} static obstacles drawn")
        for d, at, st in zip(chosen, entry["positions"], entry["states"]):
            check(at == line["drones"][d], f"{name}, tick {line['tick']}: drone {d} drawn at {at}, recorded at {line['drones'][d]}")
            check(st == line["states"][d], f"{name}, tick {line['tick']}: drone {d} drawn {st}, recorded {line['states'][d]}")
    return state


def main():
    if CHROMIUM is None:
        print("SKIP: chromium is not installed (scripts/install-deps.sh installs it)")
        sys.exit(77)
    swarmgrid = os.path.abspath(sys.argv[1])
    work = tempfile.mkdtemp()
    try:
        # Experiment 4: what is drawn, where two drones are, and a screenshot that is not blank.
        rec, page = f"{work}/e4.jsonl", f"{work}/e4.html"
        run([swarmgrid, "run", "--experiment", "4", "--seed", "1", "--trajectories", rec])
        run([swarmgrid, "view", rec, "-o", page])
        small = compare("experiment 4", page, rec, [0, 10, 30], [0, 5], work)
        print(f"frame time with {small['entities']} entities: {small['frame_ms']:.1f} ms ({small['gl']}, SwiftShader, 1000 x 700)")
        shot = f"{work}/e4.png"
        browse(page, "tick=20", work, [f"--screenshot={shot}"])
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image as mpimg
        pixels = mpimg.imread(shot)[:, :, :3]
        background = pixels[5, pixels.shape[1] // 2]
        drawn = (abs(pixels - background).sum(axis=2) > 0.1).mean()
        check(drawn > 0.05 and pixels.std() > 0.05, f"the screenshot is not blank: {100 * drawn:.1f} % of its pixels drawn, sd {pixels.std():.3f}")

        # Without the lock table drones collide: the tick of the first collision shows the marker.
        rec, page = f"{work}/nolocks.jsonl", f"{work}/nolocks.html"
        run([swarmgrid, "run", "--experiment", "3", "--seed", "1", "--no-locks", "--fail-on-collision", "none", "--trajectories", rec])
        report = subprocess.run([swarmgrid, "validate", rec], capture_output=True, text=True).stdout
        m = re.search(r":(\d+): drones \d+ and \d+ share a cell", report)
        check(m is not None, "the run without locks has a collision to show")
        if m:
            index = int(m.group(1)) - 2  # line 1 is the header
            run([swarmgrid, "view", rec, "-o", page])
            state = page_state(page, f"check={index}", work)
            check(state["ticks"][0]["collisions"] > 0, f"tick index {index}: {state['ticks'][0]['collisions']} collision markers drawn")

        # A MAPF result file, seen from above: the agents and the blocked cells, two agents' cells.
        data = Path(__file__).resolve().parent.parent / "data" / "movingai"
        result, page = f"{work}/room.txt", f"{work}/room.html"
        run([swarmgrid, "run", "--map", data / "room-64-64-8.map", "--scen", data / "room-64-64-8-random-1.scen", "--agents", "100",
             "--approach", "pibt", "--known-map", "--result", result])
        run([swarmgrid, "view", result, "-o", page, "--map", data / "room-64-64-8.map"])
        fields, steps = mapf_result(result)
        blocked = sum(row.count("@") + row.count("T") + row.count("O") + row.count("W")
                      for row in (data / "room-64-64-8.map").read_text().splitlines()[4:])
        goals = parse_cells(fields["goals"])
        indices, chosen = [0, 30, len(steps) - 1], [0, 7]
        state = page_state(page, "check=" + ",".join(map(str, indices)) + "&drones=0,7&frames=5", work)
        for entry, t in zip(state["ticks"], indices):
            check(entry["tick"] == t and entry["drones"] == len(steps[t]), f"room result, timestep {t}: {entry['drones']} agents drawn of {len(steps[t])}")
            check(entry["statics"] == blocked, f"room result: {entry['statics']} blocked cells drawn, the map has {blocked}")
            for a, at, st in zip(chosen, entry["positions"], entry["states"]):
                check(at == steps[t][a], f"room result, timestep {t}: agent {a} drawn at {at}, the file has {steps[t][a]}")
                check((st == "a") == (steps[t][a] == goals[a]), f"room result, timestep {t}: agent {a} drawn {st}, at its goal: {steps[t][a] == goals[a]}")
        # Two agents in one cell at timestep 5: the marker.
        lines = Path(result).read_text().splitlines()
        at5 = lines.index("solution=") + 6
        cells = re.findall(r"\([^)]*\)", lines[at5].split(":", 1)[1])
        cells[1] = cells[0]
        lines[at5] = "5:" + ",".join(cells)
        Path(f"{work}/conflict.txt").write_text("\n".join(lines) + "\n")
        run([swarmgrid, "view", f"{work}/conflict.txt", "-o", page, "--map", data / "room-64-64-8.map"])
        state = page_state(page, "check=4,5", work)
        check(state["ticks"][0]["collisions"] == 0 and state["ticks"][1]["collisions"] == 1,
              f"a vertex conflict at timestep 5: {state['ticks'][0]['collisions']} and {state['ticks'][1]['collisions']} markers at timesteps 4 and 5")

        # 10^4 drones (12,000 entities): all drawn; the frame time.
        rec, page = big_page(swarmgrid, work)
        state = compare("10^4 drones", page, rec, [5], [0, 4321], work)
        print(f"frame time with {state['entities']} entities: {state['frame_ms']:.1f} ms ({state['gl']}, SwiftShader, 1000 x 700)")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")


LAYERS = ["zone", "statics", "drones", "birds", "destinations", "trails", "events"]


def layers(swarmgrid):
    """--layers: the 10^4-drone page's frame time whole, with nothing drawn, and each layer alone."""
    work = tempfile.mkdtemp()
    try:
        _, page = big_page(swarmgrid, work)
        for keep in ["all", "none"] + LAYERS:
            hide = [] if keep == "all" else [l for l in LAYERS if l != keep]
            times = [page_state(page, "check=5&frames=30&hide=" + ",".join(hide), work)["frame_ms"] for _ in range(3)]
            print(f"{keep:13} " + ", ".join(f"{t:.1f}" for t in times) + " ms per frame")
    finally:
        shutil.rmtree(work, ignore_errors=True)


def big_page(swarmgrid, work):
    """A recording of 10^4 drones, 500 birds and 1,500 static obstacles, and its page."""
    rng = random.Random(7)
    side, height = 40, 20
    cells = [(x, y, z) for x in range(side) for y in range(side) for z in range(height)]
    rng.shuffle(cells)
    n, statics = 10000, 1500
    starts, goals, blocked = cells[:n], cells[n:2 * n], cells[2 * n:2 * n + statics]
    scenario = {"name": "ten thousand", "zone": [side, side, height], "seed": 7, "max_ticks": 12,
                "drones": [{"start": list(s), "destination": list(g)} for s, g in zip(starts, goals)],
                "static_obstacles": [list(c) for c in blocked], "moving_obstacles": {"count": 500, "move_every": 2}}
    Path(f"{work}/big.json").write_text(json.dumps(scenario))
    rec, page = f"{work}/big.jsonl", f"{work}/big.html"
    run([swarmgrid, "run", "--scenario", f"{work}/big.json", "--trajectories", rec, "--fail-on-collision", "none"])
    run([swarmgrid, "view", rec, "-o", page])
    return rec, page


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[2] == "--layers":
        if CHROMIUM is None:
            sys.exit("chromium is not installed (scripts/install-deps.sh installs it)")
        layers(os.path.abspath(sys.argv[1]))
    else:
        main()
