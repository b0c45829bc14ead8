#pragma once
// swarmgrid::lockgrid, the whole public interface.
#include "swarmgrid/lockgrid/grid_shape.hpp"
#include "swarmgrid/lockgrid/lock_grid.hpp"
#include "swarmgrid/lockgrid/lock_table.hpp"
#include "swarmgrid/lockgrid/owner.hpp"
#include "swarmgrid/lockgrid/striped_mutex_lock_grid.hpp"

namespace swarmgrid::lockgrid {
static_assert(CellLockTable<LockGrid>);
static_assert(CellLockTable<StripedMutexLockGrid>);
}  // namespace swarmgrid::lockgrid
