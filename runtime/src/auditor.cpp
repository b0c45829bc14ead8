#include "swarmgrid/runtime/auditor.hpp"

#include <algorithm>
#include <cstdlib>
#include <utility>

namespace swarmgrid::runtime {

Auditor::Auditor(const Scenario& s, const World& world)
    : world_(world), range_(s.sensing_range), statics_(s.static_obstacles) {
  static_buckets_.build(world_.shape(), range_ + 1, statics_, nullptr);  // static obstacles never move
}

bool Auditor::within(const Cell& a, const Cell& b) const noexcept {
  return std::abs(a.x - b.x) <= range_ && std::abs(a.y - b.y) <= range_ && std::abs(a.z - b.z) <= range_;
}

std::vector<std::size_t> Auditor::after_birds(const std::vector<Cell>& drones, const std::vector<bool>& flying) {
  std::vector<std::size_t> crashed;
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (!flying[d]) continue;
    if (const std::uint32_t birds = world_.birds_at(drones[d])) {
      collisions_.moc += birds;  // vertex collision: a bird entered the drone's cell
      crashed.push_back(d);
    }
  }
  std::sort(crashed.begin(), crashed.end());
  crashed.erase(std::unique(crashed.begin(), crashed.end()), crashed.end());
  return crashed;
}

std::vector<std::size_t> Auditor::after_drones(const std::vector<Cell>& before, const std::vector<Cell>& after,
                                               const std::vector<bool>& flying) {
  std::vector<std::size_t> crashed;
  // The flying drones by the cell they are in now, sorted (cell, drone): a cell's drones are one run.
  by_cell_.clear();
  for (std::size_t d = 0; d < after.size(); ++d) {
    if (flying[d]) by_cell_.push_back({world_.shape().index_of(after[d]), static_cast<std::uint32_t>(d)});
  }
  std::sort(by_cell_.begin(), by_cell_.end());
  for (std::size_t i = 0; i < by_cell_.size();) {
    std::size_t j = i + 1;
    while (j < by_cell_.size() && by_cell_[j].first == by_cell_[i].first) ++j;
    if (const std::size_t here = j - i; here > 1) {
      collisions_.u2uc += here * (here - 1) / 2;  // vertex collision, per pair
      for (std::size_t k = i; k < j; ++k) crashed.push_back(by_cell_[k].second);
    }
    i = j;
  }
  for (std::size_t a = 0; a < after.size(); ++a) {
    if (!flying[a] || before[a] == after[a]) continue;
    // swap collision: a and b exchanged cells this tick (b is now in the cell a left)
    const lockgrid::CellIndex left = world_.shape().index_of(before[a]);
    auto it = std::lower_bound(by_cell_.begin(), by_cell_.end(), std::pair<lockgrid::CellIndex, std::uint32_t>{left, 0});
    for (; it != by_cell_.end() && it->first == left; ++it) {
      const std::size_t b = it->second;
      if (b > a && before[b] == after[a]) {
        ++collisions_.u2uc;
        crashed.push_back(a);
        crashed.push_back(b);
      }
    }
  }
  for (std::size_t d = 0; d < after.size(); ++d) {
    if (!flying[d]) continue;
    if (world_.is_static(after[d])) {
      ++collisions_.soc;  // vertex collision with a static obstacle
      crashed.push_back(d);
    }
    if (const std::uint32_t birds = world_.birds_at(after[d])) {
      collisions_.moc += birds;  // vertex collision: the drone entered a bird's cell
      crashed.push_back(d);
    }
  }
  std::sort(crashed.begin(), crashed.end());
  crashed.erase(std::unique(crashed.begin(), crashed.end()), crashed.end());
  return crashed;
}

// From the drones' side and the table's counts (lock_grid.hpp, HELD COUNTS), never walking the cells:
// each flying drone must hold its own cell; every other drone-held cell the table counts is held by a
// drone that is not in it. Marked obstacles: only a reported static obstacle can be marked (the actors
// learn of obstacles from the events alone), so the reported ones not yet seen marked are looked at each
// tick, and any marked cell the table counts beyond those is an obstacle marked where there is none.
std::uint64_t Auditor::check_locks(const lockgrid::LockGrid& locks, const std::vector<Cell>& drones,
                                   const std::vector<bool>& flying) {
  std::uint64_t violations = 0, holding = 0;
  const auto& shape = locks.shape();
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (!flying[d]) continue;
    if (locks.owner(shape.index_of(drones[d])).is(static_cast<lockgrid::DroneId>(d))) {
      ++holding;
    } else {
      ++violations;  // a drone not holding its cell
    }
  }
  const lockgrid::HeldCounts held = locks.held_counts();
  if (held.drone_cells > holding) violations += held.drone_cells - holding;  // held by drones elsewhere
  const std::vector<lockgrid::CellIndex>& reported = world_.reported_statics();
  for (; reported_seen_ < reported.size(); ++reported_seen_) unmarked_.push_back(reported[reported_seen_]);
  std::erase_if(unmarked_, [&](lockgrid::CellIndex i) {
    const bool marked = locks.owner(i).is_obstacle();
    marked_statics_ += marked ? 1u : 0u;
    return marked;
  });
  if (held.obstacle_cells > marked_statics_) violations += held.obstacle_cells - marked_statics_;  // marked where there is none
  lock_violations_ += violations;
  return violations;
}

// Pairs within sensing range (L-inf <= range) are found through a coarse grid of buckets range + 1 cells
// wide, so that a drone's partners lie in the 27 buckets around its own: the cost follows the pairs near
// each other, not all pairs. The sets record the same pairs as a loop over every pair would.
void Auditor::Buckets::build(const lockgrid::GridShape& shape, std::int32_t width, const std::vector<Cell>& cells,
                             const std::vector<bool>* present) {
  w = width;
  nx = static_cast<std::int32_t>(shape.x()) / w + 1;
  ny = static_cast<std::int32_t>(shape.y()) / w + 1;
  nz = static_cast<std::int32_t>(shape.z()) / w + 1;
  const auto buckets = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  start.assign(buckets + 1, 0);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!present || (*present)[i]) ++start[bucket_of(cells[i]) + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  members.resize(start[buckets]);
  fill.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!present || (*present)[i]) members[fill[bucket_of(cells[i])]++] = static_cast<std::uint32_t>(i);
  }
}

std::size_t Auditor::Buckets::bucket_of(const Cell& c) const noexcept {
  // Cells outside the zone (arriving birds wait just outside) are clamped into the border buckets; the
  // range test below is exact, so clamping only widens what is looked at.
  auto clamp = [](std::int32_t v, std::int32_t n) { return std::clamp(v, 0, n - 1); };
  const std::int32_t bx = clamp(c.x >= 0 ? c.x / w : 0, nx), by = clamp(c.y >= 0 ? c.y / w : 0, ny),
                     bz = clamp(c.z >= 0 ? c.z / w : 0, nz);
  return static_cast<std::size_t>(bx) +
         static_cast<std::size_t>(nx) * (static_cast<std::size_t>(by) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(bz));
}

template <class F>
void Auditor::Buckets::near(const Cell& c, F&& visit) const {
  const auto b = bucket_of(c);
  const auto bx = static_cast<std::int32_t>(b % static_cast<std::size_t>(nx));
  const auto by = static_cast<std::int32_t>(b / static_cast<std::size_t>(nx) % static_cast<std::size_t>(ny));
  const auto bz = static_cast<std::int32_t>(b / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
  for (std::int32_t z = std::max(bz - 1, 0); z <= std::min(bz + 1, nz - 1); ++z) {
    for (std::int32_t y = std::max(by - 1, 0); y <= std::min(by + 1, ny - 1); ++y) {
      for (std::int32_t x = std::max(bx - 1, 0); x <= std::min(bx + 1, nx - 1); ++x) {
        const std::size_t k = static_cast<std::size_t>(x) +
                              static_cast<std::size_t>(nx) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(z));
        for (std::uint32_t i = start[k]; i < start[k + 1]; ++i) visit(members[i]);
      }
    }
  }
}

void Auditor::detections(const std::vector<Cell>& drones, const std::vector<bool>& flying) {
  const lockgrid::GridShape& shape = world_.shape();
  drone_buckets_.build(shape, range_ + 1, drones, &flying);
  bird_cells_.clear();
  for (const Bird& b : world_.birds()) bird_cells_.push_back(b.position);
  bird_buckets_.build(shape, range_ + 1, bird_cells_, nullptr);
  if (statics_seen_at_.size() < drones.size()) statics_seen_at_.resize(drones.size(), kNowhere);
  for (std::size_t a = 0; a < drones.size(); ++a) {
    if (!flying[a]) continue;
    drone_buckets_.near(drones[a], [&](std::uint32_t b) {
      if (b > a && within(drones[a], drones[b])) drone_pairs_.insert(a, b);
    });
    // Static obstacles never move: a drone still where its static pairs were last recorded has no new one.
    if (statics_seen_at_[a] != drones[a]) {
      statics_seen_at_[a] = drones[a];
      static_buckets_.near(drones[a], [&](std::uint32_t o) {
        if (within(drones[a], statics_[o])) static_pairs_.insert(a, o);
      });
    }
    bird_buckets_.near(drones[a], [&](std::uint32_t i) {
      const Bird& b = world_.birds()[i];
      if (within(drones[a], b.position)) bird_pairs_.insert(a, b.name);
    });
  }
}

}  // namespace swarmgrid::runtime
