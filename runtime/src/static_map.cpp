// The static map of a scenario: free cells, their components, shortest paths (scenario.hpp, StaticMap).
#include <queue>

#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

StaticMap::StaticMap(const Scenario& s)
    : shape_(s.shape()), blocked_(shape_.cell_count(), 0), component_(shape_.cell_count(), 0) {
  for (const Cell& o : s.static_obstacles) {
    if (shape_.contains(o)) blocked_[shape_.index_of(o)] = 1;
  }
  // Components: a flood fill from every free cell not yet labelled.
  std::vector<Cell> queue;
  std::uint32_t label = 0;
  for (lockgrid::CellIndex i = 0; i < shape_.cell_count(); ++i) {
    if (blocked_[i] || component_[i]) continue;
    ++label;
    component_[i] = label;
    queue.assign(1, shape_.cell_of(i));
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const Cell c = queue[head];
      for (const Cell& step : lockgrid::kFaceSteps) {
        const auto n = shape_.neighbour(c, step);
        if (!n) continue;
        const auto k = shape_.index_of(*n);
        if (blocked_[k] || component_[k]) continue;
        component_[k] = label;
        queue.push_back(*n);
      }
    }
  }
}

bool StaticMap::reachable(const Cell& a, const Cell& b) const noexcept {
  if (!shape_.contains(a) || !shape_.contains(b)) return false;
  const std::uint32_t ca = component_[shape_.index_of(a)];
  return ca != 0 && ca == component_[shape_.index_of(b)];
}

std::int64_t StaticMap::shortest_path_length(const Cell& a, const Cell& b) {
  if (!reachable(a, b)) return -1;
  if (g_.empty()) {
    g_.assign(shape_.cell_count(), 0);
    seen_.assign(shape_.cell_count(), 0);
  }
  if (++search_ == 0) {  // the stamps wrapped: forget them all
    std::fill(seen_.begin(), seen_.end(), 0);
    search_ = 1;
  }
  auto h = [&](const Cell& c) {
    return static_cast<std::uint32_t>(std::abs(c.x - b.x) + std::abs(c.y - b.y) + std::abs(c.z - b.z));
  };
  // Ordered by f = g + h, and among equal f by the larger g: the Manhattan distance leaves whole boxes of
  // cells with equal f, and preferring the deeper ones walks straight to the goal instead of filling them.
  struct Entry {
    std::uint32_t f, g;
    lockgrid::CellIndex cell;
    bool operator>(const Entry& o) const noexcept { return f != o.f ? f > o.f : g < o.g; }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto start = shape_.index_of(a), goal = shape_.index_of(b);
  g_[start] = 0;
  seen_[start] = search_;
  open.push({h(a), 0, start});
  while (!open.empty()) {
    const Entry top = open.top();
    const std::uint32_t f = top.f;
    const lockgrid::CellIndex i = top.cell;
    open.pop();
    const Cell c = shape_.cell_of(i);
    if (f != g_[i] + h(c)) continue;  // a stale entry: the cell was reached more cheaply since
    if (i == goal) return g_[i];
    for (const Cell& step : lockgrid::kFaceSteps) {
      const auto n = shape_.neighbour(c, step);
      if (!n) continue;
      const auto k = shape_.index_of(*n);
      if (blocked_[k]) continue;
      const std::uint32_t g = g_[i] + 1;
      if (seen_[k] == search_ && g_[k] <= g) continue;
      seen_[k] = search_;
      g_[k] = g;
      open.push({g + h(*n), g, k});
    }
  }
  return -1;  // not reached: the components say otherwise, so this does not happen
}

std::int64_t shortest_path_length(const Scenario& s, const Cell& a, const Cell& b) {
  return StaticMap(s).shortest_path_length(a, b);
}

}  // namespace swarmgrid::runtime
