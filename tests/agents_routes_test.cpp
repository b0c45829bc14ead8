// The guided step's parts (agents/): the distance field's repair is exact (it equals a fresh search after
// every batch of new obstacles, on random maps with a seed), route fields are shared per destination and
// bounded by their budget, the give-way mailbox keeps the highest fresh request, and the guided navigator
// steers around what is known and gives way to a drone that outranks it.

#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <vector>

#include "swarmgrid/agents/distance_field.hpp"
#include "swarmgrid/agents/give_way.hpp"
#include "swarmgrid/agents/navigator.hpp"
#include "swarmgrid/agents/route_fields.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::agents {
namespace {

using lockgrid::Cell;
using lockgrid::CellIndex;
using lockgrid::GridShape;

TEST(DistanceField, TheRepairEqualsAFreshSearchAfterEveryBatchOfObstacles) {
  const std::uint64_t seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int round = 0; round < 20; ++round) {
    const GridShape shape(static_cast<std::uint32_t>(3 + rng() % 12), static_cast<std::uint32_t>(3 + rng() % 12), static_cast<std::uint32_t>(1 + rng() % 5));
    KnownMap known(shape);
    const auto cells = static_cast<CellIndex>(shape.cell_count());
    const CellIndex destination = static_cast<CellIndex>(rng() % cells);
    DistanceField repaired(known, destination);
    std::size_t changed_total = 0;
    // Up to 60% of the cells blocked, in batches of 1 to 8 (the destination among them, at the end,
    // sometimes): the repair must match a fresh search after each batch, unreachable cells included.
    for (std::size_t batch = 0; known.count() < cells * 6 / 10; ++batch) {
      std::vector<CellIndex> fresh;
      for (std::uint64_t k = 1 + rng() % 8; k > 0; --k) {
        const CellIndex c = static_cast<CellIndex>(rng() % cells);
        if (c == destination && known.count() < cells / 2) continue;
        if (known.add(c)) fresh.push_back(c);
      }
      changed_total += repaired.block(known, fresh);
      const DistanceField searched(known, destination);
      for (CellIndex c = 0; c < cells; ++c) {
        ASSERT_EQ(repaired.at(c), searched.at(c)) << "round " << round << " batch " << batch << " cell " << lockgrid::to_string(shape.cell_of(c))
                                                  << " of " << shape.to_string();
      }
    }
    EXPECT_GT(changed_total, 0u);
  }
}

TEST(DistanceField, AnObstacleOnNoShortestPathChangesNothingButItself) {
  const GridShape shape(5, 5, 1);
  KnownMap known(shape);
  DistanceField f(known, shape.index_of({0, 0, 0}));
  EXPECT_EQ(f.at(shape.index_of({4, 4, 0})), 8u);
  // (4,4) is a corner: nothing's shortest path passes through it.
  known.add(shape.index_of({4, 4, 0}));
  const CellIndex corner[] = {shape.index_of({4, 4, 0})};
  EXPECT_EQ(f.block(known, corner), 1u);
  EXPECT_EQ(f.at(shape.index_of({4, 4, 0})), DistanceField::kUnreachable);
  EXPECT_EQ(f.at(shape.index_of({4, 3, 0})), 7u);
  // A wall at x = 1 with one gap at y = 4: (2,0) is now 2 + 4 + 4 = 10 moves away, not 2.
  std::vector<CellIndex> wall;
  for (int y = 0; y < 4; ++y) {
    known.add(shape.index_of({1, y, 0}));
    wall.push_back(shape.index_of({1, y, 0}));
  }
  EXPECT_GT(f.block(known, wall), wall.size());
  EXPECT_EQ(f.at(shape.index_of({2, 0, 0})), 10u);
  EXPECT_EQ(f.at(shape.index_of({0, 3, 0})), 3u);  // this side of the wall: unchanged
}

TEST(RouteFields, OneFieldPerDestinationFreedWithItsLastDroneAndBoundedByTheBudget) {
  const GridShape shape(10, 10, 2);  // 200 cells: 800 bytes a field
  KnownMap known(shape);
  RouteFields fields(known, 2 * 800);
  const std::uint32_t a = fields.acquire(5);
  EXPECT_EQ(fields.acquire(5), a) << "a destination shared by two drones shares its field";
  const std::uint32_t b = fields.acquire(7);
  EXPECT_NE(b, a);
  EXPECT_EQ(fields.acquire(9), RouteFields::kNoField) << "a third field would exceed the budget";
  EXPECT_EQ(fields.counts().refused, 1u);
  EXPECT_EQ(fields.bytes(), 1600u);
  fields.release(b);
  EXPECT_EQ(fields.field(b), nullptr);
  EXPECT_NE(fields.acquire(9), RouteFields::kNoField) << "the freed field's bytes are available again";
  fields.release(a);
  ASSERT_NE(fields.field(a), nullptr) << "one drone still flies to destination 5";
  // The tick's repair reaches every live field.
  known.add(6);
  const CellIndex fresh[] = {6};
  fields.prepare(fresh);
  for (std::size_t i = 0; i < fields.size(); ++i) fields.update_one(i);
  fields.finish();
  EXPECT_EQ(fields.field(a)->at(6), DistanceField::kUnreachable);
  EXPECT_EQ(fields.counts().obstacles, 1u);
  EXPECT_GT(fields.counts().repaired_cells, 0u);
}

TEST(GiveWay, TheMailboxKeepsTheHighestFreshRequestUntilTaken) {
  GiveWay way(3);
  EXPECT_FALSE(way.take(0, 10).has_value());
  way.ask(0, 50, 10, 1);
  way.ask(0, 70, 10, 3);
  way.ask(0, 60, 10, 4);  // lower than the one waiting: kept out
  const auto highest = way.take(0, 10);
  ASSERT_TRUE(highest.has_value());
  EXPECT_EQ(highest->priority, 70u);
  EXPECT_EQ(highest->face, 3u) << "the request says where its asker is";
  EXPECT_FALSE(way.take(0, 10).has_value()) << "a take empties the mailbox";
  way.ask(1, 40, 10, 0);
  EXPECT_EQ(way.take(1, 11)->priority, 40u) << "a request of the tick before is still fresh";
  way.ask(1, 40, 10, 0);
  EXPECT_FALSE(way.take(1, 12).has_value()) << "two ticks later it is not";
  way.ask(2, 90, 10, 5);
  way.ask(2, 20, 12, 2);  // the stale 90 does not keep out a fresh request
  EXPECT_EQ(way.take(2, 12)->priority, 20u);
  way.publish(2, 33);
  EXPECT_EQ(way.priority(2), 33u);
}

struct GuidedFixture {
  GridShape shape{7, 7, 1};
  lockgrid::LockGrid locks{shape};
  KnownMap known{shape};
  RouteFields fields{known, 1u << 20};
  GiveWay way{4};
  Guidance guidance{&known, &fields, &way};
  NavigationParams params;
  Navigator nav{params, locks, &guidance};
  lockgrid::HeldTally tally;

  DroneState drone(lockgrid::DroneId id, Cell at, Cell to) {
    DroneState d;
    d.id = id;
    d.name = id;
    d.position = at;
    d.destination = to;
    d.key = hash_words(1, id);
    d.field = fields.acquire(shape.index_of(to));
    EXPECT_TRUE(nav.take_off(d, tally));
    return d;
  }
  void learn(std::vector<Cell> cells) {
    std::vector<CellIndex> fresh;
    for (const Cell& c : cells) {
      if (known.add(shape.index_of(c))) fresh.push_back(shape.index_of(c));
      (void)locks.mark_static_obstacle(shape.index_of(c), tally);
    }
    fields.prepare(fresh);
    for (std::size_t i = 0; i < fields.size(); ++i) fields.update_one(i);
    fields.finish();
  }
};

// A wall at x = 3 from y = 0 to y = 5, its gap at y = 6: the Manhattan greedy step from (1,0) toward
// (5,0) would head for the wall; the guided one heads for the gap and flies the shortest known route.
TEST(GuidedNavigator, SteersByTheDistanceOverTheKnownObstaclesAndFliesTheShortestRoute) {
  GuidedFixture f;
  std::vector<Cell> wall;
  for (int y = 0; y <= 5; ++y) wall.push_back({3, y, 0});
  f.learn(wall);
  DroneState d = f.drone(0, {1, 0, 0}, {5, 0, 0});
  EXPECT_EQ(f.nav.to_go(d, d.position), 2u + 6 + 6 + 2);
  std::uint64_t tick = 0;
  for (; tick < 40 && d.position != d.destination; ++tick) {
    const StepResult r = f.nav.step(d, nullptr, tick, f.tally);
    ASSERT_EQ(r.action, Action::move) << "tick " << tick;
    f.nav.complete_move(d, f.tally);
  }
  EXPECT_EQ(d.position, d.destination);
  EXPECT_EQ(d.moves, 16u) << "the shortest route around the wall";
}

// Drone 1 sits at its destination (3,3), on drone 0's only way along a corridor y = 3 (walls above and
// below): drone 0 asks it to move, it gives way (the one cell free beside it), drone 0 passes, and drone 1
// comes back.
TEST(GuidedNavigator, ADroneAtItsDestinationGivesWayToOneThatOutranksItAndComesBack) {
  GuidedFixture f;
  std::vector<Cell> walls;
  for (int x = 0; x < 7; ++x) {
    for (int y : {0, 1, 2, 4, 5, 6}) {
      if (!(x == 3 && y == 4)) walls.push_back({x, y, 0});  // (3,4): a niche beside drone 1
    }
  }
  f.learn(walls);
  DroneState a = f.drone(0, {0, 3, 0}, {6, 3, 0});
  DroneState b = f.drone(1, {3, 3, 0}, {3, 3, 0});
  bool b_gave_way = false;
  for (std::uint64_t tick = 0; tick < 40 && !(a.position == a.destination && b.position == b.destination); ++tick) {
    const StepResult ra = f.nav.step(a, nullptr, tick, f.tally);
    const StepResult rb = f.nav.step(b, nullptr, tick, f.tally);
    if (rb.action == Action::move && b.next == Cell{3, 4, 0}) b_gave_way = true;
    if (ra.action == Action::move) f.nav.complete_move(a, f.tally);
    if (rb.action == Action::move) f.nav.complete_move(b, f.tally);
  }
  EXPECT_TRUE(b_gave_way);
  EXPECT_EQ(a.position, a.destination);
  EXPECT_EQ(b.position, b.destination) << "the drone that gave way flew back";
}

}  // namespace
}  // namespace swarmgrid::agents
