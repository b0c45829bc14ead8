// A cell as one 64-bit key, for the sets of cells that scenarios are checked and drawn with.
#pragma once

#include <cstdint>

#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

inline std::uint64_t cell_key(const Cell& c) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x)) << 42) ^
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y)) << 21) ^ static_cast<std::uint32_t>(c.z);
}

}  // namespace swarmgrid::runtime
