#include "swarmgrid/lockgrid/grid_shape.hpp"

#include <limits>

#include "swarmgrid/lockgrid/owner.hpp"

namespace swarmgrid::lockgrid {

std::string to_string(const Cell& c) {
  // Appended piece by piece: `"(" + std::to_string(...)` trips GCC 12's false -Wrestrict (GCC bug 105651).
  std::string s("(");
  s += std::to_string(c.x);
  s += ',';
  s += std::to_string(c.y);
  s += ',';
  s += std::to_string(c.z);
  s += ')';
  return s;
}

GridShape::GridShape(std::uint32_t x, std::uint32_t y, std::uint32_t z) : x_(x), y_(y), z_(z) {
  if (x == 0 || y == 0 || z == 0) {
    throw std::invalid_argument("zone " + to_string() + ": every side must be at least 1 cell");
  }
  if (cell_count() > std::numeric_limits<CellIndex>::max()) {
    throw std::invalid_argument("zone " + to_string() + ": " + std::to_string(cell_count()) +
                                " cells do not fit a 32-bit cell index");
  }
  if (x > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max()) ||
      y > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max()) ||
      z > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument("zone " + to_string() + ": a side does not fit a 32-bit coordinate");
  }
}

std::string GridShape::to_string() const {
  return std::to_string(x_) + "x" + std::to_string(y_) + "x" + std::to_string(z_);
}

void GridShape::throw_outside(const Cell& c) const {
  throw std::out_of_range("cell " + lockgrid::to_string(c) + " is outside the zone " + to_string());
}

Cell GridShape::cell_of(CellIndex i) const {
  if (!contains(i)) {
    throw std::out_of_range("cell index " + std::to_string(i) + " is outside the zone " + to_string());
  }
  const std::uint32_t x = i % x_;
  const std::uint32_t rest = i / x_;
  return Cell{static_cast<std::int32_t>(x), static_cast<std::int32_t>(rest % y_), static_cast<std::int32_t>(rest / y_)};
}

std::string to_string(Owner o) {
  if (o.is_free()) return "free";
  if (o.is_obstacle()) return "static obstacle";
  return "drone " + std::to_string(o.drone_id());
}

void bfs_distances(const GridShape& shape, const std::vector<std::uint8_t>& blocked, const Cell& from,
                   std::vector<std::uint32_t>& dist, std::optional<Cell> stop_at) {
  bfs_distances_where(shape, [&](std::size_t i) { return blocked[i] != 0; }, from, dist, stop_at);
}

}  // namespace swarmgrid::lockgrid
