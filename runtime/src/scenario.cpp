#include "swarmgrid/runtime/scenario.hpp"

#include <queue>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <unordered_set>

namespace swarmgrid::runtime {

namespace {

struct ExperimentShape {
  std::uint32_t side, drones, statics, birds;
  const char* name;
};
constexpr ExperimentShape kExperiments[] = {
    {10, 20, 20, 20, "1 small"}, {20, 50, 50, 50, "2 large"}, {10, 20, 40, 40, "3 cluttered"}, {20, 100, 50, 50, "4 high risk"}};

std::uint64_t key_of(const Cell& c) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x)) << 42) ^
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y)) << 21) ^ static_cast<std::uint32_t>(c.z);
}

}  // namespace

StaticMap::StaticMap(const Scenario& s)
    : shape_(s.shape()), blocked_(shape_.cell_count(), 0), component_(shape_.cell_count(), 0) {
  for (const Cell& o : s.static_obstacles) {
    if (shape_.contains(o)) blocked_[shape_.index_of(o)] = 1;
  }
  // Components: a flood fill from every free cell not yet labelled.
  std::vector<Cell> queue;
  std::uint32_t label = 0;
  for (lockgrid::CellIndex i = 0; i < shape_.cell_count(); ++i) {
    if (blocked_[i] || component_[i]) continue;
    ++label;
    component_[i] = label;
    queue.assign(1, shape_.cell_of(i));
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const Cell c = queue[head];
      for (const Cell& step : lockgrid::kFaceSteps) {
        const auto n = shape_.neighbour(c, step);
        if (!n) continue;
        const auto k = shape_.index_of(*n);
        if (blocked_[k] || component_[k]) continue;
        component_[k] = label;
        queue.push_back(*n);
      }
    }
  }
}

bool StaticMap::reachable(const Cell& a, const Cell& b) const noexcept {
  if (!shape_.contains(a) || !shape_.contains(b)) return false;
  const std::uint32_t ca = component_[shape_.index_of(a)];
  return ca != 0 && ca == component_[shape_.index_of(b)];
}

std::int64_t StaticMap::shortest_path_length(const Cell& a, const Cell& b) {
  if (!reachable(a, b)) return -1;
  if (g_.empty()) {
    g_.assign(shape_.cell_count(), 0);
    seen_.assign(shape_.cell_count(), 0);
  }
  if (++search_ == 0) {  // the stamps wrapped: forget them all
    std::fill(seen_.begin(), seen_.end(), 0);
    search_ = 1;
  }
  auto h = [&](const Cell& c) {
    return static_cast<std::uint32_t>(std::abs(c.x - b.x) + std::abs(c.y - b.y) + std::abs(c.z - b.z));
  };
  // Ordered by f = g + h, and among equal f by the larger g: the Manhattan distance leaves whole boxes of
  // cells with equal f, and preferring the deeper ones walks straight to the goal instead of filling them.
  struct Entry {
    std::uint32_t f, g;
    lockgrid::CellIndex cell;
    bool operator>(const Entry& o) const noexcept { return f != o.f ? f > o.f : g < o.g; }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto start = shape_.index_of(a), goal = shape_.index_of(b);
  g_[start] = 0;
  seen_[start] = search_;
  open.push({h(a), 0, start});
  while (!open.empty()) {
    const Entry top = open.top();
    const std::uint32_t f = top.f;
    const lockgrid::CellIndex i = top.cell;
    open.pop();
    const Cell c = shape_.cell_of(i);
    if (f != g_[i] + h(c)) continue;  // a stale entry: the cell was reached more cheaply since
    if (i == goal) return g_[i];
    for (const Cell& step : lockgrid::kFaceSteps) {
      const auto n = shape_.neighbour(c, step);
      if (!n) continue;
      const auto k = shape_.index_of(*n);
      if (blocked_[k]) continue;
      const std::uint32_t g = g_[i] + 1;
      if (seen_[k] == search_ && g_[k] <= g) continue;
      seen_[k] = search_;
      g_[k] = g;
      open.push({g + h(*n), g, k});
    }
  }
  return -1;  // not reached: the components say otherwise, so this does not happen
}

std::int64_t shortest_path_length(const Scenario& s, const Cell& a, const Cell& b) {
  return StaticMap(s).shortest_path_length(a, b);
}

Scenario paper_experiment(int experiment, std::uint64_t seed) {
  if (experiment < 1 || experiment > 4) {
    throw std::out_of_range("the paper has experiments 1 to 4, not " + std::to_string(experiment));
  }
  const ExperimentShape& e = kExperiments[experiment - 1];
  std::mt19937_64 rng(seed * std::uint64_t{0x9E3779B97F4A7C15} + static_cast<std::uint64_t>(experiment));
  for (int attempt = 0;; ++attempt) {
    Scenario s;
    s.name = "paper experiment " + std::string(e.name);
    s.x = s.y = s.z = e.side;
    s.seed = seed;
    s.birds.count = e.birds;
    s.max_ticks = 40 * e.side * 3;
    std::unordered_set<std::uint64_t> used;
    auto draw = [&] {
      for (;;) {
        const Cell c{static_cast<std::int32_t>(rng() % e.side), static_cast<std::int32_t>(rng() % e.side),
                     static_cast<std::int32_t>(rng() % e.side)};
        if (used.insert(key_of(c)).second) return c;
      }
    };
    for (std::uint32_t i = 0; i < e.drones; ++i) s.starts.push_back(draw());
    for (std::uint32_t i = 0; i < e.drones; ++i) s.destinations.push_back(draw());
    for (std::uint32_t i = 0; i < e.statics; ++i) s.static_obstacles.push_back(draw());
    // Birds start neither on a drone's start nor next to one: a bird that could step onto a drone before it
    // has sensed anything would make the takeoff itself a collision (the paper keeps starts obstacle-free
    // for the same reason).
    for (const Cell& start : s.starts) {
      for (const Cell& step : lockgrid::kFaceSteps) used.insert(key_of({start.x + step.x, start.y + step.y, start.z + step.z}));
    }
    for (std::uint32_t i = 0; i < e.birds; ++i) s.birds.initial.push_back(draw());
    bool reachable = true;
    const StaticMap map(s);
    for (std::size_t i = 0; i < s.starts.size() && reachable; ++i) reachable = map.reachable(s.starts[i], s.destinations[i]);
    if (reachable || attempt > 1000) return s;  // validate() refuses the (never seen) unreachable case
  }
}

void validate(const Scenario& s, const std::string& source) {
  auto fail = [&](const std::string& field, const std::string& why) {
    throw ScenarioError(source + ": " + field + ": " + why);
  };
  if (s.x == 0 || s.y == 0 || s.z == 0) fail("zone", "every side must be at least 1 cell");
  if (std::uint64_t{s.x} * s.y * s.z > 0xFFFFFFFEull) fail("zone", "more cells than a 32-bit cell index holds");
  const lockgrid::GridShape shape = s.shape();
  if (s.starts.empty()) fail("drones", "there must be at least one drone");
  if (s.starts.size() != s.destinations.size()) fail("drones", "every drone needs a start and a destination");
  if (s.sensing_range < 1) fail("sensing_range", "must be at least 1 cell");
  if (s.tick_ms <= 0) fail("tick_ms", "must be positive");
  if (s.max_ticks == 0) fail("max_ticks", "must be positive");
  if (s.birds.move_every == 0) fail("moving_obstacles.move_every", "must be at least 1 tick");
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
    statics.insert(key_of(c));
  }
  for (std::size_t i = 0; i < s.starts.size(); ++i) {
    const std::string d = "drones[" + std::to_string(i) + "]";
    for (const auto& [field, c, seen] : {std::tuple{".start", s.starts[i], &starts}, std::tuple{".destination", s.destinations[i], &destinations}}) {
      if (!shape.contains(c)) fail(d + field, "cell " + lockgrid::to_string(c) + " is outside the zone " + shape.to_string());
      if (statics.count(key_of(c))) fail(d + field, "cell " + lockgrid::to_string(c) + " is a static obstacle");
      if (!seen->insert(key_of(c)).second) {
        fail(d + field, "cell " + lockgrid::to_string(c) + " is also another drone's " + std::string(field + 1));
      }
    }
  }
  for (std::size_t i = 0; i < s.birds.initial.size(); ++i) {
    const Cell& c = s.birds.initial[i];
    const std::string f = "moving_obstacles.initial[" + std::to_string(i) + "]";
    if (!shape.contains(c)) fail(f, "cell " + lockgrid::to_string(c) + " is outside the zone " + shape.to_string());
    if (statics.count(key_of(c))) fail(f, "cell " + lockgrid::to_string(c) + " is a static obstacle");
    if (starts.count(key_of(c))) fail(f, "cell " + lockgrid::to_string(c) + " is a drone's start");
  }
  if (s.birds.count > s.birds.initial.size()) {
    // The birds drawn from the seed go to cells that are neither a static obstacle, nor a drone's start or
    // next to one, nor an initial bird's (World): there must be enough of them.
    std::unordered_set<std::uint64_t> taken(statics);
    for (const Cell& start : s.starts) {
      taken.insert(key_of(start));
      for (const Cell& step : lockgrid::kFaceSteps) {
        if (auto n = shape.neighbour(start, step)) taken.insert(key_of(*n));
      }
    }
    for (const Cell& c : s.birds.initial) taken.insert(key_of(c));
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

namespace {

Cell cell_from_json(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number_integer() || !j[1].is_number_integer() || !j[2].is_number_integer()) {
    throw ScenarioError(field + ": a cell is an array of three integers [x, y, z]");
  }
  return Cell{j[0].get<std::int32_t>(), j[1].get<std::int32_t>(), j[2].get<std::int32_t>()};
}

template <class T>
void read(const nlohmann::json& j, const char* key, T& out, const std::string& where) {
  if (!j.contains(key)) return;
  try {
    out = j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw ScenarioError(where + key + ": has the wrong type");
  }
}

}  // namespace

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot read the scenario file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ScenarioError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  Scenario s;
  try {
    if (!j.is_object()) throw ScenarioError("the top level must be an object");
    for (const auto& [key, value] : j.items()) {
      static const std::unordered_set<std::string> known = {"name", "zone", "safety", "sensing_range", "drones",
                                                            "static_obstacles", "moving_obstacles", "avoidance",
                                                            "seed", "max_ticks", "tick_ms"};
      if (!known.count(key)) throw ScenarioError(key + ": unknown field");
      (void)value;
    }
    read(j, "name", s.name, "");
    if (!j.contains("zone")) throw ScenarioError("zone: missing (an array [X, Y, Z])");
    const auto& zone = j.at("zone");
    if (!zone.is_array() || zone.size() != 3) throw ScenarioError("zone: an array of three positive integers [X, Y, Z]");
    for (std::size_t i = 0; i < 3; ++i) {
      if (!zone[i].is_number_integer() || zone[i].get<std::int64_t>() <= 0) {
        throw ScenarioError("zone[" + std::to_string(i) + "]: must be a positive integer");
      }
    }
    s.x = zone[0].get<std::uint32_t>();
    s.y = zone[1].get<std::uint32_t>();
    s.z = zone[2].get<std::uint32_t>();
    if (j.contains("safety")) {
      const auto& f = j.at("safety");
      read(f, "spacing_m", s.safety.spacing_m, "safety.");
      read(f, "max_speed_mps", s.safety.max_speed_mps, "safety.");
      read(f, "comm_latency_s", s.safety.comm_latency_s, "safety.");
      read(f, "processing_time_s", s.safety.processing_time_s, "safety.");
      read(f, "sensing_range_m", s.safety.sensing_range_m, "safety.");
    }
    read(j, "sensing_range", s.sensing_range, "");
    if (!j.contains("drones") || !j.at("drones").is_array()) throw ScenarioError("drones: missing (an array of {start, destination})");
    const auto& drones = j.at("drones");
    for (std::size_t i = 0; i < drones.size(); ++i) {
      const std::string f = "drones[" + std::to_string(i) + "]";
      if (!drones[i].contains("start") || !drones[i].contains("destination")) throw ScenarioError(f + ": needs start and destination");
      s.starts.push_back(cell_from_json(drones[i].at("start"), f + ".start"));
      s.destinations.push_back(cell_from_json(drones[i].at("destination"), f + ".destination"));
    }
    if (j.contains("static_obstacles")) {
      const auto& so = j.at("static_obstacles");
      if (!so.is_array()) throw ScenarioError("static_obstacles: an array of cells");
      for (std::size_t i = 0; i < so.size(); ++i) s.static_obstacles.push_back(cell_from_json(so[i], "static_obstacles[" + std::to_string(i) + "]"));
    }
    if (j.contains("moving_obstacles")) {
      const auto& mo = j.at("moving_obstacles");
      read(mo, "count", s.birds.count, "moving_obstacles.");
      read(mo, "move_every", s.birds.move_every, "moving_obstacles.");
      if (mo.contains("initial")) {
        for (std::size_t i = 0; i < mo.at("initial").size(); ++i) {
          s.birds.initial.push_back(cell_from_json(mo.at("initial")[i], "moving_obstacles.initial[" + std::to_string(i) + "]"));
        }
        if (s.birds.count == 0) s.birds.count = static_cast<std::uint32_t>(s.birds.initial.size());
      }
    }
    if (j.contains("avoidance")) {
      const auto& a = j.at("avoidance");
      read(a, "hover_patience", s.navigation.hover_patience, "avoidance.");
      read(a, "wander_limit", s.navigation.wander_limit, "avoidance.");
      read(a, "backtrack_steps", s.navigation.backtrack_steps, "avoidance.");
      read(a, "backtrack_attempts", s.navigation.backtrack_attempts, "avoidance.");
    }
    read(j, "seed", s.seed, "");
    read(j, "max_ticks", s.max_ticks, "");
    read(j, "tick_ms", s.tick_ms, "");
  } catch (const ScenarioError& e) {
    throw ScenarioError(path + ": " + e.what());
  }
  if (s.name.empty()) s.name = path;
  validate(s, path);
  return s;
}

}  // namespace swarmgrid::runtime
