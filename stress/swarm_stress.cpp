// Stress: the whole Swarm in concurrent mode, through the tick loop, on the lifelong scale workload:
// 10^4 drones in a release build, fewer under the sanitizers (SWARMGRID_STRESS_SCALE), on 2 and 4
// workers. The auditor checks the lock table every tick (check_locks: each drone holds its own cell, no
// cell is held by a drone elsewhere, no obstacle is marked where there is none) and counts every
// collision from ground truth. It fails if no two tile tasks ever ran at the same time: it cannot pass on
// a serial schedule. Under ThreadSanitizer this is the race check of every parallel phase (sensing, the
// actors, the detections' sweep).

#include <gtest/gtest.h>

#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/scale_workload.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::runtime {
namespace {

void fly_concurrently(unsigned threads) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  const std::size_t drones = swarmgrid::testing::scaled(10000, 600);
  const auto ticks = static_cast<std::uint32_t>(swarmgrid::testing::scaled(60, 15));
  const Scenario s = scale_workload(drones, seed, ticks);
  RunConfig c;
  c.mode = RunMode::concurrent;
  c.threads = threads;
  c.tiles = 4 * threads;  // explicit: the small zones of a sanitizer run would default to one tile
  const RunMetrics m = approaches::run_approach("proposed", s, c);
  EXPECT_EQ(m.ticks, ticks);
  EXPECT_EQ(m.lock_violations, 0u);
  EXPECT_EQ(m.u2uc, 0u) << "drone-drone collisions under real concurrency";
  EXPECT_GE(m.tile_concurrency, 2u) << "no two tiles ever ran at the same time";
  std::printf("[ stats    ] %zu drones, %u ticks, %u workers: NC %llu (U2UC %llu, SOC %llu, MOC %llu), at most %u tiles at once\n",
              drones, ticks, threads, static_cast<unsigned long long>(m.nc), static_cast<unsigned long long>(m.u2uc),
              static_cast<unsigned long long>(m.soc), static_cast<unsigned long long>(m.moc), m.tile_concurrency);
}

TEST(SwarmStress, TwoWorkersKeepTheLockInvariantsEveryTick) { fly_concurrently(2); }
TEST(SwarmStress, FourWorkersKeepTheLockInvariantsEveryTick) { fly_concurrently(4); }

}  // namespace
}  // namespace swarmgrid::runtime
