#pragma once
// A run's recording (RunConfig::trajectories; read by validate_recording, validate.hpp, and by
// `swarmgrid view`): JSON lines, a header line per run, then one line per tick with every entity's position.
//
// Version 2 (the header's "version"; a header without one is version 1, which carries only the
// positions): each tick line also has
//   "states": one character per drone, what it did that tick (DroneState below);
//   "held":   per drone, the cell it held in the lock table beside its own while it moved there ([x, y, z]),
//             or null; only for an approach with a lock table (proposed, guided), absent otherwise.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/world.hpp"

namespace swarmgrid::runtime {

inline constexpr int kRecordingVersion = 2;

// A drone's state in a recording, as its character.
enum class RecordedState : char {
  flying = 'f',        // moved, greedily
  hovering = 'h',      // stayed away from its destination
  redirecting = 'r',   // moved sideways around a hazard
  backtracking = 'b',  // moved back along its route (Algorithm 3)
  evading = 'e',       // moved out of a bird's way
  resting = 's',       // not its turn to move (heterogeneous speeds)
  arrived = 'a',       // at its destination
  crashed = 'c',       // not flying: collided, or never took off
};
bool is_recorded_state(char c) noexcept;

// The header line of a run: the recording's version and swarmgrid's, the experiment's name, the seed, the zone, the static obstacles
// and the destinations, as one JSON line.
void write_recording_header(std::ostream& out, const Scenario& s, const std::string& experiment);

// The line of one tick: each drone's cell (null when it is not flying: `shown` false) and each bird's;
// each drone's state; with `held` (one per drone, a cell outside the zone for none), each drone's held cell.
void write_recording_tick(std::ostream& out, std::uint32_t tick, const std::vector<Cell>& drones, const std::vector<bool>& shown,
                          const World& world, const std::vector<RecordedState>& states, const std::vector<Cell>* held);

}  // namespace swarmgrid::runtime
