#include "swarmgrid/runtime/world.hpp"

#include <algorithm>
#include <cstdlib>
#include <functional>

namespace swarmgrid::runtime {

World::World(const Scenario& s, const Tiling& tiling)
    : shape_(s.shape()),
      range_(s.sensing_range),
      tick_ms_(s.tick_ms),
      move_every_(s.birds.move_every),
      static_(shape_.cell_count(), 0),
      reported_(shape_.cell_count(), 0),
      static_name_(shape_.cell_count(), 0),
      bird_count_(shape_.cell_count(), 0),
      drone_here_(shape_.cell_count(), 0),
      tiling_(tiling),
      scratch_(tiling_.count()),
      seed_(s.seed),
      rng_(s.seed ^ 0xB1DDB1DDB1DDull) {
  for (std::size_t i = 0; i < s.static_obstacles.size(); ++i) {
    const auto c = shape_.index_of(s.static_obstacles[i]);
    static_[c] = 1;
    static_name_[c] = static_cast<std::uint32_t>(i);
  }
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
    for (lockgrid::CellIndex i = 0; i < shape_.cell_count(); ++i) taken[i] = static_[i] != 0;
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
    ++bird_count_[shape_.index_of(c)];
  }
}

void World::arrive_from_outside(Bird& b) {
  for (;;) {
    Cell c{static_cast<std::int32_t>(rng_() % shape_.x()), static_cast<std::int32_t>(rng_() % shape_.y()),
           static_cast<std::int32_t>(rng_() % shape_.z())};
    const int axis = static_cast<int>(rng_() % 3);
    const bool high = rng_() % 2;
    const auto side = static_cast<std::int32_t>(axis == 0 ? shape_.x() : axis == 1 ? shape_.y() : shape_.z());
    std::int32_t& coordinate = axis == 0 ? c.x : axis == 1 ? c.y : c.z;
    coordinate = high ? side - 1 : 0;
    if (is_static(c)) continue;
    b.name = next_bird_name_++;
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
        ++bird_count_[shape_.index_of(b.position)];
      }
      continue;
    }
    const Cell& step = lockgrid::kFaceSteps[rng_() % lockgrid::kFaceSteps.size()];
    const Cell to{b.position.x + step.x, b.position.y + step.y, b.position.z + step.z};
    if (!shape_.contains(to)) {
      --bird_count_[shape_.index_of(b.position)];
      arrive_from_outside(b);  // it left the zone; a new bird arrives from outside
      continue;
    }
    if (taken(to)) continue;  // never into a static obstacle or another bird
    --bird_count_[shape_.index_of(b.position)];
    b.position = to;
    ++bird_count_[shape_.index_of(b.position)];
  }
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
      drone_here_[shape_.index_of(p)] = 1;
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
        if (static_[i] && !reported_[i]) scratch.candidates.push_back(i);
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
          if (drone_here_[static_cast<std::size_t>(at + offset)]) return true;
        }
        return false;
      }
      for (const Cell& step : box_steps_) {
        const Cell c{q.x + step.x, q.y + step.y, q.z + step.z};
        if (shape_.contains(c) && drone_here_[shape_.index_of(c)]) return true;
      }
      return false;
    };
    run_tiles(runner, tiles, [&](std::size_t tile) {
      for (const std::uint32_t b : scratch_[tile].birds) bird_seen_[b] = drone_within_range(birds_[b].position) ? 1 : 0;
    });
    run_tiles(runner, tiles, [&](std::size_t tile) {
      for (const std::uint32_t d : scratch_[tile].drones) drone_here_[shape_.index_of(drones[d])] = 0;
    });
  }
  // Merged in tile order (the stage orders a tick's events by its own rule, stage.hpp): the locations,
  // each static obstacle once (the first tile to see it reports it), the birds in range.
  for (const TileScratch& t : scratch_) out.insert(out.end(), t.events.begin(), t.events.end());
  for (const TileScratch& t : scratch_) {
    for (const lockgrid::CellIndex i : t.candidates) {
      if (reported_[i]) continue;
      reported_[i] = 1;
      reported_list_.push_back(i);
      const Cell c = shape_.cell_of(i);
      out.push_back(cep::Event::of(cep::SObsEvent{static_name_[i], c.x, c.y, c.z}, tick));
    }
  }
  for (std::size_t b = 0; b < birds_.size(); ++b) {
    if (!bird_seen_[b]) continue;
    const Cell& q = birds_[b].position;
    out.push_back(cep::Event::of(cep::MObsEvent{birds_[b].name, q.x, q.y, q.z, time}, tick));
  }
}

}  // namespace swarmgrid::runtime
