#pragma once
// A MAPF agent's cost, as the result files count it (movingai.hpp): the first timestep from which it stays
// at its goal. Shared by the writer and the judge, whose positions differ in type only.

#include <cstdint>
#include <vector>

namespace swarmgrid::runtime::internal {

// steps[t][a]: agent a's position at timestep t. A row too short for a (a malformed file's, reported by
// the judge) is passed over.
template <class Pos>
std::int64_t mapf_cost(const std::vector<std::vector<Pos>>& steps, std::size_t a, const Pos& goal) {
  for (std::size_t t = steps.size(); t-- > 0;) {
    if (a < steps[t].size() && steps[t][a] != goal) return static_cast<std::int64_t>(t) + 1;
  }
  return 0;
}

}  // namespace swarmgrid::runtime::internal
