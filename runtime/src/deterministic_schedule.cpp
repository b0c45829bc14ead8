// The deterministic schedule (deterministic_schedule.hpp).
#include "deterministic_schedule.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>

#include "swarmgrid/agents/draws.hpp"

namespace swarmgrid::runtime::internal {

namespace {

// The 24 cells at Manhattan distance 1 or 2.
constexpr std::array<lockgrid::Cell, 24> kNear = [] {
  std::array<lockgrid::Cell, 24> cells{};
  std::size_t n = 0;
  for (std::int32_t dz = -2; dz <= 2; ++dz) {
    for (std::int32_t dy = -2; dy <= 2; ++dy) {
      for (std::int32_t dx = -2; dx <= 2; ++dx) {
        const std::int32_t d = (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) + (dz < 0 ? -dz : dz);
        if (d >= 1 && d <= 2) cells[n++] = {dx, dy, dz};
      }
    }
  }
  return cells;
}();

}  // namespace

void DeterministicSchedule::plan(std::uint64_t seed, std::uint64_t tick, const std::vector<agents::DroneState>& drones,
                                 const std::vector<bool>& active, const lockgrid::LockGrid& locks, const Tiling& tiling,
                                 TileRunner& runner) {
  const std::size_t n = drones.size();
  tiles_ = tiling.count();
  priority_.resize(n);
  higher_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) priority_[i] = agents::hash_words(seed, tick, i);
  // A neighbour's priority against the drone's: ties (a 2^-64 event) broken by id.
  const auto above = [&](std::uint32_t v, std::size_t u) { return priority_[v] > priority_[u] || (priority_[v] == priority_[u] && v < u); };
  // The drones by tile, so that the lock table reads run per tile.
  std::vector<std::vector<std::uint32_t>> by_tile(tiles_);
  for (std::size_t i = 0; i < n; ++i) {
    if (active[i]) by_tile[tiling.tile_of(drones[i].position.z)].push_back(static_cast<std::uint32_t>(i));
  }
  const lockgrid::GridShape& shape = locks.shape();
  // Two passes over each drone's 24 near cells (per tile, in parallel: reads of the quiescent table, each
  // task writing its own drones' slots): count its higher-priority neighbours, then list them.
  const auto visit_higher = [&](std::uint32_t u, auto&& f) {
    const lockgrid::Cell& p = drones[u].position;
    for (const lockgrid::Cell& step : kNear) {
      const lockgrid::Cell c{p.x + step.x, p.y + step.y, p.z + step.z};
      if (!shape.contains(c)) continue;
      const lockgrid::Owner o = locks.owner(shape.index_of(c));
      if (o.is_drone() && active[o.drone_id()] && above(o.drone_id(), u)) f(o.drone_id());
    }
  };
  runner.run(tiles_, [&](std::size_t t) {
    for (const std::uint32_t u : by_tile[t]) {
      std::uint32_t k = 0;
      visit_higher(u, [&](std::uint32_t) { ++k; });
      higher_start_[u + 1] = k;
    }
  });
  for (std::size_t i = 0; i < n; ++i) higher_start_[i + 1] += higher_start_[i];
  higher_.resize(higher_start_[n]);
  runner.run(tiles_, [&](std::size_t t) {
    for (const std::uint32_t u : by_tile[t]) {
      std::uint32_t at = higher_start_[u];
      visit_higher(u, [&](std::uint32_t v) { higher_[at++] = v; });
    }
  });
  // Levels: a depth-first walk up the higher-priority neighbours, each level computed once.
  level_.assign(n, 0);
  levels_ = 0;
  for (std::size_t root = 0; root < n; ++root) {
    if (!active[root] || level_[root] != 0) continue;
    stack_.assign(1, static_cast<std::uint32_t>(root));
    while (!stack_.empty()) {
      const std::uint32_t u = stack_.back();
      if (level_[u] != 0) {  // pushed twice, reached already
        stack_.pop_back();
        continue;
      }
      std::uint32_t best = 0;
      bool known = true;
      for (std::uint32_t k = higher_start_[u]; k < higher_start_[u + 1]; ++k) {
        const std::uint32_t v = higher_[k];
        if (level_[v] == 0) {
          stack_.push_back(v);
          known = false;
        } else {
          best = std::max(best, level_[v]);
        }
      }
      if (!known) continue;
      level_[u] = best + 1;
      levels_ = std::max<std::size_t>(levels_, level_[u]);
      stack_.pop_back();
    }
  }
  // The drones by (level, tile), in id order within each: a counting sort.
  start_.assign(levels_ * tiles_ + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (active[i]) ++start_[(level_[i] - 1) * tiles_ + tiling.tile_of(drones[i].position.z) + 1];
  }
  for (std::size_t k = 0; k + 1 < start_.size(); ++k) start_[k + 1] += start_[k];
  order_.resize(start_.back());
  std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (active[i]) order_[fill[(level_[i] - 1) * tiles_ + tiling.tile_of(drones[i].position.z)]++] = static_cast<std::uint32_t>(i);
  }
}

}  // namespace swarmgrid::runtime::internal
