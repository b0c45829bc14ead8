#include "swarmgrid/lockgrid/striped_mutex_lock_grid.hpp"

#include <string>

namespace swarmgrid::lockgrid {

StripedMutexLockGrid::StripedMutexLockGrid(const GridShape& shape, std::size_t stripes)
    : shape_(shape),
      cells_(shape.cell_count(), kFreeWord),
      stripes_(std::make_unique<Stripe[]>(stripes == 0 ? 1 : stripes)),
      stripe_count_(stripes == 0 ? 1 : stripes) {}

std::mutex& StripedMutexLockGrid::stripe_of(CellIndex cell) const {
  if (cell >= cells_.size()) {
    throw std::out_of_range("lock table: cell index " + std::to_string(cell) + " is outside the zone " +
                            shape_.to_string() + " (" + std::to_string(shape_.cell_count()) + " cells)");
  }
  return stripes_[cell % stripe_count_].mutex;
}

AcquireResult StripedMutexLockGrid::try_acquire(CellIndex cell, DroneId d) {
  std::lock_guard lock(stripe_of(cell));
  OwnerWord& w = cells_[cell];
  if (w != kFreeWord) return {false, Owner{w}};
  w = word_of(d);
  return {true, Owner::drone(d)};
}

ReleaseResult StripedMutexLockGrid::release(CellIndex cell, DroneId d) {
  std::lock_guard lock(stripe_of(cell));
  OwnerWord& w = cells_[cell];
  if (w != word_of(d)) return ReleaseResult::not_held_by_caller;
  w = kFreeWord;
  return ReleaseResult::released;
}

Owner StripedMutexLockGrid::owner(CellIndex cell) const {
  std::lock_guard lock(stripe_of(cell));
  return Owner{cells_[cell]};
}

Owner StripedMutexLockGrid::mark_static_obstacle(CellIndex cell) {
  std::lock_guard lock(stripe_of(cell));
  OwnerWord& w = cells_[cell];
  if (w != kFreeWord) return Owner{w};
  w = kObstacleWord;
  return Owner::free();
}

void StripedMutexLockGrid::reset() {
  for (auto& w : cells_) w = kFreeWord;
}

void StripedMutexLockGrid::clear_drones() {
  for (auto& w : cells_) {
    if (w != kObstacleWord) w = kFreeWord;
  }
}

}  // namespace swarmgrid::lockgrid
