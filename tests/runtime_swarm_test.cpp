// The embedding API's contract (runtime/swarm.hpp, MISUSE): misuse is a std::logic_error naming the drone,
// thrown before any invariant breaks; positions read back reconcile a move that did not happen.

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "swarmgrid/runtime/swarm.hpp"

namespace swarmgrid::runtime {
namespace {

using lockgrid::Cell;

struct TwoDrones {
  Swarm swarm{[] {
    SwarmConfig c;
    c.x = 6;
    c.y = 6;
    c.z = 1;
    return c;
  }()};
  std::vector<Cell> at{{0, 0, 0}, {5, 5, 0}};
  TwoDrones() {
    swarm.add_drone(at[0], {5, 0, 0});
    swarm.add_drone(at[1], {0, 5, 0});
  }
  std::span<const Decision> decide(cep::Tick t) {
    auto p = swarm.events().make_producer();
    for (std::size_t d = 0; d < at.size(); ++d) {
      p.push(cep::Event::of(cep::DroneLocEvent{static_cast<cep::NameId>(d), at[d].x, at[d].y, at[d].z, 0}, t));
    }
    return swarm.decide(t);
  }
  lockgrid::Owner owner(const Cell& c) const { return swarm.locks().owner(swarm.locks().shape().index_of(c)); }
};

std::string logic_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SwarmApi, DecidingAgainBeforeMovedIsRefusedNamingTheDroneThatHoldsTwoCells) {
  TwoDrones f;
  const auto first = f.decide(0);
  ASSERT_EQ(first[0].kind, Decision::Kind::move);
  const Cell next = first[0].next;
  EXPECT_EQ(logic_error_of([&] { (void)f.decide(1); }),
            "Swarm::decide(1): the decisions of tick 0 were not confirmed with moved(): drone 0 still holds its next cell " +
                lockgrid::to_string(next) + " as well as (0,0,0)");
  f.swarm.moved();
  EXPECT_NO_THROW((void)f.decide(1));
}

TEST(SwarmApi, ADroneFoundAtItsPreviousCellKeepsItAndItsNextCellIsReleased) {
  TwoDrones f;
  const auto d = f.decide(0);
  ASSERT_EQ(d[0].kind, Decision::Kind::move);
  ASSERT_EQ(d[1].kind, Decision::Kind::move);
  const Cell next0 = d[0].next, next1 = d[1].next;
  // Drone 0 stalled (still at its start); drone 1 moved.
  const std::vector<Cell> now{f.at[0], next1};
  f.swarm.moved(now);
  EXPECT_EQ(f.swarm.stalls(), 1u);
  EXPECT_TRUE(f.owner(f.at[0]).is(0)) << "the stalled drone keeps the cell it is still in";
  EXPECT_TRUE(f.owner(next0).is_free()) << "and its next cell is released";
  EXPECT_TRUE(f.owner(next1).is(1));
  EXPECT_TRUE(f.owner(f.at[1]).is_free()) << "the drone that moved released the cell it left";
  EXPECT_EQ(f.swarm.drone(0).position, f.at[0]);
  EXPECT_EQ(f.swarm.drone(1).position, next1);
  const lockgrid::HeldTally held = f.swarm.held();
  EXPECT_EQ(held.drone_cells, 2);
}

TEST(SwarmApi, ADroneReportedNeitherAtItsNextNorAtItsPreviousCellIsRefusedAndNothingChanges) {
  TwoDrones f;
  const auto d = f.decide(0);
  ASSERT_EQ(d[0].kind, Decision::Kind::move);
  const Cell next0 = d[0].next, next1 = d[1].next;
  const std::vector<Cell> now{{3, 3, 0}, next1};
  EXPECT_EQ(logic_error_of([&] { f.swarm.moved(now); }),
            "Swarm::moved: drone 0 is reported at (3,3,0), neither its next cell " + lockgrid::to_string(next0) + " nor its cell (0,0,0)");
  EXPECT_TRUE(f.owner(f.at[0]).is(0));
  EXPECT_TRUE(f.owner(next0).is(0)) << "nothing was released";
  EXPECT_TRUE(f.owner(f.at[1]).is(1));
  EXPECT_EQ(logic_error_of([&] { f.swarm.moved(std::vector<Cell>{next0}); }), "Swarm::moved: 1 positions for 2 drones");
  EXPECT_EQ(logic_error_of([&] { f.swarm.remove_drone(7); }), "no drone 7");
  EXPECT_EQ(logic_error_of([&] { f.swarm.set_destination(2, {1, 1, 0}); }), "no drone 2");
}

// A static obstacle reported far from every drone joins the known map and holds its cell in the lock
// table at once (rule 2 alone would make it a hazard only for drones next to it), and stays there.
TEST(SwarmApi, AReportedObstacleIsKnownAndLockedWhereverTheDronesAre) {
  TwoDrones f;
  const Cell far{3, 2, 0};
  auto p = f.swarm.events().make_producer();
  p.push(cep::Event::of(cep::SObsEvent{7, far.x, far.y, far.z}, 0));
  for (cep::Tick t = 0; t < 5; ++t) {
    (void)f.decide(t);
    f.swarm.moved();
    for (std::size_t d = 0; d < f.at.size(); ++d) f.at[d] = f.swarm.drone(static_cast<lockgrid::DroneId>(d)).position;
    EXPECT_TRUE(f.swarm.known_obstacles().blocked(f.swarm.locks().shape().index_of(far))) << "tick " << t;
    EXPECT_TRUE(f.owner(far).is_obstacle()) << "tick " << t;
  }
  EXPECT_EQ(f.swarm.known_obstacles().count(), 1u);
}

}  // namespace
}  // namespace swarmgrid::runtime
