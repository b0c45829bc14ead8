// The zone's slabs over the ranks (slab_decomposition.hpp).
#include "swarmgrid/distributed/slab_decomposition.hpp"

#include <algorithm>

namespace swarmgrid::distributed {

SlabDecomposition::SlabDecomposition(MPI_Comm comm, const lockgrid::GridShape& shape)
    : shape_(shape), plane_cells_(std::uint64_t{shape.x()} * shape.y()) {
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  int dims[1] = {ranks}, periods[1] = {0};
  MPI_Cart_create(comm, 1, dims, periods, /*reorder=*/0, &cart_);
  MPI_Comm_rank(cart_, &rank_);
  ranks_ = ranks;
  MPI_Cart_shift(cart_, 0, 1, &below_, &above_);
  first_plane_.resize(static_cast<std::size_t>(ranks_) + 1, 0);
  const std::uint32_t base = shape.z() / static_cast<std::uint32_t>(ranks_), extra = shape.z() % static_cast<std::uint32_t>(ranks_);
  for (int r = 0; r < ranks_; ++r) {
    first_plane_[static_cast<std::size_t>(r) + 1] = first_plane_[static_cast<std::size_t>(r)] + base + (static_cast<std::uint32_t>(r) < extra ? 1 : 0);
  }
}

SlabDecomposition::~SlabDecomposition() {
  if (cart_ != MPI_COMM_NULL) MPI_Comm_free(&cart_);
}

int SlabDecomposition::owner_of_plane(std::uint32_t z) const noexcept {
  // The last rank whose first plane is at most z. The slabs without a plane are the last ones (the
  // thicker slabs come first), so the rank found owns plane z.
  const auto it = std::upper_bound(first_plane_.begin() + 1, first_plane_.end() - 1, z);
  return static_cast<int>(it - first_plane_.begin()) - 1;
}

}  // namespace swarmgrid::distributed
