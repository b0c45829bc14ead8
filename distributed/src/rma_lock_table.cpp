// The lock table over MPI-3 one-sided atomics (rma_lock_table.hpp).
#include "swarmgrid/distributed/rma_lock_table.hpp"

#include <stdexcept>
#include <string>

namespace swarmgrid::distributed {

namespace {

using lockgrid::kFreeWord;
using lockgrid::kObstacleWord;
using lockgrid::OwnerWord;

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("RmaLockTable: ") + what + " failed (MPI error " + std::to_string(rc) + ")");
}

}  // namespace

RmaLockTable::RmaLockTable(const SlabDecomposition& slabs) : slabs_(slabs) {
  const MPI_Aint bytes = static_cast<MPI_Aint>(slabs.cells(slabs.rank()) * sizeof(OwnerWord));
  check(MPI_Win_allocate(bytes, sizeof(OwnerWord), MPI_INFO_NULL, slabs.comm(), &words_, &win_), "MPI_Win_allocate");
  // Free every cell of the shard before any rank's first operation: the barrier orders these local stores
  // before the epoch's RMA operations (and MPI_Win_sync in the epoch makes them the window's public copy).
  check(MPI_Win_lock_all(MPI_MODE_NOCHECK, win_), "MPI_Win_lock_all");
  rewrite_own(false);
}

RmaLockTable::~RmaLockTable() {
  if (win_ == MPI_WIN_NULL) return;
  MPI_Win_unlock_all(win_);
  MPI_Win_free(&win_);
}

OwnerWord RmaLockTable::compare_and_swap(lockgrid::CellIndex cell, OwnerWord compare, OwnerWord swap) const {
  if (!shape().contains(cell)) throw std::out_of_range("cell " + std::to_string(cell) + " is outside the zone " + shape().to_string());
  const int r = slabs_.owner_of(cell);
  const auto disp = static_cast<MPI_Aint>(cell - slabs_.first_cell(r));
  OwnerWord result = 0;
  (r == slabs_.rank() ? local_ : remote_) += 1;
  check(MPI_Compare_and_swap(&swap, &compare, &result, MPI_UINT32_T, r, disp, win_), "MPI_Compare_and_swap");
  // Completes the CAS at the origin and the target before the caller acts on it (ORDER AND VISIBILITY).
  check(MPI_Win_flush(r, win_), "MPI_Win_flush");
  return result;
}

lockgrid::AcquireResult RmaLockTable::try_acquire(lockgrid::CellIndex cell, lockgrid::DroneId d) {
  const OwnerWord before = compare_and_swap(cell, kFreeWord, lockgrid::word_of(d));
  if (before == kFreeWord) return {true, lockgrid::Owner::drone(d)};
  return {false, lockgrid::Owner{before}};
}

lockgrid::ReleaseResult RmaLockTable::release(lockgrid::CellIndex cell, lockgrid::DroneId d) {
  const OwnerWord before = compare_and_swap(cell, lockgrid::word_of(d), kFreeWord);
  return before == lockgrid::word_of(d) ? lockgrid::ReleaseResult::released : lockgrid::ReleaseResult::not_held_by_caller;
}

lockgrid::Owner RmaLockTable::owner(lockgrid::CellIndex cell) const {
  if (!shape().contains(cell)) throw std::out_of_range("cell " + std::to_string(cell) + " is outside the zone " + shape().to_string());
  const int r = slabs_.owner_of(cell);
  const auto disp = static_cast<MPI_Aint>(cell - slabs_.first_cell(r));
  OwnerWord result = 0;
  (r == slabs_.rank() ? local_ : remote_) += 1;
  check(MPI_Fetch_and_op(nullptr, &result, MPI_UINT32_T, r, disp, MPI_NO_OP, win_), "MPI_Fetch_and_op");
  check(MPI_Win_flush(r, win_), "MPI_Win_flush");
  return lockgrid::Owner{result};
}

lockgrid::Owner RmaLockTable::mark_static_obstacle(lockgrid::CellIndex cell) {
  const OwnerWord before = compare_and_swap(cell, kFreeWord, kObstacleWord);
  return before == kFreeWord ? lockgrid::Owner::free() : lockgrid::Owner{before};
}

void RmaLockTable::rewrite_own(bool keep_obstacles) {
  // Collective: every rank's RMA operations complete (flush_all), all ranks stop (barrier), each rewrites
  // its own shard with plain stores, MPI_Win_sync makes them the window's copy, and a barrier holds every
  // rank until all shards are rewritten.
  check(MPI_Win_flush_all(win_), "MPI_Win_flush_all");
  check(MPI_Barrier(slabs_.comm()), "MPI_Barrier");
  const std::uint64_t n = slabs_.cells(slabs_.rank());
  for (std::uint64_t i = 0; i < n; ++i) {
    if (!keep_obstacles || words_[i] != kObstacleWord) words_[i] = kFreeWord;
  }
  check(MPI_Win_sync(win_), "MPI_Win_sync");
  check(MPI_Barrier(slabs_.comm()), "MPI_Barrier");
}

void RmaLockTable::reset() { rewrite_own(false); }
void RmaLockTable::clear_drones() { rewrite_own(true); }

}  // namespace swarmgrid::distributed
