#include "swarmgrid/runtime/world.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cstdlib>
#include <functional>

namespace swarmgrid::runtime {

World::World(const Scenario& s, const Tiling& tiling)
    : shape_(s.shape()),
      range_(s.sensing_range),
      tick_ms_(s.tick_ms),
      move_every_(s.birds.move_every),
      cell_(shape_.cell_count(), 0),
      drone_here_((shape_.cell_count() + 63) / 64, 0),
      tiling_(tiling),
      scratch_(tiling_.count()),
      seed_(s.seed),
      known_map_(s.known_map),
      rng_(s.seed ^ 0xB1DDB1DDB1DDull) {
  name_quarantine_ = static_cast<std::uint32_t>(kBirdNameQuarantineMs / std::max<std::int64_t>(1, tick_ms_) + 1);
  for (std::size_t i = 0; i < s.static_obstacles.size(); ++i) {
    const auto c = shape_.index_of(s.static_obstacles[i]);
    cell_[c] |= kStatic;
    static_names_.emplace_back(c, static_cast<std::uint32_t>(i));
  }
  std::sort(static_names_.begin(), static_names_.end());
  for (std::int32_t dz = -range_; dz <= range_; ++dz) {
    for (std::int32_t dy = -range_; dy <= range_; ++dy) {
      for (std::int32_t dx = -range_; dx <= range_; ++dx) {
        box_steps_.push_back({dx, dy, dz});
        box_offsets_.push_back(dx + static_cast<std::int64_t>(shape_.x()) *
                                        (dy + static_cast<std::int64_t>(shape_.y()) * static_cast<std::int64_t>(dz)));
      }
    }
  }
  for (std::uint32_t k = 0; k < box_steps_.size(); ++k) {
    const Cell& step = box_steps_[k];
    const std::int32_t along[3] = {step.x, step.y, step.z};
    for (int axis = 0; axis < 3; ++axis) {
      if (along[axis] == range_) faces_[static_cast<std::size_t>(2 * axis + 1)].push_back(k);
      if (along[axis] == -range_) faces_[static_cast<std::size_t>(2 * axis)].push_back(k);
    }
  }
  // Birds not placed by the scenario are drawn from the seed among the cells that are neither a static
  // obstacle, nor a drone's start or next to one (as paper_experiment places them: a bird that could step
  // onto a drone before it has sensed anything would make the takeoff itself a collision), nor taken by
  // another bird: a random cell, redrawn while taken (one bit per cell while the World is built).
  // validate() checks that there are enough such cells, so the draw ends.
  std::vector<bool> taken;
  if (s.birds.count > s.birds.initial.size()) {
    taken.assign(shape_.cell_count(), false);
    for (lockgrid::CellIndex i = 0; i < shape_.cell_count(); ++i) taken[i] = (cell_[i] & kStatic) != 0;
    for (const Cell& start : s.starts) {
      taken[shape_.index_of(start)] = true;
      for (const Cell& step : lockgrid::kFaceSteps) {
        if (auto n = shape_.neighbour(start, step)) taken[shape_.index_of(*n)] = true;
      }
    }
    for (const Cell& c : s.birds.initial) taken[shape_.index_of(c)] = true;
    std::uint64_t room = 0;
    for (lockgrid::CellIndex i = 0; i < shape_.cell_count(); ++i) room += taken[i] ? 0u : 1u;
    if (room < s.birds.count - s.birds.initial.size()) {
      throw ScenarioError(s.name + ": moving_obstacles.count: " + std::to_string(s.birds.count) +
                          " birds do not fit the cells away from the static obstacles and the drones' starts");
    }
  }
  for (std::uint32_t i = 0; i < s.birds.count; ++i) {
    Cell c;
    if (i < s.birds.initial.size()) {
      c = s.birds.initial[i];
    } else {
      lockgrid::CellIndex k;
      do {
        k = static_cast<lockgrid::CellIndex>(rng_() % shape_.cell_count());
      } while (taken[k]);
      taken[k] = true;  // a cell holds one bird
      c = shape_.cell_of(k);
    }
    birds_.push_back({next_bird_name_++, c, static_cast<std::uint32_t>(rng_() % move_every_), false, c});
    cell_[shape_.index_of(c)] |= kBird;
  }
}

std::uint32_t World::take_bird_name(std::uint32_t tick) {
  if (!departed_names_.empty() && tick - departed_names_.front().second >= name_quarantine_) {
    const std::uint32_t name = departed_names_.front().first;
    departed_names_.pop_front();
    return name;
  }
  return next_bird_name_++;
}

void World::arrive_from_outside(Bird& b, std::uint32_t tick) {
  for (;;) {
    Cell c{static_cast<std::int32_t>(rng_() % shape_.x()), static_cast<std::int32_t>(rng_() % shape_.y()),
           static_cast<std::int32_t>(rng_() % shape_.z())};
    const int axis = static_cast<int>(rng_() % 3);
    const bool high = rng_() % 2;
    const auto side = static_cast<std::int32_t>(axis == 0 ? shape_.x() : axis == 1 ? shape_.y() : shape_.z());
    std::int32_t& coordinate = axis == 0 ? c.x : axis == 1 ? c.y : c.z;
    coordinate = high ? side - 1 : 0;
    if (is_static(c)) continue;
    b.name = take_bird_name(tick);
    b.entry = c;
    b.arriving = true;
    b.position = c;
    (axis == 0 ? b.position.x : axis == 1 ? b.position.y : b.position.z) += high ? 1 : -1;  // just outside
    return;
  }
}

void World::step_birds(std::uint32_t tick) {
  for (Bird& b : birds_) {
    if ((tick + b.phase) % move_every_ != 0) continue;
    const auto taken = [&](const Cell& to) { return is_static(to) || birds_at(to) > 0; };
    if (b.arriving) {
      // Enters its boundary cell (waits outside while another bird is there).
      if (!taken(b.entry)) {
        b.position = b.entry;
        b.arriving = false;
        cell_[shape_.index_of(b.position)] |= kBird;
      }
      continue;
    }
    const Cell& step = lockgrid::kFaceSteps[rng_() % lockgrid::kFaceSteps.size()];
    const Cell to{b.position.x + step.x, b.position.y + step.y, b.position.z + step.z};
    if (!shape_.contains(to)) {
      cell_[shape_.index_of(b.position)] &= static_cast<std::uint8_t>(~kBird);
      departed_names_.emplace_back(b.name, tick);
      arrive_from_outside(b, tick);  // it left the zone; a new bird arrives from outside
      continue;
    }
    if (taken(to)) continue;  // never into a static obstacle or another bird
    cell_[shape_.index_of(b.position)] &= static_cast<std::uint8_t>(~kBird);
    b.position = to;
    cell_[shape_.index_of(b.position)] |= kBird;
  }
}

std::uint32_t World::static_name(lockgrid::CellIndex c) const {
  const auto it = std::lower_bound(static_names_.begin(), static_names_.end(), std::pair<lockgrid::CellIndex, std::uint32_t>{c, 0});
  assert(it != static_names_.end() && it->first == c);
  return it->second;
}

// relaxed: a tile task's marks are read by the next pass of tile tasks, after run_tiles has joined this one
// (its hand-off orders them, tiles.hpp); the atomicity is only for two tiles' cells in one word.
void World::mark_drone(lockgrid::CellIndex c, bool here) noexcept {
  std::atomic_ref<std::uint64_t> word(drone_here_[c / 64]);
  const std::uint64_t bit = std::uint64_t{1} << (c % 64);
  if (here) {
    word.fetch_or(bit, std::memory_order_relaxed);  // relaxed: atomic for the shared word only, see above
  } else {
    word.fetch_and(~bit, std::memory_order_relaxed);  // relaxed: as the fetch_or
  }
}

bool World::drone_here(lockgrid::CellIndex c) noexcept {
  // Relaxed: read in a pass after every mark of this tick (see mark_drone); no tile marks during it.
  const std::atomic_ref<std::uint64_t> word(drone_here_[c / 64]);
  return (word.load(std::memory_order_relaxed) >> (c % 64)) & 1u;  // relaxed: see the comment above
}

bool World::box_inside(const Cell& c) const noexcept {
  return c.x >= range_ && c.y >= range_ && c.z >= range_ && static_cast<std::int64_t>(c.x) + range_ < shape_.x() &&
         static_cast<std::int64_t>(c.y) + range_ < shape_.y() && static_cast<std::int64_t>(c.z) + range_ < shape_.z();
}

void World::sense(std::uint32_t tick, const std::vector<Cell>& drones, const std::vector<bool>& flying,
                  bool sensing_enabled, std::vector<cep::Event>& out, TileRunner* runner) {
  const std::int64_t time = static_cast<std::int64_t>(tick) * tick_ms_;  // the events' own time property, in ms
  if (scanned_at_.size() < drones.size()) scanned_at_.resize(drones.size(), kNotScanned);
  const std::size_t tiles = tiling_.count();
  for (TileScratch& t : scratch_) {
    t.drones.clear();
    t.birds.clear();
    t.events.clear();
    t.candidates.clear();
  }
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (flying[d]) scratch_[tiling_.tile_of(drones[d].z)].drones.push_back(static_cast<std::uint32_t>(d));
  }
  for (std::size_t b = 0; b < birds_.size(); ++b) scratch_[tiling_.tile_of(birds_[b].position.z)].birds.push_back(static_cast<std::uint32_t>(b));
  bird_seen_.assign(birds_.size(), 0);
  // Per tile, in parallel: the drones' locations; the static obstacles their boxes hold that were not
  // reported before this tick (read only: a tile's candidates may repeat another's, the merge below keeps
  // the first); the drones' cells marked for the birds' look. Each task writes its own scratch, its own
  // drones' scanned_at_ and the drone_here_ bytes of its drones' cells (one drone per cell).
  run_tiles(runner, tiles, [&](std::size_t tile) {
    TileScratch& scratch = scratch_[tile];
    for (const std::uint32_t d : scratch.drones) {
      const Cell& p = drones[d];
      scratch.events.push_back(cep::Event::of(cep::DroneLocEvent{static_cast<cep::NameId>(d), p.x, p.y, p.z, time}, tick));
      if (!sensing_enabled) continue;
      mark_drone(shape_.index_of(p), true);
      if (scanned_at_[d] == p) continue;  // this box was scanned: nothing in it is unreported
      // A drone that moved by one cell from where its box was scanned has only the face of its new box on
      // that side to scan (the rest lay in the old box); otherwise the whole box. In box order either way.
      const std::vector<std::uint32_t>* cells = nullptr;
      if (const Cell& was = scanned_at_[d]; was != kNotScanned) {
        const std::int32_t dx = p.x - was.x, dy = p.y - was.y, dz = p.z - was.z;
        if (std::abs(dx) + std::abs(dy) + std::abs(dz) == 1) {
          const int axis = dx != 0 ? 0 : dy != 0 ? 1 : 2;
          cells = &faces_[static_cast<std::size_t>(2 * axis + ((dx + dy + dz) > 0 ? 1 : 0))];
        }
      }
      scanned_at_[d] = p;
      const bool inside = box_inside(p);
      const auto at = inside ? static_cast<std::int64_t>(shape_.index_of(p)) : 0;
      auto scan = [&](std::uint32_t k) {
        const Cell& step = box_steps_[k];
        const Cell c{p.x + step.x, p.y + step.y, p.z + step.z};
        lockgrid::CellIndex i;
        if (inside) {  // the box inside the zone: its cells by offset
          i = static_cast<lockgrid::CellIndex>(at + box_offsets_[k]);
        } else if (shape_.contains(c)) {
          i = shape_.index_of(c);
        } else {
          return;
        }
        if ((cell_[i] & (kStatic | kReported)) == kStatic) scratch.candidates.push_back(i);
      };
      if (cells) {
        for (const std::uint32_t k : *cells) scan(k);
      } else {
        for (std::uint32_t k = 0; k < box_steps_.size(); ++k) scan(k);
      }
    }
  });
  // A bird is reported if a flying drone is within range: each bird looks at the cells of its box (the
  // drones' cells marked above), rather than every drone at every bird. Per tile, in parallel, once every
  // tile has marked its drones; each task writes its own birds' bird_seen_.
  if (sensing_enabled) {
    auto drone_within_range = [&](const Cell& q) {
      if (box_inside(q)) {
        const auto at = static_cast<std::int64_t>(shape_.index_of(q));
        for (const std::int64_t offset : box_offsets_) {
          if (drone_here(static_cast<lockgrid::CellIndex>(at + offset))) return true;
        }
        return false;
      }
      for (const Cell& step : box_steps_) {
        const Cell c{q.x + step.x, q.y + step.y, q.z + step.z};
        if (shape_.contains(c) && drone_here(shape_.index_of(c))) return true;
      }
      return false;
    };
    run_tiles(runner, tiles, [&](std::size_t tile) {
      for (const std::uint32_t b : scratch_[tile].birds) bird_seen_[b] = drone_within_range(birds_[b].position) ? 1 : 0;
    });
    run_tiles(runner, tiles, [&](std::size_t tile) {
      for (const std::uint32_t d : scratch_[tile].drones) mark_drone(shape_.index_of(drones[d]), false);
    });
  }
  // Merged in tile order (the stage orders a tick's events by its own rule, stage.hpp): the locations,
  // each static obstacle once (the first tile to see it reports it), the birds in range.
  for (const TileScratch& t : scratch_) out.insert(out.end(), t.events.begin(), t.events.end());
  // The reports not acknowledged yet, again; then each new static obstacle's first report: marked
  // reported, listed, its SObsEvent out.
  const auto emit = [&](lockgrid::CellIndex i, std::uint32_t name) {
    const Cell c = shape_.cell_of(i);
    out.push_back(cep::Event::of(cep::SObsEvent{name, c.x, c.y, c.z}, tick));
  };
  if (sensing_enabled) {
    for (const auto& [i, name] : unacknowledged_) emit(i, name);
  }
  const auto report = [&](lockgrid::CellIndex i, std::uint32_t name) {
    if (cell_[i] & kReported) return;
    cell_[i] |= kReported;
    reported_list_.push_back(i);
    unacknowledged_.emplace_back(i, name);
    emit(i, name);
  };
  for (const TileScratch& t : scratch_) {
    for (const lockgrid::CellIndex i : t.candidates) report(i, static_name(i));
  }
  if (known_map_ && tick == 0 && sensing_enabled) {
    for (const auto& [i, name] : static_names_) report(i, name);  // by cell
  }
  for (std::size_t b = 0; b < birds_.size(); ++b) {
    if (!bird_seen_[b]) continue;
    const Cell& q = birds_[b].position;
    out.push_back(cep::Event::of(cep::MObsEvent{birds_[b].name, q.x, q.y, q.z, time}, tick));
  }
}

}  // namespace swarmgrid::runtime
