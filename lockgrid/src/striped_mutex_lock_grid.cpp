#include "swarmgrid/lockgrid/striped_mutex_lock_grid.hpp"

#include <string>

namespace swarmgrid::lockgrid {

StripedMutexLockGrid::StripedMutexLockGrid(const GridShape& shape, std::size_t stripes)
    : shape_(shape),
      cells_(shape.cell_count(), kFreeWord),
      stripes_(std::make_unique<Stripe[]>(stripes == 0 ? 1 : stripes)),
      stripe_count_(stripes == 0 ? 1 : stripes) {}

StripedMutexLockGrid::Stripe& StripedMutexLockGrid::stripe(CellIndex cell) const {
  if (cell >= cells_.size()) {
    throw std::out_of_range("lock table: cell index " + std::to_string(cell) + " is outside the zone " +
                            shape_.to_string() + " (" + std::to_string(shape_.cell_count()) + " cells)");
  }
  return stripes_[cell % stripe_count_];
}

AcquireResult StripedMutexLockGrid::try_acquire(CellIndex cell, DroneId d) {
  Stripe& s = stripe(cell);
  std::lock_guard lock(s.mutex);
  OwnerWord& w = cells_[cell];
  if (w != kFreeWord) return {false, Owner{w}};
  w = word_of(d);
  ++s.drones;
  return {true, Owner::drone(d)};
}

ReleaseResult StripedMutexLockGrid::release(CellIndex cell, DroneId d) {
  Stripe& s = stripe(cell);
  std::lock_guard lock(s.mutex);
  OwnerWord& w = cells_[cell];
  if (w != word_of(d)) return ReleaseResult::not_held_by_caller;
  w = kFreeWord;
  --s.drones;
  return ReleaseResult::released;
}

Owner StripedMutexLockGrid::owner(CellIndex cell) const {
  std::lock_guard lock(stripe(cell).mutex);
  return Owner{cells_[cell]};
}

Owner StripedMutexLockGrid::mark_static_obstacle(CellIndex cell) {
  Stripe& s = stripe(cell);
  std::lock_guard lock(s.mutex);
  OwnerWord& w = cells_[cell];
  if (w != kFreeWord) return Owner{w};
  w = kObstacleWord;
  ++s.obstacles;
  return Owner::free();
}

void StripedMutexLockGrid::reset() {
  for (auto& w : cells_) w = kFreeWord;
  for (std::size_t i = 0; i < stripe_count_; ++i) stripes_[i].drones = stripes_[i].obstacles = 0;
}

void StripedMutexLockGrid::clear_drones() {
  for (auto& w : cells_) {
    if (w != kObstacleWord) w = kFreeWord;
  }
  for (std::size_t i = 0; i < stripe_count_; ++i) stripes_[i].drones = 0;
}

HeldCounts StripedMutexLockGrid::held_counts() const {
  HeldCounts c;
  for (std::size_t i = 0; i < stripe_count_; ++i) {
    c.drone_cells += stripes_[i].drones;
    c.obstacle_cells += stripes_[i].obstacles;
  }
  return c;
}

}  // namespace swarmgrid::lockgrid
