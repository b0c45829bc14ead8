#pragma once
// Migration: the entities that crossed into a neighbour's slab handed to it, whole, once a tick, over the
// slabs' Cartesian communicator (slab_decomposition.hpp). An entity is any trivially copyable record (a
// bird's or a drone's state, its random generator included), sent as its bytes, so it resumes on the new
// rank exactly where it stopped on the old one.
//
// PROTOCOL, collective: every rank passes its entities and where each now is (its plane); the ones whose
// plane another rank owns are sent to it (MPI_Neighbor_alltoall of the counts, MPI_Neighbor_alltoallv of
// the records) and removed, the ones received are appended in (below, above) order. An entity moves at
// most one cell a tick, and a slab is at least one plane thick, so it only ever crosses into a neighbour's
// slab: an entity whose plane a rank two slabs away owns is refused (std::logic_error naming the plane).
//
// INVARIANT: after migrate(), each rank holds exactly the entities in its planes, none lost or copied
// (distributed/tests/migration_test.cpp: walkers with their own generators on 1-4 ranks end as they end in
// one process, byte for byte).

#include <mpi.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "swarmgrid/distributed/slab_decomposition.hpp"

namespace swarmgrid::distributed {

class Migration {
 public:
  explicit Migration(const SlabDecomposition& slabs) : slabs_(slabs) {}

  // plane_of(const T&) -> std::uint32_t: the entity's plane now.
  template <class T, class PlaneOf>
  void migrate(std::vector<T>& entities, PlaneOf&& plane_of) {
    static_assert(std::is_trivially_copyable_v<T>, "an entity migrates as its bytes");
    const int neighbour[2] = {slabs_.below(), slabs_.above()};
    std::vector<T> out[2];
    std::size_t kept = 0;
    for (std::size_t i = 0; i < entities.size(); ++i) {
      const int owner = slabs_.owner_of_plane(plane_of(entities[i]));
      if (owner == slabs_.rank()) {
        entities[kept++] = entities[i];
        continue;
      }
      const int k = owner == neighbour[0] ? 0 : owner == neighbour[1] ? 1 : -1;
      if (k < 0) {
        throw std::logic_error("Migration: an entity at plane " + std::to_string(plane_of(entities[i])) + " left rank " + std::to_string(slabs_.rank()) +
                               "'s slab for rank " + std::to_string(owner) + ", not a neighbour's");
      }
      out[k].push_back(entities[i]);
    }
    entities.resize(kept);
    int send_count[2], recv_count[2] = {0, 0}, send_at[2], recv_at[2];
    for (int k = 0; k < 2; ++k) send_count[k] = static_cast<int>(out[k].size() * sizeof(T));
    check(MPI_Neighbor_alltoall(send_count, 1, MPI_INT, recv_count, 1, MPI_INT, slabs_.comm()), "MPI_Neighbor_alltoall");
    std::vector<unsigned char> send(static_cast<std::size_t>(send_count[0] + send_count[1]));
    if (send_count[0] > 0) std::memcpy(send.data(), out[0].data(), static_cast<std::size_t>(send_count[0]));
    if (send_count[1] > 0) std::memcpy(send.data() + send_count[0], out[1].data(), static_cast<std::size_t>(send_count[1]));
    send_at[0] = 0;
    send_at[1] = send_count[0];
    recv_at[0] = 0;
    recv_at[1] = recv_count[0];
    std::vector<unsigned char> recv(static_cast<std::size_t>(recv_count[0] + recv_count[1]));
    check(MPI_Neighbor_alltoallv(send.data(), send_count, send_at, MPI_BYTE, recv.data(), recv_count, recv_at, MPI_BYTE, slabs_.comm()),
          "MPI_Neighbor_alltoallv");
    const std::size_t arrived = recv.size() / sizeof(T);
    entities.resize(kept + arrived);
    if (arrived > 0) std::memcpy(static_cast<void*>(entities.data() + kept), recv.data(), recv.size());
    moved_out_ += out[0].size() + out[1].size();
    bytes_sent_ += send.size();
  }

  std::uint64_t moved_out() const noexcept { return moved_out_; }
  std::uint64_t bytes_sent() const noexcept { return bytes_sent_; }

 private:
  static void check(int rc, const char* what) {
    if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("Migration: ") + what + " failed (MPI error " + std::to_string(rc) + ")");
  }
  const SlabDecomposition& slabs_;
  std::uint64_t moved_out_ = 0, bytes_sent_ = 0;
};

}  // namespace swarmgrid::distributed
