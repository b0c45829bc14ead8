#pragma once
// The offline judge: re-checks a recorded trajectory (`swarmgrid run --trajectories FILE`, JSON lines: a
// header per run with the zone and the static obstacles, then one line per tick with every drone's and
// bird's position) for collisions and illegal moves, on its own: it shares no code with the navigation or
// with the auditor. Checked per tick: no drone inside a static obstacle, no two drones in one cell, no drone
// in a bird's cell, no two drones swapping cells, no drone or bird moving more than one face step.

#include <cstddef>
#include <istream>
#include <ostream>
#include <string>

namespace swarmgrid::runtime {

struct RecordingCheck {
  std::size_t ticks = 0;
  std::size_t problems = 0;
};

// Reads the recording from `in` (`name` for messages); writes each problem (the first 20) and a summary
// line to `report`. Throws std::runtime_error naming the line for text that is not a recording.
RecordingCheck validate_recording(std::istream& in, const std::string& name, std::ostream& report);

}  // namespace swarmgrid::runtime
