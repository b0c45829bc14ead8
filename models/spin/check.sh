#!/usr/bin/env bash
# Runs every spin verification of models/spin/lock_protocol.pml and give_way.pml and checks each verdict
# against the one expected. Usage: models/spin/check.sh [WORKDIR]. Exit 0 only if every verdict is the expected one.
# The results are recorded in docs/lockgrid.md ("The spin model").
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=${1:-$(mktemp -d)}
mkdir -p "$work"
cd "$work"
cp "$here/lock_protocol.pml" "$here/give_way.pml" .
model=lock_protocol.pml
command -v spin >/dev/null || { echo "spin is not installed (scripts/install-deps.sh installs it)"; exit 1; }

failures=0
# check NAME EXPECT(pass|assert|deadlock|livelock) PAN_COMPILE_FLAGS PAN_RUN_FLAGS -- SPIN_FLAGS...
check() {
  local name=$1 expect=$2 cflags=$3 rflags=$4; shift 5
  spin -a "$@" "$model" >/dev/null
  # -w: pan.c is generated code; its warnings are spin's, not ours.
  gcc -O2 -w $cflags -o pan pan.c
  # -m: a search depth no model here reaches, so "Search not completed" never hides a truncated search.
  ./pan -m2000000 $rflags > pan.out 2>&1 || true
  local got=pass
  if grep -q "assertion violated" pan.out; then got=assert
  elif grep -q "invalid end state (at depth" pan.out; then got=deadlock
  elif grep -q "non-progress cycle (at depth" pan.out; then got=livelock
  elif ! grep -q "errors: 0" pan.out; then got=error
  fi
  if grep -q "Search not completed" pan.out && [ "$got" = pass ]; then got=incomplete; fi
  local states
  states=$(grep -Eo '[0-9]+ states, stored' pan.out | grep -Eo '^[0-9]+' || echo "?")
  local verdict=ok
  if [ "$got" != "$expect" ]; then verdict=UNEXPECTED; failures=$((failures + 1)); fi
  printf '%-58s expected %-9s got %-10s states %-9s %s\n' "$name" "$expect" "$got" "$states" "$verdict"
  if [ "$verdict" != ok ]; then sed -n 1,30p pan.out; fi
}

echo "spin $(spin -V | head -1)"
# Safety, exhaustive: MUTEX (no shared cell, no swap), AT_MOST_2, OWNER, and no deadlock.
check "safety: 2 agents, 2x1 (head-on swap)"              pass  -DSAFETY "" -- -DN=2 -DW=2 -DH=1
check "safety: 2 agents, 3x1 (head-on race)"              pass  -DSAFETY "" -- -DN=2 -DW=3 -DH=1
check "safety: 3 agents, 2x2 (rotation through one cell)" pass  -DSAFETY "" -- -DN=3 -DW=2 -DH=2
check "safety: 3 agents, 5x1"                             pass  -DSAFETY "" -- -DN=3 -DW=5 -DH=1
check "safety: 3 agents, 3x2"                             pass  -DSAFETY "" -- -DN=3 -DW=3 -DH=2
# The checker is live: a protocol that releases before moving is caught.
check "broken (release before move): 2 agents, 3x1"       assert -DSAFETY "" -- -DN=2 -DW=3 -DH=1 -DRELEASE_FIRST
# Deadlock: none when a held cell makes the acquire fail at once; found when it waits instead.
check "no deadlock, fail-fast acquire: 3 agents, 2x2"     pass     -DSAFETY "" -- -DN=3 -DW=2 -DH=2 -DNO_MONITOR
check "deadlock, waiting acquire: 2 agents, 2x1"          deadlock -DSAFETY "" -- -DN=2 -DW=2 -DH=1 -DNO_MONITOR -DBLOCKING
check "deadlock, waiting acquire: 3 agents, 2x2"          deadlock -DSAFETY "" -- -DN=3 -DW=2 -DH=2 -DNO_MONITOR -DBLOCKING
# Livelock: with a free choice of direction, retrying forever without a move is possible, even under
# weak fairness; a lone agent always progresses.
check "livelock, weak fairness: 2 agents, 3x1"            livelock -DNP "-l -f" -- -DN=2 -DW=3 -DH=1 -DNO_MONITOR
check "livelock, weak fairness: 3 agents, 2x2"            livelock -DNP "-l -f" -- -DN=3 -DW=2 -DH=2 -DNO_MONITOR
check "progress, weak fairness: 1 agent, 3x1"             pass     -DNP "-l -f" -- -DN=1 -DW=3 -DH=1 -DNO_MONITOR

# The give-way protocol (agents/give_way.hpp) beside the lock protocol: the lock invariants and MAX (a take
# returns the highest request installed since the last one), exhaustive; a blind store instead of the CAS
# loses a request. (2 x 2 with 3 agents also passes: 67 M states, ~2 min and 6.5 GB, too much for CI.)
model=give_way.pml
check "give way: 3 agents, 3x1 (two askers of the middle one)" pass   -DSAFETY "" -- -DN=3 -DW=3 -DH=1
check "give way: 3 agents, 4x1"                                 pass   -DSAFETY "" -- -DN=3 -DW=4 -DH=1
check "give way broken (blind store): 3 agents, 3x1"            assert -DSAFETY "" -- -DN=3 -DW=3 -DH=1 -DBLIND_ASK

if [ "$failures" -ne 0 ]; then echo "spin model: $failures unexpected verdict(s)"; exit 1; fi
echo "spin model: all verdicts as expected"
