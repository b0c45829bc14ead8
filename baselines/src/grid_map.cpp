#include "swarmgrid/baselines/grid_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace swarmgrid::baselines {

KnownMap::KnownMap(const GridShape& shape, std::span<const Cell> blocked) : KnownMap(shape) {
  for (const Cell& c : blocked) block(c);
}

namespace {

std::int32_t clamp_axis(double v, std::uint32_t size) {
  const double f = std::floor(v);
  if (!(f >= 0)) return 0;  // also NaN
  if (f >= static_cast<double>(size)) return static_cast<std::int32_t>(size) - 1;
  return static_cast<std::int32_t>(f);
}

std::int32_t& axis(Cell& c, int a) { return a == 0 ? c.x : (a == 1 ? c.y : c.z); }

}  // namespace

Cell cell_at(const GridShape& shape, const Eigen::Vector3d& p) {
  return {clamp_axis(p.x(), shape.x()), clamp_axis(p.y(), shape.y()), clamp_axis(p.z(), shape.z())};
}

namespace {

// The traversal itself. visit(cell, on_path) is called for every cell the closed segment touches, in
// order; on_path says whether the face-connected path steps through it. A false return stops the walk
// (and walk_segment returns false).
template <class Visit>
bool walk_segment(const GridShape& shape, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visit&& visit) {
  Cell cell = cell_at(shape, a);
  const Cell end = cell_at(shape, b);
  if (!visit(cell, true)) return false;
  // Per axis: the direction, the boundary crossings left, the segment parameter of the next crossing and
  // the parameter between crossings. The number of crossings comes from the end cells, so the walk ends
  // exactly at b's cell whatever the rounding of the parameters.
  std::array<int, 3> dir{}, left{};
  std::array<double, 3> next{}, delta{};
  const std::array<int, 3> from{cell.x, cell.y, cell.z}, to{end.x, end.y, end.z};
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double d = b[i] - a[i];
    left[k] = std::abs(to[k] - from[k]);
    dir[k] = to[k] > from[k] ? 1 : -1;
    if (left[k] == 0 || d == 0) {
      next[k] = std::numeric_limits<double>::infinity();
      delta[k] = 0;
      continue;
    }
    const double boundary = dir[k] > 0 ? from[k] + 1.0 : static_cast<double>(from[k]);
    next[k] = std::max(0.0, (boundary - a[i]) / d);
    delta[k] = 1.0 / std::abs(d);
  }
  for (;;) {
    double t = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < 3; ++k) {
      if (left[k] > 0) t = std::min(t, next[k]);
    }
    if (t == std::numeric_limits<double>::infinity()) {
      // No crossing left on an axis that moves; an axis with crossings left but no extent (clamping put
      // the endpoints in different cells) is walked straight.
      bool any = false;
      for (std::size_t k = 0; k < 3 && !any; ++k) {
        if (left[k] == 0) continue;
        any = true;
        --left[k];
        axis(cell, static_cast<int>(k)) += dir[k];
        if (!visit(cell, true)) return false;
      }
      if (!any) return true;
      continue;
    }
    std::array<int, 3> tied{};
    int ties = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      if (left[k] > 0 && next[k] <= t + kTieEpsilon) tied[static_cast<std::size_t>(ties++)] = static_cast<int>(k);
    }
    if (ties > 1) {
      // An edge (2 axes) or a corner (3): every cell around it is touched. The path's own cells (the
      // prefixes x, then y, then z) are visited below as path cells.
      for (int mask = 1; mask < (1 << ties); ++mask) {
        const bool prefix = (mask & (mask + 1)) == 0;  // 0b1, 0b11, 0b111
        if (prefix) continue;
        Cell c = cell;
        for (int j = 0; j < ties; ++j) {
          if (mask & (1 << j)) {
            const auto k = static_cast<std::size_t>(tied[static_cast<std::size_t>(j)]);
            axis(c, static_cast<int>(k)) += dir[k];
          }
        }
        if (!visit(c, false)) return false;
      }
    }
    for (int j = 0; j < ties; ++j) {  // x before y before z: one face move at a time
      const auto k = static_cast<std::size_t>(tied[static_cast<std::size_t>(j)]);
      axis(cell, static_cast<int>(k)) += dir[k];
      --left[k];
      next[k] += delta[k];
      if (!visit(cell, true)) return false;
    }
  }
}

}  // namespace

void traverse_segment(const GridShape& shape, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Path& path,
                      std::vector<Cell>* touched) {
  walk_segment(shape, a, b, [&](const Cell& c, bool on_path) {
    if (on_path && (path.empty() || path.back() != c)) path.push_back(c);
    if (touched) touched->push_back(c);
    return true;
  });
}

bool segment_free(const KnownMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return walk_segment(map.shape(), a, b, [&](const Cell& c, bool) { return map.free(c); });
}

Path polyline_to_path(const GridShape& shape, std::span<const Eigen::Vector3d> points) {
  Path path;
  if (points.empty()) return path;
  if (points.size() == 1) {
    path.push_back(cell_at(shape, points[0]));
    return path;
  }
  for (std::size_t i = 1; i < points.size(); ++i) traverse_segment(shape, points[i - 1], points[i], path);
  return path;
}

void remove_loops(Path& path) {
  auto key = [](const Cell& c) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x)) << 42) ^
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y)) << 21) ^ static_cast<std::uint32_t>(c.z);
  };
  std::unordered_map<std::uint64_t, std::size_t> at;  // cell -> its position in `out`
  Path out;
  out.reserve(path.size());
  for (const Cell& c : path) {
    auto [it, fresh] = at.try_emplace(key(c), out.size());
    if (!fresh) {
      // Back to where c was: forget the loop.
      for (std::size_t i = it->second + 1; i < out.size(); ++i) at.erase(key(out[i]));
      out.resize(it->second + 1);
      continue;
    }
    out.push_back(c);
  }
  path = std::move(out);
}

bool is_valid_plan(const KnownMap& map, const Path& path, const Cell& start, const Cell& goal) {
  if (path.empty() || path.front() != start || path.back() != goal) return false;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (map.blocked(path[i])) return false;
    if (i == 0) continue;
    const Cell& p = path[i - 1];
    const Cell& c = path[i];
    if (std::abs(c.x - p.x) + std::abs(c.y - p.y) + std::abs(c.z - p.z) != 1) return false;
  }
  return true;
}

}  // namespace swarmgrid::baselines
