#pragma once
// Pilot: one approach's side of the tick loop (tick_loop.hpp), the one interface every approach flies
// through (approaches/: proposed, PIBT, the offline planners). The loop owns the World, the auditor, the
// drones' true positions, crashes, arrivals, pacing, the recording and the metrics it can observe, so that
// every approach is judged by the same code; the pilot sees what the loop shows it and answers with the
// drones' next cells.
//
// Internal: documented for the approaches in this tree, not part of the installed API yet (the tick's
// phases may still change).
//
// Per tick t, in DESIGN.md's phases: (1) the birds step; (2) sensed(t, ...) with what sensing published;
// (3)-(4) decide(t, next), then the World moves the drones and moved(positions); crashed(d) for each drone that
// collided, at (1) or (5); (5) audit(...); in lifelong flight, retarget(d, cell) for each drone that
// arrived. Before tick 0, takes_off(d) for each drone; after the last tick,
// own_counts() and finish(m).

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "swarmgrid/agents/known_map.hpp"
#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/runtime/auditor.hpp"
#include "swarmgrid/runtime/faults.hpp"
#include "swarmgrid/runtime/metrics.hpp"
#include "swarmgrid/runtime/phase_times.hpp"
#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/swarm.hpp"

namespace swarmgrid::runtime {

// What the approach does not take (Pilot::takes, Pilot::takes_move_every): a fault, heterogeneous speeds.
// Refused before the run starts.
struct NotTaken : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

class Pilot {
 public:
  virtual ~Pilot() = default;
  // Before tick 0: false keeps drone d on the ground (it found no plan).
  virtual bool takes_off(std::size_t /*d*/) { return true; }
  // Phase 2: what was sensed this tick, given where the flying drones truly are.
  virtual void sensed(std::uint32_t tick, const std::vector<cep::Event>& events, const std::vector<Cell>& positions,
                      const std::vector<bool>& flying) = 0;
  // Phases 3-4: `next` holds the positions on entry; the pilot sets the flying drones' next cells (the loop
  // moves only the flying ones).
  virtual void decide(std::uint32_t tick, std::vector<Cell>& next) = 0;
  // The World moved the drones: `positions` is where each drone is now, by index (a flying drone at the
  // cell decide() gave it, or, under an injected stall or failure, still at its previous one).
  virtual void moved(const std::vector<Cell>& /*positions*/) {}
  // Whether the approach takes fault f (faults.hpp). The events' faults: every approach (it senses what
  // it is sent). stall and fail need an approach that reads back the positions moved() gives, slow-worker
  // one with tile tasks: an approach without is refused them.
  virtual bool takes(Fault f) const { return f != Fault::stall && f != Fault::fail && f != Fault::slow_worker; }
  // Whether the approach flies drones of different speeds (Scenario::move_every): each of its drones
  // moves only on its turns (agents::moves_at). One that does not is refused such a scenario.
  virtual bool takes_move_every() const { return false; }
  // The static obstacles the approach knows of (its known-obstacle map), or none: then an obstacle whose
  // report was delivered counts as known. The World re-reports a sensed obstacle until it is known.
  virtual const agents::KnownMap* known_obstacles() const { return nullptr; }
  // After decide(): each drone's decision with its reason (the recording's states, recording.hpp), or none:
  // then the loop tells moving, hovering and arrived apart by the moves alone.
  virtual std::span<const Decision> decisions() const { return {}; }
  // Whether a move decision's cell is held in a lock table until the drone left its own (the recording's
  // held cells).
  virtual bool holds_cells() const { return false; }
  // Drone d collided and left the mission.
  virtual void crashed(std::size_t /*d*/) {}
  // Lifelong flight (Scenario::lifelong): drone d arrived and flies on to `destination`, from the next
  // tick. False: the approach cannot take a new destination (the loop refuses the scenario).
  virtual bool retarget(std::size_t /*d*/, const Cell& /*destination*/) { return false; }
  // What decide() spent in its CEP stage and sinks, and the stage's counts, summed from the start.
  virtual PilotCosts costs() const { return {}; }
  // Phase 5: the approach's own invariants (the proposed system's locks), reported to the auditor.
  virtual void audit(Auditor& /*auditor*/, const std::vector<Cell>& /*positions*/, const std::vector<bool>& /*flying*/) {}
  // After the last tick: what only the approach knows of each of its `drones` drones (ABC, CAT), one per
  // drone in id order, or none (metrics.hpp).
  virtual std::vector<OwnCounts> own_counts(std::size_t /*drones*/) const { return {}; }
  // After the last tick: the approach's counters and how it ran (mode, threads, events, plans).
  virtual void finish(RunMetrics& /*m*/) {}
};

}  // namespace swarmgrid::runtime
