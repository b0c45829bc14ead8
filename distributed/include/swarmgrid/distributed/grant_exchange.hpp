#pragma once
// GrantExchange: the location lock table sharded over MPI ranks by slabs of z (slab_decomposition.hpp),
// operated by request and grant in a tick's phase instead of one-sided atomics (rma_lock_table.hpp).
//
// PROTOCOL: a rank posts the lock operations of its drones (acquire, release, owner, mark an obstacle;
// post() returns a ticket), then every rank calls exchange() (collective): each operation goes to its
// cell's owner (MPI_Alltoall of the counts, MPI_Alltoallv of the operations), the owner applies them to its
// shard, a LockGrid over its slab, in (origin rank, post order) order, and sends each one's result back
// (MPI_Alltoallv). After exchange() the tickets' results are read with acquired(), released(), owner().
//
// INVARIANTS: the shard is a LockGrid, so I1-I4 of lock_grid.hpp hold per cell, and every cell has one
// owner rank, so they hold across ranks. The order of application is fixed by the ranks and the posts, not
// by timing: the same posts give the same grants on any run (what deterministic mode needs). A drone
// crossing a border posts its acquire in one exchange and its release of the previous cell in a later one,
// after it has read the grant: the release is ordered after the acquire.
//
// THREADS: one thread per rank posts and exchanges; exchange() is collective over the decomposition's
// communicator, and every rank must call it the same number of times.
//
// COST: two collective rounds per exchange whatever the number of operations, so its latency is paid once
// per phase, not once per operation (docs/distributed.md measures both).

#include <mpi.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "swarmgrid/distributed/slab_decomposition.hpp"
#include "swarmgrid/lockgrid/lock_grid.hpp"

namespace swarmgrid::distributed {

class GrantExchange {
 public:
  enum class Op : std::uint32_t { acquire, release, owner, mark_obstacle };
  using Ticket = std::size_t;

  explicit GrantExchange(const SlabDecomposition& slabs);

  const lockgrid::GridShape& shape() const noexcept { return slabs_.shape(); }
  // Queues an operation for the next exchange(). Throws std::out_of_range for a cell outside the zone.
  Ticket post(Op op, lockgrid::CellIndex cell, lockgrid::DroneId d = 0);
  // Collective: applies every rank's posted operations; their results are readable until the next post
  // after it.
  void exchange();
  std::size_t posted() const noexcept { return ops_.size(); }

  // The result of ticket t, by the operation's kind (the word the cell held before it, read as LockGrid's
  // calls return it).
  lockgrid::AcquireResult acquired(Ticket t) const;
  lockgrid::ReleaseResult released(Ticket t) const;
  lockgrid::Owner owner(Ticket t) const { return lockgrid::Owner{results_.at(t)}; }

  // Bytes this rank sent to other ranks in the exchanges so far.
  std::uint64_t bytes_sent() const noexcept { return bytes_sent_; }

 private:
  struct Posted {
    Op op;
    lockgrid::CellIndex cell;
    lockgrid::DroneId drone;
  };
  const SlabDecomposition& slabs_;
  std::unique_ptr<lockgrid::LockGrid> shard_;  // null when this rank owns no plane
  std::vector<Posted> ops_;
  std::vector<lockgrid::OwnerWord> results_;   // per ticket, after exchange()
  bool fresh_ = true;                          // the next post begins a new batch
  std::uint64_t bytes_sent_ = 0;
};

}  // namespace swarmgrid::distributed
