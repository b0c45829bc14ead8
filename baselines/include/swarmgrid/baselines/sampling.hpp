#pragma once
// RRT (LaValle 1998) and RRT* (Karaman & Frazzoli 2011) through OMPL, planning one drone's route in the
// zone's continuous space on the map known at takeoff, then flying it as face-connected grid moves.
//
//   - State space: R^3 bounded by the zone, [0, X) x [0, Y) x [0, Z); start and goal are cell centres; the
//     goal is reached within 0.5 of the goal's centre (inside its cell).
//   - Validity checker: the state's cell is free. Motion validator: exact for the grid, a voxel traversal
//     of the segment that rejects it if it touches a blocked cell, edges and corners included
//     (grid_map.hpp), never OMPL's default sampling at a resolution, which cuts corners of unit cubes.
//   - The path's segments are turned into grid moves by the same traversal, so a path accepted by the
//     validator never enters a blocked cell; loops are cut.
//   - Repeatability: OMPL's global seed is set once per process (set_process_seed, before any OMPL RNG
//     exists), and every planner, and the state sampler it draws from, is reseeded from the run's seed and
//     the drone's index (RNG::setLocalSeed), so a plan depends on (seed, drone, map) only, not on what the
//     process planned before. RRT stops at its first solution or after `iterations`; RRT* always runs all
//     its `iterations` (bounded by iterations, not time, so runs repeat on any machine).
//   - An approximate solution is a failure to plan (the result's path is empty).
// Neither planner simplifies or smooths its path: RRT's tree path and RRT*'s best path are flown as found.

#include <cstdint>

#include "swarmgrid/baselines/grid_map.hpp"

namespace swarmgrid::baselines {

enum class SamplingPlanner : std::uint8_t { rrt, rrt_star };

struct SamplingParams {
  SamplingPlanner planner = SamplingPlanner::rrt;
  std::uint32_t iterations = 5000;  // RRT: at most; RRT*: exactly
  double range = 0;                 // longest edge of the tree, cells; 0 = OMPL's default (0.2 x diagonal)
  double goal_bias = 0.05;          // OMPL's default
};

struct SamplingResult {
  Path path;                     // empty on failure (no exact solution)
  bool exact = false;
  std::size_t states = 0;        // waypoints of OMPL's path
  double continuous_length = 0;  // OMPL's path length
};

// Sets OMPL's process-wide seed and quiets its log below warnings. Call once, before the first plan; later
// calls do nothing (OMPL ignores a second seed).
void set_process_seed(std::uint32_t seed);

SamplingResult plan_sampling(const KnownMap& map, const Cell& start, const Cell& goal, const SamplingParams& params,
                             std::uint64_t seed);

}  // namespace swarmgrid::baselines
