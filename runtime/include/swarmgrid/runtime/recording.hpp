#pragma once
// A run's recording (RunConfig::trajectories; read by validate_recording, validate.hpp): JSON lines, a
// header line per run, then one line per tick with every entity's position.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/world.hpp"

namespace swarmgrid::runtime {

// The header line of a run: the experiment's name, the seed, the zone, the static obstacles and the
// destinations, as one JSON line.
void write_recording_header(std::ostream& out, const Scenario& s, const std::string& experiment);

// The line of one tick: each drone's cell (null when it is not flying: `shown` false) and each bird's.
void write_recording_tick(std::ostream& out, std::uint32_t tick, const std::vector<Cell>& drones, const std::vector<bool>& shown,
                          const World& world);

}  // namespace swarmgrid::runtime
