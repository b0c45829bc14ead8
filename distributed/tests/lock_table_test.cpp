// The lock table sharded over MPI ranks (label mpi; run under mpirun with 1 to 4 ranks): RmaLockTable and
// GrantExchange each fly drones of every rank on a random walk across the slabs' borders, by the lock
// protocol (hold the current cell, acquire the next, then release the current), and after every round check
// across ranks what lock_grid.hpp's invariants promise: no two drones in one cell; every drone's cell held by
// it and no other cell held by a drone (I1-I3); an obstacle cell never acquired; every release of a cell
// the drone left succeeds (it held it until then). Exit 1 on a failure, naming the seed; the seed is
// argv[1] (default 1). With `--die R K`, rank R kills itself (SIGKILL) at round K of the exchange's walk,
// blocked collectives on the other ranks: Open MPI must then end every rank (the run exits non-zero).
#include <mpi.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "swarmgrid/distributed/grant_exchange.hpp"
#include "swarmgrid/distributed/rma_lock_table.hpp"

namespace {

using namespace swarmgrid;
using lockgrid::CellIndex;
using lockgrid::DroneId;

int failures = 0;
std::uint64_t seed = 1;
int rank = 0;
int die_rank = -1, die_round = -1;  // --die R K

void expect(bool ok, const std::string& what) {
  if (ok) return;
  ++failures;
  std::fprintf(stderr, "FAIL (rank %d, seed %llu): %s\n", rank, static_cast<unsigned long long>(seed), what.c_str());
}

constexpr int kDronesPerRank = 24;
constexpr int kRounds = 40;

struct Walk {
  const distributed::SlabDecomposition& slabs;
  std::vector<DroneId> ids;
  std::vector<CellIndex> at;
  std::vector<CellIndex> obstacles;
  std::mt19937_64 rng;
  std::uint64_t crossings = 0;

  explicit Walk(const distributed::SlabDecomposition& s)
      : slabs(s), rng(seed * 1000003u + static_cast<std::uint64_t>(s.rank())) {
    // Every rank's drones on distinct cells spread over the whole zone (ids rank * k + i), and a few
    // obstacle cells between them.
    const std::uint64_t cells = s.shape().cell_count();
    const std::uint64_t total = static_cast<std::uint64_t>(kDronesPerRank) * static_cast<std::uint64_t>(s.ranks());
    for (int i = 0; i < kDronesPerRank; ++i) {
      const DroneId id = static_cast<DroneId>(s.rank() * kDronesPerRank + i);
      ids.push_back(id);
      at.push_back(static_cast<CellIndex>(id * (cells / total)));
    }
    for (std::uint64_t k = 0; k < total; k += 5) obstacles.push_back(static_cast<CellIndex>(k * (cells / total) + cells / total / 2));
  }

  // A face neighbour of cell c in the zone, drawn at random (c itself at a corner with no other choice).
  CellIndex next_of(CellIndex c) {
    const lockgrid::Cell here = slabs.shape().cell_of(c);
    const auto step = lockgrid::kFaceSteps[rng() % 6];
    const auto n = slabs.shape().neighbour(here, step);
    return n ? slabs.shape().index_of(*n) : c;
  }

  // Across ranks, after a round: positions distinct, each held by its drone, the held tally matching.
  template <class OwnerOf>
  void check_invariants(int round, const char* table, OwnerOf&& owner_of, std::int64_t held_here) {
    const int ranks = slabs.ranks();
    std::vector<CellIndex> all(static_cast<std::size_t>(kDronesPerRank * ranks));
    MPI_Allgather(at.data(), kDronesPerRank, MPI_UINT32_T, all.data(), kDronesPerRank, MPI_UINT32_T, slabs.comm());
    std::vector<CellIndex> sorted = all;
    std::sort(sorted.begin(), sorted.end());
    expect(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end(), std::string(table) + ", round " + std::to_string(round) + ": two drones in one cell");
    for (std::size_t i = 0; i < at.size(); ++i) {
      const lockgrid::Owner o = owner_of(at[i]);
      expect(o == lockgrid::Owner::drone(ids[i]), std::string(table) + ", round " + std::to_string(round) + ": drone " + std::to_string(ids[i]) +
                                                       "'s cell " + std::to_string(at[i]) + " is not held by it");
    }
    for (CellIndex c : obstacles) {
      expect(owner_of(c).is_obstacle(), std::string(table) + ": obstacle cell " + std::to_string(c) + " lost its mark");
    }
    std::int64_t held = 0;
    MPI_Allreduce(&held_here, &held, 1, MPI_INT64_T, MPI_SUM, slabs.comm());
    expect(held == static_cast<std::int64_t>(all.size()), std::string(table) + ", round " + std::to_string(round) + ": " + std::to_string(held) +
                                                             " cells held by drones, " + std::to_string(all.size()) + " drones");
  }
};

void run_rma(const distributed::SlabDecomposition& slabs) {
  distributed::RmaLockTable table(slabs);
  Walk w(slabs);
  lockgrid::HeldTally tally;
  if (slabs.rank() == 0) {
    for (CellIndex c : w.obstacles) table.mark_static_obstacle(c);
  }
  MPI_Barrier(slabs.comm());
  for (std::size_t i = 0; i < w.at.size(); ++i) {
    const bool taken = table.try_acquire(w.at[i], w.ids[i], tally).acquired;
    expect(taken || table.owner(w.at[i]).is_obstacle(), "rma: takeoff cell taken");
    if (!taken) {  // an obstacle sits on the start: start beside it
      w.at[i] += 1;
      expect(table.try_acquire(w.at[i], w.ids[i], tally).acquired, "rma: takeoff cell beside an obstacle taken");
    }
  }
  MPI_Barrier(slabs.comm());
  for (int round = 0; round < kRounds; ++round) {
    // The ranks' drones step concurrently: each CAS races the other ranks' for the same cells.
    for (std::size_t i = 0; i < w.at.size(); ++i) {
      const CellIndex next = w.next_of(w.at[i]);
      if (next == w.at[i]) continue;
      if (!table.try_acquire(next, w.ids[i], tally).acquired) continue;
      expect(table.release(w.at[i], w.ids[i], tally) == lockgrid::ReleaseResult::released, "rma: the cell left was still held");
      w.crossings += slabs.owner_of(next) != slabs.owner_of(w.at[i]) ? 1u : 0u;
      w.at[i] = next;
    }
    MPI_Barrier(slabs.comm());
    w.check_invariants(round, "rma", [&](CellIndex c) { return table.owner(c); }, tally.drone_cells);
    MPI_Barrier(slabs.comm());
  }
  std::uint64_t crossings = 0;
  MPI_Allreduce(&w.crossings, &crossings, 1, MPI_UINT64_T, MPI_SUM, slabs.comm());
  expect(slabs.ranks() == 1 || crossings > 0, "rma: no drone crossed a border (the test exercised no remote acquire)");
  if (slabs.rank() == 0) std::printf("ok   rma lock table, %d ranks: %d rounds, %llu border crossings\n", slabs.ranks(), kRounds, static_cast<unsigned long long>(crossings));
  table.clear_drones();
  for (std::size_t i = 0; i < w.at.size(); ++i) expect(table.owner(w.at[i]).is_free(), "rma: clear_drones left a drone's cell held");
  for (CellIndex c : w.obstacles) expect(table.owner(c).is_obstacle(), "rma: clear_drones removed an obstacle");
}

void run_exchange(const distributed::SlabDecomposition& slabs) {
  using Op = distributed::GrantExchange::Op;
  distributed::GrantExchange table(slabs);
  Walk w(slabs);
  if (slabs.rank() == 0) {
    for (CellIndex c : w.obstacles) table.post(Op::mark_obstacle, c);
  }
  table.exchange();
  for (std::size_t i = 0; i < w.at.size(); ++i) table.post(Op::owner, w.at[i]);
  table.exchange();
  for (std::size_t i = 0; i < w.at.size(); ++i) {
    if (table.owner(i).is_obstacle()) w.at[i] += 1;  // an obstacle sits on the start: start beside it
  }
  for (std::size_t i = 0; i < w.at.size(); ++i) table.post(Op::acquire, w.at[i], w.ids[i]);
  table.exchange();
  std::int64_t held = 0;
  for (std::size_t i = 0; i < w.at.size(); ++i) {
    expect(table.acquired(i).acquired, "exchange: takeoff cell taken");
    held += 1;
  }
  for (int round = 0; round < kRounds; ++round) {
    if (slabs.rank() == die_rank && round == die_round) std::raise(SIGKILL);  // the others wait in exchange()
    // Phase 1: every drone's acquire of its next cell, granted by the owners in (rank, post) order.
    std::vector<CellIndex> next(w.at.size());
    std::vector<distributed::GrantExchange::Ticket> ticket(w.at.size(), SIZE_MAX);
    for (std::size_t i = 0; i < w.at.size(); ++i) {
      next[i] = w.next_of(w.at[i]);
      if (next[i] != w.at[i]) ticket[i] = table.post(Op::acquire, next[i], w.ids[i]);
    }
    table.exchange();
    // Phase 2: the releases of the cells left, after their drones read their grants.
    std::vector<std::size_t> moved;
    for (std::size_t i = 0; i < w.at.size(); ++i) {
      if (ticket[i] == SIZE_MAX || !table.acquired(ticket[i]).acquired) continue;
      moved.push_back(i);
    }
    for (std::size_t i : moved) table.post(Op::release, w.at[i], w.ids[i]);
    table.exchange();
    for (std::size_t k = 0; k < moved.size(); ++k) {
      const std::size_t i = moved[k];
      expect(table.released(k) == lockgrid::ReleaseResult::released, "exchange: the cell left was still held");
      w.crossings += slabs.owner_of(next[i]) != slabs.owner_of(w.at[i]) ? 1u : 0u;
      w.at[i] = next[i];
    }
    // The check reads every drone's cell and every obstacle through one more exchange.
    for (std::size_t i = 0; i < w.at.size(); ++i) table.post(Op::owner, w.at[i]);
    for (CellIndex c : w.obstacles) table.post(Op::owner, c);
    table.exchange();
    std::vector<lockgrid::Owner> seen;
    for (std::size_t k = 0; k < w.at.size() + w.obstacles.size(); ++k) seen.push_back(table.owner(k));
    std::size_t k = 0;
    w.check_invariants(round, "exchange", [&](CellIndex) { return seen[k++]; }, held);
  }
  std::uint64_t crossings = 0;
  MPI_Allreduce(&w.crossings, &crossings, 1, MPI_UINT64_T, MPI_SUM, slabs.comm());
  expect(slabs.ranks() == 1 || crossings > 0, "exchange: no drone crossed a border");
  if (slabs.rank() == 0) std::printf("ok   grant exchange, %d ranks: %d rounds, %llu border crossings\n", slabs.ranks(), kRounds, static_cast<unsigned long long>(crossings));
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--die" && i + 2 < argc) {
      die_rank = std::atoi(argv[i + 1]);
      die_round = std::atoi(argv[i + 2]);
      i += 2;
    } else {
      seed = std::strtoull(argv[i], nullptr, 10);
    }
  }
  int code = 0;
  {
    int ranks = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    // 3 planes per rank and one more, so that the slabs differ in thickness.
    const distributed::SlabDecomposition slabs(MPI_COMM_WORLD, lockgrid::GridShape(9, 7, static_cast<std::uint32_t>(3 * ranks + 1)));
    rank = slabs.rank();
    run_rma(slabs);
    run_exchange(slabs);
    int all = 0;
    MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, slabs.comm());
    code = all == 0 ? 0 : 1;
  }
  MPI_Finalize();
  return code;
}
