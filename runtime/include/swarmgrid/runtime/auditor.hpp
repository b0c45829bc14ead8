#pragma once
// The auditor: counts collisions from ground truth and checks the lock table's invariants, every tick,
// sharing no code with the navigation it judges (DESIGN.md "Collisions").
//
// Collisions are counted per pair, per tick: vertex (two entities in one cell) and swap (two drones
// exchanging cells in one tick), for drone-drone (U2UC), drone-static (SOC) and drone-moving (MOC). A bird
// that steps into a drone's cell collides with it as surely as a drone stepping into a bird's. A drone in a
// collision has crashed; the runtime takes it out of the mission.
// Detections (U2UD, SOD, MOD) are the distinct drone-entity pairs that came within sensing range (L-inf)
// at least once. In lifelong flight (Scenario::lifelong) the distinct pairs would grow without bound, so
// they are encounters instead: a pair counted each time it comes within range (within range after a tick
// and not before it), kept as three counts, not as pairs.
// Lock invariants (when the run uses the lock table): every flying drone holds its own cell, no cell is
// held by a drone that is not in it (after the tick's moves completed, each drone holds exactly one cell),
// and no cell is marked as an obstacle where there is none. Checked in O(drones + reported obstacles not
// yet marked) a tick from the held tallies, allocating nothing once the lists have grown.

#include <cstdint>
#include <utility>
#include <vector>

#include "swarmgrid/lockgrid/lock_grid.hpp"
#include "swarmgrid/runtime/distinct_pairs.hpp"
#include "swarmgrid/runtime/tiles.hpp"
#include "swarmgrid/runtime/world.hpp"
#include "swarmgrid/runtime/detail/range_sweep.hpp"

namespace swarmgrid::runtime {

struct CollisionCounts {
  std::uint64_t u2uc = 0, soc = 0, moc = 0;
  std::uint64_t total() const noexcept { return u2uc + soc + moc; }
};

class Auditor {
 public:
  Auditor(const Scenario& s, const World& world);

  // After the birds moved: the drones a bird stepped into. Returns the drones that crashed.
  std::vector<std::size_t> after_birds(const std::vector<Cell>& drones, const std::vector<bool>& flying);
  // After the drones moved from `before` to `after`: vertex and swap collisions of every kind, per tile of
  // the World's tiling (on the runner's workers when given one), a collision on a tile border counted once.
  std::vector<std::size_t> after_drones(const std::vector<Cell>& before, const std::vector<Cell>& after,
                                        const std::vector<bool>& flying, TileRunner* runner = nullptr);
  // The lock invariants, given what the lock-table operations left held (`held`: the runner's tallies,
  // lockgrid::HeldTally); returns the number of violations found this tick.
  std::uint64_t check_locks(const lockgrid::LockGrid& locks, const lockgrid::HeldTally& held, const std::vector<Cell>& drones,
                            const std::vector<bool>& flying);
  // Records the drone-entity pairs within sensing range this tick: per tile of the World's tiling, on the runner's
  // workers when given one, with the same result.
  void detections(const std::vector<Cell>& drones, const std::vector<bool>& flying, TileRunner* runner = nullptr);

  const CollisionCounts& collisions() const noexcept { return collisions_; }
  std::uint64_t lock_violations() const noexcept { return lock_violations_; }
  std::size_t u2ud() const noexcept { return distinct_ ? drone_pairs_.size() : encountered_.u2u; }
  std::size_t sod() const noexcept { return distinct_ ? static_pairs_.size() : encountered_.statics; }
  std::size_t mod() const noexcept { return distinct_ ? bird_pairs_.size() : encountered_.birds; }

 private:
  bool within(const Cell& a, const Cell& b) const noexcept;
  const World& world_;
  std::int32_t range_;
  bool distinct_;  // distinct pairs (a mission) or encounters (lifelong flight)
  std::vector<Cell> statics_;
  CollisionCounts collisions_;
  std::uint64_t lock_violations_ = 0;
  DistinctPairs drone_pairs_, static_pairs_, bird_pairs_;  // (drone, other drone above it / obstacle / bird)
  // detections(): the static obstacles' entries (sorted once), the flying drones' and the birds' (each
  // tick), sorted by cell, and all of them merged, for the sweep (the kind in an id's top two bits); per
  // drone entry, whether its static pairs need a look and its last cell (encounters).
  static constexpr std::uint32_t kKindMask = 3u << 30, kDrone = 0, kBird = 1u << 30, kStatic = 2u << 30;
  internal::RangeSweep sweep_;
  std::vector<internal::RangeSweep::Entry> static_entries_, drone_entries_, bird_entries_, merged_, targets_;
  std::vector<std::uint8_t> entry_fresh_;
  std::vector<Cell> entry_was_;
  // after_drones(), per tile: its flying drones as (cell, drone), sorted; its counts and crashed drones.
  std::vector<std::vector<std::pair<lockgrid::CellIndex, std::uint32_t>>> by_cell_;
  struct TileAudit {
    CollisionCounts counts;
    std::vector<std::size_t> crashed;
  };
  std::vector<TileAudit> tile_audit_;
  // check_locks(): the reported static obstacles not yet seen marked in the table, how many of the reported
  // ones were looked at, and how many were seen marked (a marked obstacle stays marked).
  std::vector<lockgrid::CellIndex> unmarked_;
  std::size_t reported_seen_ = 0;
  std::uint64_t marked_statics_ = 0;
  // detections(): where each drone's static pairs were last recorded (kNowhere: never).
  static constexpr Cell kNowhere{-1, -1, -1};
  std::vector<Cell> statics_seen_at_;
  // Encounters: the counts (and each tile's, this tick), and the drones and birds as the last
  // detections() saw them.
  struct Encounters {
    std::size_t u2u = 0, statics = 0, birds = 0;
  };
  Encounters encountered_;
  std::vector<Encounters> chunk_counts_;
  std::vector<std::size_t> chunk_start_;  // per tile: its first drone entry (and the end, last)
  std::vector<Cell> prev_drones_;
  std::vector<bool> prev_flying_;
  std::vector<Bird> prev_birds_;
};

}  // namespace swarmgrid::runtime
