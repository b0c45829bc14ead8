// A run's recording as JSON lines (recording.hpp).
#include "swarmgrid/runtime/recording.hpp"

#include <nlohmann/json.hpp>

#include "swarmgrid/version.hpp"

namespace swarmgrid::runtime {

void write_recording_header(std::ostream& out, const Scenario& s, const std::string& experiment) {
  nlohmann::json header = {{"version", kRecordingVersion},
                           {"swarmgrid", swarmgrid::version()},
                           {"experiment", experiment},
                           {"seed", s.seed},
                           {"zone", {s.x, s.y, s.z}},
                           {"static_obstacles", nlohmann::json::array()},
                           {"destinations", nlohmann::json::array()}};
  for (const Cell& o : s.static_obstacles) header["static_obstacles"].push_back({o.x, o.y, o.z});
  for (const Cell& d : s.destinations) header["destinations"].push_back({d.x, d.y, d.z});
  out << header.dump() << '\n';
}

bool is_recorded_state(char c) noexcept {
  switch (static_cast<RecordedState>(c)) {
    case RecordedState::flying: case RecordedState::hovering: case RecordedState::redirecting: case RecordedState::backtracking:
    case RecordedState::evading: case RecordedState::resting: case RecordedState::arrived: case RecordedState::crashed:
      return true;
  }
  return false;
}

void write_recording_tick(std::ostream& out, std::uint32_t tick, const std::vector<Cell>& drones, const std::vector<bool>& shown,
                          const World& world, const std::vector<RecordedState>& states, const std::vector<Cell>* held) {
  const auto cell = [&](const Cell& c) { out << '[' << c.x << ',' << c.y << ',' << c.z << ']'; };
  out << "{\"tick\":" << tick << ",\"drones\":[";
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (d) out << ',';
    if (shown[d]) {
      cell(drones[d]);
    } else {
      out << "null";
    }
  }
  out << "],\"birds\":[";
  for (std::size_t b = 0; b < world.birds().size(); ++b) {
    const Bird& bird = world.birds()[b];
    if (b) out << ',';
    out << "{\"id\":" << bird.name << ",\"at\":";
    cell(bird.position);
    out << '}';
  }
  out << "],\"states\":\"";
  for (const RecordedState st : states) out << static_cast<char>(st);
  out << '"';
  if (held) {
    out << ",\"held\":[";
    for (std::size_t d = 0; d < held->size(); ++d) {
      if (d) out << ',';
      if (world.shape().contains((*held)[d])) {
        cell((*held)[d]);
      } else {
        out << "null";
      }
    }
    out << ']';
  }
  out << "}\n";
}

}  // namespace swarmgrid::runtime
