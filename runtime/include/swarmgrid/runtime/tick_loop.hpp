#pragma once
// The tick loop: one run of an approach (its Pilot, pilot.hpp) in the simulated World, tick by tick, in
// the phases of DESIGN.md: (1) birds step; (2) sensing publishes DroneLocEvent / SObsEvent / MObsEvent;
// (3)-(4) the approach decides, the World moves the drones; (5) the auditor checks collisions, the
// approach's invariants and the detections. The run ends when every flying drone has arrived, or after the
// scenario's max_ticks (lifelong flight: always after max_ticks, each arrival given its next destination).
// With RunConfig::phases set, the time of each phase over the ticks from warmup_ticks on (phase_times.hpp).
// Injected faults (RunConfig::faults, faults.hpp) act between the phases: drones die before sensing, the
// events' faults between sensing and the approach, stalls as the World moves the drones; a static
// obstacle sensed is re-reported until the approach knows it (World::acknowledge after each tick).

#include <chrono>
#include <functional>
#include <memory>

#include "swarmgrid/runtime/metrics.hpp"
#include "swarmgrid/runtime/pilot.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

// Builds the World and the auditor from s, then the pilot (make_pilot: its set-up, offline planning
// included, counts in T), and flies. The metrics are those of metrics.hpp; m.approach is left to the caller.
RunMetrics fly(const Scenario& s, const RunConfig& config, const std::function<std::unique_ptr<Pilot>()>& make_pilot);

}  // namespace swarmgrid::runtime
