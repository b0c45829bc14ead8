// The scale workload (scale_workload.hpp).
#include "swarmgrid/runtime/scale_workload.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmgrid/agents/draws.hpp"
#include "swarmgrid/runtime/world.hpp"

namespace swarmgrid::runtime {

std::uint32_t scale_zone_side(std::size_t drones) {
  // Exact in integers: the least side with side^3 >= 50 * drones (0.02 = 1 / 50).
  const std::uint64_t cells = 50ull * drones;
  auto side = static_cast<std::uint64_t>(std::cbrt(static_cast<double>(cells)));
  while (side > 1 && (side - 1) * (side - 1) * (side - 1) >= cells) --side;
  while (side * side * side < cells) ++side;
  return static_cast<std::uint32_t>(side);
}

Scenario scale_workload(std::size_t drones, std::uint64_t seed, std::uint32_t max_ticks) {
  if (drones == 0) throw std::invalid_argument("scale workload: drones: must be at least 1");
  const std::uint32_t side = scale_zone_side(drones);
  const std::uint64_t cells = std::uint64_t{side} * side * side;
  if (cells > 0xFFFFFFFEull) throw std::invalid_argument("scale workload: drones: " + std::to_string(drones) + " need more cells than a 32-bit cell index holds");
  Scenario s;
  s.name = "scale" + std::to_string(drones);
  s.x = s.y = s.z = side;
  s.seed = seed;
  s.max_ticks = max_ticks;
  s.lifelong = true;
  s.sensing_range = 2;
  s.birds.count = static_cast<std::uint32_t>(drones / 2);
  s.birds.move_every = 5;
  const lockgrid::GridShape shape = s.shape();
  std::vector<bool> taken(cells, false);
  // A free cell drawn from hash(seed, what, i, attempt): `what` keeps the obstacles' and starts' draws apart.
  auto draw = [&](std::uint64_t what, std::uint64_t i) {
    for (std::uint64_t attempt = 0;; ++attempt) {
      const std::uint64_t c = agents::hash_words(seed, what, i, attempt) % cells;
      if (!taken[c]) {
        taken[c] = true;
        return shape.cell_of(static_cast<lockgrid::CellIndex>(c));
      }
    }
  };
  const auto statics = static_cast<std::size_t>(cells / 50);
  s.static_obstacles.reserve(statics);
  for (std::size_t i = 0; i < statics; ++i) s.static_obstacles.push_back(draw(0x57A71C, i));
  s.starts.reserve(drones);
  for (std::size_t i = 0; i < drones; ++i) s.starts.push_back(draw(0x57A127, i));
  // The first destinations: the rule of every later one (World::lifelong_destination), k = 0.
  std::vector<bool> is_static(cells, false);
  for (const Cell& c : s.static_obstacles) is_static[shape.index_of(c)] = true;
  s.destinations.reserve(drones);
  for (std::size_t d = 0; d < drones; ++d) {
    s.destinations.push_back(lifelong_destination(seed, d, 0, shape, [&](lockgrid::CellIndex c) { return is_static[c]; }));
  }
  return s;
}

}  // namespace swarmgrid::runtime
