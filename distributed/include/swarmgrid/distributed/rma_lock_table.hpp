#pragma once
// RmaLockTable: the location lock table (lockgrid/lock_grid.hpp) sharded over MPI ranks by slabs of z
// (slab_decomposition.hpp), each operation an MPI-3 one-sided atomic on the owner's shard. It satisfies
// lockgrid::CellLockTable, so the agents' protocol runs on it unchanged.
//
// PROTOCOL: the same as LockGrid's, one word per cell (lockgrid/owner.hpp: 0 free, the drone's id + 1, or
// the obstacle sentinel). Each rank exposes its slab's words in one window (MPI_Win_allocate) and opens a
// passive-target epoch on every rank for the table's lifetime (MPI_Win_lock_all, MPI_MODE_NOCHECK: no
// rank ever takes an exclusive lock). Then, on the owner r of the cell, at displacement cell - first_cell(r):
//   try_acquire(c, d)       MPI_Compare_and_swap(compare free, swap d), then MPI_Win_flush(r)
//   release(c, d)           MPI_Compare_and_swap(compare d, swap free), then MPI_Win_flush(r)
//   owner(c)                MPI_Fetch_and_op(MPI_NO_OP), then MPI_Win_flush(r)
//   mark_static_obstacle(c) MPI_Compare_and_swap(compare free, swap obstacle), then MPI_Win_flush(r)
// The rank's own cells go through the same calls: MPI does not make a CPU atomic on the window's memory
// atomic with respect to the other ranks' RMA atomics, only RMA atomics with respect to each other.
//
// INVARIANTS: those of LockGrid (I1-I4), across ranks: MPI_Compare_and_swap and MPI_Fetch_and_op on one
// location with one datatype are atomic with respect to each other whatever the origins (MPI-3.1 11.7.1),
// so one word has one owner at a time and only a CAS from free installs one (I1); a word held by d is
// changed only by d's CAS from d (I4). release is one CAS (compare d): there is no window between a check
// and a store for another rank's CAS to fall into.
//
// ORDER AND VISIBILITY (what the MEMORY ORDERINGS of lock_grid.hpp are across ranks): every call returns
// only after MPI_Win_flush(r) has completed its operation at the origin and at the target, so an operation
// is in the word's order before the call returns, and any operation on that word issued after the return,
// by any rank, is ordered after it. In particular a drone that crosses a border acquires its next cell on
// one rank, and only after that call returns releases its previous cell on the other: the release is
// ordered after the acquire, and at no point holds it neither cell (a drone holds its current cell until it
// has left it). The window publishes no other data: unlike a local acquire CAS (acq_rel), an RMA atomic
// does not make the previous holder's other writes visible; a caller that sends data with a cell sends it
// in a message.
//
// THREADS: one thread per rank calls the table (MPI_THREAD_FUNNELED or more); the ranks call it
// concurrently with each other. reset() and clear_drones() are collective over the decomposition's
// communicator: every rank calls them, and no rank's other call is in flight.
//
// PROGRESS: every call is one RMA operation and one flush: wait-free at the protocol's level, but its
// latency is the network's (or, on one machine, the shared-memory transport's), and with a transport that
// emulates RMA by messages a target progresses RMA only when it calls MPI. docs/distributed.md measures it
// against a request/grant exchange (GrantExchange).

#include <mpi.h>

#include <cstdint>

#include "swarmgrid/distributed/slab_decomposition.hpp"
#include "swarmgrid/lockgrid/counted_operations.hpp"
#include "swarmgrid/lockgrid/owner.hpp"

namespace swarmgrid::distributed {

class RmaLockTable : public lockgrid::CountedOperations<RmaLockTable> {
 public:
  // Collective over the decomposition's communicator. Every cell starts free.
  explicit RmaLockTable(const SlabDecomposition& slabs);
  ~RmaLockTable();
  RmaLockTable(const RmaLockTable&) = delete;
  RmaLockTable& operator=(const RmaLockTable&) = delete;

  using lockgrid::CountedOperations<RmaLockTable>::try_acquire;
  using lockgrid::CountedOperations<RmaLockTable>::release;
  using lockgrid::CountedOperations<RmaLockTable>::mark_static_obstacle;

  const lockgrid::GridShape& shape() const noexcept { return slabs_.shape(); }
  // Throw std::out_of_range for a cell outside the zone, as LockGrid's do.
  lockgrid::AcquireResult try_acquire(lockgrid::CellIndex cell, lockgrid::DroneId d);
  [[nodiscard]] lockgrid::ReleaseResult release(lockgrid::CellIndex cell, lockgrid::DroneId d);
  lockgrid::Owner owner(lockgrid::CellIndex cell) const;
  lockgrid::Owner mark_static_obstacle(lockgrid::CellIndex cell);
  // Collective (see THREADS): every cell free; every cell a drone holds freed (obstacles kept).
  void reset();
  void clear_drones();

  // The operations this rank issued to another rank's shard, and to its own.
  std::uint64_t remote_operations() const noexcept { return remote_; }
  std::uint64_t local_operations() const noexcept { return local_; }

 private:
  lockgrid::OwnerWord compare_and_swap(lockgrid::CellIndex cell, lockgrid::OwnerWord compare, lockgrid::OwnerWord swap) const;
  void rewrite_own(bool keep_obstacles);

  const SlabDecomposition& slabs_;
  MPI_Win win_ = MPI_WIN_NULL;
  lockgrid::OwnerWord* words_ = nullptr;  // this rank's shard (the window's memory)
  mutable std::uint64_t remote_ = 0, local_ = 0;
};

}  // namespace swarmgrid::distributed
