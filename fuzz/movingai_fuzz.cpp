// libFuzzer target: the MovingAI readers (runtime/movingai.hpp). The input is a map file, then a line
// "----", then a scenario file for it. Whatever the bytes, each reader returns or throws ScenarioError
// naming its file; a map and agents that were read make a scenario (validated like any other) or are
// refused with ScenarioError. Any other exception, a crash, a leak or a sanitizer report is a defect.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "swarmgrid/runtime/movingai.hpp"
#include "swarmgrid/runtime/scenario.hpp"

using namespace swarmgrid::runtime;

namespace {
void expect_named(const ScenarioError& e, const char* file) {
  if (std::string(e.what()).rfind(file, 0) != 0) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t cut = text.find("\n----\n");
  std::istringstream map_in(text.substr(0, cut));
  GridMap2D map;
  try {
    map = parse_movingai_map(map_in, "fuzz.map");
  } catch (const ScenarioError& e) {
    expect_named(e, "fuzz.map");
    return 0;
  }
  if (cut == std::string::npos) return 0;
  std::istringstream scen_in(text.substr(cut + 6));
  std::vector<MapfAgent> agents;
  try {
    agents = parse_movingai_scen(scen_in, "fuzz.scen", map, 16);
  } catch (const ScenarioError& e) {
    expect_named(e, "fuzz.scen");
    return 0;
  }
  try {
    const Scenario s = movingai_scenario(map, agents, 1 + static_cast<std::uint32_t>(size % 3), size % 2 == 0, "fuzz");
    validate(s, "fuzz", std::uint64_t{64} << 20);
  } catch (const ScenarioError&) {
    return 0;
  }
  return 0;
}
