#include "swarmgrid/runtime/validate.hpp"

#include "swarmgrid/runtime/recording.hpp"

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

namespace {

using Pos = std::array<std::int64_t, 3>;  // 64-bit: a recording's coordinates are whatever its text says

// An integer within +-2^31 (a coordinate: the distances below cannot overflow; an id; a tick), checked
// before it is converted: a float or a larger integer is not one.
std::int64_t integer_of(const nlohmann::json& v, const char* what) {
  constexpr std::int64_t kLimit = std::int64_t{1} << 31;
  const bool fits = v.is_number_integer() &&
                    (v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(kLimit)
                                            : v.get<std::int64_t>() >= -kLimit && v.get<std::int64_t>() <= kLimit);
  if (!fits) throw std::runtime_error(std::string(what) + " is not an integer within +-2^31");
  return v.get<std::int64_t>();
}

Pos pos_of(const nlohmann::json& j) {
  Pos p{};
  for (std::size_t k = 0; k < 3; ++k) p[k] = integer_of(j.at(k), "a coordinate");
  return p;
}

std::int64_t steps(const Pos& a, const Pos& b) { return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]); }

constexpr std::array<Pos, 6> kFaces = {{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};

// The tick's near misses: each pair of face-adjacent drones once, each drone face-adjacent to a bird.
template <class Event>
void near_misses(const std::vector<std::optional<Pos>>& now, const std::map<Pos, std::vector<std::size_t>>& cells,
                 const std::map<std::int64_t, Pos>& birds, const Event& event) {
  std::map<Pos, std::vector<std::int64_t>> bird_cells;
  for (const auto& [id, at] : birds) bird_cells[at].push_back(id);
  for (std::size_t d = 0; d < now.size(); ++d) {
    if (!now[d]) continue;
    const Pos& c = *now[d];
    for (const Pos& f : kFaces) {
      const Pos n{c[0] + f[0], c[1] + f[1], c[2] + f[2]};
      if (const auto it = cells.find(n); it != cells.end()) {
        for (const std::size_t e : it->second) {
          if (e > d) event(false, "drones " + std::to_string(d) + " and " + std::to_string(e) + " are face-adjacent", c);
        }
      }
      if (const auto it = bird_cells.find(n); it != bird_cells.end()) {
        for (const std::int64_t b : it->second) event(false, "drone " + std::to_string(d) + " is face-adjacent to bird " + std::to_string(b), c);
      }
    }
  }
}

// Version 2's fields of one tick line (recording.hpp): the states, and the held cells when given.
template <class Problem>
void check_v2(const nlohmann::json& j, std::size_t drones, const std::vector<std::optional<Pos>>& previous,
              const std::vector<std::optional<Pos>>& now, const Problem& problem) {
  const std::string states = j.at("states").get<std::string>();
  if (states.size() != drones) problem("the states have " + std::to_string(states.size()) + " characters for " + std::to_string(drones) + " drones");
  for (std::size_t d = 0; d < states.size(); ++d) {
    if (!is_recorded_state(states[d])) problem("drone " + std::to_string(d) + "'s state '" + std::string(1, states[d]) + "' is not one of fhrbesac");
  }
  if (!j.contains("held")) return;
  const auto& held = j.at("held");
  if (held.size() != drones) {
    problem("the held cells are " + std::to_string(held.size()) + " for " + std::to_string(drones) + " drones");
    return;
  }
  // Each cell held, by whom: a drone flying at the tick's start (recorded now) holds the cell it was in,
  // and its next one while it moves there.
  std::map<Pos, std::size_t> holder;
  for (std::size_t d = 0; d < previous.size() && d < drones; ++d) {
    if (previous[d] && now[d]) holder.emplace(*previous[d], d);
  }
  for (std::size_t d = 0; d < drones; ++d) {
    const bool was = d < previous.size() && previous[d];
    const bool moved = was && now[d] && *now[d] != *previous[d];
    if (held[d].is_null()) {
      if (moved) problem("drone " + std::to_string(d) + " moved without holding the cell it moved to");
      continue;
    }
    const Pos h = pos_of(held[d]);
    if (!was) continue;  // the first tick of a run: where the drone started is not recorded
    if (steps(*previous[d], h) != 1) problem("drone " + std::to_string(d) + " held a cell that is not a face step from its own");
    if (moved && *now[d] != h) problem("drone " + std::to_string(d) + " moved elsewhere than the cell it held");
    if (const auto [it, fresh] = holder.emplace(h, d); !fresh) {
      problem("drone " + std::to_string(d) + " held a cell drone " + std::to_string(it->second) + " held too");
    }
  }
}

}  // namespace

RecordingCheck validate_recording(std::istream& in, const std::string& name, std::ostream& report, bool collect_events) {
  RecordingCheck check;
  std::string line;
  std::size_t line_no = 0;
  std::set<Pos> statics;
  std::vector<std::optional<Pos>> previous;
  std::map<std::int64_t, Pos> previous_birds;
  std::int64_t tick = 0;
  auto event = [&](bool collision, const std::string& what, const Pos& at) {
    if (collect_events && check.events.size() < kMaxRecordingEvents) check.events.push_back({tick, collision, what, at});
  };
  auto problem = [&](const std::string& what) {
    if (check.problems++ < 20) report << name << ':' << line_no << ": " << what << '\n';
  };
  auto collision = [&](const std::string& what, const Pos& at) {
    problem(what);
    event(true, what, at);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j.contains("zone")) {  // a run's header
        check.version = j.contains("version") ? static_cast<int>(integer_of(j.at("version"), "the version")) : 1;
        if (check.version < 1 || check.version > 2) throw std::runtime_error("version " + std::to_string(check.version) + " is not 1 or 2");
        statics.clear();
        for (const auto& o : j.at("static_obstacles")) statics.insert(pos_of(o));
        previous.clear();
        previous_birds.clear();
        continue;
      }
      ++check.ticks;
      tick = j.contains("tick") ? integer_of(j.at("tick"), "the tick") : static_cast<std::int64_t>(check.ticks - 1);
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
        if (statics.count(c)) collision("drone " + std::to_string(d) + " is inside a static obstacle", c);
        // Collisions are per pair (as the auditor counts them): three drones in a cell are three.
        std::vector<std::size_t>& here = cells[c];
        for (std::size_t other : here) collision("drones " + std::to_string(other) + " and " + std::to_string(d) + " share a cell", c);
        here.push_back(d);
        if (d < previous.size() && previous[d]) {
          const Pos& p = *previous[d];
          if (steps(p, c) > 1) problem("drone " + std::to_string(d) + " moved " + std::to_string(steps(p, c)) + " cells in one tick");
          if (const auto it = were.find(c); it != were.end() && p != c) {
            for (const std::size_t e : it->second) {
              if (e < d && now[e] && *now[e] == p) collision("drones " + std::to_string(e) + " and " + std::to_string(d) + " swapped cells", c);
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
          for (std::size_t d : it->second) collision("drone " + std::to_string(d) + " and bird " + std::to_string(id) + " share a cell", at);
        }
        if (auto it = previous_birds.find(id); it != previous_birds.end() && steps(it->second, at) > 1) {
          problem("bird " + std::to_string(id) + " moved " + std::to_string(steps(it->second, at)) + " cells in one tick");
        }
      }
      if (collect_events) near_misses(now, cells, birds, event);
      if (check.version >= 2) check_v2(j, drones.size(), previous, now, problem);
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
