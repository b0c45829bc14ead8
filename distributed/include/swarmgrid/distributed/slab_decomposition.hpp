#pragma once
// SlabDecomposition: the zone cut into slabs of z planes, one per MPI rank, on a one-dimensional Cartesian
// communicator (MPI_Cart_create), the decomposition the distributed runtime is built on (docs/distributed.md).
//
// The lock table's cells are x fastest, z slowest (lockgrid/grid_shape.hpp), so a slab of planes
// z0 .. z1 - 1 is one contiguous range of cell indices, [z0 * X * Y, z1 * X * Y): a rank's shard of the lock
// table is a plain array, and a cell's owner is found from its plane. The planes are shared out as evenly
// as they go, the first Z mod ranks slabs one plane thicker; a rank may own no plane when there are more
// ranks than planes (its slab is then empty and it owns no cell).

#include <mpi.h>

#include <cstdint>
#include <vector>

#include "swarmgrid/lockgrid/grid_shape.hpp"

namespace swarmgrid::distributed {

class SlabDecomposition {
 public:
  // Collective over `comm`: builds the Cartesian communicator (not periodic, ranks kept in order).
  SlabDecomposition(MPI_Comm comm, const lockgrid::GridShape& shape);
  ~SlabDecomposition();
  SlabDecomposition(const SlabDecomposition&) = delete;
  SlabDecomposition& operator=(const SlabDecomposition&) = delete;

  MPI_Comm comm() const noexcept { return cart_; }
  int rank() const noexcept { return rank_; }
  int ranks() const noexcept { return ranks_; }
  const lockgrid::GridShape& shape() const noexcept { return shape_; }
  // Rank r's planes [plane_begin(r), plane_end(r)).
  std::uint32_t plane_begin(int r) const noexcept { return first_plane_[static_cast<std::size_t>(r)]; }
  std::uint32_t plane_end(int r) const noexcept { return first_plane_[static_cast<std::size_t>(r) + 1]; }
  // The owner of plane z (z < shape().z()).
  int owner_of_plane(std::uint32_t z) const noexcept;
  int owner_of(lockgrid::CellIndex cell) const noexcept { return owner_of_plane(static_cast<std::uint32_t>(cell / plane_cells_)); }
  // The first cell of rank r's slab, and its number of cells.
  std::uint64_t first_cell(int r) const noexcept { return std::uint64_t{plane_begin(r)} * plane_cells_; }
  std::uint64_t cells(int r) const noexcept { return std::uint64_t{plane_end(r) - plane_begin(r)} * plane_cells_; }
  // The neighbours on the Cartesian communicator (MPI_PROC_NULL at the zone's ends).
  int below() const noexcept { return below_; }
  int above() const noexcept { return above_; }

 private:
  lockgrid::GridShape shape_;
  std::uint64_t plane_cells_;
  MPI_Comm cart_ = MPI_COMM_NULL;
  int rank_ = 0, ranks_ = 1, below_ = MPI_PROC_NULL, above_ = MPI_PROC_NULL;
  std::vector<std::uint32_t> first_plane_;  // ranks + 1 entries
};

}  // namespace swarmgrid::distributed
