#pragma once
// One run of the paper's system (`proposed`) in the simulated World, tick by tick, in the phases of
// DESIGN.md: (1) birds step; (2) sensing publishes DroneLocEvent / SObsEvent / MObsEvent; (3) the CEP stage
// drains the tick's events and the prediction sinks publish the hazards; (4) the UAV actors decide, lock
// and move; (5) the auditor checks.
//
// Modes:
//   concurrent     the actors of a tick run on a oneTBB task_arena of `threads` workers and really race on
//                  the lock table. Spatial affinity: the zone is cut into `threads` slabs along x, re-bucketed
//                  every tick as drones move, and each slab's actors run as one task, so they share a worker
//                  (and its cache) within the tick and CAS traffic between workers stays at the slab
//                  borders. (oneTBB cannot pin a slab to the same worker from tick to tick; one arena per
//                  slab could, for the large-scale runs to come.)
//   deterministic  the same actor code, run one actor at a time in an order drawn from the seed: the same
//                  seed gives the same result, bit for bit, whatever `threads` is.
// Each actor step is one non-blocking attempt that returns (agents/navigator.hpp).

#include <cstdint>
#include <ostream>
#include <string>

#include "swarmgrid/baselines/greedy_ga.hpp"
#include "swarmgrid/baselines/pso.hpp"
#include "swarmgrid/baselines/sampling.hpp"
#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

enum class RunMode : std::uint8_t { deterministic, concurrent };
const char* to_string(RunMode m) noexcept;

struct RunConfig {
  RunMode mode = RunMode::deterministic;
  unsigned threads = 1;
  // Ablations: what each layer alone prevents.
  bool sensing = true;   // false: no SObsEvent / MObsEvent reaches the CEP stage
  bool hazards = true;   // false: the actors ignore the CEP predictions
  bool locks = true;     // false: the actors move without the lock table
  std::ostream* trajectories = nullptr;  // JSON lines, one per tick: every entity's position
  // Clock: simulated time by default (ticks back to back); real_time paces each tick on the wall clock at
  // the scenario's tick_ms (the paper's 50 ms). T counts compute only, never the waiting.
  bool real_time = false;
  // The offline baselines' parameters (docs/baselines.md).
  baselines::PsoParams pso;
  baselines::GaParams ga;
  baselines::SamplingParams rrt{baselines::SamplingPlanner::rrt, 5000};
  baselines::SamplingParams rrt_star{baselines::SamplingPlanner::rrt_star, 1500};
};

struct RunMetrics {
  std::string approach = "proposed";
  std::string scenario;
  std::uint64_t seed = 0;
  RunMode mode = RunMode::deterministic;
  unsigned threads = 1;
  std::uint32_t drones = 0;
  std::uint32_t arrived = 0;
  double completion = 0;      // arrived / drones
  double arl = 0;             // mean moves of the drones that arrived
  std::uint64_t llr = 0;      // most moves of a drone that arrived
  double lb_arl = 0;          // shortest paths on the static map, over the same drones
  std::uint64_t lb_llr = 0;
  std::uint64_t nc = 0, u2uc = 0, soc = 0, moc = 0;
  double ahc = 0;             // hover ticks per drone
  double abc = 0;             // backtrack episodes per drone
  double cat_ticks = 0;       // ticks redirecting, hovering, evading or backtracking, per drone
  double cat_ms = 0;          // the same in ms of the paper's time interval
  std::uint64_t u2ud = 0, sod = 0, mod = 0;
  std::uint32_t makespan = 0;  // tick at which the last drone arrived (or the ticks run)
  std::uint32_t ticks = 0;
  double t_ms = 0;             // wall-clock compute of the run, scenario generation and output excluded
  std::uint64_t lock_violations = 0;
  std::uint64_t events = 0, matches = 0;
  std::uint32_t unplanned = 0;  // offline baselines: drones that found no plan at takeoff and stayed on the ground
  std::uint64_t replans = 0;    // PSO: plans made again on detecting a moving obstacle
};

// The header line of a run in a recording (RunConfig::trajectories, read by validate_recording): the
// experiment's name, the seed, the zone, the static obstacles and the destinations, as one JSON line.
void write_recording_header(std::ostream& out, const Scenario& s, const std::string& experiment);

RunMetrics run_proposed(const Scenario& s, const RunConfig& config);

// PIBT (baselines/pibt.hpp) in the same World, with the same sensing and the same auditor; it plans
// centrally, so the run's mode and threads do not apply (it reports deterministic, 1 thread), nor do the
// lock table and its checks.
RunMetrics run_pibt(const Scenario& s, const RunConfig& config);

// The offline baselines (baselines/): every drone plans its route at takeoff on the static obstacles,
// all of them known (a generous assumption: the proposed system and PIBT learn them by sensing), knowing
// nothing of the other drones' plans, and flies it one cell per tick, in the same World with the same
// auditor; no lock table, no CEP stage. PSO plans again when the drone detects a moving obstacle (its
// paper's rule); the others never replan. A drone that finds no plan stays on the ground (counted in
// `unplanned`; it does not arrive). Deterministic, 1 thread.
//   approach: "pso", "ga" (greedy + GA), "rrt", "rrtstar".
RunMetrics run_planned(const std::string& approach, const Scenario& s, const RunConfig& config);

// The approaches by name, as the `approach` column of runs.csv.
inline constexpr const char* kApproaches[] = {"proposed", "pso", "ga", "rrt", "rrtstar", "pibt"};

// By name (kApproaches). Throws std::invalid_argument otherwise.
RunMetrics run_approach(const std::string& approach, const Scenario& s, const RunConfig& config);

}  // namespace swarmgrid::runtime
