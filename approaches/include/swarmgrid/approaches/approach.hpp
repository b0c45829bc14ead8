#pragma once
// Approach: one way of flying the swarm (the paper's `proposed`, PIBT, the offline planners), as the
// registry (registry.hpp) lists it: its name, what it is, its own parameters, and its Pilot, the side of
// the tick loop it implements (runtime/pilot.hpp). A new approach is one file here (its Approach and its
// Pilot) and one line in src/registry.cpp.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "swarmgrid/runtime/metrics.hpp"
#include "swarmgrid/runtime/pilot.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::approaches {

// A tunable count of an approach, bound to the Approach object that owns it: the command line sets it
// (--<flag>, within [min, max]) and runs.json reports it (under the approach's name, as `key`).
struct Parameter {
  std::string key;
  std::string flag;  // empty: reported, not settable from the command line
  std::string help;
  std::uint32_t* value;
  std::uint32_t min = 1, max = 1;
};

class Approach {
 public:
  virtual ~Approach() = default;
  // The `approach` column of runs.csv and the command line's --approach value.
  virtual std::string_view name() const noexcept = 0;
  // One line: what it is and whose it is (the command line's help, `swarmgrid approaches`).
  virtual std::string_view summary() const noexcept = 0;
  // Its parameters, bound to this object: set them before run().
  virtual std::vector<Parameter> parameters() { return {}; }
  // Its side of the tick loop for one run of s.
  virtual std::unique_ptr<runtime::Pilot> pilot(const runtime::Scenario& s, const runtime::RunConfig& config) const = 0;
};

// One run of the approach on s (runtime::fly with its pilot); the metrics carry its name.
runtime::RunMetrics run(const Approach& approach, const runtime::Scenario& s, const runtime::RunConfig& config);

}  // namespace swarmgrid::approaches
