// A run's recording as JSON lines (recording.hpp).
#include "swarmgrid/runtime/recording.hpp"

#include <nlohmann/json.hpp>

namespace swarmgrid::runtime {

void write_recording_header(std::ostream& out, const Scenario& s, const std::string& experiment) {
  nlohmann::json header = {{"experiment", experiment},
                           {"seed", s.seed},
                           {"zone", {s.x, s.y, s.z}},
                           {"static_obstacles", nlohmann::json::array()},
                           {"destinations", nlohmann::json::array()}};
  for (const Cell& o : s.static_obstacles) header["static_obstacles"].push_back({o.x, o.y, o.z});
  for (const Cell& d : s.destinations) header["destinations"].push_back({d.x, d.y, d.z});
  out << header.dump() << '\n';
}

void write_recording_tick(std::ostream& out, std::uint32_t tick, const std::vector<Cell>& drones, const std::vector<bool>& shown,
                          const World& world) {
  out << "{\"tick\":" << tick << ",\"drones\":[";
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (d) out << ',';
    if (shown[d]) {
      out << '[' << drones[d].x << ',' << drones[d].y << ',' << drones[d].z << ']';
    } else {
      out << "null";
    }
  }
  out << "],\"birds\":[";
  for (std::size_t b = 0; b < world.birds().size(); ++b) {
    const Bird& bird = world.birds()[b];
    if (b) out << ',';
    out << "{\"id\":" << bird.name << ",\"at\":[" << bird.position.x << ',' << bird.position.y << ',' << bird.position.z << "]}";
  }
  out << "]}\n";
}

}  // namespace swarmgrid::runtime
