// The prediction sinks apply Algorithm 1's rules 1-3 to the matches of the paper's queries and publish,
// per drone, the cells it must not choose next.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <tuple>

#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::cep {
namespace {

Event drone(NameId n, Tick t, int x, int y, int z) { return Event::of(DroneLocEvent{n, x, y, z, 50 * t}, t); }

class FixedIntents : public IntentSource {
 public:
  std::map<NameId, CellXYZ> next;
  std::optional<CellXYZ> desired_next(NameId d) const override {
    if (auto it = next.find(d); it != next.end()) return it->second;
    return std::nullopt;
  }
};

struct Fixture {
  CepStage stage{StageConfig{{10, 10, 10}, 50, 1024}};
  FixedIntents intents;
  PredictionSinks sinks{stage, &intents};
  void tick(Tick t, std::vector<Event> events) {
    stage.process_tick(t, events);
    sinks.publish();
  }
};

TEST(Prediction, Rule1AvoidsTheNearDronesCurrentAndDesiredNextLocation) {
  Fixture f;
  f.intents.next[1] = {5, 6, 5};
  f.intents.next[0] = {4, 5, 5};
  f.tick(0, {drone(0, 0, 5, 5, 5), drone(1, 0, 6, 5, 5), drone(2, 0, 9, 9, 9)});
  const auto s = f.sinks.current();
  EXPECT_EQ(s->tick(), 0u);
  EXPECT_TRUE(s->avoid(0, {6, 5, 5}));   // l_j: where drone 1 is
  EXPECT_TRUE(s->avoid(0, {5, 6, 5}));   // l_n: where drone 1 wants to go
  EXPECT_FALSE(s->avoid(0, {5, 5, 6}));  // a free neighbour
  EXPECT_TRUE(s->avoid(1, {5, 5, 5}));
  EXPECT_TRUE(s->avoid(1, {4, 5, 5}));
  EXPECT_TRUE(s->for_drone(2).empty());  // far from everyone
  EXPECT_EQ(f.sinks.last_counts().drone_pairs, 2u);  // both orientations
}

TEST(Prediction, Rule1UsesTheLatestReportOfTheOtherDrone) {
  Fixture f;
  f.tick(0, {drone(0, 0, 0, 0, 0), drone(1, 0, 1, 0, 0)});
  f.tick(1, {drone(0, 1, 0, 0, 0), drone(1, 1, 2, 0, 0)});
  const auto s = f.sinks.current();
  EXPECT_TRUE(s->avoid(0, {2, 0, 0}));
  EXPECT_FALSE(s->avoid(0, {1, 0, 0}));  // where drone 1 was a tick ago: no longer a hazard
}

TEST(Prediction, Rule2AvoidsADetectedStaticObstacleNextToTheDrone) {
  Fixture f;
  f.tick(0, {Event::of(SObsEvent{7, 3, 3, 3}, 0), Event::of(SObsEvent{8, 5, 5, 5}, 0)});
  f.tick(1, {drone(0, 1, 3, 3, 4)});
  const auto s = f.sinks.current();
  EXPECT_TRUE(s->avoid(0, {3, 3, 3}));
  EXPECT_FALSE(s->avoid(0, {5, 5, 5}));
  ASSERT_EQ(s->for_drone(0).size(), 1u);
  EXPECT_EQ(s->for_drone(0)[0].kind, HazardKind::static_obstacle);
  EXPECT_EQ(s->for_drone(0)[0].entity, 7u);
}

TEST(Prediction, Rule3AvoidsTheMovingObstacleAndEveryCellItCanReachNext) {
  Fixture f;
  f.tick(0, {Event::of(MObsEvent{4, 5, 5, 5, 0}, 0), drone(0, 0, 5, 5, 7)});
  const auto s = f.sinks.current();
  EXPECT_TRUE(s->avoid(0, {5, 5, 5}));
  for (CellXYZ c : {CellXYZ{4, 5, 5}, CellXYZ{6, 5, 5}, CellXYZ{5, 4, 5}, CellXYZ{5, 6, 5}, CellXYZ{5, 5, 4}, CellXYZ{5, 5, 6}}) {
    EXPECT_TRUE(s->avoid(0, c)) << c.x << "," << c.y << "," << c.z;
  }
  EXPECT_FALSE(s->avoid(0, {5, 5, 7}));  // its own cell is not a hazard
  EXPECT_EQ(s->for_drone(0).size(), 7u);
}

TEST(Prediction, ASnapshotNeverChangesOncePublished) {
  Fixture f;
  f.tick(0, {drone(0, 0, 0, 0, 0), drone(1, 0, 1, 0, 0)});
  const auto first = f.sinks.current();
  const auto before = first->size();
  f.tick(1, {drone(0, 1, 9, 9, 9), drone(1, 1, 0, 9, 0)});
  EXPECT_EQ(first->size(), before);
  EXPECT_TRUE(first->avoid(0, {1, 0, 0}));
  EXPECT_NE(f.sinks.current().get(), first.get());
}


// publish() lists each drone's hazards in (kind, entity) order, one per entity and kind, each drone's current
// cell followed by its desired next one and each moving obstacle's by the six cells it can reach. The
// stage admits one report per entity a tick (a second one is counted as a duplicate and dropped), so the
// sinks never see a pair twice: here every drone and bird moves at random and some drones report twice.
TEST(Prediction, EachDronesHazardsAreOnePerEntityAndKindInKindAndEntityOrder) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  std::mt19937_64 rng(seed);
  Fixture f;
  constexpr NameId kDrones = 150, kBirds = 40;
  struct Pos {
    int x, y, z;
  };
  auto random_pos = [&] { return Pos{static_cast<int>(rng() % 10), static_cast<int>(rng() % 10), static_cast<int>(rng() % 10)}; };
  auto step = [&](Pos& p) {
    int* axis[3] = {&p.x, &p.y, &p.z};
    int& c = *axis[rng() % 3];
    c = std::clamp(c + (rng() % 2 ? 1 : -1), 0, 9);
  };
  std::vector<Pos> drones(kDrones), birds(kBirds);
  for (auto& p : drones) p = random_pos();
  for (auto& p : birds) p = random_pos();
  std::size_t busiest = 0;  // the most drone_current, static and moving hazards one drone had
  for (Tick t = 0; t < 25; ++t) {
    std::vector<Event> events;
    if (t == 0) {
      for (NameId o = 0; o < 20; ++o) {
        const Pos p = random_pos();
        events.push_back(Event::of(SObsEvent{o, p.x, p.y, p.z}, t));
      }
    }
    for (NameId d = 0; d < kDrones; ++d) {
      step(drones[d]);
      f.intents.next[d] = {drones[d].x, drones[d].y, std::min(drones[d].z + 1, 9)};
      events.push_back(drone(d, t, drones[d].x, drones[d].y, drones[d].z));
      if (d % 17 == 0) events.push_back(drone(d, t, drones[d].x, drones[d].y, drones[d].z));  // a duplicate report
    }
    for (NameId b = 0; b < kBirds; ++b) {
      step(birds[b]);
      events.push_back(Event::of(MObsEvent{b, birds[b].x, birds[b].y, birds[b].z, 50 * t}, t));
    }
    f.tick(t, events);
    const auto s = f.sinks.current();
    for (NameId d = 0; d < kDrones; ++d) {
      const auto hazards = s->for_drone(d);
      std::size_t primary = 0;
      std::tuple<int, NameId> last{-1, 0};
      for (std::size_t i = 0; i < hazards.size(); ++i) {
        const Hazard& h = hazards[i];
        ASSERT_TRUE(h.kind == HazardKind::drone_current || h.kind == HazardKind::static_obstacle || h.kind == HazardKind::moving_obstacle)
            << "tick " << t << ", drone " << d << ", hazard " << i << ": a follower without its entity";
        const std::tuple<int, NameId> key{static_cast<int>(h.kind), h.entity};
        ASSERT_LT(last, key) << "tick " << t << ", drone " << d << ", hazard " << i << ": out of order or twice";
        last = key;
        ++primary;
        if (h.kind == HazardKind::drone_current) {
          ASSERT_LT(i + 1, hazards.size());
          const Hazard& next = hazards[++i];
          EXPECT_EQ(next.kind, HazardKind::drone_next);
          EXPECT_EQ(next.entity, h.entity);
          EXPECT_EQ(next.cell, f.intents.next[h.entity]);
          EXPECT_EQ(h.cell, (CellXYZ{drones[h.entity].x, drones[h.entity].y, drones[h.entity].z}));  // where it is now
        } else if (h.kind == HazardKind::moving_obstacle) {
          ASSERT_LE(i + 6, hazards.size() - 1);
          for (int k = 0; k < 6; ++k) {
            const Hazard& reach = hazards[++i];
            EXPECT_EQ(reach.kind, HazardKind::moving_reach);
            EXPECT_EQ(reach.entity, h.entity);
          }
        }
      }
      busiest = std::max(busiest, primary);
    }
  }
  EXPECT_GE(busiest, 4u);  // the runs were long enough for their order to mean something
}

}  // namespace
}  // namespace swarmgrid::cep
