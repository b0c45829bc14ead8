// The offline baselines (baselines/grid_map.hpp, greedy_ga.hpp, pso.hpp, sampling.hpp): the voxel
// traversal is exact for unit cubes (no corner cut, no cell missed), every planner's plan is a valid
// face-connected path from start to goal that avoids the obstacles it knew, the OMPL path-to-grid
// conversion never enters a blocked cell, an unreachable goal is a failure (never an approximate plan),
// and PSO and the GA improve their fitness over the iterations. Their runs in the World:
// approaches_test.cpp.

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "swarmgrid/baselines/greedy_ga.hpp"
#include "swarmgrid/baselines/grid_map.hpp"
#include "swarmgrid/baselines/pso.hpp"
#include "swarmgrid/baselines/sampling.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::baselines {
namespace {

using V = Eigen::Vector3d;

bool contains(const std::vector<Cell>& cells, const Cell& c) { return std::find(cells.begin(), cells.end(), c) != cells.end(); }

bool face_connected(const Path& p) {
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (std::abs(p[i].x - p[i - 1].x) + std::abs(p[i].y - p[i - 1].y) + std::abs(p[i].z - p[i - 1].z) != 1) return false;
  }
  return true;
}

// A wall across x = 4 on a 9 x 9 x 3 zone, with one hole: the straight line from start to goal is blocked.
KnownMap walled(Cell hole = {4, 7, 1}) {
  const GridShape shape(9, 9, 3);
  KnownMap map(shape);
  for (int y = 0; y < 9; ++y) {
    for (int z = 0; z < 3; ++z) {
      if (Cell{4, y, z} != hole) map.block({4, y, z});
    }
  }
  return map;
}
const Cell kStart{1, 2, 1}, kGoal{7, 2, 1};

// The same wall with a gap three cells wide (y = 6..8, every z): PSO's particles are polylines, and
// the gap must be wide enough for a scattered swarm to find it.
KnownMap gapped() {
  const GridShape shape(9, 9, 3);
  KnownMap map(shape);
  for (int y = 0; y < 6; ++y) {
    for (int z = 0; z < 3; ++z) map.block({4, y, z});
  }
  return map;
}

TEST(VoxelTraversal, ACornerCrossingTouchesEveryCellAroundTheCorner) {
  const GridShape shape(3, 3, 1);
  Path path;
  std::vector<Cell> touched;
  traverse_segment(shape, V(0.5, 0.5, 0.5), V(1.5, 1.5, 0.5), path, &touched);
  EXPECT_EQ(path, (Path{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}));  // x first, then y: face moves only
  EXPECT_TRUE(contains(touched, {0, 1, 0}));                 // the corner's other cell is touched too
  KnownMap map(shape);
  map.block({0, 1, 0});
  EXPECT_FALSE(segment_free(map, V(0.5, 0.5, 0.5), V(1.5, 1.5, 0.5))) << "the diagonal cuts the blocked cell's corner";
  // Just above the corner, the segment goes through (0,1) and never touches (1,0).
  KnownMap other(shape);
  other.block({1, 0, 0});
  EXPECT_TRUE(segment_free(other, V(0.5, 0.5, 0.5), V(1.5, 1.5 + 1e-3, 0.5)));
  EXPECT_FALSE(segment_free(map, V(0.5, 0.5, 0.5), V(1.5, 1.5 + 1e-3, 0.5)));
}

TEST(VoxelTraversal, ThePathIsFaceConnectedAndNoCellTheSegmentCrossesIsMissed) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  std::mt19937_64 rng(seed);
  const GridShape shape(8, 7, 6);
  std::uniform_real_distribution<double> ux(0, 8), uy(0, 7), uz(0, 6);
  const auto segments = static_cast<int>(swarmgrid::testing::scaled(400));
  for (int i = 0; i < segments; ++i) {
    const V a(ux(rng), uy(rng), uz(rng)), b(ux(rng), uy(rng), uz(rng));
    Path path;
    std::vector<Cell> touched;
    traverse_segment(shape, a, b, path, &touched);
    ASSERT_FALSE(path.empty());
    EXPECT_EQ(path.front(), cell_at(shape, a));
    EXPECT_EQ(path.back(), cell_at(shape, b));
    EXPECT_TRUE(face_connected(path)) << "segment " << i;
    for (const Cell& c : path) EXPECT_TRUE(contains(touched, c));
    // Dense sampling of the segment: every cell a sample falls in must be touched.
    for (int k = 0; k <= 4000; ++k) {
      const V p = a + (b - a) * (k / 4000.0);
      ASSERT_TRUE(contains(touched, cell_at(shape, p))) << "segment " << i << " misses the cell of sample " << k;
    }
  }
}

TEST(VoxelTraversal, RemoveLoopsKeepsAFaceConnectedSubPath) {
  Path p{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {2, 0, 0}};
  remove_loops(p);
  // Back at (0,0,0) the first loop is cut; back at (1,0,0), erased with that loop, nothing more is cut.
  EXPECT_EQ(p, (Path{{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {2, 0, 0}}));
  EXPECT_TRUE(face_connected(p));
}

TEST(GreedyGa, PlansAValidPathAroundAWallAndTheGaImprovesItsFitness) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  const KnownMap map = walled();
  std::mt19937_64 rng(seed);
  const Path greedy = greedy_plan(map, kStart, kGoal, rng);
  EXPECT_TRUE(is_valid_plan(map, greedy, kStart, kGoal));
  GaParams p;
  const GreedyGaResult r = GreedyGa(p).plan(map, kStart, kGoal, rng);
  EXPECT_TRUE(is_valid_plan(map, r.path, kStart, kGoal));
  EXPECT_LE(moves(r.path), moves(r.greedy)) << "the better of the two plans is flown";
  ASSERT_EQ(r.best_fitness.size(), p.generations + 1);
  for (std::size_t i = 1; i < r.best_fitness.size(); ++i) EXPECT_LE(r.best_fitness[i], r.best_fitness[i - 1]) << "elitism";
  // Started from random walks only (no greedy seed), the GA must improve on its first generation. One run
  // can stagnate (seed 11690401156053177100 stays at 18, the optimum being 16), so the property is asserted
  // over eight runs: never worse in any, better on the whole (a GA that does not search fails this).
  GaParams walks_only = p;
  walks_only.seed_with_greedy = false;
  const GreedyGa ga(walks_only);
  double first_total = 0, last_total = 0;
  for (std::uint64_t k = 1; k <= 8; ++k) {
    std::mt19937_64 walks(seed + k);
    const GreedyGaResult blind = ga.plan(map, kStart, kGoal, walks);
    EXPECT_LE(blind.best_fitness.back(), blind.best_fitness.front()) << "run " << k;
    first_total += blind.best_fitness.front();
    last_total += blind.best_fitness.back();
  }
  EXPECT_LT(last_total, first_total);
  const GreedyGa::Decoded seeded = ga.decode(map, kStart, kGoal, {0, 0, 0, 0, 0, 0});  // straight +x: into the wall
  EXPECT_GT(seeded.violations, 0u);
  EXPECT_EQ(seeded.path.back(), (Cell{3, 2, 1}));
}

TEST(GreedyGa, AnUnreachableGoalGivesNoPlan) {
  KnownMap map = walled({-1, -1, -1});  // no hole
  std::mt19937_64 rng(1);
  EXPECT_TRUE(greedy_plan(map, kStart, kGoal, rng).empty());
  EXPECT_TRUE(GreedyGa().plan(map, kStart, kGoal, rng).path.empty());
}

TEST(Pso, PlansValidPathsAroundAWallAndImprovesItsFitness) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  const KnownMap map = gapped();
  PsoParams p;
  p.iterations = 80;
  // PSO is a stochastic search: over 40 swarms, a plan it returns is always valid, it finds one almost
  // always, 9 in 10 at least (the straight line crosses the wall: 1 blocked cell), and the iterations lower
  // the fitness. (Over 20 swarms with 19 required, a seed in a few hundred fell one short: 18 of 20.)
  int found = 0, improved = 0;
  double initial = 0, final = 0;
  for (std::uint64_t k = 0; k < 40; ++k) {
    std::mt19937_64 rng(seed + k);
    const PsoResult r = PsoPlanner(p).plan(map, kStart, kGoal, rng);
    ASSERT_GE(r.best_fitness.size(), p.iterations + 1);
    for (std::size_t i = 1; i < r.best_fitness.size(); ++i) ASSERT_LE(r.best_fitness[i], r.best_fitness[i - 1]);
    if (!r.path.empty()) {
      ++found;
      EXPECT_EQ(r.blocked_cells, 0u);
      EXPECT_TRUE(is_valid_plan(map, r.path, kStart, kGoal));
    }
    initial += r.best_fitness.front();
    final += r.best_fitness.back();
    improved += r.best_fitness.back() < r.best_fitness.front() ? 1 : 0;
  }
  EXPECT_GE(found, 36);
  EXPECT_GE(improved, 10);
  EXPECT_LT(final, initial);
}

TEST(Pso, AnUnreachableGoalGivesNoPlan) {
  const KnownMap map = walled({-1, -1, -1});
  std::mt19937_64 rng(3);
  const PsoResult r = PsoPlanner().plan(map, kStart, kGoal, rng);
  EXPECT_TRUE(r.path.empty());
  EXPECT_GT(r.blocked_cells, 0u);
}

class Sampling : public ::testing::TestWithParam<SamplingPlanner> {};

TEST_P(Sampling, PathsToGridNeverEnterABlockedCell) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  std::mt19937_64 rng(seed);
  const GridShape shape(10, 10, 10);
  SamplingParams params;
  params.planner = GetParam();
  params.iterations = GetParam() == SamplingPlanner::rrt ? 20000 : 800;
  const auto maps = static_cast<int>(swarmgrid::testing::scaled(30));
  int planned = 0;
  for (int m = 0; m < maps; ++m) {
    // A cluttered map (25% blocked): many segments pass edges and corners of obstacles.
    KnownMap map(shape);
    std::uniform_int_distribution<int> u(0, 9);
    for (int k = 0; k < 250; ++k) map.block({u(rng), u(rng), u(rng)});
    auto free_cell = [&] {
      for (;;) {
        const Cell c{u(rng), u(rng), u(rng)};
        if (map.free(c)) return c;
      }
    };
    const Cell start = free_cell(), goal = free_cell();
    if (start == goal) continue;
    const SamplingResult r = plan_sampling(map, start, goal, params, seed + static_cast<std::uint64_t>(m));
    if (!r.exact) {
      EXPECT_TRUE(r.path.empty()) << "an approximate solution is a failure, never a plan";
      continue;
    }
    ++planned;
    ASSERT_TRUE(face_connected(r.path)) << "map " << m;
    for (const Cell& c : r.path) ASSERT_TRUE(map.free(c)) << "map " << m << ": the grid path enters blocked " << to_string(c);
    EXPECT_TRUE(is_valid_plan(map, r.path, start, goal));
  }
  EXPECT_GT(planned, 0);
}

TEST_P(Sampling, PlansAroundAWallAndFailsOnAnUnreachableGoal) {
  SamplingParams params;
  params.planner = GetParam();
  params.iterations = 3000;
  const KnownMap map = walled();
  const SamplingResult r = plan_sampling(map, kStart, kGoal, params, 7);
  ASSERT_TRUE(r.exact);
  EXPECT_TRUE(is_valid_plan(map, r.path, kStart, kGoal));
  const SamplingResult again = plan_sampling(map, kStart, kGoal, params, 7);
  EXPECT_EQ(r.path, again.path) << "the same seed plans the same path, whatever the process planned before";
  const SamplingResult none = plan_sampling(walled({-1, -1, -1}), kStart, kGoal, params, 7);
  EXPECT_FALSE(none.exact);
  EXPECT_TRUE(none.path.empty());
}

INSTANTIATE_TEST_SUITE_P(Ompl, Sampling, ::testing::Values(SamplingPlanner::rrt, SamplingPlanner::rrt_star),
                         [](const auto& p) { return p.param == SamplingPlanner::rrt ? "Rrt" : "RrtStar"; });

}  // namespace
}  // namespace swarmgrid::baselines
