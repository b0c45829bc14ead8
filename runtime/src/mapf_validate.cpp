// The offline judge of MAPF result files (movingai.hpp, validate_mapf_result).
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "swarmgrid/runtime/movingai.hpp"
#include "mapf_cost.hpp"

namespace swarmgrid::runtime {

namespace {

using Pos = std::tuple<std::int64_t, std::int64_t, std::int64_t>;

// "(x,y),(x,y,z),..." into positions (z = 0 when absent); false if malformed.
bool parse_cells(const std::string& text, std::vector<Pos>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == ',') {
      ++i;
      continue;
    }
    if (text[i] != '(') return false;
    const std::size_t close = text.find(')', i);
    if (close == std::string::npos) return false;
    std::int64_t v[3] = {0, 0, 0};
    int k = 0;
    const char* p = text.data() + i + 1;
    const char* end = text.data() + close;
    while (p < end && k < 3) {
      const auto [next, ec] = std::from_chars(p, end, v[k]);
      if (ec != std::errc{}) return false;
      ++k;
      p = next;
      if (p < end && *p == ',') ++p;
    }
    if (p != end || k < 2) return false;
    out.emplace_back(v[0], v[1], v[2]);
    i = close + 1;
  }
  return true;
}

std::string show(const Pos& p) {
  return "(" + std::to_string(std::get<0>(p)) + "," + std::to_string(std::get<1>(p)) + (std::get<2>(p) ? "," + std::to_string(std::get<2>(p)) : "") + ")";
}

}  // namespace

std::size_t validate_mapf_result(std::istream& in, const std::string& path, const std::string& map_path, std::ostream& report) {
  std::size_t problems = 0;
  const auto problem = [&](std::size_t line, const std::string& what) {
    ++problems;
    report << path << ":" << line << ": " << what << "\n";
  };
  std::map<std::string, std::string> fields;
  std::map<std::string, std::size_t> field_line;
  std::vector<std::vector<Pos>> steps;
  std::vector<std::size_t> step_line;
  std::string line;
  std::size_t no = 0;
  bool in_solution = false;
  while (std::getline(in, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (in_solution) {
      const std::size_t colon = line.find(':');
      std::size_t t = 0;
      std::vector<Pos> cells;
      if (colon == std::string::npos || std::from_chars(line.data(), line.data() + colon, t).ec != std::errc{} || !parse_cells(line.substr(colon + 1), cells)) {
        throw ScenarioError(path + ":" + std::to_string(no) + ": a solution line is 't:(x,y),(x,y),...'");
      }
      if (t != steps.size()) problem(no, "timestep " + std::to_string(t) + " where " + std::to_string(steps.size()) + " was expected");
      steps.push_back(std::move(cells));
      step_line.push_back(no);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) throw ScenarioError(path + ":" + std::to_string(no) + ": expected 'key=value', read '" + line + "'");
    const std::string key = line.substr(0, eq);
    fields[key] = line.substr(eq + 1);
    field_line[key] = no;
    if (key == "solution") in_solution = true;
  }
  for (const char* required : {"agents", "map_file", "solved", "soc", "makespan", "starts", "goals", "solution"}) {
    if (!fields.count(required)) throw ScenarioError(path + ": no '" + std::string(required) + "=' line");
  }
  std::size_t agents = 0;
  if (std::from_chars(fields["agents"].data(), fields["agents"].data() + fields["agents"].size(), agents).ec != std::errc{}) {
    throw ScenarioError(path + ":" + std::to_string(field_line["agents"]) + ": agents is not a number");
  }
  std::string map_file = map_path;
  if (map_file.empty()) map_file = (std::filesystem::path(path).parent_path() / fields["map_file"]).string();
  const GridMap2D map = read_movingai_map(map_file);
  std::vector<Pos> starts, goals;
  if (!parse_cells(fields["starts"], starts) || !parse_cells(fields["goals"], goals)) throw ScenarioError(path + ": starts= and goals= are lists of (x,y)");
  if (starts.size() != agents) problem(field_line["starts"], std::to_string(starts.size()) + " starts for " + std::to_string(agents) + " agents");
  if (goals.size() != agents) problem(field_line["goals"], std::to_string(goals.size()) + " goals for " + std::to_string(agents) + " agents");
  if (steps.empty()) problem(field_line["solution"], "the solution has no timestep");
  const auto free_cell = [&](const Pos& p) {
    const auto [x, y, z] = p;
    return x >= 0 && y >= 0 && x < map.width && y < map.height && z >= 0 && !map.is_blocked(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y));
  };
  for (std::size_t t = 0; t < steps.size(); ++t) {
    const std::vector<Pos>& now = steps[t];
    if (now.size() != agents) {
      problem(step_line[t], std::to_string(now.size()) + " positions for " + std::to_string(agents) + " agents");
      continue;
    }
    std::map<Pos, std::size_t> at;
    for (std::size_t a = 0; a < agents; ++a) {
      if (!free_cell(now[a])) problem(step_line[t], "agent " + std::to_string(a) + " at " + show(now[a]) + ", not a free cell of " + map.name);
      if (const auto [it, fresh] = at.emplace(now[a], a); !fresh) {
        problem(step_line[t], "agents " + std::to_string(it->second) + " and " + std::to_string(a) + " both at " + show(now[a]));
      }
    }
    if (t == 0) {
      if (now != starts) problem(step_line[t], "timestep 0 is not starts=");
      continue;
    }
    const std::vector<Pos>& before = steps[t - 1];
    if (before.size() != agents) continue;
    for (std::size_t a = 0; a < agents; ++a) {
      const auto [x0, y0, z0] = before[a];
      const auto [x1, y1, z1] = now[a];
      if (std::abs(x1 - x0) + std::abs(y1 - y0) + std::abs(z1 - z0) > 1) {
        problem(step_line[t], "agent " + std::to_string(a) + " jumps from " + show(before[a]) + " to " + show(now[a]));
      }
      if (now[a] == before[a]) continue;
      if (const auto it = at.find(before[a]); it != at.end() && before[it->second] == now[a]) {
        if (a < it->second) problem(step_line[t], "agents " + std::to_string(a) + " and " + std::to_string(it->second) + " swap cells");
      }
    }
  }
  // The totals: each agent's cost is the first timestep from which it stays at its goal.
  std::int64_t soc = 0, makespan = 0;
  bool all_there = !steps.empty() && steps.back().size() == agents;
  for (std::size_t a = 0; a < agents && a < goals.size(); ++a) {
    const std::int64_t cost = internal::mapf_cost(steps, a, goals[a]);
    if (all_there && steps.back()[a] != goals[a]) all_there = false;
    soc += cost;
    makespan = std::max(makespan, cost);
  }
  const bool solved = fields["solved"] == "1";
  if (solved && !all_there) problem(field_line["solved"], "solved=1 but not every agent ends at its goal");
  if (solved && fields["soc"] != std::to_string(soc)) problem(field_line["soc"], "soc=" + fields["soc"] + " but the solution's is " + std::to_string(soc));
  if (solved && fields["makespan"] != std::to_string(makespan)) {
    problem(field_line["makespan"], "makespan=" + fields["makespan"] + " but the solution's is " + std::to_string(makespan));
  }
  report << path << ": " << agents << " agents, " << steps.size() << " timesteps on " << map.name << ", " << (solved ? "solved" : "not solved") << ", "
         << problems << (problems == 1 ? " problem\n" : " problems\n");
  return problems;
}

}  // namespace swarmgrid::runtime
