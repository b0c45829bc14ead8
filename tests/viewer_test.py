#!/usr/bin/python3
"""The replay page in a real browser (label browser): headless Chromium (SwiftShader's WebGL) loads pages that
`swarmgrid view` wrote from real recordings and reports, from the page's own drawn state (#check=...), what it
drew at chosen ticks; this test compares that with the recordings:

- experiment 4: the drones, birds and obstacles drawn at three ticks, and where two chosen drones are drawn
  and in which state, against the recording's lines; a screenshot that is not blank (pixel statistics);
- experiment 3 without the lock table: a tick with a collision shows the collision marker;
- a swarm of 10^4 drones (12,000 entities): everything drawn, and the frame time (printed, as docs/viewer.md reports it;
  never asserted).

Skipped (exit 77) with a message where chromium is missing: scripts/install-deps.sh installs it.
Usage: viewer_test.py path/to/swarmgrid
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

        # 10^4 drones (12,000 entities): all drawn; the frame time.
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
        state = compare("10^4 drones", page, rec, [5], [0, 4321], work)
        print(f"frame time with {state['entities']} entities: {state['frame_ms']:.1f} ms ({state['gl']}, SwiftShader, 1000 x 700)")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")


if __name__ == "__main__":
    main()
