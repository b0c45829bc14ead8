#pragma once
// The registry: every approach, in one list (src/registry.cpp), in the order of the tables (runs.csv, the
// paper-shaped table, `--approaches all`). The command line, the tests and `swarmgrid approaches` (which
// the docs quote) read the names from it.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "swarmgrid/approaches/approach.hpp"

namespace swarmgrid::approaches {

class Registry {
 public:
  // Every approach, with its default parameters.
  Registry();
  const std::vector<std::unique_ptr<Approach>>& all() const noexcept { return approaches_; }
  std::vector<std::string> names() const;
  // The approach of that name; throws std::invalid_argument naming the known ones.
  Approach& find(std::string_view name) const;

 private:
  std::vector<std::unique_ptr<Approach>> approaches_;
};

// One run of the approach of that name with its default parameters (throws as Registry::find).
runtime::RunMetrics run_approach(std::string_view name, const runtime::Scenario& s, const runtime::RunConfig& config);

}  // namespace swarmgrid::approaches
