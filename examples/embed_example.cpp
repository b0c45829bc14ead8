// Embedding swarmgrid: a program that flies its own drones (here, three pretend drones and a pretend
// obstacle sensor) uses the runtime through its public API, swarmgrid::runtime::Swarm (docs/embedding.md).
// Built and run as a test: it exits non-zero if a drone did not arrive or two drones ever shared a cell.

#include <cstdio>
#include <cstdlib>
#include <set>
#include <tuple>
#include <vector>

#include "swarmgrid/runtime/swarm.hpp"

using swarmgrid::lockgrid::Cell;
using swarmgrid::runtime::Decision;
using swarmgrid::runtime::Swarm;
using swarmgrid::runtime::SwarmConfig;

int main() {
  // 1. Create the runtime for an 8 x 8 x 3 zone.
  SwarmConfig config;
  config.x = 8;
  config.y = 8;
  config.z = 3;
  config.threads = 2;  // actors race on the lock table on a oneTBB arena of two workers
  Swarm swarm(config);

  // 2. Register the drones: start and destination (ids 0, 1, 2 are also their names in the events).
  std::vector<Cell> where = {{0, 0, 0}, {7, 0, 0}, {0, 7, 2}};
  const std::vector<Cell> goal = {{7, 7, 0}, {0, 7, 0}, {7, 0, 2}};
  for (std::size_t d = 0; d < where.size(); ++d) swarm.add_drone(where[d], goal[d]);

  // What the pretend sensors know: a block of static obstacles in the middle of the zone, in the way.
  std::vector<Cell> wall;
  for (int y = 2; y < 6; ++y) {
    for (int z = 0; z < 3; ++z) wall.push_back({4, y, z});
  }
  std::set<std::size_t> reported;

  // 3. Each tick: feed the sensors' events, get each drone's decision, fly it, confirm.
  auto sensors = swarm.events().make_producer();  // one producer per sensor thread
  for (swarmgrid::cep::Tick t = 0; t < 400; ++t) {
    for (std::size_t d = 0; d < where.size(); ++d) {
      sensors.push(swarmgrid::cep::Event::of(
          swarmgrid::cep::DroneLocEvent{static_cast<swarmgrid::cep::NameId>(d), where[d].x, where[d].y, where[d].z, 50 * t}, t));
      for (std::size_t o = 0; o < wall.size(); ++o) {  // a static obstacle is reported once, when first seen
        const Cell& w = wall[o];
        if (!reported.count(o) && std::abs(w.x - where[d].x) <= 2 && std::abs(w.y - where[d].y) <= 2 && std::abs(w.z - where[d].z) <= 2) {
          reported.insert(o);
          sensors.push(swarmgrid::cep::Event::of(swarmgrid::cep::SObsEvent{static_cast<swarmgrid::cep::NameId>(o), w.x, w.y, w.z}, t));
        }
      }
    }
    const auto decisions = swarm.decide(t);
    bool all_arrived = true;
    std::set<std::tuple<int, int, int>> occupied;
    for (std::size_t d = 0; d < where.size(); ++d) {
      if (decisions[d].kind == Decision::Kind::move) where[d] = decisions[d].next;  // "fly" the drone there
      all_arrived = all_arrived && decisions[d].kind == Decision::Kind::arrived;
      if (!occupied.insert({where[d].x, where[d].y, where[d].z}).second) {
        std::fprintf(stderr, "tick %u: two drones in one cell\n", t);
        return 1;
      }
      for (const Cell& w : wall) {
        if (w == where[d]) {
          std::fprintf(stderr, "tick %u: drone %zu flew into the wall\n", t, d);
          return 1;
        }
      }
    }
    swarm.moved();  // the moves were flown: release the cells the drones left
    if (all_arrived) {
      std::printf("all %zu drones arrived after %u ticks, around the obstacles\n", where.size(), t);
      return 0;
    }
  }
  for (std::size_t d = 0; d < where.size(); ++d) {
    std::fprintf(stderr, "drone %zu at (%d,%d,%d), destination (%d,%d,%d)\n", d, where[d].x, where[d].y, where[d].z, goal[d].x,
                 goal[d].y, goal[d].z);
  }
  std::fprintf(stderr, "not every drone arrived\n");
  return 1;
}
