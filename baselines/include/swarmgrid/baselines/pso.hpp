#pragma once
// Particle swarm path planning, after Sujit and Beard, "Multiple UAV Path Planning using Anytime
// Algorithms" (ACC 2009): a particle is a sequence of waypoints between the drone's position and its
// goal; the path is the polyline start -> waypoints -> goal; the fitness trades the path's length against
// the blocked cells it enters. A drone plans with PSO at takeoff on the map it knows (the static obstacles)
// and, as the paper describes it, plans again when it detects a moving obstacle, with the cells that
// obstacle holds or can enter next added to the blocked ones (docs/baselines.md says what is taken from
// the paper and what had to be chosen).
//
// Particles live in R^(3W) (W waypoints, continuous zone coordinates, Eigen vectors); global-best PSO with
// an inertia weight decreasing linearly from w_start to w_end and acceleration constants c1 = c2,
// velocities clamped to a fraction of the zone. Decoding: the polyline's voxel traversal
// (grid_map.hpp), loops cut. Fitness = moves + blocked_weight * blocked cells entered (the polyline
// always ends at the goal, so no distance-left term is needed). The
// swarm starts with the straight line (waypoints evenly spaced on it), half of the other particles
// scattered around it and half uniform in the zone (PSO's usual initialisation).
// If the best particle still enters a blocked cell after the iterations, a new swarm is drawn (keeping the
// best so far as its first particle), up to `restarts` times: the "anytime" reading of the paper, with a
// fixed budget instead of a deadline. A plan is flown only if the best particle enters no blocked cell;
// the budgets are counts, so a run repeats for a seed.

#include <cstdint>
#include <random>
#include <vector>

#include "swarmgrid/baselines/grid_map.hpp"

namespace swarmgrid::baselines {

struct PsoParams {
  std::uint32_t particles = 30;
  std::uint32_t iterations = 60;
  std::uint32_t waypoints = 3;
  double w_start = 0.9, w_end = 0.4;  // inertia, linearly decreasing (Shi & Eberhart)
  double c1 = 2.0, c2 = 2.0;          // cognitive and social acceleration
  double max_velocity = 0.2;          // per coordinate, as a fraction of the zone's side
  double spread = 0.25;               // initial scatter around the straight line, fraction of the side
  double blocked_weight = 50.0;       // per blocked cell entered
  std::uint32_t restarts = 3;         // new swarms (keeping the best so far) while the best enters a blocked cell
};

struct PsoResult {
  Path path;                          // empty if the best particle still enters a blocked cell
  Path best;                          // the best particle's path, whatever it enters
  std::uint32_t blocked_cells = 0;    // blocked cells the best particle's path enters
  std::vector<double> best_fitness;   // the initial swarm's best, then the global best after each iteration
};

class PsoPlanner {
 public:
  explicit PsoPlanner(PsoParams params = {}) : params_(params) {}
  PsoResult plan(const KnownMap& map, const Cell& start, const Cell& goal, std::mt19937_64& rng) const;

 private:
  PsoParams params_;
};

}  // namespace swarmgrid::baselines
