// DistanceField (distance_field.hpp): the breadth-first build and the two-pass repair.
#include "swarmgrid/agents/distance_field.hpp"

#include <algorithm>
#include <functional>
#include <queue>
#include <utility>

namespace swarmgrid::agents {

namespace {

// The repair's marks of affected cells, one byte per cell, per thread (fields are repaired in parallel),
// reset after each repair by walking its affected list: the cost stays proportional to the repair.
std::vector<std::uint8_t>& affected_marks(std::uint64_t cells) {
  thread_local std::vector<std::uint8_t> marks;
  if (marks.size() < cells) marks.resize(cells, 0);
  return marks;
}

}  // namespace

DistanceField::DistanceField(const KnownMap& known, lockgrid::CellIndex destination) : shape_(known.shape()), destination_(destination) {
  rebuild(known);
}

int DistanceField::neighbours(lockgrid::CellIndex i, lockgrid::CellIndex (&out)[6]) const noexcept {
  const std::uint32_t sx = shape_.x(), sy = shape_.y(), sz = shape_.z();
  const std::uint32_t x = i % sx, y = (i / sx) % sy, z = i / (sx * sy);
  int n = 0;
  if (x + 1 < sx) out[n++] = i + 1;
  if (x > 0) out[n++] = i - 1;
  if (y + 1 < sy) out[n++] = i + sx;
  if (y > 0) out[n++] = i - sx;
  if (z + 1 < sz) out[n++] = i + sx * sy;
  if (z > 0) out[n++] = i - sx * sy;
  return n;
}

void DistanceField::rebuild(const KnownMap& known) {
  lockgrid::bfs_distances_where(shape_, [&](std::size_t i) { return known.blocked(static_cast<lockgrid::CellIndex>(i)); },
                                shape_.cell_of(destination_), dist_);
}

std::size_t DistanceField::block(const KnownMap& known, std::span<const lockgrid::CellIndex> cells) {
  if (known.blocked(destination_)) {
    const bool was_reachable = dist_[destination_] != kUnreachable;
    std::fill(dist_.begin(), dist_.end(), kUnreachable);
    return was_reachable ? dist_.size() : 0;
  }
  std::vector<std::uint8_t>& marked = affected_marks(dist_.size());
  lockgrid::CellIndex nb[6];
  std::vector<lockgrid::CellIndex> work, affected;
  std::size_t changed = 0;
  // The new obstacles leave the field; their children are the first cells that may have lost support.
  for (const lockgrid::CellIndex b : cells) {
    const std::uint32_t old = dist_[b];
    if (old == kUnreachable) continue;
    dist_[b] = kUnreachable;
    ++changed;
    const int n = neighbours(b, nb);
    for (int k = 0; k < n; ++k) {
      if (dist_[nb[k]] == old + 1 && !known.blocked(nb[k])) work.push_back(nb[k]);
    }
  }
  // Pass 1: the affected cells (their distances still the old ones, which their children's checks read).
  const auto supported = [&](lockgrid::CellIndex u) {
    const int n = neighbours(u, nb);
    for (int k = 0; k < n; ++k) {
      const lockgrid::CellIndex v = nb[k];
      if (!marked[v] && dist_[v] != kUnreachable && dist_[v] + 1 == dist_[u] && !known.blocked(v)) return true;
    }
    return false;
  };
  while (!work.empty()) {
    const lockgrid::CellIndex u = work.back();
    work.pop_back();
    if (marked[u] || dist_[u] == 0 || supported(u)) continue;
    marked[u] = 1;
    affected.push_back(u);
    const int n = neighbours(u, nb);
    for (int k = 0; k < n; ++k) {
      if (!marked[nb[k]] && dist_[nb[k]] == dist_[u] + 1 && !known.blocked(nb[k])) work.push_back(nb[k]);
    }
  }
  // Pass 2: each affected cell from its best unaffected neighbour, then Dijkstra among the affected.
  for (const lockgrid::CellIndex u : affected) dist_[u] = kUnreachable;
  using Item = std::pair<std::uint32_t, lockgrid::CellIndex>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (const lockgrid::CellIndex u : affected) {
    std::uint32_t best = kUnreachable;
    const int n = neighbours(u, nb);
    for (int k = 0; k < n; ++k) {
      const lockgrid::CellIndex v = nb[k];
      if (!marked[v] && dist_[v] != kUnreachable && !known.blocked(v)) best = std::min(best, dist_[v] + 1);
    }
    if (best != kUnreachable) {
      dist_[u] = best;
      heap.emplace(best, u);
    }
  }
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (d != dist_[u]) continue;
    const int n = neighbours(u, nb);
    for (int k = 0; k < n; ++k) {
      const lockgrid::CellIndex w = nb[k];
      if (marked[w] && dist_[w] > d + 1) {
        dist_[w] = d + 1;
        heap.emplace(d + 1, w);
      }
    }
  }
  for (const lockgrid::CellIndex u : affected) marked[u] = 0;
  return changed + affected.size();
}

}  // namespace swarmgrid::agents
