// Each decision of the navigation policy (agents/navigator.hpp): greedy step, redirect, hazards (rules 1-3),
// hover, the two backtrack triggers, Algorithm 3's step away, evading a bird, and the lock protocol's
// detected error.

#include <gtest/gtest.h>

#include "swarmgrid/agents/navigator.hpp"

namespace swarmgrid::agents {
namespace {

using lockgrid::GridShape;
using lockgrid::LockGrid;

struct Fixture {
  GridShape shape{6, 6, 6};
  LockGrid locks{shape};
  NavigationParams params;
  cep::CepStage stage{cep::StageConfig{{6, 6, 6}, 50, 1024}};
  cep::PredictionSinks sinks{stage, nullptr};
  cep::Tick tick = 0;
  lockgrid::HeldTally tally;  // the navigator's lock-table successes (unchecked here)

  DroneState drone(DroneId id, Cell at, Cell to, std::uint64_t seed = 1) {
    DroneState d;
    d.id = id;
    d.name = id;
    d.position = at;
    d.destination = to;
    d.key = agents::hash_words(seed, id);
    return d;
  }
  // Publishes the hazards of one tick in which these events were sensed.
  std::shared_ptr<const cep::HazardSnapshot> sense(std::vector<cep::Event> events) {
    for (auto& e : events) e.tick = tick;
    stage.process_tick(tick++, events);
    sinks.publish();
    return sinks.current();
  }
  cep::Event at(const DroneState& d) { return cep::Event::of(cep::DroneLocEvent{d.name, d.position.x, d.position.y, d.position.z, 0}, 0); }
};

TEST(Navigator, GreedyStepReducesTheDistance) {
  Fixture f;
  Navigator nav(f.params, f.locks);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    DroneState d = f.drone(0, {0, 0, 0}, {2, 3, 0}, seed);
    ASSERT_TRUE(nav.take_off(d, f.tally));
    const StepResult r = nav.step(d, nullptr, f.tick, f.tally);
    ASSERT_EQ(r.action, Action::move);
    EXPECT_EQ(r.reason, Reason::greedy);
    EXPECT_EQ(manhattan(d.next, d.destination), 4u);
    EXPECT_TRUE(f.locks.owner(f.shape.index_of(d.next)).is(0));  // holds current and next
    EXPECT_TRUE(f.locks.owner(f.shape.index_of(d.position)).is(0));
    nav.complete_move(d, f.tally);
    EXPECT_TRUE(f.locks.owner(f.shape.index_of({0, 0, 0})).is_free());
    f.locks.reset();
  }
}

TEST(Navigator, RedirectsToAnotherAxisWhenTheGreedyCellIsHeld) {
  Fixture f;
  Navigator nav(f.params, f.locks);
  DroneState d = f.drone(0, {0, 2, 2}, {3, 2, 2});
  ASSERT_TRUE(nav.take_off(d, f.tally));
  ASSERT_TRUE(f.locks.try_acquire(f.shape.index_of({1, 2, 2}), 9).acquired);  // another drone's cell
  const StepResult r = nav.step(d, nullptr, f.tick, f.tally);
  ASSERT_EQ(r.action, Action::move);
  EXPECT_EQ(r.reason, Reason::redirect);
  EXPECT_EQ(d.next.x, 0);  // sideways, on y or z
  EXPECT_EQ(manhattan(d.next, d.destination), 4u);
}

TEST(Navigator, Rule2HazardIsNeverChosenAndIsMarkedInTheLockTable) {
  Fixture f;
  Navigator nav(f.params, f.locks);
  DroneState d = f.drone(0, {2, 2, 2}, {2, 2, 5});
  ASSERT_TRUE(nav.take_off(d, f.tally));
  const auto hazards = f.sense({cep::Event::of(cep::SObsEvent{0, 2, 2, 3}, 0), f.at(d)});
  for (int i = 0; i < 10; ++i) {
    const StepResult r = nav.step(d, hazards.get(), static_cast<std::uint64_t>(i), f.tally);
    ASSERT_EQ(r.action, Action::move);
    EXPECT_NE(d.next, (Cell{2, 2, 3}));
    EXPECT_EQ(r.reason, Reason::redirect);  // the only greedy cell is the obstacle
    (void)f.locks.release(f.shape.index_of(d.next), 0);
    d.moving = false;
  }
  EXPECT_TRUE(f.locks.owner(f.shape.index_of({2, 2, 3})).is_obstacle());  // detected, so now a permanent holder
}

TEST(Navigator, Rule1AvoidsTheNearDronesCell) {
  Fixture f;
  Navigator nav(f.params, f.locks);
  DroneState a = f.drone(0, {1, 1, 1}, {3, 1, 1});
  DroneState b = f.drone(1, {2, 1, 1}, {5, 5, 5});
  ASSERT_TRUE(nav.take_off(a, f.tally));
  const auto hazards = f.sense({f.at(a), f.at(b)});  // b is not even in the lock table: the hazard alone
  const StepResult r = nav.step(a, hazards.get(), f.tick, f.tally);
  ASSERT_EQ(r.action, Action::move);
  EXPECT_NE(a.next, (Cell{2, 1, 1}));
}

TEST(Navigator, HoversWhenBoxedInAndBacktracksAfterHoverPatience) {
  Fixture f;
  f.params.hover_patience = 3;
  Navigator nav(f.params, f.locks);
  DroneState d = f.drone(0, {2, 2, 2}, {5, 2, 2});
  ASSERT_TRUE(nav.take_off(d, f.tally));
  for (const Cell& s : lockgrid::kFaceSteps) {
    ASSERT_TRUE(f.locks.try_acquire(f.shape.index_of({2 + s.x, 2 + s.y, 2 + s.z}), 7).acquired);
  }
  for (std::uint32_t i = 1; i <= 3; ++i) {
    EXPECT_EQ(nav.step(d, nullptr, f.tick, f.tally).action, Action::hover);
    EXPECT_EQ(d.hovers, i);
  }
  EXPECT_EQ(d.mode, Mode::backtracking);
  EXPECT_EQ(d.backtrack_episodes, 1u);
  // Free the way back: Algorithm 3 moves away from the destination, on a random axis.
  f.locks.clear_drones();
  ASSERT_TRUE(nav.take_off(d, f.tally));
  bool moved = false;
  for (int i = 0; i < 6 && !moved; ++i) {
    const StepResult r = nav.step(d, nullptr, static_cast<std::uint64_t>(i), f.tally);
    if (r.action == Action::move) {
      moved = true;
      EXPECT_EQ(r.reason, Reason::backtrack);
      EXPECT_EQ(manhattan(d.next, d.destination), 4u);  // one cell further than before
    }
  }
  EXPECT_TRUE(moved);
}

TEST(Navigator, WanderingWithoutProgressTriggersBacktracking) {
  Fixture f;
  f.params.wander_limit = 4;
  Navigator nav(f.params, f.locks);
  DroneState d = f.drone(0, {0, 0, 0}, {5, 5, 5});
  ASSERT_TRUE(nav.take_off(d, f.tally));
  d.best_distance = 1;  // it has been closer than it will get now
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(nav.step(d, nullptr, static_cast<std::uint64_t>(i), f.tally).action, Action::move);
    nav.complete_move(d, f.tally);
  }
  EXPECT_EQ(d.mode, Mode::backtracking);
  EXPECT_EQ(d.backtrack_episodes, 1u);
}

TEST(Navigator, BacktrackingEndsAfterItsStepsOrAttempts) {
  Fixture f;
  f.params.backtrack_steps = 2;
  f.params.backtrack_attempts = 5;
  Navigator nav(f.params, f.locks);
  DroneState d = f.drone(0, {3, 3, 3}, {5, 3, 3});
  ASSERT_TRUE(nav.take_off(d, f.tally));
  d.mode = Mode::backtracking;
  int steps = 0;
  while (d.mode == Mode::backtracking && steps < 10) {
    if (nav.step(d, nullptr, static_cast<std::uint64_t>(steps), f.tally).action == Action::move) nav.complete_move(d, f.tally);
    ++steps;
  }
  EXPECT_EQ(d.mode, Mode::flying);
  EXPECT_LE(steps, 5);
}

TEST(Navigator, EvadesABirdThatCanEnterItsCellEvenAtItsDestination) {
  Fixture f;
  Navigator nav(f.params, f.locks);
  DroneState d = f.drone(0, {2, 2, 2}, {2, 2, 2});
  ASSERT_TRUE(nav.take_off(d, f.tally));
  EXPECT_EQ(nav.step(d, nullptr, f.tick, f.tally).action, Action::arrived);
  const auto hazards = f.sense({cep::Event::of(cep::MObsEvent{0, 2, 2, 3, 0}, 0), f.at(d)});
  const StepResult r = nav.step(d, hazards.get(), f.tick, f.tally);
  ASSERT_EQ(r.action, Action::move);
  EXPECT_EQ(r.reason, Reason::evade);
  EXPECT_FALSE(hazards->avoid(0, {d.next.x, d.next.y, d.next.z}));  // out of the bird's reach
}

TEST(Navigator, ReleasingACellTheDroneDoesNotHoldIsAProtocolError) {
  Fixture f;
  Navigator nav(f.params, f.locks);
  DroneState d = f.drone(0, {0, 0, 0}, {3, 0, 0});
  ASSERT_TRUE(nav.take_off(d, f.tally));
  ASSERT_EQ(nav.step(d, nullptr, f.tick, f.tally).action, Action::move);
  ASSERT_EQ(f.locks.release(f.shape.index_of({0, 0, 0}), 0), lockgrid::ReleaseResult::released);  // corrupt it
  EXPECT_THROW(nav.complete_move(d, f.tally), lockgrid::ProtocolError);
}

}  // namespace
}  // namespace swarmgrid::agents
