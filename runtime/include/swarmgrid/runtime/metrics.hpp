#pragma once
// What a run reports (DESIGN.md "Metrics"), and how the tick loop computes it.
//
// Who counts what: the loop observes every drone's cell each tick, so the moves and hovers, and from them
// ARL, LLR, AHC, completion and makespan, are the loop's counts, the same code for every approach. What only
// the approach knows of its drones (backtrack episodes: ABC; ticks spent redirecting, hovering, evading or
// backtracking: CAT) is the approach's own count (Pilot::own_counts); an approach that reports none has no
// backtracking, and its avoidance ticks are its hovers away from the destination.

#include <cstdint>
#include <string>
#include <vector>

#include "swarmgrid/runtime/auditor.hpp"
#include "swarmgrid/runtime/faults.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

struct RunMetrics {
  std::string approach;
  std::string scenario;
  std::uint64_t seed = 0;
  RunMode mode = RunMode::deterministic;
  unsigned threads = 1;
  unsigned tile_concurrency = 1;  // the most tile tasks seen running at once (the loop's and the approach's)
  std::uint32_t drones = 0;
  std::uint32_t arrived = 0;
  double completion = 0;      // arrived / drones
  double arl = 0;             // mean moves of the drones that arrived
  std::uint64_t llr = 0;      // most moves of a drone that arrived
  double lb_arl = 0;          // shortest paths on the static map, over the same drones
  std::uint64_t lb_llr = 0;
  std::uint64_t nc = 0, u2uc = 0, soc = 0, moc = 0;
  std::uint64_t soc_known = 0;  // of soc: into a static obstacle the approach knew of (Pilot::known_obstacles)
  double ahc = 0;             // hover ticks per drone
  double abc = 0;             // backtrack episodes per drone (the approach's own count)
  double cat_ticks = 0;       // ticks redirecting, hovering, evading or backtracking, per drone (the approach's own count)
  double cat_ms = 0;          // the same in ms of the paper's time interval
  std::uint64_t u2ud = 0, sod = 0, mod = 0;
  std::uint32_t makespan = 0;  // tick at which the last drone arrived (or the ticks run)
  std::uint32_t ticks = 0;
  double t_ms = 0;             // wall-clock compute of the run, scenario generation and output excluded
  std::uint64_t lock_violations = 0;
  std::uint64_t events = 0, matches = 0;
  // What the approach's CEP stage did not take in (each shard routed an event counts it): its ingest queue
  // refused (full: lost), and the stage refused as late (stamped with a tick already processed), early
  // beyond its bound, outside the zone, a second report of one entity in one tick, or of a name never
  // registered.
  std::uint64_t refused = 0, late = 0, early_dropped = 0, out_of_range = 0, duplicates = 0, unknown_names = 0;
  // Injected faults (faults.hpp): the plan ("" for none), how many times each struck, and what they left.
  std::string faults;
  FaultCounts injected;
  std::uint32_t failed = 0;      // drones that died in flight (fail)
  double completion_alive = 0;   // arrived / (drones - failed)
  std::vector<std::uint32_t> overruns;  // real time: the ticks whose compute overran the tick interval
  std::uint32_t unplanned = 0;  // offline baselines: drones that found no plan at takeoff and stayed on the ground
  std::uint64_t replans = 0;    // PSO: plans made again on detecting a moving obstacle
};

// The loop's count of one drone: cells changed, and ticks it stayed away from its destination.
struct DroneTally {
  std::uint64_t moves = 0, hovers = 0;
};

// What only the approach knows of one drone (metrics.hpp's top comment).
struct OwnCounts {
  std::uint64_t backtrack_episodes = 0, avoidance_ticks = 0;
};

// Fills m's counts from the loop's tallies, the approach's own counts (own: one per drone, or empty: none),
// the arrivals (the tick each drone arrived, -1 if it did not), the drones still flying, and the auditor;
// m.failed is the loop's, set before.
void finish_metrics(RunMetrics& m, const Scenario& s, const std::vector<DroneTally>& tallies, const std::vector<OwnCounts>& own,
                    const std::vector<std::int64_t>& arrived_at, const std::vector<bool>& flying, const Auditor& auditor,
                    std::uint32_t ticks);

}  // namespace swarmgrid::runtime
