// Injected faults (runtime/faults.hpp), each with what must hold under it (docs/reliability.md): the plan
// read and refused by name; the events' faults doing what they say and nothing else; a sensed obstacle
// re-reported until it is known; and the paper's experiments flown by `proposed` under every fault, with
// U2UC = 0 and no lock violation throughout, and each fault's own property.

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/faults.hpp"
#include "swarmgrid/runtime/pilot.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/world.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::runtime {
namespace {

std::string parse_error(const std::string& spec) {
  try {
    (void)FaultPlan::parse(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(FaultPlan, ReadsKindsAndRatesAndRefusesWhatIsNotOneNamingIt) {
  const FaultPlan p = FaultPlan::parse("stall=0.25,drop-loc=1,noise=0");
  EXPECT_EQ(p[Fault::stall], 0.25);
  EXPECT_EQ(p[Fault::drop_loc], 1.0);
  EXPECT_EQ(p[Fault::noise], 0.0);
  EXPECT_TRUE(p.any());
  EXPECT_EQ(p.spec(), "drop-loc=1,stall=0.25");  // the table's order, rates as read
  EXPECT_EQ(FaultPlan::parse(p.spec()).rate, p.rate);
  EXPECT_FALSE(FaultPlan::parse("").any());
  EXPECT_EQ(parse_error("stall"), "'stall' is not KIND=RATE");
  EXPECT_EQ(parse_error("gust=0.1"),
            "unknown fault 'gust' (one of drop-loc, delay-loc, dup-loc, reorder, drop-sobs, drop-mobs, noise, stall, fail, slow-worker)");
  EXPECT_EQ(parse_error("stall=0.1,stall=0.2"), "'stall' given twice");
  EXPECT_EQ(parse_error("stall=1.5"), "stall's rate '1.5' is not a number in [0, 1]");
  EXPECT_EQ(parse_error("stall=-0.1"), "stall's rate '-0.1' is not a number in [0, 1]");
  EXPECT_EQ(parse_error("stall=nan"), "stall's rate 'nan' is not a number in [0, 1]");
  EXPECT_EQ(parse_error("stall=0.1x"), "stall's rate '0.1x' is not a number in [0, 1]");
}

TEST(FaultPlan, StrikesAtItsRateAsAPureFunctionOfSeedTickEntityAndFault) {
  const std::uint64_t seed = testing::test_seed();
  SCOPED_TRACE(testing::seed_note(seed));
  const FaultPlan p = FaultPlan::parse("stall=0.2,fail=0.2");
  std::uint64_t stalls = 0, both = 0;
  const std::uint64_t draws = 200000;
  for (std::uint64_t e = 0; e < draws; ++e) {
    const bool s = strikes(p, Fault::stall, seed, e / 100, e % 100);
    EXPECT_EQ(s, strikes(p, Fault::stall, seed, e / 100, e % 100));  // pure
    stalls += s ? 1u : 0u;
    both += s && strikes(p, Fault::fail, seed, e / 100, e % 100) ? 1u : 0u;
  }
  // Binomial(200000, 0.2): sd ~ 179; six of them either side.
  EXPECT_NEAR(static_cast<double>(stalls), 0.2 * draws, 1100);
  // Two faults draw independently: both strike at 0.04 (sd ~ 88).
  EXPECT_NEAR(static_cast<double>(both), 0.04 * draws, 550);
  EXPECT_FALSE(strikes(FaultPlan{}, Fault::stall, seed, 1, 1));
}

cep::Event loc(cep::NameId d, cep::Tick t) { return cep::Event::of(cep::DroneLocEvent{d, 1, 2, 3, 0}, t); }
cep::Event bird(cep::NameId b, cep::Tick t) { return cep::Event::of(cep::MObsEvent{b, 4, 5, 6, 0}, t); }
cep::Event obstacle(cep::NameId o, cep::Tick t) { return cep::Event::of(cep::SObsEvent{o, 7, 8, 9}, t); }

TEST(EventFaults, EachFaultLosesDelaysDuplicatesOrMovesOnlyItsOwnEvents) {
  const std::vector<cep::Event> tick0 = {loc(0, 0), loc(1, 0), obstacle(0, 0), bird(0, 0)};
  auto deliver = [&](const std::string& spec, std::uint32_t ticks) {
    EventFaults f(FaultPlan::parse(spec), 7);
    std::vector<std::vector<cep::Event>> out;
    for (std::uint32_t t = 0; t < ticks; ++t) {
      std::vector<cep::Event> events = tick0;
      for (cep::Event& e : events) e.tick = t;
      f.deliver(t, events);
      out.push_back(events);
    }
    return std::pair(out, f.counts());
  };
  const auto types = [](const std::vector<cep::Event>& v, cep::StreamType s) {
    return std::count_if(v.begin(), v.end(), [&](const cep::Event& e) { return e.type == s; });
  };
  {
    const auto [out, counts] = deliver("drop-loc=1", 1);
    EXPECT_EQ(types(out[0], cep::StreamType::DroneLocEvent), 0);
    EXPECT_EQ(out[0].size(), 2u);
    EXPECT_EQ(counts[Fault::drop_loc], 2u);
  }
  {
    const auto [out, counts] = deliver("drop-sobs=1,drop-mobs=1", 1);
    EXPECT_EQ(out[0].size(), 2u);
    EXPECT_EQ(types(out[0], cep::StreamType::DroneLocEvent), 2);
    EXPECT_EQ(counts.total(), 2u);
  }
  {
    const auto [out, counts] = deliver("dup-loc=1", 1);
    EXPECT_EQ(types(out[0], cep::StreamType::DroneLocEvent), 4);
    EXPECT_EQ(out[0].size(), 6u);
    EXPECT_EQ(counts[Fault::dup_loc], 2u);
  }
  {
    // Every location one or two ticks late, before the later tick's own events, its stamp unchanged.
    const auto [out, counts] = deliver("delay-loc=1", 4);
    EXPECT_EQ(types(out[0], cep::StreamType::DroneLocEvent), 0);
    for (std::uint32_t t = 1; t < 4; ++t) {
      for (std::size_t i = 0; i < out[t].size(); ++i) {
        const cep::Event& e = out[t][i];
        if (e.type != cep::StreamType::DroneLocEvent) continue;
        EXPECT_TRUE(e.tick + 1 == t || e.tick + 2 == t) << "stamped " << e.tick << ", delivered at " << t;
        EXPECT_EQ(out[t][0].type, cep::StreamType::DroneLocEvent);  // the late ones come first
      }
    }
    EXPECT_EQ(counts[Fault::delay_loc], 8u);
  }
  {
    // Everything one tick late, after the later tick's own events.
    const auto [out, counts] = deliver("reorder=1", 2);
    EXPECT_TRUE(out[0].empty());
    ASSERT_EQ(out[1].size(), 4u);
    for (const cep::Event& e : out[1]) EXPECT_EQ(e.tick, 0u);
    EXPECT_EQ(counts[Fault::reorder], 8u);
  }
  {
    // One coordinate one cell off, for locations and birds; obstacles untouched.
    const auto [out, counts] = deliver("noise=1", 1);
    ASSERT_EQ(out[0].size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
      const cep::Event &was = tick0[i], &now = out[0][i];
      const int off = std::abs(now.x - was.x) + std::abs(now.y - was.y) + std::abs(now.z - was.z);
      EXPECT_EQ(off, was.type == cep::StreamType::SObsEvent ? 0 : 1) << "event " << i;
    }
    EXPECT_EQ(counts[Fault::noise], 3u);
  }
}

TEST(World, ASensedObstacleIsReportedAgainEveryTickUntilItIsKnown) {
  Scenario s = paper_experiment(1, 1);
  s.birds.count = 0;
  s.static_obstacles = {Cell{5, 5, 5}};
  s.starts = {Cell{3, 5, 5}};
  s.destinations = {Cell{0, 0, 0}};
  World world(s);
  const std::vector<bool> flying{true};
  const auto reports = [&](std::uint32_t tick) {
    std::vector<cep::Event> out;
    world.sense(tick, s.starts, flying, true, out);
    return std::count_if(out.begin(), out.end(), [](const cep::Event& e) { return e.type == cep::StreamType::SObsEvent; });
  };
  EXPECT_EQ(reports(0), 1);
  EXPECT_EQ(reports(1), 1);  // not acknowledged: again (the drone's box was scanned; the report repeats anyway)
  world.acknowledge([](lockgrid::CellIndex) { return false; });
  EXPECT_EQ(reports(2), 1);
  world.acknowledge([](lockgrid::CellIndex) { return true; });
  EXPECT_EQ(world.unacknowledged(), 0u);
  EXPECT_EQ(reports(3), 0);
  EXPECT_EQ(world.reported_statics().size(), 1u);  // one obstacle, reported first once
}

// The paper's four experiments flown by `proposed` under `spec`, seeds 1..seeds, with `config`'s mode.
struct Flown {
  std::vector<RunMetrics> runs;
  std::uint64_t sum(std::uint64_t RunMetrics::*f) const {
    std::uint64_t n = 0;
    for (const RunMetrics& m : runs) n += m.*f;
    return n;
  }
};
Flown fly_paper(const std::string& spec, std::uint64_t seeds, RunConfig config = {}, const char* approach = "proposed") {
  config.faults = FaultPlan::parse(spec);
  Flown f;
  for (int e = 1; e <= 4; ++e) {
    for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
      SCOPED_TRACE("experiment " + std::to_string(e) + " seed " + std::to_string(seed) + " --fault " + spec);
      f.runs.push_back(approaches::run_approach(approach, paper_experiment(e, seed), config));
      const RunMetrics& m = f.runs.back();
      EXPECT_EQ(m.u2uc, 0u) << "replay: swarmgrid run --experiment " << e << " --seed " << seed << " --fault " << spec;
      EXPECT_EQ(m.lock_violations, 0u);
      EXPECT_EQ(m.soc_known, 0u);  // a known obstacle is in the lock table
      EXPECT_EQ(m.refused, 0u);
    }
  }
  return f;
}

std::uint64_t seeds() { return testing::scaled(5, 2); }

TEST(Faults, LostLateDuplicatedAndReorderedLocationsNeverBringTwoDronesTogether) {
  for (const char* spec : {"drop-loc=0.3", "delay-loc=0.3", "dup-loc=0.3", "reorder=0.3"}) {
    const Flown f = fly_paper(spec, seeds());
    std::uint64_t injected = 0;
    for (const RunMetrics& m : f.runs) injected += m.injected.total();
    EXPECT_GT(injected, 0u) << spec;
    // What was lost shows in the stage's counters: every duplicate refused as one, the late ones as late.
    if (std::string(spec).starts_with("dup")) {
      EXPECT_EQ(f.sum(&RunMetrics::duplicates), injected);
    }
    if (std::string(spec).starts_with("delay") || std::string(spec).starts_with("reorder")) {
      EXPECT_GT(f.sum(&RunMetrics::late), 0u) << spec;
    }
  }
}

TEST(Faults, LostObstacleReportsAreSentAgainSoThatFarFewerObstaclesAreHit) {
  // SOC = 0 needs every report before contact lost: at sensing range 2, two in a row for a drone heading
  // straight at the obstacle. Re-reporting until known leaves that; reporting once leaves every lost one.
  const Flown again = fly_paper("drop-sobs=0.3", seeds());
  RunConfig once;
  once.rereport = false;
  const Flown lost = fly_paper("drop-sobs=0.3", seeds(), once);
  EXPECT_LT(again.sum(&RunMetrics::soc) * 4, lost.sum(&RunMetrics::soc)) << "re-reported " << again.sum(&RunMetrics::soc)
                                                                         << ", reported once " << lost.sum(&RunMetrics::soc);
  // No fault, no obstacle collision, and re-reporting costs no event.
  const Flown clean = fly_paper("", seeds());
  RunConfig once_clean;
  once_clean.rereport = false;
  const Flown clean_once = fly_paper("", seeds(), once_clean);
  EXPECT_EQ(clean.sum(&RunMetrics::soc), 0u);
  EXPECT_EQ(clean.sum(&RunMetrics::events), clean_once.sum(&RunMetrics::events));
}

TEST(Faults, LostBirdReportsAndNoisyPositionsAreCountedAsCollisionsNotHidden) {
  // Measured, not held: every bird report lost leaves the drones blind to birds and MOC shows it.
  const Flown blind = fly_paper("drop-mobs=1", seeds());
  EXPECT_GT(blind.sum(&RunMetrics::moc), 0u);
  const Flown noisy = fly_paper("noise=0.3", seeds());
  std::uint64_t noise = 0;
  for (const RunMetrics& m : noisy.runs) noise += m.injected[Fault::noise];
  EXPECT_GT(noise, 0u);
  EXPECT_EQ(fly_paper("", seeds()).sum(&RunMetrics::moc), 0u);
}

TEST(Faults, StalledMovesKeepTheirCellsAndEveryDroneStillArrives) {
  for (const RunMode mode : {RunMode::deterministic, RunMode::concurrent}) {
    RunConfig c;
    c.mode = mode;
    c.threads = 2;
    const Flown f = fly_paper("stall=0.3", seeds(), c);
    for (const RunMetrics& m : f.runs) {
      EXPECT_GT(m.injected[Fault::stall], 0u);
      EXPECT_EQ(m.completion, 1.0) << m.scenario << " seed " << m.seed;
    }
  }
}

TEST(Faults, DroneThatDiesInFlightIsRoutedAroundAndTheRestArrive) {
  const Flown f = fly_paper("fail=0.01", seeds());
  std::uint64_t failed = 0, arrived = 0, alive = 0;
  for (const RunMetrics& m : f.runs) {
    failed += m.failed;
    arrived += m.arrived;
    alive += m.drones - m.failed;
    EXPECT_EQ(m.failed, m.injected[Fault::fail]);
  }
  EXPECT_GT(failed, 0u);
  // No deadlock of the whole swarm: the living drones arrive (a bird may still hit one).
  EXPECT_GE(static_cast<double>(arrived), 0.95 * static_cast<double>(alive)) << arrived << " of " << alive;
}

TEST(Faults, SlowWorkerKeepsConcurrentModeSafeAndRealTimeReportsEveryOverrun) {
  Scenario s = paper_experiment(1, 3);
  RunConfig c;
  c.mode = RunMode::concurrent;
  c.threads = 2;
  c.tiles = 1;  // one tile: its task is struck at (seed, tick, 0)
  c.real_time = true;
  c.faults = FaultPlan::parse("slow-worker=0.25");
  const RunMetrics m = approaches::run_approach("proposed", s, c);
  EXPECT_EQ(m.nc, 0u);
  EXPECT_GT(m.injected[Fault::slow_worker], 0u);
  // A struck tick sleeps a whole interval, so it overran; the last tick has no next one to be late for.
  const std::set<std::uint32_t> overran(m.overruns.begin(), m.overruns.end());
  for (std::uint32_t t = 0; t + 1 < m.ticks; ++t) {
    if (strikes(c.faults, Fault::slow_worker, s.seed, t, 0)) {
      EXPECT_TRUE(overran.contains(t)) << "tick " << t;
    }
  }
}

TEST(Faults, TheSameSeedInjectsTheSameFaultsWhateverTheThreads) {
  Scenario s = paper_experiment(3, 4);
  RunConfig one, two;
  one.faults = two.faults = FaultPlan::parse("drop-loc=0.1,delay-loc=0.1,dup-loc=0.1,reorder=0.1,drop-sobs=0.1,drop-mobs=0.1,noise=0.1,stall=0.1,fail=0.005");
  two.threads = 2;
  const RunMetrics a = approaches::run_approach("proposed", s, one), b = approaches::run_approach("proposed", s, two);
  EXPECT_EQ(a.injected.injected, b.injected.injected);
  EXPECT_EQ(a.arl, b.arl);
  EXPECT_EQ(a.nc, b.nc);
  EXPECT_EQ(a.ticks, b.ticks);
  EXPECT_EQ(a.late, b.late);
}

TEST(Faults, AnApproachThatFliesItsOwnPlanIsRefusedStallAndFailNamingIt) {
  RunConfig c;
  c.faults = FaultPlan::parse("stall=0.1");
  try {
    (void)approaches::run_approach("pibt", paper_experiment(1, 1), c);
    FAIL() << "accepted";
  } catch (const NotTaken& e) {
    EXPECT_EQ(std::string(e.what()),
              "pibt: --fault stall: the approach does not take it (it flies its own plan and does not read the drones' positions back; "
              "proposed and guided do)");
  }
  c.faults = FaultPlan::parse("drop-loc=0.5");  // the events' faults: every approach senses what it is sent
  EXPECT_NO_THROW((void)approaches::run_approach("pibt", paper_experiment(1, 1), c));
}

}  // namespace
}  // namespace swarmgrid::runtime
