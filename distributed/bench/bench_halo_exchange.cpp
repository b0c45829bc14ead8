// The CEP halo between ranks, measured (docs/distributed.md): each rank's events of one tick at the scale
// workload's densities (drones and birds per cell, every one reporting: bench/distributed_model.py's
// events a cell a tick), exchanged with its neighbours by HaloExchange, with the queries' reach of 2
// planes. Prints per zone the events a rank produces, the bytes it sends a tick and per face, against the
// model's face cells x 2 planes x density x 32 bytes, and the time of an exchange.
// Usage: mpirun -np 2 bench_halo_exchange [EVENTS_PER_CELL] [TICKS]
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "swarmgrid/distributed/halo_exchange.hpp"

int main(int argc, char** argv) {
  using namespace swarmgrid;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  const double density = argc > 1 ? std::atof(argv[1]) : 0.0276;  // the 10^6-drone scale case's
  const int ticks = argc > 2 ? std::atoi(argv[2]) : 20;
  {
    int ranks = 1, rank = 0;
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) {
      std::printf("%d ranks, %.4f events a cell a tick, reach 2 planes, %d ticks\n", ranks, density, ticks);
      std::printf("%14s %14s %16s %16s %16s %14s\n", "zone", "events/rank", "bytes/tick", "bytes/face/tick", "model B/face", "us/exchange");
    }
    for (std::uint32_t side : {64u, 128u, 256u}) {
      const distributed::SlabDecomposition slabs(MPI_COMM_WORLD, lockgrid::GridShape(side, side, side));
      distributed::HaloExchange halo(slabs, 2);
      // This rank's events: every cell of its slab reports with probability `density`, a fresh draw a tick.
      std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(rank));
      std::bernoulli_distribution reports(density);
      std::vector<std::vector<cep::Event>> own(static_cast<std::size_t>(ticks));
      cep::NameId name = static_cast<cep::NameId>(rank) << 24;
      for (int t = 0; t < ticks; ++t) {
        for (std::uint32_t z = slabs.plane_begin(rank); z < slabs.plane_end(rank); ++z) {
          for (std::uint32_t y = 0; y < side; ++y) {
            for (std::uint32_t x = 0; x < side; ++x) {
              if (reports(rng)) {
                own[static_cast<std::size_t>(t)].push_back(
                    cep::Event::of(cep::DroneLocEvent{name++, static_cast<std::int32_t>(x), static_cast<std::int32_t>(y), static_cast<std::int32_t>(z), 50 * t}, static_cast<cep::Tick>(t)));
              }
            }
          }
        }
      }
      std::vector<cep::Event> watched;
      MPI_Barrier(slabs.comm());
      const double t0 = MPI_Wtime();
      for (int t = 0; t < ticks; ++t) halo.exchange(own[static_cast<std::size_t>(t)], watched);
      const double us = (MPI_Wtime() - t0) / ticks * 1e6;
      const int faces = (slabs.below() != MPI_PROC_NULL ? 1 : 0) + (slabs.above() != MPI_PROC_NULL ? 1 : 0);
      const double per_tick = static_cast<double>(halo.bytes_sent()) / ticks;
      const double model = static_cast<double>(side) * side * 2 * density * sizeof(cep::Event);
      if (rank == 0) {
        std::printf("%10u^3 %14zu %16.0f %16.0f %16.0f %14.1f\n", side, own[0].size(), per_tick, faces ? per_tick / faces : 0.0, model, us);
      }
    }
  }
  MPI_Finalize();
  return 0;
}
