// The CEP halo between neighbouring ranks (halo_exchange.hpp).
#include "swarmgrid/distributed/halo_exchange.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace swarmgrid::distributed {

namespace {

cep::Zone whole_zone(const lockgrid::GridShape& s) {
  return {static_cast<std::int32_t>(s.x()), static_cast<std::int32_t>(s.y()), static_cast<std::int32_t>(s.z()), 0, 0, 0};
}

std::vector<std::int32_t> cuts_of(const SlabDecomposition& slabs) {
  std::vector<std::int32_t> cuts;
  for (int r = 1; r < slabs.ranks(); ++r) cuts.push_back(static_cast<std::int32_t>(slabs.plane_begin(r)));
  return cuts;
}

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("HaloExchange: ") + what + " failed (MPI error " + std::to_string(rc) + ")");
}

}  // namespace

HaloExchange::HaloExchange(const SlabDecomposition& slabs, std::int32_t reach)
    : slabs_(slabs), plan_(whole_zone(slabs.shape()), cuts_of(slabs), reach), neighbour_{slabs.below(), slabs.above()} {
  for (int r = 0; r < slabs.ranks(); ++r) {
    if (slabs.plane_end(r) - slabs.plane_begin(r) < static_cast<std::uint32_t>(reach)) {
      throw std::invalid_argument("HaloExchange: rank " + std::to_string(r) + "'s slab has " + std::to_string(slabs.plane_end(r) - slabs.plane_begin(r)) +
                                  " planes, fewer than the halo's " + std::to_string(reach) + " (use fewer ranks)");
    }
  }
}

void HaloExchange::exchange(std::span<const cep::Event> own, std::vector<cep::Event>& watched) {
  watched.clear();
  for (auto& o : out_) o.clear();
  const cep::Zone& mine = shard().zone;
  const cep::Zone whole = whole_zone(slabs_.shape());
  for (const cep::Event& e : own) {
    // An event outside the zone stays where it was produced, for that stage to count out of range once.
    if (mine.contains(e.x, e.y, e.z) || !whole.contains(e.x, e.y, e.z)) watched.push_back(e);
    for (int k = 0; k < 2; ++k) {
      if (neighbour_[k] == MPI_PROC_NULL) continue;
      if (plan_.shard(static_cast<std::size_t>(neighbour_[k])).zone.contains(e.x, e.y, e.z)) out_[k].push_back(e);
    }
  }
  constexpr int kBytes = static_cast<int>(sizeof(cep::Event));
  int send_count[2], recv_count[2] = {0, 0}, send_at[2], recv_at[2];
  for (int k = 0; k < 2; ++k) send_count[k] = static_cast<int>(out_[k].size()) * kBytes;
  check(MPI_Neighbor_alltoall(send_count, 1, MPI_INT, recv_count, 1, MPI_INT, slabs_.comm()), "MPI_Neighbor_alltoall");
  std::vector<cep::Event> send(out_[0].size() + out_[1].size());
  std::copy(out_[0].begin(), out_[0].end(), send.begin());
  std::copy(out_[1].begin(), out_[1].end(), send.begin() + static_cast<std::ptrdiff_t>(out_[0].size()));
  send_at[0] = 0;
  send_at[1] = send_count[0];
  recv_at[0] = 0;
  recv_at[1] = recv_count[0];
  const std::size_t have = watched.size();
  watched.resize(have + static_cast<std::size_t>((recv_count[0] + recv_count[1]) / kBytes));
  check(MPI_Neighbor_alltoallv(send.data(), send_count, send_at, MPI_BYTE, watched.data() + have, recv_count, recv_at, MPI_BYTE, slabs_.comm()),
        "MPI_Neighbor_alltoallv");
  bytes_sent_ += static_cast<std::uint64_t>(send_count[0]) + static_cast<std::uint64_t>(send_count[1]);
  ++exchanges_;
}

}  // namespace swarmgrid::distributed
