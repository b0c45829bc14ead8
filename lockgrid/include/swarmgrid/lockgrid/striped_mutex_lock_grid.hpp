#pragma once
// StripedMutexLockGrid: the lock-based reference implementation of the CellLockTable interface.
//
// The design a careful engineer would write without atomics: a plain owner word per cell, guarded by one of
// a fixed number of mutexes (stripes), cell i -> stripe i % stripe_count. Each stripe's mutex sits on its
// own cache line so two stripes never false-share. Every operation locks one stripe, reads or writes the
// word, and unlocks: blocking (a caller may wait for another caller's critical section) but never for long,
// since no critical section does more than a compare and a store.
//
// Same semantics as LockGrid (lock_grid.hpp): the same invariants, the same results, the same quiescence
// requirement for reset() and clear_drones(). It exists so that the two can be run against the same
// workload (bench/bench_lockgrid.cpp) and against each other (tests/lockgrid_test.cpp).
//
// Memory ordering: the mutex's lock/unlock give acquire/release on everything inside the critical section,
// which includes what the atomic version orders explicitly.

#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "swarmgrid/lockgrid/counted_operations.hpp"
#include "swarmgrid/lockgrid/grid_shape.hpp"
#include "swarmgrid/lockgrid/owner.hpp"

namespace swarmgrid::lockgrid {

class StripedMutexLockGrid : public CountedOperations<StripedMutexLockGrid> {
 public:
  // The counting overloads (lock_grid.hpp, HELD TALLIES), beside the plain operations below.
  using CountedOperations::try_acquire;
  using CountedOperations::release;
  using CountedOperations::mark_static_obstacle;
  static constexpr std::size_t kDefaultStripes = 1024;

  explicit StripedMutexLockGrid(const GridShape& shape, std::size_t stripes = kDefaultStripes);

  const GridShape& shape() const noexcept { return shape_; }
  AcquireResult try_acquire(CellIndex cell, DroneId d);
  [[nodiscard]] ReleaseResult release(CellIndex cell, DroneId d);
  Owner owner(CellIndex cell) const;
  Owner mark_static_obstacle(CellIndex cell);
  void reset();
  void clear_drones();
  static constexpr std::size_t bytes_per_cell() noexcept { return sizeof(OwnerWord); }

 private:
  struct alignas(64) Stripe {
    std::mutex mutex;
  };
  std::mutex& stripe_of(CellIndex cell) const;

  GridShape shape_;
  std::vector<OwnerWord> cells_;                // guarded by stripes_[cell % stripes_.size()]
  std::unique_ptr<Stripe[]> stripes_;
  std::size_t stripe_count_;
};

}  // namespace swarmgrid::lockgrid
