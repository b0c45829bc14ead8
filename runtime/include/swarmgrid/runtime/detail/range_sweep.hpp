// RangeSweep: every (query, target) pair of entities within L-inf distance `range` of each other, found
// by one merge-like pass over both sets sorted by cell, with no grid of buckets and no random reads.
//
// The zone is grown by `range` cells on every side (arriving birds wait just outside it) and each entity
// keyed by its cell's index in the grown grid, x fastest. The targets within range of a query at index e
// lie, for each of the (2 range + 1)^2 rows (dy, dz), in the index interval [e + off - range, e + off +
// range] with off = dy X' + dz X' Y': the margin keeps that interval inside the row, so every target found
// there is within range. As the queries are visited in increasing e, every interval moves only forward:
// one cursor per row, each passing over the targets once. Cost: O((queries + targets) (2 range + 1)^2),
// sequential. A sweep of a range of queries starts its cursors by binary search, so that the queries can
// be cut into ranges (tiles: the sort is z-major) swept in parallel.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "swarmgrid/lockgrid/grid_shape.hpp"

namespace swarmgrid::runtime::internal {

class RangeSweep {
 public:
  struct Entry {
    std::uint64_t index;  // the cell's index in the grown grid
    std::uint32_t id;     // the entity's
    lockgrid::Cell cell;
    bool operator<(const Entry& o) const noexcept { return index != o.index ? index < o.index : id < o.id; }
  };

  RangeSweep(const lockgrid::GridShape& zone, std::int32_t range)
      : range_(range),
        gx_(static_cast<std::int64_t>(zone.x()) + 2 * range),
        gy_(static_cast<std::int64_t>(zone.y()) + 2 * range),
        gz_(static_cast<std::int64_t>(zone.z()) + 2 * range) {
    for (std::int64_t dz = -range; dz <= range; ++dz) {
      for (std::int64_t dy = -range; dy <= range; ++dy) rows_.push_back(dy * gx_ + dz * gx_ * gy_);
    }
  }

  // Whether c lies in the grown zone (the entities a sweep can hold).
  bool holds(const lockgrid::Cell& c) const noexcept {
    return c.x >= -range_ && c.y >= -range_ && c.z >= -range_ && c.x + range_ < gx_ && c.y + range_ < gy_ && c.z + range_ < gz_;
  }
  // The entry of entity `id` in cell c (holds(c)).
  Entry entry(std::uint32_t id, const lockgrid::Cell& c) const noexcept {
    const auto index = static_cast<std::uint64_t>((c.x + range_) + gx_ * ((c.y + range_) + gy_ * static_cast<std::int64_t>(c.z + range_)));
    return {index, id, c};
  }

  // visit(q, t) for every query entry q in [q0, q1) and target entry t within range (indices into the two
  // vectors, both sorted by Entry::operator<). Const, with cursors of its own: sweeps of disjoint query
  // ranges may run concurrently.
  template <class Visit>
  void pairs(const std::vector<Entry>& queries, std::size_t q0, std::size_t q1, const std::vector<Entry>& targets, Visit&& visit) const {
    if (q0 >= q1) return;
    std::vector<std::size_t> cursors(rows_.size());
    // Each cursor starts at the first target of its row's interval for the first query.
    const auto first = static_cast<std::int64_t>(queries[q0].index);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const std::int64_t lo = first + rows_[r] - range_;
      cursors[r] = static_cast<std::size_t>(
          std::lower_bound(targets.begin(), targets.end(), lo, [](const Entry& e, std::int64_t v) { return static_cast<std::int64_t>(e.index) < v; }) -
          targets.begin());
    }
    const auto n = targets.size();
    for (std::size_t q = q0; q < q1; ++q) {
      const auto e = static_cast<std::int64_t>(queries[q].index);
      for (std::size_t r = 0; r < rows_.size(); ++r) {
        const std::int64_t lo = e + rows_[r] - range_, hi = e + rows_[r] + range_;
        std::size_t& t = cursors[r];
        while (t < n && static_cast<std::int64_t>(targets[t].index) < lo) ++t;
        for (std::size_t u = t; u < n && static_cast<std::int64_t>(targets[u].index) <= hi; ++u) visit(q, u);
      }
    }
  }

 private:
  std::int32_t range_;
  std::int64_t gx_, gy_, gz_;
  std::vector<std::int64_t> rows_;     // the row offsets (dy, dz), in increasing order
};

}  // namespace swarmgrid::runtime::internal
