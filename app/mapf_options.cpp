// The MovingAI options of `swarmgrid run` and the result file (mapf_options.hpp).
#include "mapf_options.hpp"

#include <filesystem>

namespace swarmgrid::app {

void add_mapf_options(CLI::App* run, MapfOptions& o, const std::vector<CLI::Option*>& exclusive) {
  o.map_option = run->add_option("--map", o.map, "a MovingAI grid map (.map): the zone, its blocked cells extruded through every layer")
                     ->check(CLI::ExistingFile);
  auto* scen = run->add_option("--scen", o.scen, "a MovingAI scenario (.scen) for --map: the agents' starts and goals")->check(CLI::ExistingFile);
  auto* agents = run->add_option("--agents", o.agents, "the first N agents of --scen")->check(CLI::Range(1u, 1000000u));
  auto* height = run->add_option("--height", o.height, "layers of the zone built from --map (agents on z = 0)")->check(CLI::Range(1u, 1024u))->capture_default_str();
  auto* known = run->add_flag("--known-map", o.known_map, "every static obstacle reported at tick 0 (MAPF's known map) instead of sensed in flight");
  auto* result = run->add_option("--result", o.result, "write the run as a MAPF result file (pibt2 / LaCAM format) to FILE");
  o.map_option->needs(scen)->needs(agents);
  scen->needs(o.map_option);
  agents->needs(o.map_option);
  height->needs(o.map_option);
  known->needs(o.map_option);
  result->needs(o.map_option);
  for (CLI::Option* other : exclusive) o.map_option->excludes(other);
}

bool mapf_asked(const MapfOptions& o) { return !o.map.empty(); }

runtime::Scenario mapf_scenario(const MapfOptions& o) {
  const runtime::GridMap2D map = runtime::read_movingai_map(o.map);
  const std::vector<runtime::MapfAgent> agents = runtime::read_movingai_scen(o.scen, map, o.agents);
  const std::string name = std::filesystem::path(o.scen).stem().string() + " x" + std::to_string(o.agents) + (o.known_map ? " known" : "");
  return runtime::movingai_scenario(map, agents, o.height, o.known_map, name);
}

MapfRecorder::MapfRecorder(const runtime::Scenario& s, const MapfOptions& o, std::string solver) {
  run_.map_file = std::filesystem::path(o.map).filename().string();
  run_.solver = std::move(solver);
  run_.goals = s.destinations;
  run_.three_d = s.z > 1;
  run_.steps.push_back(s.starts);
  runtime::StaticMap paths(s);
  for (std::size_t i = 0; i < s.starts.size(); ++i) run_.lower_bounds.push_back(paths.shortest_path_length(s.starts[i], s.destinations[i]));
}

void MapfRecorder::attach(runtime::RunConfig& config) {
  config.on_tick = [this](std::uint32_t, const std::vector<runtime::Cell>& positions) { run_.steps.push_back(positions); };
}

void MapfRecorder::write(std::ostream& out, double comp_time_ms) {
  run_.comp_time_ms = comp_time_ms;
  runtime::write_mapf_result(out, run_);
}

}  // namespace swarmgrid::app
