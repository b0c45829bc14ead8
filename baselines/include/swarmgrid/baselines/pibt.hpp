#pragma once
// PIBT: Priority Inheritance with Backtracking (Okumura, Machida, Défago, Tamura, "Priority Inheritance with
// Backtracking for Iterative Multi-agent Path Finding", IJCAI 2019 / AIJ 2022), on the same 3D grid, as the
// modern one-step peer of the paper's approach (the offline baselines: grid_map.hpp, pso.hpp, greedy_ga.hpp, sampling.hpp).
//
// Each tick every agent gets a next cell (or stays) such that no two agents share a cell and no two swap:
//   - priorities: an agent's priority grows by one every tick it is not at its goal and drops to its
//     fractional tie-breaker when it arrives (the paper's rule, so that an agent left behind eventually
//     goes first);
//   - in decreasing priority, an agent without a decision calls PIBT(i): it tries its candidate cells (its
//     neighbours and its own cell) by increasing distance to its goal on the known map, skipping cells
//     reserved this tick, blocked, or held by its parent (no swap with the agent that pushed it); if the
//     cell is occupied by an agent k without a decision, k inherits i's priority and must move away first
//     (PIBT(k, i)); if k cannot, i tries its next candidate (backtracking); if nothing works, i stays.
// Distances are breadth-first on the map the swarm knows (static obstacles sensed so far). A new obstacle
// makes an agent's map stale only where shortest paths ran through it; an agent's map is recomputed when a
// newly sensed obstacle is no farther from its goal than its own cell (only then can it lie on a shortest
// path from one of its candidate cells; otherwise the candidates' distances are still exact).
// Cells a sensed bird occupies or can enter next are blocked this tick, like the
// proposed approach's rule 3 hazards; PIBT uses neither the lock table nor the CEP stage: its collision
// avoidance among drones is its own reservation table, computed centrally.
//
// Not thread-safe: one planner, one thread.

#include <cstdint>
#include <random>
#include <vector>

#include "swarmgrid/lockgrid/grid_shape.hpp"

namespace swarmgrid::baselines {

using lockgrid::Cell;
using lockgrid::GridShape;

class Pibt {
 public:
  Pibt(const GridShape& shape, std::vector<Cell> starts, std::vector<Cell> goals, std::uint64_t seed);

  // What the swarm sensed: a static obstacle (permanent), and this tick's blocked cells (birds and their reach).
  void add_static_obstacle(const Cell& c);
  void set_blocked_this_tick(const std::vector<Cell>& cells);

  // One tick: the next cell of every active agent (its current cell if it stays). Agents marked inactive
  // (crashed) are left where they are and block nothing.
  const std::vector<Cell>& step();
  // The agents really moved there (the World may have removed some): positions for the next tick.
  void set_positions(const std::vector<Cell>& positions, const std::vector<bool>& active);

  // Breadth-first distance from c to agent i's goal on the known map (a large value if unreachable); exact
  // for the agent's candidate cells (see the refresh rule above), possibly stale elsewhere.
  std::uint32_t distance(std::size_t agent, const Cell& c);

 private:
  bool plan(std::size_t i, std::int64_t parent);
  void refresh_distances(std::size_t agent);
  void refresh_stale_distances();

  GridShape shape_;
  std::vector<Cell> positions_, goals_, next_;
  std::vector<bool> active_, decided_;
  std::vector<double> priority_;
  std::vector<std::uint8_t> static_, blocked_;
  std::vector<std::int64_t> occupant_;   // per cell: the agent there now, or -1
  std::vector<std::int64_t> reserved_;   // per cell: the agent that reserved it this tick, or -1
  std::vector<std::vector<std::uint32_t>> dist_;  // per agent, per cell
  std::vector<Cell> new_obstacles_;               // every static obstacle sensed, in order
  std::vector<std::size_t> applied_;              // per agent: new_obstacles_[0, applied) are in its map
  std::mt19937_64 rng_;
};

}  // namespace swarmgrid::baselines
