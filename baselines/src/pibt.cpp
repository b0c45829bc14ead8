#include "swarmgrid/baselines/pibt.hpp"

#include <algorithm>
#include <array>
#include <deque>
#include <limits>
#include <stdexcept>

namespace swarmgrid::baselines {

using lockgrid::kUnreachable;

Pibt::Pibt(const GridShape& shape, std::vector<Cell> starts, std::vector<Cell> goals, std::uint64_t seed)
    : shape_(shape),
      positions_(std::move(starts)),
      goals_(std::move(goals)),
      next_(positions_),
      active_(positions_.size(), true),
      decided_(positions_.size(), false),
      priority_(positions_.size(), 0.0),
      static_(shape.cell_count(), 0),
      blocked_(shape.cell_count(), 0),
      occupant_(shape.cell_count(), -1),
      reserved_(shape.cell_count(), -1),
      dist_(positions_.size()),
      applied_(positions_.size(), 0),
      rng_(seed ^ 0x9B1B7ull) {
  if (positions_.size() != goals_.size()) throw std::invalid_argument("PIBT: every agent needs a start and a goal");
  std::uniform_real_distribution<double> tie(0.0, 1.0);
  for (double& p : priority_) p = tie(rng_);  // the fractional tie-breaker
  for (std::size_t i = 0; i < goals_.size(); ++i) refresh_distances(i);
}

void Pibt::add_static_obstacle(const Cell& c) {
  if (!shape_.contains(c)) return;
  auto& s = static_[shape_.index_of(c)];
  if (!s) new_obstacles_.push_back(c);
  s = 1;
}

void Pibt::set_blocked_this_tick(const std::vector<Cell>& cells) {
  std::fill(blocked_.begin(), blocked_.end(), 0);
  for (const Cell& c : cells) {
    if (shape_.contains(c)) blocked_[shape_.index_of(c)] = 1;
  }
}

void Pibt::refresh_distances(std::size_t i) {
  lockgrid::bfs_distances(shape_, static_, goals_[i], dist_[i]);
  applied_[i] = new_obstacles_.size();
}

void Pibt::refresh_stale_distances() {
  for (std::size_t i = 0; i < goals_.size(); ++i) {
    if (!active_[i] || applied_[i] == new_obstacles_.size()) continue;
    // A candidate cell is at most one step farther from the goal than the agent; a shortest path from it
    // only visits cells nearer the goal than itself. An obstacle farther away than that is on none of them.
    const std::uint32_t reach = dist_[i][shape_.index_of(positions_[i])] + 1;
    for (std::size_t k = applied_[i]; k < new_obstacles_.size(); ++k) {
      if (dist_[i][shape_.index_of(new_obstacles_[k])] <= reach) {
        refresh_distances(i);
        break;
      }
    }
  }
}

std::uint32_t Pibt::distance(std::size_t agent, const Cell& c) { return dist_[agent][shape_.index_of(c)]; }

bool Pibt::plan(std::size_t i, std::int64_t parent) {
  // Candidates: the neighbours and the current cell, nearest to the goal first, ties broken at random.
  std::array<Cell, 7> candidates{};
  std::size_t n = 0;
  candidates[n++] = positions_[i];
  for (const Cell& step : lockgrid::kFaceSteps) {
    if (auto c = shape_.neighbour(positions_[i], step)) candidates[n++] = *c;
  }
  for (std::size_t k = n; k > 1; --k) std::swap(candidates[k - 1], candidates[rng_() % k]);
  std::stable_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(n),
                   [&](const Cell& a, const Cell& b) { return distance(i, a) < distance(i, b); });
  for (std::size_t k = 0; k < n; ++k) {
    const Cell& v = candidates[k];
    const auto cell = shape_.index_of(v);
    if (reserved_[cell] >= 0) continue;                                 // vertex conflict this tick
    if (static_[cell] || blocked_[cell]) continue;  // a known obstacle, or a bird's cell or reach (staying
                                                    // there too: it is the last resort, below)
    if (parent >= 0 && v == positions_[static_cast<std::size_t>(parent)]) continue;  // swap with the parent
    reserved_[cell] = static_cast<std::int64_t>(i);
    next_[i] = v;
    decided_[i] = true;
    const std::int64_t k_agent = occupant_[cell];
    if (k_agent >= 0 && static_cast<std::size_t>(k_agent) != i && !decided_[static_cast<std::size_t>(k_agent)]) {
      // Priority inheritance: the agent in v must move away first.
      if (!plan(static_cast<std::size_t>(k_agent), static_cast<std::int64_t>(i))) {
        reserved_[cell] = k_agent;  // backtrack: the occupant stays in v; try the next candidate
        decided_[i] = false;
        continue;
      }
    }
    return true;
  }
  // Nothing works: stay (the current cell is reserved by this agent unless someone already took it).
  next_[i] = positions_[i];
  decided_[i] = true;
  const auto here = shape_.index_of(positions_[i]);
  if (reserved_[here] < 0) reserved_[here] = static_cast<std::int64_t>(i);
  return false;
}

const std::vector<Cell>& Pibt::step() {
  refresh_stale_distances();
  std::fill(reserved_.begin(), reserved_.end(), -1);
  std::fill(occupant_.begin(), occupant_.end(), -1);
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    decided_[i] = !active_[i];
    next_[i] = positions_[i];
    if (active_[i]) occupant_[shape_.index_of(positions_[i])] = static_cast<std::int64_t>(i);
  }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    if (active_[i]) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return priority_[a] > priority_[b]; });
  for (std::size_t i : order) {
    if (!decided_[i]) plan(i, -1);
  }
  return next_;
}

void Pibt::set_positions(const std::vector<Cell>& positions, const std::vector<bool>& active) {
  positions_ = positions;
  active_ = active;
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    if (positions_[i] == goals_[i]) {
      priority_[i] -= static_cast<double>(static_cast<std::int64_t>(priority_[i]));  // back to the tie-breaker
    } else {
      priority_[i] += 1.0;
    }
  }
}

}  // namespace swarmgrid::baselines
