#pragma once
// One case of `swarmgrid scale` (scale_command.hpp), measured in the process that calls it: the scale
// workload (or a scenario file) flown by `proposed` with the tick loop's per-phase times, and the raw CAS
// rate of a lock table of the same shape, each worker on its own tile. Each returns a JSON object; the
// parent process adds the peak RSS it observed (wait4) and derives the per-drone figures.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::app {

struct ScaleCase {
  std::size_t drones = 0;        // the scale workload's size (0: the scenario file's)
  std::string scenario_file;     // in place of the generated workload, flown lifelong
  unsigned threads = 1;
  runtime::RunMode mode = runtime::RunMode::concurrent;
  std::uint32_t ticks = 100;     // measured ticks, after the warm-up
  std::uint32_t warmup = 20;
  std::uint64_t seed = 1;
  runtime::FaultPlan faults;     // injected (runtime/faults.hpp)
  std::uint64_t max_memory = runtime::kDefaultMaxMemory;  // the scenario's memory estimate is checked against it
};

// The scenario a case flies: the scale workload of c.drones for warmup + ticks ticks, or the file's,
// lifelong, for as many.
runtime::Scenario scale_scenario(const ScaleCase& c);

// Flies the case: drone-ticks, the phases' nanoseconds, the stage's events, matches and refusals,
// collisions by kind, lock violations, arrivals (JSON keys as in docs/scaling.md).
nlohmann::json measure_run(const ScaleCase& c, const approaches::Registry& registry);

// The raw CAS rate on a lock table of the case's zone: c.threads workers, each acquiring and releasing
// cells drawn from the seed within its own slab of z (a tile), `ops` pairs each. Keys: cas_pairs_per_s.
nlohmann::json measure_cas(const ScaleCase& c, std::uint64_t ops);

}  // namespace swarmgrid::app
