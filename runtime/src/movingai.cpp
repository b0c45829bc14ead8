// MovingAI maps and scenarios read into a Scenario, and a run written as a MAPF result (movingai.hpp).
#include "swarmgrid/runtime/movingai.hpp"

#include "mapf_cost.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace swarmgrid::runtime {

namespace {

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& what) {
  throw ScenarioError(path + ":" + std::to_string(line) + ": " + what);
}

// The line without a trailing carriage return (files written on Windows).
bool next_line(std::istream& in, std::string& line) {
  if (!std::getline(in, line)) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

// "key value" with an unsigned value in [1, max].
std::uint32_t header_number(const std::string& line, const std::string& key, std::uint64_t max, const std::string& path, std::size_t no) {
  std::istringstream words(line);
  std::string k, v, rest;
  words >> k >> v;
  if (k != key || v.empty() || (words >> rest)) fail(path, no, "expected '" + key + " N', read '" + line + "'");
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
  if (ec != std::errc{} || end != v.data() + v.size() || n == 0 || n > max) {
    fail(path, no, key + ": '" + v + "' is not a whole number from 1 to " + std::to_string(max));
  }
  return static_cast<std::uint32_t>(n);
}

std::uint32_t field_number(const std::string& text, const std::string& what, const std::string& path, std::size_t no) {
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc{} || end != text.data() + text.size() || n > 0xFFFFFFFFu) fail(path, no, what + ": '" + text + "' is not a whole number");
  return static_cast<std::uint32_t>(n);
}

}  // namespace

GridMap2D parse_movingai_map(std::istream& in, const std::string& path) {
  GridMap2D m;
  m.name = std::filesystem::path(path).filename().string();
  std::string line;
  std::size_t no = 0;
  const auto need = [&](const char* what) {
    if (!next_line(in, line)) fail(path, no + 1, std::string("the file ends before ") + what);
    ++no;
  };
  need("'type octile'");
  if (line != "type octile") fail(path, no, "expected 'type octile', read '" + line + "'");
  need("'height'");
  m.height = header_number(line, "height", kMaxMapCells, path, no);
  need("'width'");
  m.width = header_number(line, "width", kMaxMapCells, path, no);
  if (std::uint64_t{m.width} * m.height > kMaxMapCells) {
    fail(path, no, "the map has " + std::to_string(std::uint64_t{m.width} * m.height) + " cells, more than the " + std::to_string(kMaxMapCells) + " read");
  }
  need("'map'");
  if (line != "map") fail(path, no, "expected 'map', read '" + line + "'");
  m.blocked.assign(std::size_t{m.width} * m.height, 0);
  for (std::uint32_t y = 0; y < m.height; ++y) {
    need("the last row of the map");
    if (line.size() != m.width) fail(path, no, "row " + std::to_string(y) + " has " + std::to_string(line.size()) + " cells, not " + std::to_string(m.width));
    for (std::uint32_t x = 0; x < m.width; ++x) {
      switch (line[x]) {
        case '.': case 'G': case 'S': break;
        case '@': case 'O': case 'T': case 'W': m.blocked[std::size_t{y} * m.width + x] = 1; break;
        default: {
          const unsigned char c = static_cast<unsigned char>(line[x]);
          std::ostringstream what;
          what << "column " << (x + 1) << ": '" << (c >= 0x20 && c < 0x7F ? std::string(1, line[x]) : "\\x" + [&] {
            std::ostringstream h;
            h << std::hex << static_cast<int>(c);
            return h.str();
          }()) << "' is not a map cell (free: . G S; blocked: @ O T W)";
          throw ScenarioError(path + ":" + std::to_string(no) + ":" + std::to_string(x + 1) + ": " + what.str());
        }
      }
    }
  }
  while (next_line(in, line)) {
    ++no;
    if (!line.empty()) fail(path, no, "text after the map's last row");
  }
  return m;
}

GridMap2D read_movingai_map(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot read the map file");
  return parse_movingai_map(in, path);
}

std::vector<MapfAgent> parse_movingai_scen(std::istream& in, const std::string& path, const GridMap2D& map, std::size_t agents) {
  std::string line;
  std::size_t no = 1;
  if (!next_line(in, line)) fail(path, 1, "the file is empty (expected 'version 1')");
  if (line != "version 1" && line != "version 1.0") fail(path, 1, "expected 'version 1', read '" + line + "'");
  std::vector<MapfAgent> out;
  while ((agents == 0 || out.size() < agents) && next_line(in, line)) {
    ++no;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::size_t from = 0;
    for (std::size_t tab; (tab = line.find('\t', from)) != std::string::npos; from = tab + 1) f.push_back(line.substr(from, tab - from));
    f.push_back(line.substr(from));
    if (f.size() != 9) fail(path, no, "expected 9 tab-separated fields (bucket, map, width, height, start x, start y, goal x, goal y, length), read " + std::to_string(f.size()));
    const std::uint32_t w = field_number(f[2], "width", path, no), h = field_number(f[3], "height", path, no);
    if (w != map.width || h != map.height) {
      fail(path, no, "the scenario is for a " + std::to_string(w) + " x " + std::to_string(h) + " map, " + map.name + " is " + std::to_string(map.width) + " x " + std::to_string(map.height));
    }
    MapfAgent a{field_number(f[4], "start x", path, no), field_number(f[5], "start y", path, no), field_number(f[6], "goal x", path, no),
                field_number(f[7], "goal y", path, no)};
    for (const auto& [x, y, what] : {std::tuple{a.sx, a.sy, "start"}, std::tuple{a.gx, a.gy, "goal"}}) {
      if (x >= map.width || y >= map.height) fail(path, no, std::string(what) + " (" + std::to_string(x) + "," + std::to_string(y) + ") is outside the map");
      if (map.is_blocked(x, y)) fail(path, no, std::string(what) + " (" + std::to_string(x) + "," + std::to_string(y) + ") is a blocked cell of " + map.name);
    }
    out.push_back(a);
  }
  if (agents != 0 && out.size() < agents) fail(path, no, "has " + std::to_string(out.size()) + " agents, " + std::to_string(agents) + " were asked for");
  return out;
}

std::vector<MapfAgent> read_movingai_scen(const std::string& path, const GridMap2D& map, std::size_t agents) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot read the scenario file");
  return parse_movingai_scen(in, path, map, agents);
}

Scenario movingai_scenario(const GridMap2D& map, const std::vector<MapfAgent>& agents, std::uint32_t height, bool known_map,
                           const std::string& name) {
  if (height == 0) throw ScenarioError(name + ": the height must be at least one layer");
  Scenario s;
  s.name = name;
  s.x = map.width;
  s.y = map.height;
  s.z = height;
  s.known_map = known_map;
  s.all_at_once = true;
  for (std::uint32_t z = 0; z < height; ++z) {
    for (std::uint32_t y = 0; y < map.height; ++y) {
      for (std::uint32_t x = 0; x < map.width; ++x) {
        if (map.is_blocked(x, y)) s.static_obstacles.push_back({static_cast<std::int32_t>(x), static_cast<std::int32_t>(y), static_cast<std::int32_t>(z)});
      }
    }
  }
  for (const MapfAgent& a : agents) {
    s.starts.push_back({static_cast<std::int32_t>(a.sx), static_cast<std::int32_t>(a.sy), 0});
    s.destinations.push_back({static_cast<std::int32_t>(a.gx), static_cast<std::int32_t>(a.gy), 0});
  }
  // Ten times the largest lower bound (the validation below checks reachability and uniqueness).
  StaticMap paths(s);
  std::int64_t longest = 1;
  for (std::size_t i = 0; i < s.starts.size(); ++i) longest = std::max(longest, paths.shortest_path_length(s.starts[i], s.destinations[i]));
  s.max_ticks = static_cast<std::uint32_t>(std::min<std::int64_t>(10 * longest, 0xFFFFFFFFll));
  validate(s, name);
  return s;
}

void write_mapf_result(std::ostream& out, const MapfRun& run) {
  const std::size_t n = run.goals.size();
  const auto cell = [&](const Cell& c) {
    return "(" + std::to_string(c.x) + "," + std::to_string(c.y) + (run.three_d ? "," + std::to_string(c.z) : "") + ")";
  };
  std::int64_t soc = 0, makespan = 0, lb_soc = 0, lb_makespan = 0;
  bool solved = !run.steps.empty();
  for (std::size_t a = 0; a < n; ++a) {
    const std::int64_t cost = internal::mapf_cost(run.steps, a, run.goals[a]);
    if (run.steps.empty() || run.steps.back()[a] != run.goals[a]) solved = false;
    soc += cost;
    makespan = std::max(makespan, cost);
    lb_soc += run.lower_bounds[a];
    lb_makespan = std::max(lb_makespan, run.lower_bounds[a]);
  }
  out << "agents=" << n << "\nmap_file=" << run.map_file << "\nsolver=" << run.solver << "\nsolved=" << (solved ? 1 : 0) << "\nsoc=" << soc
      << "\nlb_soc=" << lb_soc << "\nmakespan=" << makespan << "\nlb_makespan=" << lb_makespan
      << "\ncomp_time=" << static_cast<std::int64_t>(run.comp_time_ms + 0.5) << "\nstarts=";
  for (std::size_t a = 0; a < n && !run.steps.empty(); ++a) out << cell(run.steps[0][a]) << ",";
  out << "\ngoals=";
  for (std::size_t a = 0; a < n; ++a) out << cell(run.goals[a]) << ",";
  out << "\nsolution=\n";
  for (std::size_t t = 0; t < run.steps.size(); ++t) {
    out << t << ":";
    for (std::size_t a = 0; a < n; ++a) out << cell(run.steps[t][a]) << ",";
    out << "\n";
  }
}

}  // namespace swarmgrid::runtime
