// What a run relies on of a scenario, checked before any run (scenario.hpp, validate).
#include "swarmgrid/runtime/scenario.hpp"

#include <string>
#include <unordered_set>

#include "cell_key.hpp"

namespace swarmgrid::runtime {

std::uint64_t memory_estimate(const Scenario& s) {
  const std::uint64_t cells = std::uint64_t{s.x} * s.y * s.z;
  return cells * kBytesPerCell + s.starts.size() * kBytesPerDrone + std::uint64_t{s.birds.count} * kBytesPerBird +
         s.static_obstacles.size() * kBytesPerStatic;
}

void check_memory(const Scenario& s, const std::string& source, std::uint64_t max_memory) {
  if (const std::uint64_t need = memory_estimate(s); need > max_memory) {
    throw ScenarioError(source + ": zone: the run needs about " + std::to_string(need >> 20) + " MiB (" + std::to_string(std::uint64_t{s.x} * s.y * s.z) +
                        " cells, " + std::to_string(s.starts.size()) + " drones, " + std::to_string(s.birds.count) + " birds), more than the " +
                        std::to_string(max_memory >> 20) + " MiB allowed (--max-memory)");
  }
}

void validate(const Scenario& s, const std::string& source, std::uint64_t max_memory) {
  auto fail = [&](const std::string& field, const std::string& why) {
    throw ScenarioError(source + ": " + field + ": " + why);
  };
  if (s.x == 0 || s.y == 0 || s.z == 0) fail("zone", "every side must be at least 1 cell");
  if (std::uint64_t{s.x} * s.y * s.z > 0xFFFFFFFEull) fail("zone", "more cells than a 32-bit cell index holds");
  const lockgrid::GridShape shape = s.shape();
  if (s.starts.empty()) fail("drones", "there must be at least one drone");
  if (s.starts.size() != s.destinations.size()) fail("drones", "every drone needs a start and a destination");
  if (s.sensing_range < 1 || s.sensing_range > kMaxSensingRange) {
    fail("sensing_range", "must be from 1 to " + std::to_string(kMaxSensingRange) + " cells (a drone scans (2 R + 1)^3 cells)");
  }
  // What the run will allocate, checked before anything is (validation's own static map included).
  check_memory(s, source, max_memory);
  if (s.tick_ms <= 0) fail("tick_ms", "must be positive");
  if (s.max_ticks == 0) fail("max_ticks", "must be positive");
  if (s.birds.move_every == 0) fail("moving_obstacles.move_every", "must be at least 1 tick");
  if (!s.move_every.empty() && s.move_every.size() != s.starts.size()) fail("drones", "every drone needs a move_every, or none");
  for (std::size_t i = 0; i < s.move_every.size(); ++i) {
    if (s.move_every[i] < 1 || s.move_every[i] > kMaxMoveEvery) {
      fail("drones[" + std::to_string(i) + "].move_every", "must be from 1 to " + std::to_string(kMaxMoveEvery) + " ticks");
    }
  }
  const double dis_s = s.safety.safe_distance_m();
  if (s.safety.spacing_m < dis_s || s.safety.spacing_m > s.safety.sensing_range_m) {
    fail("safety.spacing_m", "the cell spacing " + std::to_string(s.safety.spacing_m) +
                                 " m must lie between the safe distance dis_s = 2 Sp (2 Cl + Pt) = " + std::to_string(dis_s) +
                                 " m and the sensing range " + std::to_string(s.safety.sensing_range_m) + " m (paper eq. 1)");
  }
  std::unordered_set<std::uint64_t> statics, starts, destinations;
  for (std::size_t i = 0; i < s.static_obstacles.size(); ++i) {
    const Cell& c = s.static_obstacles[i];
    if (!shape.contains(c)) {
      fail("static_obstacles[" + std::to_string(i) + "]", "cell " + lockgrid::to_string(c) + " is outside the zone " + shape.to_string());
    }
    statics.insert(cell_key(c));
  }
  for (std::size_t i = 0; i < s.starts.size(); ++i) {
    const std::string d = "drones[" + std::to_string(i) + "]";
    for (const auto& [field, c, seen] : {std::tuple{".start", s.starts[i], &starts}, std::tuple{".destination", s.destinations[i], &destinations}}) {
      if (!shape.contains(c)) fail(d + field, "cell " + lockgrid::to_string(c) + " is outside the zone " + shape.to_string());
      if (statics.count(cell_key(c))) fail(d + field, "cell " + lockgrid::to_string(c) + " is a static obstacle");
      if (!seen->insert(cell_key(c)).second) {
        fail(d + field, "cell " + lockgrid::to_string(c) + " is also another drone's " + std::string(field + 1));
      }
    }
  }
  std::unordered_set<std::uint64_t> birds;
  for (std::size_t i = 0; i < s.birds.initial.size(); ++i) {
    const Cell& c = s.birds.initial[i];
    const std::string f = "moving_obstacles.initial[" + std::to_string(i) + "]";
    if (!shape.contains(c)) fail(f, "cell " + lockgrid::to_string(c) + " is outside the zone " + shape.to_string());
    if (statics.count(cell_key(c))) fail(f, "cell " + lockgrid::to_string(c) + " is a static obstacle");
    if (starts.count(cell_key(c))) fail(f, "cell " + lockgrid::to_string(c) + " is a drone's start");
    if (!birds.insert(cell_key(c)).second) fail(f, "cell " + lockgrid::to_string(c) + " is also another bird's (birds never share a cell)");
  }
  if (s.birds.count > s.birds.initial.size()) {
    // The birds drawn from the seed go to cells that are neither a static obstacle, nor a drone's start or
    // next to one, nor an initial bird's (World): there must be enough of them.
    std::unordered_set<std::uint64_t> taken(statics);
    for (const Cell& start : s.starts) {
      taken.insert(cell_key(start));
      for (const Cell& step : lockgrid::kFaceSteps) {
        if (auto n = shape.neighbour(start, step)) taken.insert(cell_key(*n));
      }
    }
    for (const Cell& c : s.birds.initial) taken.insert(cell_key(c));
    const std::uint64_t room = shape.cell_count() - taken.size();
    if (room < s.birds.count - s.birds.initial.size()) {
      fail("moving_obstacles.count", std::to_string(s.birds.count - s.birds.initial.size()) +
                                         " birds to draw, but only " + std::to_string(room) +
                                         " cells are neither a static obstacle, nor a drone's start or next to one, nor an initial bird's");
    }
  }
  const StaticMap map(s);
  for (std::size_t i = 0; i < s.starts.size(); ++i) {
    if (!map.reachable(s.starts[i], s.destinations[i])) {
      fail("drones[" + std::to_string(i) + "].destination",
           "not reachable from the start " + lockgrid::to_string(s.starts[i]) + " on the static map");
    }
  }
}

void assign_move_every(Scenario& s, const std::vector<std::uint32_t>& periods) {
  s.move_every.clear();
  if (periods.empty()) return;
  for (std::size_t i = 0; i < s.starts.size(); ++i) {
    s.move_every.push_back(periods[agents::hash_words(s.seed, i, 0x5BEEDu) % periods.size()]);
  }
}

}  // namespace swarmgrid::runtime
