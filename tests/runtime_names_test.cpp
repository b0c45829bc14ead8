// Event names bounded at the ingest: the CEP stage refuses (and counts) a name its stream never
// registered instead of sizing its per-name state for it; the Swarm registers each drone's name as the
// drone is added; the World gives a departed bird's name to a new one once no window can hold it, so that
// a lifelong run's names stay bounded.

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <vector>

#include "swarmgrid/cep/stage.hpp"
#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/swarm.hpp"
#include "swarmgrid/runtime/world.hpp"

namespace swarmgrid::runtime {
namespace {

TEST(Names, AStageRefusesANameItsStreamNeverRegisteredAndCountsIt) {
  cep::StageConfig config{cep::Zone{8, 8, 8, 0, 0, 0}, 50, 64};
  config.name_limit = {4, 4, 4};
  cep::CepStage stage(config);
  const cep::Event events[] = {cep::Event::of(cep::DroneLocEvent{3, 1, 1, 1, 0}, 0), cep::Event::of(cep::DroneLocEvent{4, 2, 2, 2, 0}, 0),
                               cep::Event::of(cep::MObsEvent{0xFFFFFFFFu, 3, 3, 3, 0}, 0)};
  stage.process_tick(0, events);
  EXPECT_EQ(stage.counters().admitted, 1u);
  EXPECT_EQ(stage.counters().unknown_names, 2u);
  EXPECT_EQ(stage.counters().rejected_of[static_cast<std::size_t>(cep::StreamType::MObsEvent)], 1u);
  stage.set_name_limit(cep::StreamType::DroneLocEvent, 5);  // drone 4 registered
  const cep::Event later[] = {cep::Event::of(cep::DroneLocEvent{4, 2, 2, 2, 0}, 1)};
  stage.process_tick(1, later);
  EXPECT_EQ(stage.counters().admitted, 2u);
  EXPECT_EQ(stage.counters().unknown_names, 2u);
}

TEST(Names, ASwarmAdmitsTheNamesOfItsDronesAndNoOther) {
  SwarmConfig config;
  config.x = config.y = config.z = 8;
  Swarm swarm(config);
  (void)swarm.add_drone({1, 1, 1}, {6, 6, 6});
  (void)swarm.add_drone({2, 1, 1}, {6, 5, 6});
  auto producer = swarm.events().make_producer();
  for (const cep::NameId name : {0u, 1u, 2u, 0xFFFFFFFFu}) {
    ASSERT_TRUE(producer.push(cep::Event::of(cep::DroneLocEvent{name, 1, 1, 1, 0}, 0)));
  }
  (void)swarm.decide(0);
  swarm.moved();
  EXPECT_EQ(swarm.counters().unknown_names, 2u);  // names 2 and 2^32 - 1: no such drone
}

TEST(Names, ADepartedBirdsNameIsReusedOnlyAfterAnHourAndNamesStayBounded) {
  Scenario s;
  s.x = s.y = s.z = 4;
  s.tick_ms = 1000;  // an hour is 3,600 ticks
  s.starts = {{0, 0, 0}};
  s.destinations = {{3, 3, 3}};
  s.birds.count = 6;
  s.birds.move_every = 1;
  World world(s);
  const std::uint32_t quarantine = 3600;
  std::map<std::uint32_t, std::uint32_t> left_at;  // a name no longer flying: the tick it left
  std::set<std::uint32_t> flying;
  for (const Bird& b : world.birds()) flying.insert(b.name);
  std::uint32_t largest = 0, reused = 0;
  std::vector<std::uint32_t> departures;  // the ticks birds left at, in order
  for (std::uint32_t tick = 1; tick <= 20000; ++tick) {
    world.step_birds(tick);
    std::set<std::uint32_t> now;
    for (const Bird& b : world.birds()) {
      ASSERT_TRUE(now.insert(b.name).second) << "two birds named " << b.name << " at tick " << tick;
      largest = std::max(largest, b.name);
      if (!flying.contains(b.name) && left_at.contains(b.name)) {
        EXPECT_GE(tick - left_at[b.name], quarantine) << "bird name " << b.name << " reused at tick " << tick;
        ++reused;
      }
    }
    for (const std::uint32_t name : flying) {
      if (!now.contains(name)) {
        left_at[name] = tick;
        departures.push_back(tick);
      }
    }
    flying = std::move(now);
  }
  EXPECT_GT(reused, 0u);
  // A name is new only when every departed one is still in quarantine: the names stay below the birds
  // plus the most departures within one quarantine.
  std::size_t most = 0;
  for (std::size_t i = 0, j = 0; j < departures.size(); ++j) {
    while (departures[j] - departures[i] >= quarantine) ++i;
    most = std::max(most, j - i + 1);
  }
  EXPECT_LT(largest, 6u + most) << most << " departures within an hour at most, " << departures.size() << " in all";
  EXPECT_LT(6u + most, departures.size());  // the bound is below one name per departure
}

}  // namespace
}  // namespace swarmgrid::runtime
