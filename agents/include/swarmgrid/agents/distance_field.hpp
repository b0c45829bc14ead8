#pragma once
// DistanceField: the shortest-path distance, in face moves, from every cell of the zone to one destination,
// over the obstacles known so far (KnownMap); a cell not known to be blocked is taken to be free (the
// free-space assumption of online planners such as D* Lite: the map is learnt while flying).
//
// INCREMENTAL: the known map only grows, so distances only grow. block() repairs the field for newly known
// obstacles without recomputing it, in two passes (a decremental repair after Ramalingam and Reps, for unit
// weights):
//   1. the affected cells: a cell is affected when none of its neighbours at its distance minus one is
//      still a support (unblocked, unaffected). Starting from the new obstacles' children (neighbours one
//      step farther), a cell found without support is marked affected and its own children are checked
//      again, so a cell judged supported by a neighbour that is affected later is checked again then.
//   2. the affected cells' new distances: each starts at one more than its best unaffected neighbour, and a
//      Dijkstra over the affected cells alone (unit weights) settles them.
// EXACT: every unaffected cell keeps a chain of supports, one step nearer each, down to the destination,
// none of them blocked: a path of its old length, which was already a lower bound. So unaffected distances
// are still exact, and pass 2 is Dijkstra from exact boundary values into the rest.
// COST per new obstacle: O(affected + their neighbours), times log(affected) for pass 2's heap; an obstacle
// on no shortest path (no child depends on it alone) costs its six neighbours' checks. Measured in
// bench_agents (bench/bench_agents.cpp).
//
// MEMORY: 4 bytes per cell (distances up to 2^31 - 2), and the repair's scratch, proportional to the
// affected cells.
//
// THREAD SAFETY: block() and rebuild() write; at() may be read concurrently by any threads between them.

#include <cstdint>
#include <span>
#include <vector>

#include "swarmgrid/agents/known_map.hpp"

namespace swarmgrid::agents {

class DistanceField {
 public:
  static constexpr std::uint32_t kUnreachable = lockgrid::kUnreachable;

  // The field of `destination` over `known` (one breadth-first search).
  DistanceField(const KnownMap& known, lockgrid::CellIndex destination);

  lockgrid::CellIndex destination() const noexcept { return destination_; }
  std::uint32_t at(lockgrid::CellIndex i) const noexcept { return dist_[i]; }
  // Full breadth-first search over `known` (lockgrid::bfs_distances_where; the construction does one).
  void rebuild(const KnownMap& known);
  // The cells in `cells` are now blocked in `known` (already added there): repairs the distances they
  // change. Returns the number of cells whose distance changed.
  std::size_t block(const KnownMap& known, std::span<const lockgrid::CellIndex> cells);

 private:
  // The face neighbours of i inside the zone, written to out; returns how many.
  int neighbours(lockgrid::CellIndex i, lockgrid::CellIndex (&out)[6]) const noexcept;

  lockgrid::GridShape shape_;
  lockgrid::CellIndex destination_;
  std::vector<std::uint32_t> dist_;
};

}  // namespace swarmgrid::agents
