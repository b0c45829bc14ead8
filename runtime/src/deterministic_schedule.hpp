// The deterministic schedule (DESIGN.md "Deterministic mode without a global order"): which drones of a
// tick may step at the same time, so that the result is the one of stepping them one at a time in the
// order of their priorities hash(seed, tick, drone), whatever the threads and tiles.
//
// Two drones interact within a tick only if they are within Manhattan distance 2 (the only ones that can
// want the same cell, or read a cell the other may take); the obstacles the actors know of are marked
// before any step (Navigator::mark_known_obstacles: idempotent, order-free). So a drone must step after
// every higher-priority drone within distance 2 and before the lower-priority ones, and drones farther
// apart may step in any order. The schedule gives each drone a level: 1 + the highest level among its
// higher-priority neighbours (1 if none). Two neighbours never share a level, so the drones of one level
// step in parallel, tile by tile, level after level.
//
// Neighbours are read from the lock table before the tick's steps, when every flying drone holds exactly
// its own cell (the protocol, after moved()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "swarmgrid/agents/navigator.hpp"
#include "swarmgrid/runtime/tiles.hpp"

namespace swarmgrid::runtime::internal {

class DeterministicSchedule {
 public:
  // Levels the active drones of tick t; then level(l) lists, per tile, the drones of level l (0-based).
  void plan(std::uint64_t seed, std::uint64_t tick, const std::vector<agents::DroneState>& drones, const std::vector<bool>& active,
            const lockgrid::LockGrid& locks, const Tiling& tiling, TileRunner& runner);
  std::size_t levels() const noexcept { return levels_; }
  // The drones of level l in tile t, in id order.
  template <class F>
  void for_each(std::size_t l, std::size_t t, F&& f) const {
    const std::size_t k = l * tiles_ + t;
    for (std::size_t i = start_[k]; i < start_[k + 1]; ++i) f(order_[i]);
  }

 private:
  std::vector<std::uint64_t> priority_;
  std::vector<std::uint32_t> higher_start_, higher_;  // per drone (CSR): its higher-priority neighbours
  std::vector<std::uint32_t> level_;                   // per drone: 1-based, 0 while unknown
  std::vector<std::uint32_t> stack_;
  std::vector<std::size_t> start_;                     // per (level, tile): where its drones begin in order_
  std::vector<std::uint32_t> order_;
  std::size_t levels_ = 0, tiles_ = 0;
};

}  // namespace swarmgrid::runtime::internal
