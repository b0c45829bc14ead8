#pragma once
// KnownMap: the static obstacles the swarm has been told of, one bit per cell of the zone, never forgotten.
//
// Its cells come from the CEP stage (cep::KnownObstacleFeed: every SObsEvent admitted), never from ground
// truth; a static obstacle does not move, so once known it stays known (unlike rule 2's hazard, which
// lasts as long as the SObsEvent's 1-hour window holds it). The runtime marks each newly known cell in the
// lock table too, so that no drone can acquire it, near the obstacle's reporter or not.
//
// THREAD SAFETY: add() is called between the actors' steps, on one thread; blocked() may then be called
// from any threads until the next add() (the runtime's phases order them: the tasks of a phase start after
// the phase before it has ended).

#include <cstdint>
#include <vector>

#include "swarmgrid/lockgrid/grid_shape.hpp"

namespace swarmgrid::agents {

class KnownMap {
 public:
  explicit KnownMap(const lockgrid::GridShape& shape) : shape_(shape), bits_((shape.cell_count() + 63) / 64, 0) {}

  const lockgrid::GridShape& shape() const noexcept { return shape_; }
  // Adds a cell inside the zone; true if it was not known yet.
  bool add(lockgrid::CellIndex i) noexcept {
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if (bits_[i >> 6] & bit) return false;
    bits_[i >> 6] |= bit;
    ++count_;
    return true;
  }
  bool blocked(lockgrid::CellIndex i) const noexcept { return (bits_[i >> 6] >> (i & 63)) & 1u; }
  std::uint64_t count() const noexcept { return count_; }

 private:
  lockgrid::GridShape shape_;
  std::vector<std::uint64_t> bits_;
  std::uint64_t count_ = 0;
};

}  // namespace swarmgrid::agents
