// The list of approaches (registry.hpp), and a run of one.
#include "swarmgrid/approaches/registry.hpp"

#include <stdexcept>

#include "swarmgrid/runtime/tick_loop.hpp"

namespace swarmgrid::approaches {

// Each approach's file defines its factory.
std::unique_ptr<Approach> make_proposed();
std::unique_ptr<Approach> make_guided();
std::unique_ptr<Approach> make_pso();
std::unique_ptr<Approach> make_ga();
std::unique_ptr<Approach> make_rrt();
std::unique_ptr<Approach> make_rrtstar();
std::unique_ptr<Approach> make_pibt();

Registry::Registry() {
  // The order of the tables: the paper's system and its guided variant, the offline planners, the central
  // planner.
  for (auto make : {make_proposed, make_guided, make_pso, make_ga, make_rrt, make_rrtstar, make_pibt}) approaches_.push_back(make());
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& a : approaches_) out.emplace_back(a->name());
  return out;
}

Approach& Registry::find(std::string_view name) const {
  for (const auto& a : approaches_) {
    if (a->name() == name) return *a;
  }
  std::string known;
  for (const std::string& n : names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown approach '" + std::string(name) + "' (known: " + known + ")");
}

runtime::RunMetrics run(const Approach& approach, const runtime::Scenario& s, const runtime::RunConfig& config) {
  runtime::RunMetrics m;
  try {
    m = runtime::fly(s, config, [&] { return approach.pilot(s, config); });
  } catch (const runtime::NotTaken& e) {
    throw runtime::NotTaken(std::string(approach.name()) + ": " + e.what());  // the approach named
  }
  m.approach = std::string(approach.name());
  return m;
}

runtime::RunMetrics run_approach(std::string_view name, const runtime::Scenario& s, const runtime::RunConfig& config) {
  const Registry registry;
  return run(registry.find(name), s, config);
}

}  // namespace swarmgrid::approaches
