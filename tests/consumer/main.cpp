// Flies a small swarm through the installed swarmgrid::runtime: four drones cross an 8 x 8 x 2 zone to
// each other's corners, their locations reported every tick. Exits 0 when every drone arrived, no two ever
// shared a cell or swapped cells, and the headers' version is the library's.
#include <cstdio>
#include <cstring>
#include <set>
#include <tuple>
#include <vector>

#include <swarmgrid/runtime/swarm.hpp>
#include <swarmgrid/version.hpp>

int main() {
  using swarmgrid::lockgrid::Cell;
  if (std::strcmp(swarmgrid::version(), SWARMGRID_VERSION_STRING) != 0) {
    std::fprintf(stderr, "headers %s, library %s\n", SWARMGRID_VERSION_STRING, swarmgrid::version());
    return 1;
  }
  swarmgrid::runtime::SwarmConfig config;
  config.x = 8;
  config.y = 8;
  config.z = 2;
  config.mode = swarmgrid::runtime::RunMode::deterministic;
  swarmgrid::runtime::Swarm swarm(config);
  const std::vector<Cell> starts = {{0, 0, 0}, {7, 0, 0}, {0, 7, 0}, {7, 7, 0}};
  const std::vector<Cell> goals = {{7, 7, 0}, {0, 7, 0}, {7, 0, 0}, {0, 0, 0}};
  for (std::size_t i = 0; i < starts.size(); ++i) swarm.add_drone(starts[i], goals[i]);
  std::vector<Cell> at = starts;
  auto sensors = swarm.events().make_producer();
  for (std::uint32_t t = 0; t < 200; ++t) {
    for (std::size_t i = 0; i < at.size(); ++i) {
      sensors.push(swarmgrid::cep::Event::of(swarmgrid::cep::DroneLocEvent{static_cast<swarmgrid::cep::NameId>(i), at[i].x, at[i].y, at[i].z, 50 * t}, t));
    }
    const auto decisions = swarm.decide(t);
    std::vector<Cell> next = at;
    bool all_arrived = true;
    for (std::size_t i = 0; i < at.size(); ++i) {
      if (decisions[i].kind == swarmgrid::runtime::Decision::Kind::move) next[i] = decisions[i].next;
      all_arrived = all_arrived && decisions[i].kind == swarmgrid::runtime::Decision::Kind::arrived;
    }
    if (all_arrived) {
      std::printf("swarmgrid %s: 4 drones arrived by tick %u, NC 0\n", swarmgrid::version(), t);
      return 0;
    }
    std::set<std::tuple<int, int, int>> cells;
    for (std::size_t i = 0; i < next.size(); ++i) {
      if (!cells.emplace(next[i].x, next[i].y, next[i].z).second) {
        std::fprintf(stderr, "tick %u: two drones in one cell\n", t);
        return 1;
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (next[i] == at[j] && next[j] == at[i] && at[i] != at[j]) {
          std::fprintf(stderr, "tick %u: drones %zu and %zu swapped cells\n", t, j, i);
          return 1;
        }
      }
    }
    at = next;
    swarm.moved();
  }
  std::fprintf(stderr, "not every drone arrived in 200 ticks\n");
  return 1;
}
