#pragma once
// HaloExchange: each rank's CEP stage given the events of its halo by its neighbours, over the slabs'
// Cartesian communicator (slab_decomposition.hpp), so that it matches as one stage over the whole zone
// would for the events in its own planes (cep/shards.hpp, the same plan across processes).
//
// PROTOCOL, once per tick, collective: every rank passes the events its sensors produced (of the
// entities in its own planes), and gets back what its stage watches: its own events in its shard's zone
// (the owned planes and a halo of the queries' reach, ShardPlan), then the neighbour below's and the
// neighbour above's events in it, received with one MPI_Neighbor_alltoallv (the counts first, with
// MPI_Neighbor_alltoall). A rank sends a neighbour exactly the events its shard's zone holds; events travel
// one hop, so every slab must be at least `reach` planes thick (the constructor refuses thinner ones).
//
// INVARIANT: after exchange(), a rank's watched events are exactly those of the union of every rank's
// events that its shard's zone holds (what ShardPlan::route gives it), in (own, below, above) order (the
// stage does not depend on the order it is given); an event outside the whole zone stays with the rank that
// produced it, whose stage counts it out of range. distributed/tests/halo_exchange_test.cpp checks it, and
// that the ranks' stages match as one stage over the whole zone.
//
// THREADS: one thread per rank calls exchange(); every rank calls it once per tick.

#include <mpi.h>

#include <cstdint>
#include <span>
#include <vector>

#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/cep/shards.hpp"
#include "swarmgrid/distributed/slab_decomposition.hpp"

namespace swarmgrid::distributed {

class HaloExchange {
 public:
  // The whole zone's cep::Zone is the decomposition's shape at the origin; `reach`: the queries' (ShardPlan::reach_of).
  HaloExchange(const SlabDecomposition& slabs, std::int32_t reach);

  // The shard plan every rank shares, and this rank's shard.
  const cep::ShardPlan& plan() const noexcept { return plan_; }
  const cep::Shard& shard() const noexcept { return plan_.shard(static_cast<std::size_t>(slabs_.rank())); }
  // Collective: `own`, this rank's events; `watched` (cleared first), what its stage is to process.
  void exchange(std::span<const cep::Event> own, std::vector<cep::Event>& watched);

  // Bytes sent to the neighbours so far, and the exchanges made.
  std::uint64_t bytes_sent() const noexcept { return bytes_sent_; }
  std::uint64_t exchanges() const noexcept { return exchanges_; }

 private:
  const SlabDecomposition& slabs_;
  cep::ShardPlan plan_;
  int neighbour_[2];  // below, above: MPI_Cart_shift's order, which MPI_Neighbor_* follow
  std::vector<cep::Event> out_[2];
  std::uint64_t bytes_sent_ = 0, exchanges_ = 0;
};

}  // namespace swarmgrid::distributed
