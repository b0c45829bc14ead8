// The lock table across ranks, measured (docs/distributed.md): RmaLockTable (one MPI-3 atomic and a flush
// per operation) against GrantExchange (two collective rounds per phase, whatever its operations), with k
// drones per rank whose cells are all on another rank's shard (every operation remote), each drone moving
// back and forth between two cells of its own: per round an acquire of the next cell and a release of the
// one left. Prints, per k, the time of a round and per operation, and the bytes sent per operation.
// Usage: mpirun -np 2 bench_lock_exchange [ROUNDS]
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "swarmgrid/distributed/grant_exchange.hpp"
#include "swarmgrid/distributed/rma_lock_table.hpp"

namespace {

using namespace swarmgrid;
using lockgrid::CellIndex;
using lockgrid::DroneId;

struct Case {
  std::vector<DroneId> ids;
  std::vector<CellIndex> home;  // a drone's two cells: home and home + 1, on the next rank's slab
};

Case make_case(const distributed::SlabDecomposition& slabs, int k) {
  Case c;
  const int target = (slabs.rank() + 1) % slabs.ranks();
  for (int i = 0; i < k; ++i) {
    c.ids.push_back(static_cast<DroneId>(slabs.rank() * k + i));
    // Rank r's drones use the even cells from 2 * k * r on, in the target's slab.
    c.home.push_back(static_cast<CellIndex>(slabs.first_cell(target) + 2 * static_cast<std::uint64_t>(k) * static_cast<std::uint64_t>(slabs.rank()) +
                                            2 * static_cast<std::uint64_t>(i)));
  }
  return c;
}

double rma_round_us(const distributed::SlabDecomposition& slabs, int k, int rounds) {
  distributed::RmaLockTable table(slabs);
  const Case c = make_case(slabs, k);
  for (int i = 0; i < k; ++i) table.try_acquire(c.home[static_cast<std::size_t>(i)], c.ids[static_cast<std::size_t>(i)]);
  MPI_Barrier(slabs.comm());
  const double t0 = MPI_Wtime();
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t i = 0; i < c.ids.size(); ++i) {
      const CellIndex from = c.home[i] + static_cast<CellIndex>(r % 2), to = c.home[i] + static_cast<CellIndex>(1 - r % 2);
      if (!table.try_acquire(to, c.ids[i]).acquired || table.release(from, c.ids[i]) != lockgrid::ReleaseResult::released) MPI_Abort(MPI_COMM_WORLD, 3);
    }
  }
  MPI_Barrier(slabs.comm());
  return (MPI_Wtime() - t0) / rounds * 1e6;
}

double exchange_round_us(const distributed::SlabDecomposition& slabs, int k, int rounds, double& bytes_per_op) {
  using Op = distributed::GrantExchange::Op;
  distributed::GrantExchange table(slabs);
  const Case c = make_case(slabs, k);
  for (int i = 0; i < k; ++i) table.post(Op::acquire, c.home[static_cast<std::size_t>(i)], c.ids[static_cast<std::size_t>(i)]);
  table.exchange();
  const std::uint64_t bytes0 = table.bytes_sent();
  MPI_Barrier(slabs.comm());
  const double t0 = MPI_Wtime();
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t i = 0; i < c.ids.size(); ++i) table.post(Op::acquire, c.home[i] + static_cast<CellIndex>(1 - r % 2), c.ids[i]);
    table.exchange();
    for (std::size_t i = 0; i < c.ids.size(); ++i) {
      if (!table.acquired(i).acquired) MPI_Abort(MPI_COMM_WORLD, 3);
    }
    for (std::size_t i = 0; i < c.ids.size(); ++i) table.post(Op::release, c.home[i] + static_cast<CellIndex>(r % 2), c.ids[i]);
    table.exchange();
  }
  MPI_Barrier(slabs.comm());
  const double us = (MPI_Wtime() - t0) / rounds * 1e6;
  bytes_per_op = static_cast<double>(table.bytes_sent() - bytes0) / (2.0 * rounds * k);
  return us;
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 200;
  {
    int ranks = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    const distributed::SlabDecomposition slabs(MPI_COMM_WORLD, lockgrid::GridShape(256, 256, static_cast<std::uint32_t>(4 * ranks)));
    if (slabs.rank() == 0) {
      std::printf("%d ranks, %d rounds; every operation on another rank's shard (an acquire and a release per drone a round)\n", ranks, rounds);
      std::printf("%8s %16s %14s %16s %14s %14s\n", "drones", "rma us/round", "rma us/op", "exchange us/rnd", "exchange us/op", "exch B/op");
    }
    for (int k : {1, 16, 256, 4096}) {
      const double rma = rma_round_us(slabs, k, k >= 4096 ? rounds / 10 + 1 : rounds);
      double bytes = 0;
      const double ex = exchange_round_us(slabs, k, rounds, bytes);
      if (slabs.rank() == 0) std::printf("%8d %16.1f %14.2f %16.1f %14.3f %14.1f\n", k, rma, rma / (2.0 * k), ex, ex / (2.0 * k), bytes);
    }
  }
  MPI_Finalize();
  return 0;
}
