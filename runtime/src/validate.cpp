#include "swarmgrid/runtime/validate.hpp"

#include <array>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace swarmgrid::runtime {

RecordingCheck validate_recording(std::istream& in, const std::string& name, std::ostream& report) {
  using Pos = std::array<std::int64_t, 3>;  // 64-bit: a recording's coordinates are whatever its text says
  RecordingCheck check;
  std::string line;
  std::size_t line_no = 0;
  std::set<Pos> statics;
  std::vector<std::optional<Pos>> previous;
  std::map<std::int64_t, Pos> previous_birds;
  auto problem = [&](const std::string& what) {
    if (check.problems++ < 20) report << name << ':' << line_no << ": " << what << '\n';
  };
  // An integer within +-2^31 (a coordinate: the distances below cannot overflow; an id), checked before it
  // is converted: a float or a larger integer is not one.
  auto integer_of = [](const nlohmann::json& v, const char* what) {
    constexpr std::int64_t kLimit = std::int64_t{1} << 31;
    const bool fits = v.is_number_integer() &&
                      (v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(kLimit)
                                              : v.get<std::int64_t>() >= -kLimit && v.get<std::int64_t>() <= kLimit);
    if (!fits) throw std::runtime_error(std::string(what) + " is not an integer within +-2^31");
    return v.get<std::int64_t>();
  };
  auto pos_of = [&](const nlohmann::json& j) {
    Pos p{};
    for (std::size_t k = 0; k < 3; ++k) p[k] = integer_of(j.at(k), "a coordinate");
    return p;
  };
  auto steps = [](const Pos& a, const Pos& b) { return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]); };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j.contains("zone")) {  // a run's header
        statics.clear();
        for (const auto& o : j.at("static_obstacles")) statics.insert(pos_of(o));
        previous.clear();
        previous_birds.clear();
        continue;
      }
      ++check.ticks;
      const auto& drones = j.at("drones");
      std::vector<std::optional<Pos>> now(drones.size());
      std::map<Pos, std::vector<std::size_t>> cells;  // the drones in each occupied cell
      std::map<Pos, std::vector<std::size_t>> were;   // the drones in each cell the tick before
      for (std::size_t e = 0; e < previous.size(); ++e) {
        if (previous[e]) were[*previous[e]].push_back(e);
      }
      for (std::size_t d = 0; d < drones.size(); ++d) {
        if (drones[d].is_null()) continue;
        now[d] = pos_of(drones[d]);
        const Pos& c = *now[d];
        if (statics.count(c)) problem("drone " + std::to_string(d) + " is inside a static obstacle");
        // Collisions are per pair (as the auditor counts them): three drones in a cell are three.
        std::vector<std::size_t>& here = cells[c];
        for (std::size_t other : here) problem("drones " + std::to_string(other) + " and " + std::to_string(d) + " share a cell");
        here.push_back(d);
        if (d < previous.size() && previous[d]) {
          const Pos& p = *previous[d];
          if (steps(p, c) > 1) problem("drone " + std::to_string(d) + " moved " + std::to_string(steps(p, c)) + " cells in one tick");
          if (const auto it = were.find(c); it != were.end() && p != c) {
            for (const std::size_t e : it->second) {
              if (e < d && now[e] && *now[e] == p) problem("drones " + std::to_string(e) + " and " + std::to_string(d) + " swapped cells");
            }
          }
        }
      }
      std::map<std::int64_t, Pos> birds;
      for (const auto& b : j.at("birds")) {
        const std::int64_t id = integer_of(b.at("id"), "a bird's id");
        const Pos at = pos_of(b.at("at"));
        birds[id] = at;
        if (auto it = cells.find(at); it != cells.end()) {
          for (std::size_t d : it->second) problem("drone " + std::to_string(d) + " and bird " + std::to_string(id) + " share a cell");
        }
        if (auto it = previous_birds.find(id); it != previous_birds.end() && steps(it->second, at) > 1) {
          problem("bird " + std::to_string(id) + " moved " + std::to_string(steps(it->second, at)) + " cells in one tick");
        }
      }
      previous = std::move(now);
      previous_birds = std::move(birds);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(name + ":" + std::to_string(line_no) + ": not a recording line (" + e.what() + ")");
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(name + ":" + std::to_string(line_no) + ": not a recording line (" + e.what() + ")");
    }
  }
  report << name << ": " << check.ticks << " ticks, " << check.problems << " problem(s)\n";
  return check;
}

}  // namespace swarmgrid::runtime
