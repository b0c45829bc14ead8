// PIBT (baselines/pibt.hpp): every step is a set of face moves or waits with no shared cell and no swap,
// it never enters a known obstacle or a blocked cell, and agents reach their goals. Its runs in the World:
// approaches_test.cpp.

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "swarmgrid/baselines/pibt.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::baselines {
namespace {

std::uint64_t key(const Cell& c) { return (std::uint64_t(std::uint32_t(c.x)) << 40) | (std::uint64_t(std::uint32_t(c.y)) << 20) | std::uint32_t(c.z); }

TEST(Pibt, StepsAreFaceMovesWithNoSharedCellAndNoSwap) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  std::mt19937_64 rng(seed);
  const GridShape shape(6, 6, 2);
  std::set<std::uint64_t> used;
  std::vector<Cell> starts, goals;
  auto draw = [&] {
    for (;;) {
      Cell c{int(rng() % 6), int(rng() % 6), int(rng() % 2)};
      if (used.insert(key(c)).second) return c;
    }
  };
  for (int i = 0; i < 30; ++i) starts.push_back(draw());  // dense: 30 agents on 72 cells
  used.clear();
  for (int i = 0; i < 30; ++i) goals.push_back(draw());
  Pibt pibt(shape, starts, goals, seed);
  std::vector<Cell> at = starts;
  std::vector<bool> active(at.size(), true);
  int arrived_steps = 0;
  for (int t = 0; t < 200; ++t) {
    pibt.set_positions(at, active);
    const std::vector<Cell> next = pibt.step();
    std::map<std::uint64_t, std::size_t> cells;
    for (std::size_t i = 0; i < at.size(); ++i) {
      const int step = std::abs(next[i].x - at[i].x) + std::abs(next[i].y - at[i].y) + std::abs(next[i].z - at[i].z);
      ASSERT_LE(step, 1) << "agent " << i << " jumped at step " << t;
      ASSERT_TRUE(shape.contains(next[i]));
      ASSERT_TRUE(cells.emplace(key(next[i]), i).second) << "vertex conflict at step " << t;  // vertex collision
      for (std::size_t j = 0; j < i; ++j) {
        ASSERT_FALSE(next[i] == at[j] && next[j] == at[i] && at[i] != at[j]) << "swap at step " << t;  // swap collision
      }
    }
    at = next;
    bool all = true;
    for (std::size_t i = 0; i < at.size(); ++i) all = all && at[i] == goals[i];
    if (all) ++arrived_steps;
  }
  EXPECT_GT(arrived_steps, 0) << "the agents never all stood on their goals together";
}

TEST(Pibt, NeverEntersAKnownObstacleOrABlockedCell) {
  const GridShape shape(5, 1, 1);
  Pibt pibt(shape, {{0, 0, 0}}, {{4, 0, 0}}, 1);
  pibt.add_static_obstacle({2, 0, 0});
  std::vector<Cell> at{{0, 0, 0}};
  pibt.set_positions(at, {true});
  EXPECT_EQ(pibt.step()[0], (Cell{0, 0, 0}));  // the only way is walled: it waits
  Pibt open(shape, {{0, 0, 0}}, {{4, 0, 0}}, 1);
  open.set_blocked_this_tick({{1, 0, 0}});
  open.set_positions(at, {true});
  EXPECT_EQ(open.step()[0], (Cell{0, 0, 0}));
  open.set_blocked_this_tick({});
  EXPECT_EQ(open.step()[0], (Cell{1, 0, 0}));
}

}  // namespace
}  // namespace swarmgrid::baselines
