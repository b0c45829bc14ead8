#pragma once
// The World: ground truth of the simulation. The zone, the static obstacles, the moving obstacles (birds)
// and the drones' true positions. Only the runtime and the auditor read it; the agents learn about it only
// through the events sense() produces.
//
// Birds: each moves one cell every K ticks (its own phase, drawn from the seed), to a random face neighbour
// that is neither a static obstacle nor another bird; a bird that steps out of the zone leaves and a new one
// arrives from outside: it waits just outside a random boundary cell (where drones near the boundary can
// already sense it) and enters that cell at its next turn, so the population stays at its initial size.
// Birds ignore drones, so their trajectories depend on the seed alone: every approach flown with a seed
// meets the same birds.
//
// Sensing (DESIGN.md): a drone detects the static obstacles and birds within `sensing_range` cells (L-inf).
// A static obstacle is reported when first detected by any drone (one SObsEvent), and again every tick
// until it is acknowledged as known (acknowledge(): the approach's known-obstacle map holds it, or it was
// delivered), so that a lost report is not a forgotten obstacle; a bird in range of any drone is reported
// every tick (one MObsEvent per bird per tick); every flying drone reports its location every tick
// (DroneLocEvent).

#include <array>
#include <cstdint>
#include <deque>
#include <random>
#include <utility>
#include <vector>

#include "swarmgrid/agents/draws.hpp"
#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/tiles.hpp"

namespace swarmgrid::runtime {

// Lifelong flight: destination k of `drone`, the first cell hash(seed, drone, k, attempt) for attempt = 0,
// 1, ... that is not a static obstacle (is_static(cell index)): a pure function of (seed, drone, k).
template <class IsStatic>
Cell lifelong_destination(std::uint64_t seed, std::size_t drone, std::uint64_t k, const lockgrid::GridShape& shape,
                          const IsStatic& is_static) {
  for (std::uint64_t attempt = 0;; ++attempt) {
    const auto c = static_cast<lockgrid::CellIndex>(agents::hash_words(seed, drone, k, attempt) % shape.cell_count());
    if (!is_static(c)) return shape.cell_of(c);
  }
}

// A departed bird's name is given to an arriving one only once no CEP window can still hold the departed
// bird's reports: after kBirdNameQuarantineMs (one hour, the longest window of the paper's queries) of
// ticks, so that a lifelong run's bird names stay below the birds plus those departed within the hour.
inline constexpr std::int64_t kBirdNameQuarantineMs = 3'600'000;

struct Bird {
  std::uint32_t name;  // a replacement bird gets a new one, or one free again (kBirdNameQuarantineMs)
  Cell position;       // outside the zone while arriving
  std::uint32_t phase;
  bool arriving = false;
  Cell entry;          // arriving: the boundary cell it will enter
};

class World {
 public:
  // `tiling`: how sense() cuts its work (tiles.hpp); the events do not depend on it.
  explicit World(const Scenario& s, const Tiling& tiling);
  explicit World(const Scenario& s) : World(s, Tiling::of(s.z, std::uint64_t{s.x} * s.y, 1, 1)) {}
  const Tiling& tiling() const noexcept { return tiling_; }

  const lockgrid::GridShape& shape() const noexcept { return shape_; }
  bool is_static(const Cell& c) const { return (cell_[shape_.index_of(c)] & kStatic) != 0; }
  // The name of the static obstacle in c (its index in the scenario's list); c must be one.
  std::uint32_t static_name(const Cell& c) const { return static_name(shape_.index_of(c)); }
  const std::vector<Bird>& birds() const noexcept { return birds_; }
  // The static obstacles reported so far, in the order of their first reports.
  const std::vector<lockgrid::CellIndex>& reported_statics() const noexcept { return reported_list_; }
  // How many birds are in cell c (0 outside the zone: arriving birds wait there).
  std::uint32_t birds_at(const Cell& c) const noexcept {
    return shape_.contains(c) && (cell_[shape_.index_of(c)] & kBird) ? 1u : 0u;
  }
  // Lifelong flight: destination k of drone `drone` on this World's static map (the free function above).
  Cell lifelong_destination(std::size_t drone, std::uint64_t k) const {
    return runtime::lifelong_destination(seed_, drone, k, shape_, [&](lockgrid::CellIndex c) { return (cell_[c] & kStatic) != 0; });
  }
  // Ticks every bird whose turn it is (phase 1 of a tick).
  void step_birds(std::uint32_t tick);
  // Phase 2: the events of this tick, given the drones still flying and where they truly are.
  // Computed per tile (tiles.hpp), on the runner's workers when given one; the events are the same
  // whatever the runner: the locations in tile order, each new static obstacle once, the birds in range.
  // With Scenario::known_map, tick 0 reports every static obstacle (in cell order) after those sensed.
  // The reports not acknowledged yet come first among the SObsEvents, in the order of their first report.
  void sense(std::uint32_t tick, const std::vector<Cell>& drone_positions, const std::vector<bool>& flying,
             bool sensing_enabled, std::vector<cep::Event>& out, TileRunner* runner = nullptr);
  // After the approach's tick: the reported static obstacles for which known(cell index) holds are no
  // longer re-reported.
  template <class Known>
  void acknowledge(const Known& known) {
    std::erase_if(unacknowledged_, [&](const std::pair<lockgrid::CellIndex, std::uint32_t>& r) { return known(r.first); });
  }
  // Static obstacles reported and not acknowledged yet.
  std::size_t unacknowledged() const noexcept { return unacknowledged_.size(); }

 private:
  void arrive_from_outside(Bird& b, std::uint32_t tick);
  std::uint32_t take_bird_name(std::uint32_t tick);
  std::deque<std::pair<std::uint32_t, std::uint32_t>> departed_names_;  // name and the tick it left, oldest first
  std::uint32_t name_quarantine_;  // ticks
  lockgrid::GridShape shape_;
  bool box_inside(const Cell& c) const noexcept;  // the sensing box around c lies inside the zone
  std::int32_t range_;
  std::int64_t tick_ms_;
  std::uint32_t move_every_;
  std::uint32_t static_name(lockgrid::CellIndex c) const;
  // MEMORY: a byte and a bit per cell. cell_ holds what is in a cell: a static obstacle, reported or not,
  // and a bird (one at most: birds never share a cell). It is written only outside sense()'s parallel
  // parts (step_birds, and sense()'s serial merge), which read it. drone_here_ is sense()'s scratch, a bit
  // per cell: set and cleared by the tile tasks, which may share a word at a tile border, so with atomic
  // read-modify-writes (relaxed: run_tiles orders each pass after the one before, tiles.hpp).
  static constexpr std::uint8_t kStatic = 1, kReported = 2, kBird = 4;
  std::vector<std::uint8_t> cell_;
  std::vector<lockgrid::CellIndex> reported_list_;  // the reported static obstacles' cells, in report order
  std::vector<std::pair<lockgrid::CellIndex, std::uint32_t>> unacknowledged_;  // cell and name, in report order
  // The static obstacles' names (their index in the scenario's list) by cell, sorted by cell: 8 bytes an
  // obstacle, not 4 a cell.
  std::vector<std::pair<lockgrid::CellIndex, std::uint32_t>> static_names_;
  std::vector<Bird> birds_;
  std::vector<std::uint64_t> drone_here_;
  void mark_drone(lockgrid::CellIndex c, bool here) noexcept;
  bool drone_here(lockgrid::CellIndex c) noexcept;
  // sense(): the sensing box (side 2 range + 1) around a cell whose box lies inside the zone, as offsets in
  // (dz, dy, dx) order: the cells', and their linear indices'.
  std::vector<Cell> box_steps_;
  std::vector<std::int64_t> box_offsets_;
  // The box's six faces as indices into box_steps_ (2 axis + 1: the +range face, 2 axis: the -range one):
  // the cells a box gains when its centre moves one cell that way.
  std::array<std::vector<std::uint32_t>, 6> faces_;
  // sense(): where each drone's box was last scanned for static obstacles (kNotScanned: never, a cell no
  // drone is in). A static obstacle is reported once and never moves, so a box scanned before holds none
  // unreported.
  static constexpr Cell kNotScanned{-1, -1, -1};
  std::vector<Cell> scanned_at_;
  // sense(), per tile: its flying drones and its birds this tick, its drones' location events and the
  // static obstacles its boxes hold that were unreported when the tick began.
  struct TileScratch {
    std::vector<std::uint32_t> drones, birds;
    std::vector<cep::Event> events;
    std::vector<lockgrid::CellIndex> candidates;
  };
  Tiling tiling_;
  std::vector<TileScratch> scratch_;
  std::vector<std::uint8_t> bird_seen_;
  std::uint64_t seed_;
  bool known_map_ = false;
  std::uint32_t next_bird_name_ = 0;
  std::mt19937_64 rng_;                     // the birds' own random stream
};

}  // namespace swarmgrid::runtime
