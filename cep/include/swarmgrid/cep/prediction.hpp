#pragma once
// PredictionSinks: the event sinks of the paper's three queries, applying Algorithm 1's collision
// prediction rules, and the hazards they publish for the agents.
//
// Each tick the stage runs the paper's Listings 1-3; the sinks turn the matches into, per drone, the cells
// it must not choose as its desired next location, with the reason:
//   Rule 1 (drone-drone, Listing 1): for a drone d_i near d_j, the current location l_j of d_j and its
//          desired next location l_n (from the IntentSource: the next cell d_j holds in the lock table or
//          has announced). d_i's desired next l_m collides if l_m = l_j or l_m = l_n.
//          (The rule's third case, l_n = l_i, is d_j's hazard and appears in d_j's list.)
//   Rule 2 (drone-static, Listing 2): the static obstacle's cell (every face neighbour of a drone is within
//          Listing 2's range, so an obstacle next to a drone is always among its hazards; the agents' side
//          also marks it in the lock table as a permanent holder).
//   Rule 3 (drone-moving, Listing 3): the moving obstacle's current cell l_j and, safety first, every cell
//          it can reach in one move (its six face neighbours), since it may step before the drone does.
// Where an entity is now is what matters: the windows also hold older reports, which Esper matches too, but
// every drone and every bird in range is reported every tick, so only pairs of this tick's reports become
// hazards (an older report is a cell the entity has left, or a bird that has left the zone); a static
// obstacle's single report stays a hazard, for the drones' reports of this tick, for as long as its window
// holds it. The sinks read only those matches (MatchBatch::arrived_matches: the others are skipped from
// their seqs, unread, ~19 in 20 at the paper's density). Nothing a drone acts on is lost: the cells its
// hazards are tested at (its own and its six neighbours') are within the queries' range of where it is now,
// so its report of this tick meets the report of this tick of every entity that makes one of them a hazard.
// (Keeping the older reports' matches too, as hazards of drones' earlier positions, gives the same
// trajectories for four times the hazards: docs/cep.md, Sinks and prediction.)
//
// PUBLICATION: the sinks fill a new HazardSnapshot during the stage's tick; publish() swaps it in as the
// current one, and current() hands out a shared pointer to the current one. Both hold a mutex for the
// pointer copy only (a few nanoseconds): the unlock of publish() releases the snapshot's contents to the lock
// of every later current(). A snapshot never changes once published, so readers then use it with no
// synchronization at all, while the stage builds the next one; the runtime takes it once per tick per
// worker, not per drone. (std::atomic<std::shared_ptr> was tried: libstdc++ 12's implementation is reported
// by ThreadSanitizer, and a report is never waved away as benign.)

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep {

struct CellXYZ {
  std::int32_t x = 0, y = 0, z = 0;
  friend bool operator==(const CellXYZ&, const CellXYZ&) = default;
};

enum class HazardKind : std::uint8_t { drone_current, drone_next, static_obstacle, moving_obstacle, moving_reach };

struct Hazard {
  CellXYZ cell;
  HazardKind kind = HazardKind::drone_current;
  NameId entity = 0;  // the other drone or the obstacle
  friend bool operator==(const Hazard&, const Hazard&) = default;
};

// A drone's hazards as the snapshot lists them: per other entity, in (kind, entity) order, its cell, then
// for a drone its desired next cell (drone_next), for a bird the six cells it can reach next
// (moving_reach). The snapshot stores a bird's cell only; the six follow it as they are read (at 10^6
// drones, ~1.2 birds near each: 140 MB not stored), so the list hands out hazards by value.
class HazardList {
 public:
  class iterator {
   public:
    using value_type = Hazard;
    using difference_type = std::ptrdiff_t;
    iterator() = default;
    Hazard operator*() const noexcept {
      if (step_ == 0) return *at_;
      const auto& d = kReach[step_ - 1];
      return {{at_->cell.x + d[0], at_->cell.y + d[1], at_->cell.z + d[2]}, HazardKind::moving_reach, at_->entity};
    }
    iterator& operator++() noexcept {
      if (at_->kind == HazardKind::moving_obstacle && step_ < 6) {
        ++step_;
      } else {
        ++at_;
        step_ = 0;
      }
      return *this;
    }
    iterator operator++(int) noexcept {
      iterator was = *this;
      ++*this;
      return was;
    }
    friend bool operator==(const iterator&, const iterator&) = default;

   private:
    friend class HazardList;
    iterator(const Hazard* at, int step) : at_(at), step_(step) {}
    const Hazard* at_ = nullptr;
    int step_ = 0;  // 0: the stored hazard; 1-6: its bird's reach
  };
  // The face steps of a bird's reach, in the order listed.
  static constexpr int kReach[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

  HazardList() = default;
  explicit HazardList(std::span<const Hazard> stored) : stored_(stored) {}
  iterator begin() const noexcept { return {stored_.data(), 0}; }
  iterator end() const noexcept { return {stored_.data() + stored_.size(), 0}; }
  bool empty() const noexcept { return stored_.empty(); }
  std::size_t size() const noexcept;
  Hazard operator[](std::size_t i) const noexcept;  // a walk from the first: for tests
  // True if one of the hazards is at `cell` (a bird's reach tested as a face neighbour of its cell).
  bool contains(const CellXYZ& cell) const noexcept;

 private:
  std::span<const Hazard> stored_;
};

class HazardSnapshot {
 public:
  Tick tick() const noexcept { return tick_; }
  // The hazards of drone d (empty if none): per other entity, its cell (and for a drone its desired next
  // cell, for a bird the six cells it can reach next).
  HazardList for_drone(NameId d) const noexcept;
  // True if drone d must not choose `cell` as its desired next location.
  bool avoid(NameId d, const CellXYZ& cell) const noexcept { return for_drone(d).contains(cell); }
  // The hazards of every drone, as their lists count them (a bird's reach included).
  std::size_t size() const noexcept { return listed_; }

 private:
  friend class PredictionSinks;
  Tick tick_ = 0;
  std::vector<std::uint32_t> begin_;  // per drone id: index of its first hazard; size = drones + 1
  std::vector<Hazard> hazards_;  // a bird's reach not stored (HazardList)
  std::size_t listed_ = 0;
};

// Where each drone wants to go next (rule 1's l_n). Implemented by the agents' side; called on the stage's
// thread during the sinks, after the agents have announced or locked their next cells.
class IntentSource {
 public:
  virtual ~IntentSource() = default;
  virtual std::optional<CellXYZ> desired_next(NameId drone) const = 0;
};

class PredictionSinks {
 public:
  // Registers the paper's three queries on `stage` with this object's sinks. `intents` may be null (rule 1
  // then uses current locations only). Both must outlive this object.
  PredictionSinks(CepStage& stage, const IntentSource* intents);

  // Makes the snapshot built by the last process_tick current (call once after each process_tick).
  void publish();
  // The last published snapshot (never null; empty before the first publish). Thread-safe.
  std::shared_ptr<const HazardSnapshot> current() const {
    std::lock_guard lock(mutex_);
    return current_;
  }

  // Drone-entity pairs predicted per rule in the last tick (for metrics and tests).
  struct Counts {
    std::uint64_t drone_pairs = 0, static_pairs = 0, moving_pairs = 0;
  };
  Counts last_counts() const noexcept { return counts_; }

 private:
  struct Pending {
    NameId drone;
    Hazard hazard;
  };
  void on_drones(const MatchBatch& b);
  void on_static(const MatchBatch& b);
  void on_moving(const MatchBatch& b);

  const IntentSource* intents_;
  std::vector<Pending> pending_;
  std::vector<std::uint32_t> sorted_;      // publish's scratch: pending_'s indices grouped by drone
  std::vector<std::uint32_t> run_start_, run_fill_;  // publish's scratch: where each drone's run begins
  Tick tick_ = 0;
  Counts counts_;
  mutable std::mutex mutex_;
  std::shared_ptr<const HazardSnapshot> current_;  // guarded by mutex_
};

}  // namespace swarmgrid::cep
