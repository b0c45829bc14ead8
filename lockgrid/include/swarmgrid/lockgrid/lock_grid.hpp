#pragma once
// LockGrid: the location lock table of the paper's Section 3.2 (Figure 2), one atomic word per cell.
//
// PROTOCOL (one drone d, each tick):
//   1. d holds its current cell c (acquired at takeoff, before its first move).
//   2. d chooses a desired next cell n and calls try_acquire(n, d): a single compare-and-swap free -> d.
//      If it fails, nothing changed and d knows at once who holds n; d does not wait or spin: the caller
//      redirects (tries another n), hovers (keeps c, tries again next tick) or backtracks.
//   3. d moves physically from c to n (it is "in" both cells during the move: it holds both).
//   4. d calls release(c, d): c becomes free for the others.
//   A static obstacle, once detected, is marked with mark_static_obstacle(c): a CAS free -> sentinel that
//   no release ever undoes; no drone can acquire that cell again for the rest of the mission.
//
// INVARIANTS (checked by tests/, stress/ and models/):
//   I1  no cell has two owners: the word holds one owner at a time and only a CAS from free can install one.
//   I2  a drone holds at most two cells, its current and its next (the protocol's caller guarantees it by
//       acquiring a next cell only while holding exactly one; the stress suite and the spin model check it).
//   I3  every held cell's owner is the drone whose position, or next position, it is.
//   I4  a cell held by a drone changes only by that drone's release; an obstacle cell never changes
//       (until reset()).
//   So no two drones are ever in one cell, and two drones can never swap cells in one tick: each would need
//   the other's current cell, which stays held until its holder has left it.
//
// PROGRESS: every operation is wait-free (one load, one store or one CAS, no loop): try_acquire fails at once
// on a held cell. The protocol itself gives no freedom from livelock (two drones can forever choose each
// other's cells): that is the avoidance layer's job (agents/), and models/spin shows the case.
//
// THREAD SAFETY: try_acquire, release, owner and mark_static_obstacle may be called concurrently from any
// threads, on any cells. reset() and clear_drones() need quiescence: no other call may run concurrently.
//
// MEMORY ORDERINGS: the CAS alone gives mutual exclusion, even if relaxed (a single word's modification
// order is total). The orderings below are there for the data around the cell, named at each use. The
// product keeps no such data today: the per-cell payload named below exists only in the Relacy model
// (models/relacy: each cell's last visitor, which it shows safe under these orderings and racy if one is
// weakened), and the announced intent is the data a caller may publish with its CAS under the same rule:
//   - acquire success (acq_rel): acquire half synchronizes-with the previous holder's release store, so
//     what it wrote while it held the cell (a per-cell payload, its departure record) is visible to the new
//     holder; release half publishes what the new holder wrote before acquiring (its announced intent) to
//     any thread that reads the word with acquire and sees this holder (rule 1's "desired next location").
//   - acquire failure (acquire): the failing caller is told who holds the cell and may read that holder's
//     published state, so the failed CAS's load synchronizes-with the holder's successful CAS.
//   - release check (relaxed): only the holder writes a held cell, so a drone reading its own id is reading
//     its own CAS or later; coherence forbids it from reading an older value than its own last write.
//   - release store (release): pairs with the next acquirer's CAS (acquire half).
//   - owner (acquire): pairs with the release half of the holder's CAS and with the release store.
// On x86 every one of these is free (lock cmpxchg is a full barrier, plain loads and stores are acquire and
// release); they matter on ARM and POWER, and models/relacy shows that weakening one is a real bug.
//
// HELD TALLIES: try_acquire, release and mark_static_obstacle have overloads that also count their
// successes in a HeldTally the caller passes (owner.hpp): cells drones took and gave back, cells marked as
// obstacles. A tally is a plain struct, one per worker (a tile task), never shared, so counting costs an
// increment in the worker's own cache line and no atomic; summed at quiescence, the tallies of every call
// since reset() are the cells drones hold and the cells marked. With them an auditor checks the invariants
// from the drones' side without walking every cell: if each of n flying drones holds its own cell and the
// tallies say n cells are held, no cell is held by a drone that is not in it.
//
// GENERIC OVER ITS ATOMIC TYPE: BasicLockGrid<Atomic, Orders> runs the same code with std::atomic (the
// product) and with a Relacy atomic (models/relacy), as folly's DeterministicAtomic does; Orders lets the
// model weaken one ordering at a time to show that the checker catches it.
//
// WHAT IT IS NOT: it does not know coordinates beyond the shape, drones' positions, or obstacles it was not
// told about; a sharded implementation across processes can provide the same CellLockTable interface.

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "swarmgrid/lockgrid/counted_operations.hpp"
#include "swarmgrid/lockgrid/grid_shape.hpp"
#include "swarmgrid/lockgrid/owner.hpp"

namespace swarmgrid::lockgrid {

// The orderings of the protocol, one per point of use (documented above and at each use).
struct ProtocolOrders {
  // CAS success: acquire the previous holder's writes, release ours to owner() readers.
  static constexpr std::memory_order acquire_success = std::memory_order_acq_rel;
  // CAS failure: see the holder's writes published by its CAS.
  static constexpr std::memory_order acquire_failure = std::memory_order_acquire;
  // Release check: only the holder writes a held cell (coherence suffices).
  static constexpr std::memory_order release_check = std::memory_order_relaxed;
  // Release store: hand everything written while holding to the next acquirer.
  static constexpr std::memory_order release_store = std::memory_order_release;
  // owner(): pairs with the holder's CAS and with release stores.
  static constexpr std::memory_order owner_load = std::memory_order_acquire;
};

template <template <class> class Atomic = std::atomic, class Orders = ProtocolOrders>
class BasicLockGrid : public CountedOperations<BasicLockGrid<Atomic, Orders>> {
 public:
  using Word = Atomic<OwnerWord>;
  // The counting overloads (HELD TALLIES above), beside the plain operations below.
  using CountedOperations<BasicLockGrid>::try_acquire;
  using CountedOperations<BasicLockGrid>::release;
  using CountedOperations<BasicLockGrid>::mark_static_obstacle;

  // All cells free. Memory: sizeof(Word) per cell (4 bytes for std::atomic<uint32_t>).
  explicit BasicLockGrid(const GridShape& shape) : shape_(shape), cells_(shape.cell_count()) {
    // Relaxed: quiescent, nobody else can see the table yet; the caller's hand-off of the object publishes it.
    for (auto& w : cells_) w.store(kFreeWord, std::memory_order_relaxed);
  }

  BasicLockGrid(const BasicLockGrid&) = delete;
  BasicLockGrid& operator=(const BasicLockGrid&) = delete;

  const GridShape& shape() const noexcept { return shape_; }

  // One CAS free -> d. Never waits. Throws std::out_of_range for a cell outside the zone.
  AcquireResult try_acquire(CellIndex cell, DroneId d) {
    OwnerWord expected = kFreeWord;
    // Success acq_rel / failure acquire: see MEMORY ORDERINGS above (pairs with the previous holder's
    // release store, publishes d's prior writes to owner() readers; a failure reads the holder's CAS).
    if (at(cell).compare_exchange_strong(expected, word_of(d), Orders::acquire_success, Orders::acquire_failure)) {
      return {true, Owner::drone(d)};
    }
    return {false, Owner{expected}};
  }

  // Frees a cell that d holds. Releasing a cell d does not hold (free, another drone's, an obstacle)
  // changes nothing and returns not_held_by_caller. Throws std::out_of_range for a cell outside the zone.
  [[nodiscard]] ReleaseResult release(CellIndex cell, DroneId d) {
    Word& w = at(cell);
    // Relaxed: only d writes a cell d holds, so reading d's id here means d's own CAS (or later) was read.
    if (w.load(Orders::release_check) != word_of(d)) return ReleaseResult::not_held_by_caller;
    // Release: pairs with the next acquirer's CAS, handing over everything d wrote while holding the cell.
    w.store(kFreeWord, Orders::release_store);
    return ReleaseResult::released;
  }

  // Who holds the cell now (a snapshot: it may change right after unless the caller holds it).
  Owner owner(CellIndex cell) const {
    // Acquire: pairs with the holder's CAS (release half) so the holder's announced state (if a caller
    // keeps one: the ORDERINGS above) is visible.
    return Owner{at(cell).load(Orders::owner_load)};
  }

  // Marks a detected static obstacle: CAS free -> sentinel. Returns the owner before the call: free (now
  // marked), obstacle (already marked: idempotent) or a drone (nothing changed; the drone holding the cell
  // must learn of the obstacle through its own hazards and give the cell up).
  Owner mark_static_obstacle(CellIndex cell) {
    Word& w = at(cell);
    // Acquire, as owner(): an obstacle is marked once and re-reported every tick by every drone near it;
    // seeing it held already costs a shared read instead of taking the cache line for a CAS.
    if (const OwnerWord seen = w.load(Orders::owner_load); seen != kFreeWord) return Owner{seen};
    OwnerWord expected = kFreeWord;
    // acq_rel / acquire, as for try_acquire: the marker publishes what it recorded about the obstacle.
    if (w.compare_exchange_strong(expected, kObstacleWord, Orders::acquire_success, Orders::acquire_failure)) {
      return Owner::free();
    }
    return Owner{expected};
  }

  // Frees every cell, obstacles included. Needs quiescence (no concurrent call); relaxed stores because the
  // synchronization that ends the quiescent period (a join, a barrier, a task hand-off) publishes them.
  void reset() noexcept {
    for (auto& w : cells_) w.store(kFreeWord, std::memory_order_relaxed);  // relaxed: quiescent, see above
  }

  // Frees every cell held by a drone, keeping obstacles. Needs quiescence, as reset().
  void clear_drones() noexcept {
    for (auto& w : cells_) {
      // relaxed: quiescent (see reset)
      if (w.load(std::memory_order_relaxed) != kObstacleWord) w.store(kFreeWord, std::memory_order_relaxed);
    }
  }

  static constexpr std::size_t bytes_per_cell() noexcept { return sizeof(Word); }

 private:
  Word& at(CellIndex cell) {
    if (cell >= cell_count_) [[unlikely]] throw_out_of_range(cell);
    return cells_.data()[cell];
  }
  const Word& at(CellIndex cell) const {
    if (cell >= cell_count_) [[unlikely]] throw_out_of_range(cell);
    return cells_.data()[cell];
  }
  [[noreturn]] __attribute__((cold, noinline)) void throw_out_of_range(CellIndex cell) const {
    throw std::out_of_range("lock table: cell index " + std::to_string(cell) + " is outside the zone " +
                            shape_.to_string() + " (" + std::to_string(shape_.cell_count()) + " cells)");
  }

  GridShape shape_;
  std::vector<Word> cells_;  // flat, x fastest: x + X * (y + Y * z)
  CellIndex cell_count_ = static_cast<CellIndex>(cells_.size());
};

using LockGrid = BasicLockGrid<>;

static_assert(std::atomic<OwnerWord>::is_always_lock_free, "the owner word must be a lock-free atomic");
static_assert(sizeof(std::atomic<OwnerWord>) == 4, "one 4-byte word per cell");

}  // namespace swarmgrid::lockgrid
