// The offline judge of MAPF result files (movingai.hpp, validate_mapf_result).
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>

#include "swarmgrid/runtime/movingai.hpp"
#include "mapf_cost.hpp"

namespace swarmgrid::runtime {

namespace {

using Pos = MapfCell;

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
    Pos v{0, 0, 0};
    std::size_t k = 0;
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
    out.push_back(v);
    i = close + 1;
  }
  return true;
}

}  // namespace

std::string to_string(const MapfCell& p) {
  return "(" + std::to_string(p[0]) + "," + std::to_string(p[1]) + (p[2] ? "," + std::to_string(p[2]) : "") + ")";
}

MapfResultFile read_mapf_result(std::istream& in, const std::string& path) {
  MapfResultFile r;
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
      r.steps.push_back(std::move(cells));
      r.step_number.push_back(t);
      r.step_line.push_back(no);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) throw ScenarioError(path + ":" + std::to_string(no) + ": expected 'key=value', read '" + line + "'");
    const std::string key = line.substr(0, eq);
    r.fields[key] = line.substr(eq + 1);
    r.field_line[key] = no;
    if (key == "solution") in_solution = true;
  }
  for (const char* required : {"agents", "map_file", "solved", "soc", "makespan", "starts", "goals", "solution"}) {
    if (!r.fields.count(required)) throw ScenarioError(path + ": no '" + std::string(required) + "=' line");
  }
  const std::string& agents = r.fields["agents"];
  if (std::from_chars(agents.data(), agents.data() + agents.size(), r.agents).ec != std::errc{}) {
    throw ScenarioError(path + ":" + std::to_string(r.field_line["agents"]) + ": agents is not a number");
  }
  if (!parse_cells(r.fields["starts"], r.starts) || !parse_cells(r.fields["goals"], r.goals)) throw ScenarioError(path + ": starts= and goals= are lists of (x,y)");
  return r;
}

GridMap2D mapf_result_map(const MapfResultFile& result, const std::string& path, const std::string& map_path) {
  if (!map_path.empty()) return read_movingai_map(map_path);
  const std::filesystem::path beside = std::filesystem::path(path).parent_path() / result.fields.at("map_file");
  if (!std::filesystem::exists(beside)) {
    throw ScenarioError(path + ":" + std::to_string(result.field_line.at("map_file")) + ": map_file=" + result.fields.at("map_file") + " is not beside the result (" +
                        beside.string() + "); give the map with --map");
  }
  return read_movingai_map(beside.string());
}

std::size_t validate_mapf_result(std::istream& in, const std::string& path, const std::string& map_path, std::ostream& report) {
  std::size_t problems = 0;
  const auto problem = [&](std::size_t line, const std::string& what) {
    ++problems;
    report << path << ":" << line << ": " << what << "\n";
  };
  MapfResultFile r = read_mapf_result(in, path);
  auto& fields = r.fields;
  auto& field_line = r.field_line;
  const auto& steps = r.steps;
  const auto& step_line = r.step_line;
  const auto& starts = r.starts;
  const auto& goals = r.goals;
  const std::size_t agents = r.agents;
  for (std::size_t t = 0; t < steps.size(); ++t) {
    if (r.step_number[t] != t) problem(step_line[t], "timestep " + std::to_string(r.step_number[t]) + " where " + std::to_string(t) + " was expected");
  }
  const GridMap2D map = mapf_result_map(r, path, map_path);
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
      if (!free_cell(now[a])) problem(step_line[t], "agent " + std::to_string(a) + " at " + to_string(now[a]) + ", not a free cell of " + map.name);
      if (const auto [it, fresh] = at.emplace(now[a], a); !fresh) {
        problem(step_line[t], "agents " + std::to_string(it->second) + " and " + std::to_string(a) + " both at " + to_string(now[a]));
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
        problem(step_line[t], "agent " + std::to_string(a) + " jumps from " + to_string(before[a]) + " to " + to_string(now[a]));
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
