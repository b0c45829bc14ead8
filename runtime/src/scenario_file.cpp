// A scenario file (JSON, docs/scenario.md), read and validated (scenario.hpp, load_scenario).
#include <cmath>
#include <fstream>
#include <limits>
#include <type_traits>
#include <nlohmann/json.hpp>
#include <unordered_set>

#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

namespace {

Cell cell_from_json(const nlohmann::json& j, const std::string& field) {
  const auto coordinate = [&](const nlohmann::json& v) {
    return v.is_number_integer() && (v.is_number_unsigned() ? v.get<std::uint64_t>() <= 0x7FFFFFFFull
                                                            : v.get<std::int64_t>() >= -0x80000000ll && v.get<std::int64_t>() <= 0x7FFFFFFFll);
  };
  if (!j.is_array() || j.size() != 3 || !coordinate(j[0]) || !coordinate(j[1]) || !coordinate(j[2])) {
    throw ScenarioError(field + ": a cell is an array of three integers [x, y, z]");
  }
  return Cell{j[0].get<std::int32_t>(), j[1].get<std::int32_t>(), j[2].get<std::int32_t>()};
}

// A field of type T, checked before it is converted: a boolean, a finite number, a string, or an integer
// within T's range (never wrapped or truncated). The message names the field and what it must be.
template <class T>
void read(const nlohmann::json& j, const char* key, T& out, const std::string& where) {
  if (!j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  const std::string field = where + key;
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw ScenarioError(field + ": must be true or false");
    out = v.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    using Limits = std::numeric_limits<T>;
    const std::string range = "must be an integer from " + std::to_string(Limits::min()) + " to " + std::to_string(Limits::max());
    if (!v.is_number_integer()) throw ScenarioError(field + ": " + range);
    if (v.is_number_unsigned()) {
      if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(Limits::max())) throw ScenarioError(field + ": " + range);
    } else {
      const std::int64_t i = v.get<std::int64_t>();
      if (i < static_cast<std::int64_t>(Limits::min()) || (i > 0 && static_cast<std::uint64_t>(i) > static_cast<std::uint64_t>(Limits::max()))) {
        throw ScenarioError(field + ": " + range);
      }
    }
    out = v.get<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) throw ScenarioError(field + ": must be a number");
    out = v.get<T>();
  } else {
    if (!v.is_string()) throw ScenarioError(field + ": must be a string");
    out = v.get<T>();
  }
}

}  // namespace

Scenario load_scenario(const std::string& path, std::uint64_t max_memory) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot read the scenario file");
  return parse_scenario(in, path, max_memory);
}

Scenario parse_scenario(std::istream& in, const std::string& path, std::uint64_t max_memory) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // a parse error, or a number too large for a double (out_of_range)
    throw ScenarioError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  Scenario s;
  try {
    if (!j.is_object()) throw ScenarioError("the top level must be an object");
    for (const auto& [key, value] : j.items()) {
      static const std::unordered_set<std::string> known = {"name", "zone", "safety", "sensing_range", "drones",
                                                            "static_obstacles", "moving_obstacles", "avoidance",
                                                            "seed", "max_ticks", "tick_ms", "lifelong", "known_map"};
      if (!known.count(key)) throw ScenarioError(key + ": unknown field");
      (void)value;
    }
    read(j, "name", s.name, "");
    if (!j.contains("zone")) throw ScenarioError("zone: missing (an array [X, Y, Z])");
    const auto& zone = j.at("zone");
    if (!zone.is_array() || zone.size() != 3) throw ScenarioError("zone: an array of three positive integers [X, Y, Z]");
    for (std::size_t i = 0; i < 3; ++i) {
      if (!zone[i].is_number_integer() || zone[i].get<std::int64_t>() <= 0 || zone[i].get<std::uint64_t>() > 0xFFFFFFFFull) {
        throw ScenarioError("zone[" + std::to_string(i) + "]: must be an integer from 1 to 4294967295");
      }
    }
    s.x = zone[0].get<std::uint32_t>();
    s.y = zone[1].get<std::uint32_t>();
    s.z = zone[2].get<std::uint32_t>();
    if (j.contains("safety")) {
      const auto& f = j.at("safety");
      if (!f.is_object()) throw ScenarioError("safety: an object of the paper's eq. 1 quantities");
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
      if (!drones[i].is_object() || !drones[i].contains("start") || !drones[i].contains("destination")) throw ScenarioError(f + ": needs start and destination");
      s.starts.push_back(cell_from_json(drones[i].at("start"), f + ".start"));
      s.destinations.push_back(cell_from_json(drones[i].at("destination"), f + ".destination"));
      for (const auto& [key, value] : drones[i].items()) {
        if (key != "start" && key != "destination" && key != "move_every") throw ScenarioError(f + "." + key + ": unknown field");
        (void)value;
      }
      if (drones[i].contains("move_every")) {
        if (s.move_every.empty()) s.move_every.assign(i, 1u);  // the drones before it move every tick
        read(drones[i], "move_every", s.move_every.emplace_back(), f + ".");
      } else if (!s.move_every.empty()) {
        s.move_every.push_back(1);
      }
    }
    if (j.contains("static_obstacles")) {
      const auto& so = j.at("static_obstacles");
      if (!so.is_array()) throw ScenarioError("static_obstacles: an array of cells");
      for (std::size_t i = 0; i < so.size(); ++i) s.static_obstacles.push_back(cell_from_json(so[i], "static_obstacles[" + std::to_string(i) + "]"));
    }
    if (j.contains("moving_obstacles")) {
      const auto& mo = j.at("moving_obstacles");
      if (!mo.is_object()) throw ScenarioError("moving_obstacles: an object {count, move_every, initial}");
      read(mo, "count", s.birds.count, "moving_obstacles.");
      read(mo, "move_every", s.birds.move_every, "moving_obstacles.");
      if (mo.contains("initial")) {
        if (!mo.at("initial").is_array()) throw ScenarioError("moving_obstacles.initial: an array of cells");
        for (std::size_t i = 0; i < mo.at("initial").size(); ++i) {
          s.birds.initial.push_back(cell_from_json(mo.at("initial")[i], "moving_obstacles.initial[" + std::to_string(i) + "]"));
        }
        if (s.birds.count == 0) s.birds.count = static_cast<std::uint32_t>(s.birds.initial.size());
      }
    }
    if (j.contains("avoidance")) {
      const auto& a = j.at("avoidance");
      if (!a.is_object()) throw ScenarioError("avoidance: an object of Algorithms 2 and 3's parameters");
      read(a, "hover_patience", s.navigation.hover_patience, "avoidance.");
      read(a, "wander_limit", s.navigation.wander_limit, "avoidance.");
      read(a, "backtrack_steps", s.navigation.backtrack_steps, "avoidance.");
      read(a, "backtrack_attempts", s.navigation.backtrack_attempts, "avoidance.");
    }
    read(j, "seed", s.seed, "");
    read(j, "max_ticks", s.max_ticks, "");
    read(j, "tick_ms", s.tick_ms, "");
    read(j, "lifelong", s.lifelong, "");
    read(j, "known_map", s.known_map, "");
  } catch (const ScenarioError& e) {
    throw ScenarioError(path + ": " + e.what());
  }
  if (s.name.empty()) s.name = path;
  validate(s, path, max_memory);
  return s;
}

}  // namespace swarmgrid::runtime
