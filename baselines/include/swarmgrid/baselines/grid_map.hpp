#pragma once
// What the offline baselines (PSO, greedy+GA, RRT, RRT*) know and how their plans become grid moves.
//
// KnownMap: the zone and the cells a planner treats as blocked (the static obstacles known at takeoff, and
// for PSO's replanning the cells a sensed bird holds or can enter next).
//
// Continuous coordinates: cell (i, j, k) is the unit cube [i, i+1) x [j, j+1) x [k, k+1); its centre is
// (i + 0.5, j + 0.5, k + 0.5). A straight segment between two points is turned into grid moves by a voxel
// traversal (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing", 1987), made exact for a
// grid of unit-cube obstacles:
//   - the `path` is the face-connected sequence of cells the segment passes through, one axis step at a time;
//   - where the segment crosses an edge or a corner (two or three axes cross a cell boundary at the same
//     parameter, within kTieEpsilon), it touches every cell around that edge or corner, not only the ones
//     the path steps through: all of them are reported in `touched`, and a segment is free only if every
//     touched cell is. A near-tie is treated as a tie, which errs on the safe side.
// So a segment judged free yields a path that enters no blocked cell, and a corner is never cut.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "swarmgrid/lockgrid/grid_shape.hpp"

namespace swarmgrid::baselines {

using lockgrid::Cell;
using lockgrid::GridShape;
using Path = std::vector<Cell>;  // cells from start to goal, both included

class KnownMap {
 public:
  explicit KnownMap(const GridShape& shape) : shape_(shape), blocked_(shape.cell_count(), 0) {}
  KnownMap(const GridShape& shape, std::span<const Cell> blocked);

  const GridShape& shape() const noexcept { return shape_; }
  // Cells outside the zone count as blocked.
  bool blocked(const Cell& c) const noexcept { return !shape_.contains(c) || blocked_[index(c)] != 0; }
  bool free(const Cell& c) const noexcept { return !blocked(c); }
  void block(const Cell& c) {
    if (shape_.contains(c)) blocked_[index(c)] = 1;
  }

 private:
  std::size_t index(const Cell& c) const noexcept {
    return static_cast<std::size_t>(c.x) +
           shape_.x() * (static_cast<std::size_t>(c.y) + std::size_t{shape_.y()} * static_cast<std::size_t>(c.z));
  }
  GridShape shape_;
  std::vector<std::uint8_t> blocked_;
};

inline constexpr double kTieEpsilon = 1e-9;

inline Eigen::Vector3d centre(const Cell& c) { return {c.x + 0.5, c.y + 0.5, c.z + 0.5}; }
// The cell containing p (p on a boundary belongs to the upper cell), clamped into the zone.
Cell cell_at(const GridShape& shape, const Eigen::Vector3d& p);

// Appends the cells of segment a -> b to `path` (a's cell first unless it equals path.back()) and, if
// `touched` is given, every cell the closed segment touches. Both endpoints are clamped into the zone.
void traverse_segment(const GridShape& shape, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Path& path,
                      std::vector<Cell>* touched = nullptr);

// True if every cell segment a -> b touches is free on `map`.
bool segment_free(const KnownMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// The polyline through `points` as face-connected grid moves.
Path polyline_to_path(const GridShape& shape, std::span<const Eigen::Vector3d> points);

// Cuts every loop: when a cell recurs, the moves between its two visits are dropped. The result is still
// face-connected, visits only cells of the input, and is no longer.
void remove_loops(Path& path);

// A plan a drone can fly: starts at `start`, ends at `goal`, every step a face move (no waits), every cell
// inside the zone and free on `map`.
bool is_valid_plan(const KnownMap& map, const Path& path, const Cell& start, const Cell& goal);

// Moves of a path (cells - 1), 0 for an empty path.
inline std::size_t moves(const Path& p) { return p.empty() ? 0 : p.size() - 1; }

}  // namespace swarmgrid::baselines
