#pragma once
// The offline judge: re-checks a recorded trajectory (`swarmgrid run --trajectories FILE`, JSON lines: a
// header per run with the zone and the static obstacles, then one line per tick with every drone's and
// bird's position) for collisions and illegal moves, on its own: it shares no code with the navigation or
// with the auditor. Checked per tick: no drone inside a static obstacle, no two drones in one cell, no drone
// in a bird's cell, no two drones swapping cells, no drone or bird moving more than one face step. A
// version 2 recording (recording.hpp) is checked for its states (one known character per drone) and held
// cells too: each held cell one face step from its drone's cell, no cell held by two drones or held while
// another drone is in it, and a drone that moved moved into the cell it held.

#include <array>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace swarmgrid::runtime {

// A collision or a near miss (a drone face-adjacent to another drone or to a bird), by tick: what
// `swarmgrid view` marks.
struct RecordingEvent {
  std::int64_t tick = 0;
  bool collision = false;  // else a near miss
  std::string what;
  std::array<std::int64_t, 3> at{};  // the cell (a collision) or the drone's cell (a near miss)
};

struct RecordingCheck {
  std::size_t ticks = 0;
  std::size_t problems = 0;
  int version = 1;
  std::vector<RecordingEvent> events;  // with collect_events: the first kMaxRecordingEvents
};
inline constexpr std::size_t kMaxRecordingEvents = 100000;

// Reads the recording from `in` (`name` for messages); writes each problem (the first 20) and a summary
// line to `report`. Throws std::runtime_error naming the line for text that is not a recording.
RecordingCheck validate_recording(std::istream& in, const std::string& name, std::ostream& report, bool collect_events = false);

}  // namespace swarmgrid::runtime
