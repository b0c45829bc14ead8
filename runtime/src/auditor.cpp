#include "swarmgrid/runtime/auditor.hpp"

#include "swarmgrid/runtime/detail/range_sweep.hpp"

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <utility>

namespace swarmgrid::runtime {

Auditor::Auditor(const Scenario& s, const World& world)
    : world_(world), range_(s.sensing_range), distinct_(!s.lifelong), statics_(s.static_obstacles), sweep_(world.shape(), s.sensing_range) {
  for (std::size_t o = 0; o < statics_.size(); ++o) static_entries_.push_back(sweep_.entry(kStatic | static_cast<std::uint32_t>(o), statics_[o]));
  std::sort(static_entries_.begin(), static_entries_.end());  // static obstacles never move: sorted once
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

// Per tile of the World's tiling, in two passes (on the runner's workers when given one): each tile's
// flying drones by the cell they are in now, sorted (cell, drone), so that a cell's drones are one run in
// the list of the cell's tile; then, per tile, its vertex collisions (a cell is in one tile: counted once),
// its drones' swaps (a pair counted from its lower id, whose partner is found in the list of the tile of
// the cell it left, border or not), and its drones in a static obstacle's or a bird's cell. The second
// pass only reads the lists; each task writes its own tile's counts and crashed drones.
std::vector<std::size_t> Auditor::after_drones(const std::vector<Cell>& before, const std::vector<Cell>& after,
                                               const std::vector<bool>& flying, TileRunner* runner) {
  const lockgrid::GridShape& shape = world_.shape();
  const Tiling& tiling = world_.tiling();
  const std::size_t tiles = tiling.count();
  by_cell_.resize(tiles);
  tile_audit_.resize(tiles);
  for (auto& list : by_cell_) list.clear();
  for (std::size_t d = 0; d < after.size(); ++d) {
    if (flying[d]) by_cell_[tiling.tile_of(after[d].z)].push_back({shape.index_of(after[d]), static_cast<std::uint32_t>(d)});
  }
  run_tiles(runner, tiles, [&](std::size_t t) { std::sort(by_cell_[t].begin(), by_cell_[t].end()); });
  run_tiles(runner, tiles, [&](std::size_t t) {
    TileAudit& audit = tile_audit_[t];
    audit = {};
    const auto& list = by_cell_[t];
    for (std::size_t i = 0; i < list.size();) {
      std::size_t j = i + 1;
      while (j < list.size() && list[j].first == list[i].first) ++j;
      if (const std::size_t here = j - i; here > 1) {
        audit.counts.u2uc += here * (here - 1) / 2;  // vertex collision, per pair
        for (std::size_t k = i; k < j; ++k) audit.crashed.push_back(list[k].second);
      }
      i = j;
    }
    for (const auto& [cell, drone] : list) {
      const std::size_t a = drone;
      if (before[a] != after[a]) {
        // swap collision: a and b exchanged cells this tick (b is now in the cell a left)
        const lockgrid::CellIndex left = shape.index_of(before[a]);
        const auto& there = by_cell_[tiling.tile_of(before[a].z)];
        auto it = std::lower_bound(there.begin(), there.end(), std::pair<lockgrid::CellIndex, std::uint32_t>{left, 0});
        for (; it != there.end() && it->first == left; ++it) {
          const std::size_t b = it->second;
          if (b > a && before[b] == after[a]) {
            ++audit.counts.u2uc;
            audit.crashed.push_back(a);
            audit.crashed.push_back(b);
          }
        }
      }
      if (world_.is_static(after[a])) {
        ++audit.counts.soc;  // vertex collision with a static obstacle
        audit.crashed.push_back(a);
      }
      if (const std::uint32_t birds = world_.birds_at(after[a])) {
        audit.counts.moc += birds;  // vertex collision: the drone entered a bird's cell
        audit.crashed.push_back(a);
      }
    }
  });
  std::vector<std::size_t> crashed;
  for (const TileAudit& audit : tile_audit_) {
    collisions_.u2uc += audit.counts.u2uc;
    collisions_.soc += audit.counts.soc;
    collisions_.moc += audit.counts.moc;
    crashed.insert(crashed.end(), audit.crashed.begin(), audit.crashed.end());
  }
  std::sort(crashed.begin(), crashed.end());
  crashed.erase(std::unique(crashed.begin(), crashed.end()), crashed.end());
  return crashed;
}

// From the drones' side and the held tallies (lock_grid.hpp, HELD TALLIES), never walking the cells: each
// flying drone must hold its own cell; every other drone-held cell the tallies count is held by a drone
// that is not in it. Marked obstacles: only a reported static obstacle can be marked (the actors
// learn of obstacles from the events alone), so the reported ones not yet seen marked are looked at each
// tick, and any marked cell the table counts beyond those is an obstacle marked where there is none.
std::uint64_t Auditor::check_locks(const lockgrid::LockGrid& locks, const lockgrid::HeldTally& held,
                                   const std::vector<Cell>& drones, const std::vector<bool>& flying) {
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
  const auto held_cells = static_cast<std::uint64_t>(std::max<std::int64_t>(0, held.drone_cells));
  if (held_cells > holding) violations += held_cells - holding;  // held by drones elsewhere
  const std::vector<lockgrid::CellIndex>& reported = world_.reported_statics();
  for (; reported_seen_ < reported.size(); ++reported_seen_) unmarked_.push_back(reported[reported_seen_]);
  std::erase_if(unmarked_, [&](lockgrid::CellIndex i) {
    const bool marked = locks.owner(i).is_obstacle();
    marked_statics_ += marked ? 1u : 0u;
    return marked;
  });
  const auto marked = static_cast<std::uint64_t>(std::max<std::int64_t>(0, held.obstacle_cells));
  if (marked > marked_statics_) violations += marked - marked_statics_;  // marked where there is none
  lock_violations_ += violations;
  return violations;
}

void Auditor::detections(const std::vector<Cell>& drones, const std::vector<bool>& flying, TileRunner* runner) {
  if (statics_seen_at_.size() < drones.size()) statics_seen_at_.resize(drones.size(), kNowhere);
  const bool encounters = !distinct_;
  if (encounters && prev_drones_.size() < drones.size()) {
    prev_drones_.resize(drones.size(), kNowhere);
    prev_flying_.resize(drones.size(), false);
  }
  // One sweep (range_sweep.hpp) of the flying drones over every entity, all sorted by cell: the drones,
  // the birds and the static obstacles merged into one target list, the kind in the id's top two bits.
  drone_entries_.clear();
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (flying[d]) drone_entries_.push_back(sweep_.entry(static_cast<std::uint32_t>(d), drones[d]));
  }
  std::sort(drone_entries_.begin(), drone_entries_.end());
  bird_entries_.clear();
  const std::vector<Bird>& birds = world_.birds();
  for (std::size_t i = 0; i < birds.size(); ++i) {
    // A bird beyond the grown zone is out of every drone's range (arriving birds wait one cell outside).
    if (sweep_.holds(birds[i].position)) bird_entries_.push_back(sweep_.entry(kBird | static_cast<std::uint32_t>(i), birds[i].position));
  }
  std::sort(bird_entries_.begin(), bird_entries_.end());
  merged_.resize(drone_entries_.size() + bird_entries_.size());
  std::merge(drone_entries_.begin(), drone_entries_.end(), bird_entries_.begin(), bird_entries_.end(), merged_.begin());
  targets_.resize(merged_.size() + static_entries_.size());
  std::merge(merged_.begin(), merged_.end(), static_entries_.begin(), static_entries_.end(), targets_.begin());
  // Per drone entry: whether its static pairs need a look (static obstacles never move: a drone still
  // where its static pairs were last recorded has no new one), and its last cell (encounters: an entity
  // within range now that was not within range of it then).
  entry_fresh_.resize(drone_entries_.size());
  entry_was_.resize(drone_entries_.size());
  for (std::size_t q = 0; q < drone_entries_.size(); ++q) {
    const std::uint32_t a = drone_entries_[q].id;
    entry_fresh_[q] = statics_seen_at_[a] != drones[a];
    entry_was_[q] = encounters && prev_flying_[a] ? prev_drones_[a] : kNowhere;
    statics_seen_at_[a] = drones[a];
  }
  const auto new_encounter = [&](std::size_t q, const Cell& then) {
    return entry_was_[q] == kNowhere || !within(entry_was_[q], then);
  };
  if (!encounters) {
    drone_pairs_.resize(drones.size());
    static_pairs_.resize(drones.size());
    bird_pairs_.resize(drones.size());
  }
  // The drones cut by tile (the sort is z-major: a tile's drones are one range of entries), each range
  // swept by one task. A task writes only its own drones' pair lists and its own tile's counts.
  const Tiling& tiling = world_.tiling();
  const std::size_t tiles = tiling.count();
  chunk_start_.resize(tiles + 1);
  for (std::size_t t = 0; t <= tiles; ++t) {
    const auto z = static_cast<std::int32_t>(tiling.first_plane(static_cast<std::uint32_t>(t)));
    const std::uint64_t from = t == 0 ? 0 : t == tiles ? ~std::uint64_t{0} : sweep_.entry(0, Cell{-range_, -range_, z}).index;
    chunk_start_[t] = static_cast<std::size_t>(
        std::lower_bound(drone_entries_.begin(), drone_entries_.end(), from,
                         [](const internal::RangeSweep::Entry& e, std::uint64_t v) { return e.index < v; }) -
        drone_entries_.begin());
  }
  chunk_counts_.assign(tiles, {});
  const auto sweep_tile = [&](std::size_t tile) {
    Encounters& counts = chunk_counts_[tile];
    sweep_.pairs(drone_entries_, chunk_start_[tile], chunk_start_[tile + 1], targets_, [&](std::size_t q, std::size_t t) {
      const internal::RangeSweep::Entry& drone = drone_entries_[q];
      const internal::RangeSweep::Entry& other = targets_[t];
      const std::uint32_t kind = other.id & kKindMask, id = other.id & ~kKindMask;
      if (kind == kDrone) {
        // Each drone pair once, from its lower id (the sweep sees it from both sides: both are queries).
        if (drone.id >= id) return;
        if (!encounters) {
          drone_pairs_.insert(drone.id, id);
        } else if (!(prev_flying_[id] && !new_encounter(q, prev_drones_[id]))) {
          ++counts.u2u;
        }
      } else if (kind == kBird) {
        const Bird& b = birds[id];
        if (!encounters) {
          bird_pairs_.insert(drone.id, b.name);
        } else if (!(id < prev_birds_.size() && prev_birds_[id].name == b.name && !new_encounter(q, prev_birds_[id].position))) {
          ++counts.birds;
        }
      } else if (entry_fresh_[q]) {
        if (!encounters) {
          static_pairs_.insert(drone.id, id);
        } else if (new_encounter(q, other.cell)) {
          ++counts.statics;
        }
      }
    });
  };
  run_tiles(runner, tiles, sweep_tile);
  for (const Encounters& c : chunk_counts_) {
    encountered_.u2u += c.u2u;
    encountered_.statics += c.statics;
    encountered_.birds += c.birds;
  }
  if (encounters) {
    std::copy(drones.begin(), drones.end(), prev_drones_.begin());
    std::copy(flying.begin(), flying.end(), prev_flying_.begin());
    prev_birds_.assign(world_.birds().begin(), world_.birds().end());
  }
}

}  // namespace swarmgrid::runtime
