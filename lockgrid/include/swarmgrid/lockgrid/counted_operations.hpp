#pragma once
// CountedOperations: the counting overloads every lock table offers (lock_grid.hpp, HELD TALLIES), written
// once over the table's plain operations (CRTP): try_acquire, release and mark_static_obstacle, each also
// adding its success to the caller's HeldTally. A table derives from CountedOperations<itself> and brings
// the overloads into its scope with `using`.

#include "swarmgrid/lockgrid/owner.hpp"

namespace swarmgrid::lockgrid {

template <class Table>
class CountedOperations {
 public:
  AcquireResult try_acquire(CellIndex cell, DroneId d, HeldTally& tally) {
    const AcquireResult r = table().try_acquire(cell, d);
    tally.drone_cells += r.acquired ? 1 : 0;
    return r;
  }
  [[nodiscard]] ReleaseResult release(CellIndex cell, DroneId d, HeldTally& tally) {
    const ReleaseResult r = table().release(cell, d);
    tally.drone_cells -= r == ReleaseResult::released ? 1 : 0;
    return r;
  }
  Owner mark_static_obstacle(CellIndex cell, HeldTally& tally) {
    const Owner before = table().mark_static_obstacle(cell);
    tally.obstacle_cells += before.is_free() ? 1 : 0;
    return before;
  }

 private:
  Table& table() noexcept { return static_cast<Table&>(*this); }
};

}  // namespace swarmgrid::lockgrid
