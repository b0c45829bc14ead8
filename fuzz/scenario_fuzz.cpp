// libFuzzer target: the scenario loader and validator (runtime/scenario.hpp). Whatever the bytes,
// parse_scenario returns a scenario that validate() accepts or throws ScenarioError naming the file; any
// other exception, a crash, a leak or a sanitizer report is a defect. The memory budget is small, so that
// a short input cannot ask for more than the fuzzer's RSS limit.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "swarmgrid/runtime/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const swarmgrid::runtime::Scenario s = swarmgrid::runtime::parse_scenario(in, "fuzz.json", std::uint64_t{64} << 20);
    swarmgrid::runtime::validate(s, "fuzz.json", std::uint64_t{64} << 20);  // what was accepted stays accepted
  } catch (const swarmgrid::runtime::ScenarioError& e) {
    if (std::string(e.what()).rfind("fuzz.json", 0) != 0) __builtin_trap();  // every message names the file
  }
  return 0;
}
