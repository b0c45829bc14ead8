#pragma once
// The MovingAI benchmarks (Sturtevant 2012; Stern et al. 2019), in and out: grid maps and MAPF scenario
// files read into a Scenario, and a run written as a MAPF result file that the pibt2 / LaCAM tools and
// mapf-visualizer read, and that `swarmgrid validate` checks.
//
// MAP (`.map`): `type octile`, `height H`, `width W`, `map`, then H rows of W characters: `.`, `G`, `S`
// free; `@`, `O`, `T`, `W` blocked; (0,0) the upper-left corner, x the column, y the row.
// SCENARIO (`.scen`): `version 1` (or `version 1.0`), then one agent a line, tab-separated: bucket, map
// name, width, height, start x, start y, goal x, goal y, optimal length (8-connected, not used: the bounds
// are computed on the 4-connected grid).
// Every error names the file and the line (and the column, for a map character) and says what is wrong;
// nothing is allocated before the sizes are checked (a map of at most kMaxMapCells cells).
//
// AS A SCENARIO: a zone W x H x `height` layers, each blocked cell extruded through every layer, agents
// on z = 0; no birds; max_ticks ten times the largest shortest-path length; `known_map` as asked
// (Scenario::known_map); the run ends when every agent is at its goal at once (Scenario::all_at_once).

#include <array>
#include <cstdint>
#include <istream>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

inline constexpr std::uint64_t kMaxMapCells = std::uint64_t{1} << 24;

struct GridMap2D {
  std::string name;  // the file's name without its directory
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> blocked;  // width * height, row by row
  bool is_blocked(std::uint32_t x, std::uint32_t y) const { return blocked[std::size_t{y} * width + x] != 0; }
};

struct MapfAgent {
  std::uint32_t sx = 0, sy = 0, gx = 0, gy = 0;
};

// Throws ScenarioError("<path>:<line>[:<column>]: <what>").
GridMap2D read_movingai_map(const std::string& path);
GridMap2D parse_movingai_map(std::istream& in, const std::string& path);
// The first `agents` agents of the file (all of them for 0); a file with fewer is an error, as is a line
// whose width or height differ from the map's or whose cells are outside it or blocked.
std::vector<MapfAgent> read_movingai_scen(const std::string& path, const GridMap2D& map, std::size_t agents);
std::vector<MapfAgent> parse_movingai_scen(std::istream& in, const std::string& path, const GridMap2D& map, std::size_t agents);

Scenario movingai_scenario(const GridMap2D& map, const std::vector<MapfAgent>& agents, std::uint32_t height, bool known_map,
                           const std::string& name);

// A run as a MAPF result (pibt2 / LaCAM's format): `agents=`, `map_file=`, `solver=`, `solved=`, `soc=`,
// `lb_soc=`, `makespan=`, `lb_makespan=`, `comp_time=` (ms), `starts=`, `goals=`, then `solution=` and one
// line `t:(x,y),(x,y),...` per timestep from 0 (the starts) to the last (`(x,y,z)` when the zone has more
// than one layer). An agent's cost is the first timestep from which it stays at its goal; `solved` is 1
// when every agent ends at its goal.
struct MapfRun {
  std::string map_file, solver;
  std::vector<Cell> goals;
  std::vector<std::vector<Cell>> steps;  // steps[t][agent], steps[0] the starts
  std::vector<std::int64_t> lower_bounds;  // per agent: its shortest path length
  double comp_time_ms = 0;
  bool three_d = false;
};
void write_mapf_result(std::ostream& out, const MapfRun& run);

// A result file read back, unchecked (the judge's and the viewer's input): its `key=value` fields with
// their line numbers, and the solution's timesteps, each with the number it gives itself and its line.
// Throws ScenarioError naming the line for text that is not a result file (a line that is neither
// `key=value` nor, after `solution=`, `t:(x,y),...`), and for a missing field the judge needs.
using MapfCell = std::array<std::int64_t, 3>;  // (x, y, z), z = 0 for a 2D file
struct MapfResultFile {
  std::map<std::string, std::string> fields;
  std::map<std::string, std::size_t> field_line;
  std::vector<std::vector<MapfCell>> steps;
  std::vector<std::size_t> step_number, step_line;
  std::vector<MapfCell> starts, goals;
  std::size_t agents = 0;
};
MapfResultFile read_mapf_result(std::istream& in, const std::string& path);
// "(x,y)", or "(x,y,z)" off the first layer: a cell as messages about a result file show it.
std::string to_string(const MapfCell& c);
// The map a result file names (`map_file=`, resolved beside the result file unless `map_path` is given).
GridMap2D mapf_result_map(const MapfResultFile& result, const std::string& path, const std::string& map_path);

// Checks a result file against its map (`map_file=`, resolved beside the result file unless `map_path`
// is given): every timestep lists every agent on a free cell of the map, agents move by at most one
// face step a timestep, no two share a cell or swap, the first timestep is `starts=` and, when solved, the
// last is `goals=`, and soc and makespan are what the solution says. Prints one line per problem and a
// summary to `report`; returns the problems found.
std::size_t validate_mapf_result(std::istream& in, const std::string& path, const std::string& map_path, std::ostream& report);

}  // namespace swarmgrid::runtime
