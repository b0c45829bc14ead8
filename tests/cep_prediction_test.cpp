// The prediction sinks apply Algorithm 1's rules 1-3 to the matches of the paper's queries and publish,
// per drone, the cells it must not choose next.

#include <gtest/gtest.h>

#include <map>

#include "swarmgrid/cep/prediction.hpp"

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

}  // namespace
}  // namespace swarmgrid::cep
