// Entities migrating between ranks (label mpi; under mpirun with 1 to 4 ranks): walkers, each with its own
// random generator (std::mt19937_64, part of its record), step one face cell a tick for 60 ticks, each rank
// stepping the walkers in its slab and handing the ones that crossed to its neighbours (Migration). At the
// end every rank gathers all walkers and compares them, byte for byte (id, cell, generator state), with the
// same walk run in one process; and checks that each rank held only walkers of its own planes after every
// tick, and that walkers did cross. Exit 1 on a failure, naming the seed (argv[1], default 1).
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "swarmgrid/distributed/migration.hpp"

namespace {

using namespace swarmgrid;

struct Walker {
  std::uint32_t id;
  std::int32_t x, y, z;
  std::mt19937_64 rng;  // the walker's own: it travels with it
};

constexpr std::int32_t X = 8, Y = 6;
constexpr int kTicks = 60;

void step(Walker& w, std::int32_t Z) {
  const auto r = w.rng();
  const int axis = static_cast<int>(r % 3);
  const int dir = (r >> 8) % 2 ? 1 : -1;
  std::int32_t& v = axis == 0 ? w.x : axis == 1 ? w.y : w.z;
  v = std::clamp(v + dir, 0, (axis == 0 ? X : axis == 1 ? Y : Z) - 1);
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  const std::uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  int failures = 0, code = 0;
  {
    int ranks = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    const auto Z = static_cast<std::int32_t>(3 * ranks + 2);
    const distributed::SlabDecomposition slabs(MPI_COMM_WORLD, lockgrid::GridShape(X, Y, static_cast<std::uint32_t>(Z)));
    const int rank = slabs.rank();
    auto fail = [&](const std::string& what) {
      ++failures;
      std::fprintf(stderr, "FAIL (rank %d, seed %llu): %s\n", rank, static_cast<unsigned long long>(seed), what.c_str());
    };
    // Every walker, as one process would hold them; each rank keeps those of its planes.
    std::mt19937_64 place(seed);
    std::vector<Walker> everyone, mine;
    for (std::uint32_t id = 0; id < 40u * static_cast<std::uint32_t>(ranks); ++id) {
      Walker w{id, static_cast<std::int32_t>(place() % X), static_cast<std::int32_t>(place() % Y), static_cast<std::int32_t>(place() % static_cast<std::uint64_t>(Z)),
               std::mt19937_64(seed * 7919 + id)};
      everyone.push_back(w);
      if (slabs.owner_of_plane(static_cast<std::uint32_t>(w.z)) == rank) mine.push_back(w);
    }
    distributed::Migration migration(slabs);
    for (int t = 0; t < kTicks; ++t) {
      for (Walker& w : everyone) step(w, Z);
      for (Walker& w : mine) step(w, Z);
      migration.migrate(mine, [](const Walker& w) { return static_cast<std::uint32_t>(w.z); });
      for (const Walker& w : mine) {
        if (slabs.owner_of_plane(static_cast<std::uint32_t>(w.z)) != rank) fail("tick " + std::to_string(t) + ": walker " + std::to_string(w.id) + " on another rank's plane");
      }
    }
    // Gathered, by id: the same records as one process's, byte for byte.
    const int bytes = static_cast<int>(mine.size() * sizeof(Walker));
    std::vector<int> counts(static_cast<std::size_t>(ranks)), at(static_cast<std::size_t>(ranks), 0);
    MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, slabs.comm());
    for (int r = 1; r < ranks; ++r) at[static_cast<std::size_t>(r)] = at[static_cast<std::size_t>(r) - 1] + counts[static_cast<std::size_t>(r) - 1];
    std::vector<Walker> gathered((static_cast<std::size_t>(at.back()) + static_cast<std::size_t>(counts.back())) / sizeof(Walker));
    MPI_Allgatherv(mine.data(), bytes, MPI_BYTE, gathered.data(), counts.data(), at.data(), MPI_BYTE, slabs.comm());
    std::sort(gathered.begin(), gathered.end(), [](const Walker& a, const Walker& b) { return a.id < b.id; });
    if (gathered.size() != everyone.size()) fail(std::to_string(gathered.size()) + " walkers gathered, " + std::to_string(everyone.size()) + " flew");
    for (std::size_t i = 0; i < std::min(gathered.size(), everyone.size()); ++i) {
      if (std::memcmp(&gathered[i], &everyone[i], sizeof(Walker)) != 0) {
        fail("walker " + std::to_string(everyone[i].id) + " differs from one process's (cell or generator)");
        break;
      }
    }
    std::uint64_t moved = migration.moved_out(), all_moved = 0;
    MPI_Allreduce(&moved, &all_moved, 1, MPI_UINT64_T, MPI_SUM, slabs.comm());
    if (ranks > 1 && all_moved == 0) fail("no walker crossed a border");
    int all = 0;
    MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, slabs.comm());
    if (rank == 0 && all == 0) {
      std::printf("ok   migration, %d ranks: %zu walkers, %d ticks, %llu crossings, as one process's byte for byte\n", ranks, everyone.size(), kTicks,
                  static_cast<unsigned long long>(all_moved));
    }
    code = all == 0 ? 0 : 1;
  }
  MPI_Finalize();
  return code;
}
