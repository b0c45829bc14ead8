#pragma once
// How a run is flown, whatever the approach: the mode, the threads, the ablations, the recording and the
// clock. What an approach tunes (a planner's budget, say) is the approach's own (approaches/).
//
// Modes:
//   concurrent     the actors of a tick run on a oneTBB task_arena of `threads` workers and really race on
//                  the lock table. Spatial affinity: the zone is cut into tiles (tiles.hpp: slabs of z,
//                  contiguous in the lock table), the drones bucketed by tile every tick as they move, and
//                  each tile's actors run as one task, so they share a worker (and its cache) within the
//                  tick and CAS traffic between workers stays at the tile borders. (oneTBB cannot pin a
//                  tile to the same worker from tick to tick.) Sensing, the CEP shards and the audit run
//                  per tile on the same workers.
//   deterministic  the same actor code, run one actor at a time, each tick in the order of the drones'
//                  priorities hash(seed, tick, drone), every choice drawn from hash(seed, tick, drone, k)
//                  (agents/draws.hpp): the same seed gives the same result, bit for bit, whatever
//                  `threads` is.
// An approach that plans centrally or offline runs deterministically on one thread whatever the mode.

#include <cstdint>
#include <functional>
#include <ostream>
#include <vector>

#include "swarmgrid/lockgrid/grid_shape.hpp"

#include "swarmgrid/runtime/faults.hpp"
#include "swarmgrid/runtime/phase_times.hpp"

namespace swarmgrid::runtime {

using lockgrid::Cell;

enum class RunMode : std::uint8_t { deterministic, concurrent };
const char* to_string(RunMode m) noexcept;

struct RunConfig {
  RunMode mode = RunMode::deterministic;
  unsigned threads = 1;
  // Tiles (tiles.hpp): slabs of z, 0 for the default of `threads` workers. No result depends on it.
  std::uint32_t tiles = 0;
  // Ablations: what each layer alone prevents.
  bool sensing = true;   // false: no SObsEvent / MObsEvent reaches the CEP stage
  bool hazards = true;   // false: the actors ignore the CEP predictions
  bool locks = true;     // false: the actors move without the lock table
  bool evade = true;     // false: the actors do not evade approaching birds (beyond the paper's text)
  bool rereport = true;  // false: a static obstacle is reported once, never again until known (World::sense)
  std::ostream* trajectories = nullptr;  // JSON lines, one per tick: every entity's position (recording.hpp)
  // Called at the end of every tick with the drones' cells after it (a MAPF result's timestep t + 1).
  std::function<void(std::uint32_t tick, const std::vector<Cell>& positions)> on_tick;
  // Clock: simulated time by default (ticks back to back); real_time paces each tick on the wall clock at
  // the scenario's tick_ms (the paper's 50 ms). T counts compute only, never the waiting.
  bool real_time = false;
  // Injected faults (faults.hpp), every one a pure function of (seed, tick, entity, fault).
  FaultPlan faults;
  // Profiling: the time of each phase of the ticks from warmup_ticks on (phase_times.hpp), when set.
  TickPhaseTimes* phases = nullptr;
  std::uint32_t warmup_ticks = 0;
};

}  // namespace swarmgrid::runtime
