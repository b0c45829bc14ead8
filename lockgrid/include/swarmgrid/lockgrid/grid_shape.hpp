#pragma once
// The flying zone as a flat array of cells: X x Y x Z, 6-connected (paper Section 2, DESIGN.md "Flying zone").
//
// A cell is addressed either by its coordinates (Cell) or by its flat index (CellIndex,
// x + X * (y + Y * z)), which is what the lock table stores. Conversions from coordinates check the range
// and throw std::out_of_range naming the cell and the zone; the index-based hot paths check with one compare.

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarmgrid::lockgrid {

using CellIndex = std::uint32_t;

struct Cell {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;
  friend constexpr bool operator==(const Cell&, const Cell&) = default;
};

std::string to_string(const Cell& cell);

// The six face-neighbour directions, in a fixed order: +x, -x, +y, -y, +z, -z.
inline constexpr std::array<Cell, 6> kFaceSteps{{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};

class GridShape {
 public:
  // Throws std::invalid_argument if a side is zero or the cell count does not fit a CellIndex.
  GridShape(std::uint32_t x, std::uint32_t y, std::uint32_t z);

  std::uint32_t x() const noexcept { return x_; }
  std::uint32_t y() const noexcept { return y_; }
  std::uint32_t z() const noexcept { return z_; }
  std::uint64_t cell_count() const noexcept { return std::uint64_t{x_} * y_ * z_; }

  bool contains(const Cell& c) const noexcept {
    return c.x >= 0 && c.y >= 0 && c.z >= 0 && static_cast<std::uint32_t>(c.x) < x_ &&
           static_cast<std::uint32_t>(c.y) < y_ && static_cast<std::uint32_t>(c.z) < z_;
  }
  bool contains(CellIndex i) const noexcept { return i < cell_count(); }

  // Throws std::out_of_range("cell (x,y,z) is outside the zone XxYxZ").
  CellIndex index_of(const Cell& c) const {
    if (!contains(c)) [[unlikely]] throw_outside(c);
    return static_cast<CellIndex>(static_cast<std::uint32_t>(c.x) +
                                  x_ * (static_cast<std::uint32_t>(c.y) + y_ * static_cast<std::uint32_t>(c.z)));
  }
  // Throws std::out_of_range if i >= cell_count().
  Cell cell_of(CellIndex i) const;

  // The neighbour of c one step along `step` (one of kFaceSteps), or nothing at the zone's boundary.
  std::optional<Cell> neighbour(const Cell& c, const Cell& step) const noexcept {
    const Cell n{c.x + step.x, c.y + step.y, c.z + step.z};
    if (!contains(n)) return std::nullopt;
    return n;
  }

  std::string to_string() const;
  friend bool operator==(const GridShape&, const GridShape&) = default;

 private:
  [[noreturn]] void throw_outside(const Cell& c) const;
  std::uint32_t x_;
  std::uint32_t y_;
  std::uint32_t z_;
};

// Breadth-first distances in face moves from `from` to every cell reachable without entering a blocked
// cell (`blocked`: one byte per cell by CellIndex, non-zero = blocked); kUnreachable elsewhere. If
// `stop_at` is given, the search stops once that cell's distance is known (other cells may then be left
// kUnreachable). `from` must be inside the zone (std::out_of_range otherwise); a blocked `from` reaches
// nothing. Used by the planners and by the lower bounds of the metrics.
inline constexpr std::uint32_t kUnreachable = 0x7FFFFFFFu;
void bfs_distances(const GridShape& shape, const std::vector<std::uint8_t>& blocked, const Cell& from,
                   std::vector<std::uint32_t>& dist, std::optional<Cell> stop_at = std::nullopt);
// The same search with `blocked(i)` (a CellIndex as std::size_t -> bool) telling the blocked cells, for
// callers that keep them otherwise (a bitset: agents::KnownMap).
template <class Blocked>
void bfs_distances_where(const GridShape& shape, const Blocked& blocked, const Cell& from, std::vector<std::uint32_t>& dist,
                         std::optional<Cell> stop_at = std::nullopt) {
  const CellIndex start = shape.index_of(from);
  dist.assign(shape.cell_count(), kUnreachable);
  if (blocked(std::size_t{start})) return;
  const auto X = static_cast<std::int32_t>(shape.x()), Y = static_cast<std::int32_t>(shape.y()),
             Z = static_cast<std::int32_t>(shape.z());
  const std::int64_t sy = X, sz = static_cast<std::int64_t>(X) * Y;
  const std::int64_t goal = stop_at && shape.contains(*stop_at) ? static_cast<std::int64_t>(shape.index_of(*stop_at)) : -1;
  // The queue holds cells in the order found; a cell's index is recomputed from its coordinates, and a
  // neighbour's from the strides, so that no step divides or range-checks twice.
  std::vector<Cell> queue;
  queue.reserve(256);
  queue.push_back(from);
  dist[start] = 0;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    const std::int64_t i = c.x + sy * c.y + sz * c.z;
    if (i == goal) return;
    const std::uint32_t next = dist[static_cast<std::size_t>(i)] + 1;
    auto visit = [&](bool inside, std::int64_t k, Cell n) {
      if (!inside) return;
      const auto u = static_cast<std::size_t>(k);
      if (blocked(u) || dist[u] != kUnreachable) return;
      dist[u] = next;
      queue.push_back(n);
    };
    // The order of kFaceSteps: +x, -x, +y, -y, +z, -z.
    visit(c.x + 1 < X, i + 1, {c.x + 1, c.y, c.z});
    visit(c.x > 0, i - 1, {c.x - 1, c.y, c.z});
    visit(c.y + 1 < Y, i + sy, {c.x, c.y + 1, c.z});
    visit(c.y > 0, i - sy, {c.x, c.y - 1, c.z});
    visit(c.z + 1 < Z, i + sz, {c.x, c.y, c.z + 1});
    visit(c.z > 0, i - sz, {c.x, c.y, c.z - 1});
  }
}

}  // namespace swarmgrid::lockgrid
