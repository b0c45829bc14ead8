#pragma once
// `swarmgrid run --map FILE.map --scen FILE.scen --agents N [--height H] [--known-map] [--result FILE]`: a
// MovingAI instance (runtime/movingai.hpp) as the run's scenario, and the run written as a MAPF result
// file (pibt2 / LaCAM's format) that mapf tools and `swarmgrid validate` read.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "swarmgrid/runtime/movingai.hpp"
#include "swarmgrid/runtime/run_config.hpp"

namespace swarmgrid::app {

struct MapfOptions {
  std::string map, scen, result;
  std::uint32_t agents = 0;
  std::uint32_t height = 1;
  bool known_map = false;
  CLI::Option* map_option = nullptr;
};

// Adds the options to `run`; --map needs --scen and --agents, and excludes `exclusive` (--scenario, ...).
void add_mapf_options(CLI::App* run, MapfOptions& o, const std::vector<CLI::Option*>& exclusive);
bool mapf_asked(const MapfOptions& o);
// The instance as a scenario (read and validated; errors name the file and line).
runtime::Scenario mapf_scenario(const MapfOptions& o);

// Collects one run's timesteps (RunConfig::on_tick) and writes its result file.
class MapfRecorder {
 public:
  MapfRecorder(const runtime::Scenario& s, const MapfOptions& o, std::string solver);
  void attach(runtime::RunConfig& config);
  void write(std::ostream& out, double comp_time_ms);

 private:
  runtime::MapfRun run_;
};

}  // namespace swarmgrid::app
