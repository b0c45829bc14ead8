// Heterogeneous speeds (Scenario::move_every, `--move-every`): each drone moves only on its own turns,
// the paper's experiments stay collision-free and complete at mixed speeds for both of the system's
// approaches, the scenario field is read and range-checked by name, and an approach that flies every drone
// at one speed is refused such a scenario.

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <vector>

#include "swarmgrid/agents/draws.hpp"
#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/pilot.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {
namespace {

TEST(Speeds, TurnsComeOnceEveryPeriodAtEachDronesOwnPhase) {
  for (std::uint64_t key : {0ull, 7ull, 0xDEADBEEFull}) {
    for (std::uint32_t period : {1u, 2u, 3u, 7u}) {
      std::uint32_t turns = 0, last = 0;
      bool first = true;
      for (std::uint32_t t = 0; t < 70 * period; ++t) {
        if (!agents::moves_at(key, period, t)) continue;
        if (!first) {
          EXPECT_EQ(t - last, period);
        }
        first = false;
        last = t;
        ++turns;
      }
      EXPECT_EQ(turns, 70u);
    }
  }
}

TEST(Speeds, MixedSpeedsFlyThePaperExperimentsCollisionFreeToCompletion) {
  for (const char* approach : {"proposed", "guided"}) {
    for (int e = 1; e <= 4; ++e) {
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        SCOPED_TRACE(std::string(approach) + " experiment " + std::to_string(e) + " seed " + std::to_string(seed) +
                     " (replay: swarmgrid run --move-every 1,2,3 --approach " + approach + ")");
        Scenario mixed = paper_experiment(e, seed);
        assign_move_every(mixed, {1, 2, 3});
        // Every move watched: a drone's cell changes only on its turns.
        RunConfig c;
        std::vector<Cell> before = mixed.starts;
        std::uint64_t moves = 0, off_turn = 0;
        c.on_tick = [&](std::uint32_t tick, const std::vector<Cell>& after) {
          for (std::size_t i = 0; i < after.size(); ++i) {
            if (after[i] == before[i]) continue;
            ++moves;
            if (!agents::moves_at(agents::hash_words(mixed.seed, i), mixed.move_every[i], tick)) ++off_turn;
          }
          before = after;
        };
        const RunMetrics m = approaches::run_approach(approach, mixed, c);
        EXPECT_EQ(m.nc, 0u);
        EXPECT_EQ(m.lock_violations, 0u);
        EXPECT_EQ(m.completion, 1.0);
        EXPECT_GT(moves, 0u);
        EXPECT_EQ(off_turn, 0u);
      }
    }
  }
}

TEST(Speeds, TheGeneratorGivesEachPeriodItsShareFromTheSeed) {
  Scenario s = paper_experiment(2, 5);
  assign_move_every(s, {1, 4});
  ASSERT_EQ(s.move_every.size(), s.starts.size());
  const auto slow = std::count(s.move_every.begin(), s.move_every.end(), 4u);
  EXPECT_GT(slow, static_cast<long>(s.starts.size() / 4));
  EXPECT_LT(slow, static_cast<long>(3 * s.starts.size() / 4));
  Scenario again = paper_experiment(2, 5);
  assign_move_every(again, {1, 4});
  EXPECT_EQ(again.move_every, s.move_every);
}

std::string load_error(const std::string& text) {
  std::istringstream in(text);
  try {
    (void)parse_scenario(in, "speeds.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Speeds, TheScenarioFieldIsReadAndCheckedByName) {
  const std::string head = R"({"zone": [6, 6, 3], "drones": [{"start": [0, 0, 0], "destination": [5, 5, 2]}, {"start": [5, 0, 0], "destination": [0, 5, 1])";
  std::istringstream in(head + R"(, "move_every": 3}]})");
  const Scenario s = parse_scenario(in, "speeds.json");
  EXPECT_EQ(s.move_every, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(load_error(head + R"(, "move_every": 0}]})"), "speeds.json: drones[1].move_every: must be from 1 to 1000 ticks");
  EXPECT_EQ(load_error(head + R"(, "move_every": -2}]})"), "speeds.json: drones[1].move_every: must be an integer from 0 to 4294967295");
  EXPECT_EQ(load_error(head + R"(, "speed": 2}]})"), "speeds.json: drones[1].speed: unknown field");
}

TEST(Speeds, AnApproachThatFliesOneSpeedIsRefusedNamingIt) {
  Scenario s = paper_experiment(1, 1);
  assign_move_every(s, {2});
  try {
    (void)approaches::run_approach("pibt", s, RunConfig{});
    FAIL() << "accepted";
  } catch (const NotTaken& e) {
    EXPECT_EQ(std::string(e.what()), "pibt: " + s.name + ": drones[].move_every: the approach flies every drone at one speed (proposed and guided take it)");
  }
}

}  // namespace
}  // namespace swarmgrid::runtime
