// The paper's experiments (Table 3), drawn from a seed (scenario.hpp, paper_experiment).
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include "cell_key.hpp"
#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

namespace {

struct ExperimentShape {
  std::uint32_t side, drones, statics, birds;
  const char* name;
};
constexpr ExperimentShape kExperiments[] = {
    {10, 20, 20, 20, "1 small"}, {20, 50, 50, 50, "2 large"}, {10, 20, 40, 40, "3 cluttered"}, {20, 100, 50, 50, "4 high risk"}};

}  // namespace

Scenario paper_experiment(int experiment, std::uint64_t seed) {
  if (experiment < 1 || experiment > 4) {
    throw std::out_of_range("the paper has experiments 1 to 4, not " + std::to_string(experiment));
  }
  const ExperimentShape& e = kExperiments[experiment - 1];
  std::mt19937_64 rng(seed * std::uint64_t{0x9E3779B97F4A7C15} + static_cast<std::uint64_t>(experiment));
  for (int attempt = 0;; ++attempt) {
    Scenario s;
    s.name = "paper experiment " + std::string(e.name);
    s.x = s.y = s.z = e.side;
    s.seed = seed;
    s.birds.count = e.birds;
    s.max_ticks = 40 * e.side * 3;
    std::unordered_set<std::uint64_t> used;
    auto draw = [&] {
      for (;;) {
        const Cell c{static_cast<std::int32_t>(rng() % e.side), static_cast<std::int32_t>(rng() % e.side),
                     static_cast<std::int32_t>(rng() % e.side)};
        if (used.insert(cell_key(c)).second) return c;
      }
    };
    for (std::uint32_t i = 0; i < e.drones; ++i) s.starts.push_back(draw());
    for (std::uint32_t i = 0; i < e.drones; ++i) s.destinations.push_back(draw());
    for (std::uint32_t i = 0; i < e.statics; ++i) s.static_obstacles.push_back(draw());
    // Birds start neither on a drone's start nor next to one: a bird that could step onto a drone before it
    // has sensed anything would make the takeoff itself a collision (the paper keeps starts obstacle-free
    // for the same reason).
    for (const Cell& start : s.starts) {
      for (const Cell& step : lockgrid::kFaceSteps) used.insert(cell_key({start.x + step.x, start.y + step.y, start.z + step.z}));
    }
    for (std::uint32_t i = 0; i < e.birds; ++i) s.birds.initial.push_back(draw());
    bool reachable = true;
    const StaticMap map(s);
    for (std::size_t i = 0; i < s.starts.size() && reachable; ++i) reachable = map.reachable(s.starts[i], s.destinations[i]);
    if (reachable || attempt > 1000) return s;  // validate() refuses the (never seen) unreachable case
  }
}

}  // namespace swarmgrid::runtime
