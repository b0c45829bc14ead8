#pragma once
// The CellLockTable interface: what the agents may ask of a lock table, and nothing more.
//
// acquire, release, owner, obstacle marking (each also with its successes counted in the caller's tally)
// and the quiescent bulk operations. The agents are written
// against this interface (not against a local array) so that a sharded table spanning processes can take
// LockGrid's place later. Both LockGrid and StripedMutexLockGrid satisfy it.

#include <concepts>

#include "swarmgrid/lockgrid/grid_shape.hpp"
#include "swarmgrid/lockgrid/owner.hpp"

namespace swarmgrid::lockgrid {

template <class T>
concept CellLockTable = requires(T& table, const T& const_table, CellIndex cell, DroneId drone, HeldTally& tally) {
  { const_table.shape() } -> std::same_as<const GridShape&>;
  { table.try_acquire(cell, drone) } -> std::same_as<AcquireResult>;
  { table.release(cell, drone) } -> std::same_as<ReleaseResult>;
  { const_table.owner(cell) } -> std::same_as<Owner>;
  { table.mark_static_obstacle(cell) } -> std::same_as<Owner>;
  table.reset();
  table.clear_drones();
  { table.try_acquire(cell, drone, tally) } -> std::same_as<AcquireResult>;
  { table.release(cell, drone, tally) } -> std::same_as<ReleaseResult>;
  { table.mark_static_obstacle(cell, tally) } -> std::same_as<Owner>;
};

}  // namespace swarmgrid::lockgrid
