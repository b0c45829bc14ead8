#!/usr/bin/env bash
# The command line's contract (label unit): bad input exits 2 with a message naming the option or the
# file and field and leaves no output behind; a baseline run writes its rows; collisions of the system
# under test exit 3 (and of any approach with --fail-on-collision any); a recording with problems exits 4.
# Usage: cli_test.sh [launcher ...] path/to/swarmgrid
set -uo pipefail
swarmgrid=("$@")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
expect() {  # expect NAME WANT_RC PATTERN -- command...
  local name=$1 want=$2 pattern=$3
  shift 4
  "$@" > "$work/out" 2> "$work/err"
  local rc=$?
  if [[ $rc -ne $want ]]; then
    echo "FAIL $name: exit $rc, expected $want"; cat "$work/err"; failures=$((failures + 1)); return
  fi
  if [[ -n $pattern ]] && ! grep -q -e "$pattern" "$work/out" "$work/err"; then
    echo "FAIL $name: no '$pattern' in the output"; cat "$work/out" "$work/err"; failures=$((failures + 1)); return
  fi
  echo "ok   $name"
}

expect bad_flag_value 2 "--rrtstar-iterations" -- "${swarmgrid[@]}" run --experiment 1 --rrtstar-iterations 0
expect seed_overflow 2 "the last seed would exceed 2^64 - 1" -- "${swarmgrid[@]}" run --experiment 1 --seed 18446744073709551615 --seeds 2
expect bad_fault_kind 2 "unknown fault 'gust'" -- "${swarmgrid[@]}" run --experiment 1 --fault gust=0.1
expect bad_fault_rate 2 "stall's rate '1.5' is not a number in \[0, 1\]" -- "${swarmgrid[@]}" scale --drones 1000 --fault stall=1.5
expect fault_refused 2 "pibt: --fault stall: the approach does not take it" -- "${swarmgrid[@]}" run --experiment 1 --approach pibt --fault stall=0.1 --out "$work/refused"
[[ -e $work/refused ]] && { echo "FAIL fault_refused: left $work/refused behind"; failures=$((failures + 1)); }
# A run under faults counts them in runs.csv, and the lock table still keeps the drones apart.
expect faults_counted 0 "" -- "${swarmgrid[@]}" run --experiment 3 --seeds 2 --fault drop-loc=0.2,stall=0.2 --fail-on-collision none --out "$work/faults"
python3 - "$work/faults/runs.csv" <<'PY' || failures=$((failures + 1))
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ok = len(rows) == 2 and all(r["faults"] == "drop-loc=0.2,stall=0.2" and int(r["injected"]) > 0 and r["u2uc"] == "0" for r in rows)
print("ok   faults_counted_in_csv" if ok else "FAIL faults_counted_in_csv: %s" % rows)
sys.exit(0 if ok else 1)
PY
expect scale_max_memory 2 "more than the 100 MiB allowed (--max-memory)" -- "${swarmgrid[@]}" scale --drones 100000 --max-memory 100 --ticks 2 --warmup 0 --out "$work/scale"
[[ -e $work/scale ]] && { echo "FAIL scale_max_memory: left $work/scale behind"; failures=$((failures + 1)); }
expect speeds_refused 2 "pibt: paper experiment 1 small: drones\[\].move_every" -- "${swarmgrid[@]}" run --experiment 1 --approach pibt --move-every 1,2
expect unknown_approach 2 "bogus" -- "${swarmgrid[@]}" experiment paper --approaches pso,bogus --out "$work/none"
[[ -e $work/none ]] && { echo "FAIL unknown_approach: left $work/none behind"; failures=$((failures + 1)); }

# `swarmgrid approaches` lists the registry: every name the command line accepts, with its own flags.
expect approaches_listed 0 "rrtstar-iterations" -- "${swarmgrid[@]}" approaches
for name in proposed guided pso ga rrt rrtstar pibt; do
  grep -q "^$name " "$work/out" || { echo "FAIL approaches_listed: $name missing"; failures=$((failures + 1)); }
done

cat > "$work/bad.json" <<'JSON'
{"zone": [6, 6, 3], "drones": [{"start": [0, 0, 0], "destination": [9, 0, 0]}]}
JSON
expect bad_scenario 2 "bad.json: drones\[0\].destination" -- "${swarmgrid[@]}" run --scenario "$work/bad.json" --out "$work/bad"
[[ -e $work/bad/runs.csv ]] && { echo "FAIL bad_scenario: left runs.csv behind"; failures=$((failures + 1)); }

expect baseline_rows 0 "" -- "${swarmgrid[@]}" run --experiment 1 --approach ga --out "$work/ga"
if ! head -1 "$work/ga/runs.csv" | grep -q "unplanned,replans" || ! grep -q "^ga,1,1," "$work/ga/runs.csv"; then
  echo "FAIL baseline_rows: runs.csv lacks the ga row or the baseline columns"; failures=$((failures + 1))
fi

# RRT on experiment 1, seed 1 collides (its drones fly blind): measured, not a failure by default.
expect baseline_collisions_measured 0 "rrt" -- "${swarmgrid[@]}" run --experiment 1 --approach rrt --trajectories "$work/rrt.jsonl"
# `swarmgrid view`: a page from the recording; without three.js a clear error and no page left behind.
expect view_page 0 "wrote $work/rrt.html" -- "${swarmgrid[@]}" view "$work/rrt.jsonl" -o "$work/rrt.html"
grep -q 'THREE.OrbitControls' "$work/rrt.html" || { echo "FAIL view_page: three.js not inlined"; failures=$((failures + 1)); }
expect view_without_three 2 "three.min.js: not found (three.js is Debian's libjs-three" -- "${swarmgrid[@]}" view "$work/rrt.jsonl" -o "$work/none.html" --three-dir "$work/nothing"
[[ -e $work/none.html ]] && { echo "FAIL view_without_three: left a page behind"; failures=$((failures + 1)); }
expect version 0 "swarmgrid 0.2.0" -- "${swarmgrid[@]}" --version
expect baseline_collisions_fail_on_any 3 "" -- "${swarmgrid[@]}" run --experiment 1 --approach rrt --fail-on-collision any
expect recording_with_collisions 4 "problem" -- "${swarmgrid[@]}" validate "$work/rrt.jsonl"

# MovingAI in and out: a run of a .map / .scen instance written as a MAPF result that `validate` accepts;
# a malformed map or scenario exits 2 naming the file, line (and column) and leaves no result behind.
data="$(cd "$(dirname "$0")/.." && pwd)/data/movingai"
expect mapf_result 0 "wrote" -- "${swarmgrid[@]}" run --map "$data/random-32-32-20.map" --scen "$data/random-32-32-20-random-2.scen" --agents 20 --approach guided --known-map --result "$work/mapf/r.txt"
grep -q '^solver=guided$' "$work/mapf/r.txt" && grep -q '^solution=$' "$work/mapf/r.txt" || { echo "FAIL mapf_result: not a result file"; failures=$((failures + 1)); }
expect mapf_result_valid 0 "0 problems" -- "${swarmgrid[@]}" validate "$work/mapf/r.txt" --map "$data/random-32-32-20.map"
sed 's/^1:(\([0-9]*\),/1:(9\1,/' "$work/mapf/r.txt" > "$work/mapf/bad.txt"
expect mapf_result_doctored 4 "jumps" -- "${swarmgrid[@]}" validate "$work/mapf/bad.txt" --map "$data/random-32-32-20.map"
# `swarmgrid view` of a result file: its map named by map_file= (not beside it here: the error says --map),
# or given; a result file cut short is refused naming its line, and no page is left behind.
expect view_result_no_map 2 "map_file=random-32-32-20.map is not beside the result .*; give the map with --map" -- "${swarmgrid[@]}" view "$work/mapf/r.txt" -o "$work/r.html"
expect view_result 0 "wrote $work/r.html: .* ticks of 20 drones" -- "${swarmgrid[@]}" view "$work/mapf/r.txt" --map "$data/random-32-32-20.map" -o "$work/r.html"
sed '$s/([0-9]*,[0-9]*),$//' "$work/mapf/r.txt" > "$work/mapf/short.txt"
expect view_result_short 2 "short.txt:$(wc -l < "$work/mapf/short.txt"): 19 positions for 20 agents" -- "${swarmgrid[@]}" view "$work/mapf/short.txt" --map "$data/random-32-32-20.map" -o "$work/short.html"
[[ -e $work/short.html ]] && { echo "FAIL view_result_short: left a page behind"; failures=$((failures + 1)); }
# A result whose agents fly 60,000 layers up: the map's cells through every layer refused before any is written.
expect mapf_room 0 "wrote" -- "${swarmgrid[@]}" run --map "$data/room-64-64-8.map" --scen "$data/room-64-64-8-random-1.scen" --agents 4 --approach pibt --known-map --result "$work/mapf/room.txt"
sed 's/^1:(\([0-9]*\),\([0-9]*\)),/1:(\1,\2,60000),/' "$work/mapf/room.txt" > "$work/mapf/deep.txt"
expect view_result_too_deep 2 "deep.txt: the map's 864 blocked cells through 60001 layers would exceed 200 MB: keep a box of the zone with --region" -- "${swarmgrid[@]}" view "$work/mapf/deep.txt" --map "$data/room-64-64-8.map" -o "$work/deep.html"
[[ -e $work/deep.html ]] && { echo "FAIL view_result_too_deep: left a page behind"; failures=$((failures + 1)); }
printf 'type octile\nheight 2\nwidth 3\nmap\n..@\n.#.\n' > "$work/bad.map"
expect mapf_bad_map 2 "bad.map:6:2: column 2: '#' is not a map cell" -- "${swarmgrid[@]}" run --map "$work/bad.map" --scen "$data/random-32-32-20-random-1.scen" --agents 2 --result "$work/mapf_bad/r.txt"
[[ -e $work/mapf_bad/r.txt ]] && { echo "FAIL mapf_bad_map: left a result behind"; failures=$((failures + 1)); }
expect mapf_scen_for_another_map 2 "random-1.scen:2: the scenario is for a 64 x 64 map, maze-32-32-2.map is 32 x 32" -- "${swarmgrid[@]}" run --map "$data/maze-32-32-2.map" --scen "$data/room-64-64-8-random-1.scen" --agents 2
expect mapf_needs_scen 2 "--scen" -- "${swarmgrid[@]}" run --map "$data/maze-32-32-2.map" --agents 2

# `swarmgrid scale`: each case in a child process, its row in scale.csv and scale.json; bad input refused.
expect scale_rows 0 "ns per drone-tick" -- "${swarmgrid[@]}" scale --drones 300,1200 --threads 1,2 --ticks 4 --warmup 2 --cas-ops 2000 --out "$work/scale"
if [[ $(tail -n +2 "$work/scale/scale.csv" | wc -l) -ne 4 ]] || ! grep -q '"cases"' "$work/scale/scale.json"; then
  echo "FAIL scale_rows: scale.csv or scale.json lacks its four cases"; cat "$work/scale/scale.csv"; failures=$((failures + 1))
fi
if ! awk -F, 'NR > 1 && ($26 != 0 || $34 != 0 || $31 != 0) { bad = 1 } END { exit bad }' "$work/scale/scale.csv"; then
  echo "FAIL scale_rows: a case refused events, violated a lock or had a drone-drone collision"; failures=$((failures + 1))
fi
expect scale_bad_drones 2 "--drones" -- "${swarmgrid[@]}" scale --drones 0 --out "$work/scale_bad"
expect scale_bad_scenario 2 "bad.json" -- "${swarmgrid[@]}" scale --scenario "$work/bad.json" --threads 1 --ticks 2 --out "$work/scale_bad"
[[ -e $work/scale_bad ]] && { echo "FAIL scale_bad: left $work/scale_bad behind"; failures=$((failures + 1)); }

exit $((failures > 0))
