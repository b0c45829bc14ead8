// The whole system: the paper's four experiments fly collision-free to completion in both modes; the
// deterministic mode repeats bit for bit whatever the threads and tiles; the auditor counts collisions per
// pair and once on a tile border and finds every lock violation; the ablations show what each layer
// prevents; recorded trajectories pass the offline judge and doctored ones fail it; bad scenarios are refused
// naming the field.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/runtime/auditor.hpp"
#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/recording.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scale_workload.hpp"
#include "swarmgrid/runtime/tiles.hpp"
#include "swarmgrid/runtime/validate.hpp"
#include "swarmgrid/runtime/world.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::runtime {
namespace {

RunMetrics run_proposed(const Scenario& s, const RunConfig& c) { return approaches::run_approach("proposed", s, c); }

std::uint64_t seeds_to_run() { return swarmgrid::testing::scaled(10, 2); }

void expect_safe(RunMode mode, unsigned threads) {
  for (int e = 1; e <= 4; ++e) {
    for (std::uint64_t seed = 1; seed <= seeds_to_run(); ++seed) {
      SCOPED_TRACE("experiment " + std::to_string(e) + " seed " + std::to_string(seed) + " (replay: swarmgrid run --experiment " +
                   std::to_string(e) + " --seed " + std::to_string(seed) + " --mode " + to_string(mode) + ")");
      RunConfig c;
      c.mode = mode;
      c.threads = threads;
      const RunMetrics m = run_proposed(paper_experiment(e, seed), c);
      EXPECT_EQ(m.nc, 0u) << "U2UC " << m.u2uc << " SOC " << m.soc << " MOC " << m.moc;
      EXPECT_EQ(m.completion, 1.0);
      EXPECT_EQ(m.lock_violations, 0u);
      EXPECT_GE(m.arl, m.lb_arl);
      EXPECT_GT(m.events, 0u);
    }
  }
}

TEST(PaperExperiments, DeterministicModeIsCollisionFreeAndCompletes) { expect_safe(RunMode::deterministic, 1); }
TEST(PaperExperiments, ConcurrentModeIsCollisionFreeAndCompletes) { expect_safe(RunMode::concurrent, 2); }

std::string recording(const Scenario& s, RunConfig c, RunMetrics* m = nullptr) {
  std::ostringstream out;
  c.trajectories = &out;
  const RunMetrics r = run_proposed(s, c);
  if (m) *m = r;
  return out.str();
}

// Deterministic mode is a replay: the same seed flies the same run, tick by tick.
TEST(DeterministicMode, SameSeedSameRecording) {
  for (int e : {1, 4}) {
    const Scenario s = paper_experiment(e, 7);
    RunMetrics a, b;
    const std::string ra = recording(s, RunConfig{}, &a);
    const std::string rb = recording(s, RunConfig{}, &b);
    EXPECT_EQ(ra, rb) << "experiment " << e;
    EXPECT_GT(std::count(ra.begin(), ra.end(), '\n'), 10) << "experiment " << e;
    EXPECT_EQ(a.arl, b.arl);
    EXPECT_EQ(a.llr, b.llr);
    EXPECT_EQ(a.ahc, b.ahc);
    EXPECT_EQ(a.u2ud, b.u2ud);
  }
}

// Deterministic mode without a global order: the drones of one level of the schedule step in parallel,
// tile by tile (runtime/src/deterministic_schedule.hpp), and the sensing and detections run per tile; the
// trajectories are the same byte for byte with 1, 2 and 4 threads and 1, 3 and 7 tiles, on a paper
// experiment and on the lifelong scale workload (2,000 drones, 47^3 cells, drones crossing tile borders
// every tick).
TEST(DeterministicMode, TheSameRunWhateverTheThreadsAndTiles) {
  const std::uint64_t seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  for (const Scenario& s : {paper_experiment(4, seed), scale_workload(2000, seed, static_cast<std::uint32_t>(swarmgrid::testing::scaled(40, 12)))}) {
    std::string reference;
    RunMetrics first;
    for (const unsigned threads : {1u, 2u, 4u}) {
      for (const std::uint32_t tiles : {1u, 3u, 7u}) {
        RunConfig c;
        c.threads = threads;
        c.tiles = tiles;
        RunMetrics m;
        const std::string r = recording(s, c, &m);
        if (reference.empty()) {
          reference = r;
          first = m;
          EXPECT_GT(std::count(r.begin(), r.end(), '\n'), 10) << s.name;
          continue;
        }
        EXPECT_TRUE(r == reference) << s.name << ": " << threads << " threads, " << tiles << " tiles differ from 1 thread, 1 tile";
        EXPECT_EQ(m.u2ud, first.u2ud) << s.name;
        EXPECT_EQ(m.sod, first.sod) << s.name;
        EXPECT_EQ(m.mod, first.mod) << s.name;
        EXPECT_EQ(m.events, first.events) << s.name;  // (matches are not: each tile's CEP shard finds its halo's too)
      }
    }
    EXPECT_EQ(first.nc, 0u) << s.name;
  }
}

TEST(Birds, TrajectoriesDependOnTheSeedAlone) {
  // The same seed with and without the drones' avoidance: the birds fly the same way.
  const Scenario s = paper_experiment(3, 5);
  RunConfig normal;
  RunConfig blind;
  blind.sensing = false;
  std::istringstream a(recording(s, normal)), b(recording(s, blind));
  std::string la, lb;
  int compared = 0;
  while (std::getline(a, la) && std::getline(b, lb) && compared < 20) {
    const auto birds = [](const std::string& line) {  // the birds' part of a tick line, before the drones' states
      const std::size_t from = line.find("\"birds\"");
      return line.substr(from, line.find("\"states\"") - from);
    };
    EXPECT_EQ(birds(la), birds(lb)) << "tick " << compared;
    ++compared;
  }
  EXPECT_GT(compared, 5);
}

RunMetrics total(int experiment, RunConfig c, std::uint64_t seeds = 5) {
  RunMetrics sum;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const RunMetrics m = run_proposed(paper_experiment(experiment, seed), c);
    sum.u2uc += m.u2uc;
    sum.soc += m.soc;
    sum.moc += m.moc;
  }
  return sum;
}

TEST(Ablation, WithoutSensingDronesHitStaticAndMovingObstacles) {
  RunConfig c;
  c.sensing = false;
  const RunMetrics m = total(3, c);
  EXPECT_GT(m.soc, 0u);
  EXPECT_GT(m.moc, 0u);
}

TEST(Ablation, IgnoringThePredictionsLetsDronesHitObstacles) {
  RunConfig c;
  c.hazards = false;
  const RunMetrics m = total(3, c);
  EXPECT_GT(m.soc + m.moc, 0u);
}

TEST(Ablation, WithoutTheLockTableDronesCollideWithEachOther) {
  // Rule 1's hazards keep drones out of each other's current cells; two drones choosing the same free cell
  // in one tick are stopped by the lock table alone.
  RunConfig c;
  c.locks = false;
  EXPECT_GT(total(4, c).u2uc, 0u);
  RunConfig with_locks;
  EXPECT_EQ(total(4, with_locks).u2uc, 0u);
}

TEST(Validate, ARecordedRunPassesTheOfflineJudgeAndADoctoredOneFails) {
  const Scenario s = paper_experiment(2, 3);
  std::ostringstream header;
  write_recording_header(header, s, "test");
  std::string text = header.str() + recording(s, RunConfig{});
  std::ostringstream report;
  std::istringstream good(text);
  const RecordingCheck ok = validate_recording(good, "good", report);
  EXPECT_GT(ok.ticks, 10u);
  EXPECT_EQ(ok.problems, 0u) << report.str();
  // Doctor tick 5: drone 1 teleported onto drone 0.
  std::istringstream lines(text);
  std::string line, doctored;
  for (int n = 0; std::getline(lines, line); ++n) {
    if (n == 6) {
      const auto open = line.find("[[") + 1;
      const auto first_end = line.find(']', open) + 1;
      const std::string first = line.substr(open, first_end - open);
      const auto second_end = line.find(']', first_end + 1) + 1;
      line = line.substr(0, first_end) + "," + first + line.substr(second_end);
    }
    doctored += line + "\n";
  }
  std::istringstream bad(doctored);
  std::ostringstream bad_report;
  const RecordingCheck caught = validate_recording(bad, "bad", bad_report);
  EXPECT_GT(caught.problems, 0u);
  EXPECT_NE(bad_report.str().find("share a cell"), std::string::npos) << bad_report.str();
}

// The judge counts collisions per pair, as the auditor does: two drones and a bird in one cell are three
// collisions (the two drones', and each drone's with the bird), three drones in a cell three more.
TEST(Validate, TheJudgeCountsCollisionsPerPair) {
  const std::string recording =
      R"({"experiment":"pairs","seed":1,"zone":[4,4,4],"static_obstacles":[],"destinations":[[3,3,3],[3,3,2],[3,2,3]]})" "\n"
      R"({"tick":0,"drones":[[1,1,1],[1,1,2],[1,2,1]],"birds":[{"id":9,"at":[1,1,0]}]})" "\n"
      R"({"tick":1,"drones":[[1,1,1],[1,1,1],[1,2,1]],"birds":[{"id":9,"at":[1,1,1]}]})" "\n"
      R"({"tick":2,"drones":[[1,1,1],[1,1,1],[1,1,1]],"birds":[{"id":9,"at":[1,1,0]}]})" "\n";
  std::istringstream in(recording);
  std::ostringstream report;
  EXPECT_EQ(validate_recording(in, "pairs", report).problems, 6u) << report.str();
}

TEST(Validate, ANumberThatIsNoCoordinateOrIdIsRefusedNamingTheLine) {
  const auto error_of = [](const std::string& line) {
    std::istringstream in(R"({"zone":[4,4,4],"static_obstacles":[]})" "\n" + line + "\n");
    std::ostringstream report;
    try {
      (void)validate_recording(in, "hostile.jsonl", report);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  // Found by the recording fuzz target: a float id converted to an integer, a coordinate whose distance
  // overflows (tests/fuzz/recording/).
  EXPECT_EQ(error_of(R"({"tick":0,"drones":[],"birds":[{"id":5.5e109,"at":[1,1,1]}]})"),
            "hostile.jsonl:2: not a recording line (a bird's id is not an integer within +-2^31)");
  EXPECT_EQ(error_of(R"({"tick":0,"drones":[[-9223372036854775808,0,0]],"birds":[]})"),
            "hostile.jsonl:2: not a recording line (a coordinate is not an integer within +-2^31)");
  EXPECT_EQ(error_of(R"({"tick":0,"drones":[[1.5,0,0]],"birds":[]})"),
            "hostile.jsonl:2: not a recording line (a coordinate is not an integer within +-2^31)");
}

// The auditor from ground truth: collisions per pair (three drones in one cell are three, a swap one), each
// crashed drone once; detections as distinct pairs, a pair seen on many ticks counted once.
TEST(Auditor, CollisionsArePerPairAndDetectionsDistinctPairs) {
  Scenario s;
  s.x = s.y = s.z = 8;
  s.sensing_range = 1;
  s.starts = {{1, 1, 1}, {1, 1, 2}, {1, 2, 1}, {5, 5, 5}, {5, 5, 6}};
  s.destinations = s.starts;
  s.static_obstacles = {{6, 6, 6}};
  const World world(s);
  Auditor auditor(s, world);
  const std::vector<bool> flying(5, true);
  // Tick 1: drones 0, 1 and 2 meet in (1, 1, 1); drones 3 and 4 swap.
  const std::vector<Cell> before = s.starts;
  const std::vector<Cell> after = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {5, 5, 6}, {5, 5, 5}};
  const std::vector<std::size_t> crashed = auditor.after_drones(before, after, flying);
  EXPECT_EQ(crashed, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(auditor.collisions().u2uc, 3u + 1u);
  // Detections over two ticks at the start cells: pairs (0,1), (0,2), (1,2) within range 1, (3,4), and
  // drones 3 and 4 with the static obstacle at (6, 6, 6); each once.
  auditor.detections(before, flying);
  auditor.detections(before, flying);
  EXPECT_EQ(auditor.u2ud(), 4u);
  EXPECT_EQ(auditor.sod(), 2u);
  EXPECT_EQ(auditor.mod(), 0u);
}

// The audit per tile: a vertex collision in a cell on a tile border (its two drones coming from both
// tiles) and a swap across the border are each counted once, whether one tile or two, serial or on two
// workers.
TEST(Auditor, ACollisionOnATileBorderIsCountedOnce) {
  Scenario s;
  s.x = s.y = 6;
  s.z = 16;
  s.sensing_range = 1;
  // The border between the two tiles of 8 planes lies between z = 7 and z = 8.
  s.starts = {{2, 2, 7}, {2, 2, 9}, {4, 4, 7}, {4, 4, 8}, {0, 0, 0}};
  s.destinations = s.starts;
  const std::vector<Cell> after = {{2, 2, 8}, {2, 2, 8}, {4, 4, 8}, {4, 4, 7}, {0, 0, 1}};
  const std::vector<bool> flying(5, true);
  TileRunner two(2);
  for (const std::uint32_t tiles : {1u, 2u}) {
    for (TileRunner* runner : {static_cast<TileRunner*>(nullptr), &two}) {
      const World world(s, Tiling::of(s.z, 36, tiles, 1));
      ASSERT_EQ(world.tiling().count(), tiles);
      Auditor auditor(s, world);
      const std::vector<std::size_t> crashed = auditor.after_drones(s.starts, after, flying, runner);
      EXPECT_EQ(crashed, (std::vector<std::size_t>{0, 1, 2, 3})) << tiles << " tiles";
      EXPECT_EQ(auditor.collisions().u2uc, 2u) << tiles << " tiles: one vertex pair, one swap";
    }
  }
}

// check_locks from the drones' side and the held tallies: a drone not holding its cell, a cell held by a
// drone that is not in it, an obstacle marked where there is none, each found; a reported static obstacle
// marked by the actors is not a violation.
TEST(Auditor, CheckLocksFindsEveryKindOfViolationWithoutWalkingTheCells) {
  Scenario s;
  s.x = s.y = s.z = 6;
  s.sensing_range = 1;
  s.starts = {{1, 1, 1}, {4, 4, 4}};
  s.destinations = s.starts;
  s.static_obstacles = {{1, 1, 2}};
  World world(s);
  Auditor auditor(s, world);
  const std::vector<bool> flying(2, true);
  std::vector<cep::Event> events;
  world.sense(0, s.starts, flying, true, events);  // reports the obstacle next to drone 0
  ASSERT_EQ(world.reported_statics().size(), 1u);
  lockgrid::LockGrid locks(s.shape());
  lockgrid::HeldTally held;
  const auto at = [&](const Cell& c) { return s.shape().index_of(c); };
  ASSERT_TRUE(locks.try_acquire(at(s.starts[0]), 0, held).acquired);
  ASSERT_TRUE(locks.try_acquire(at(s.starts[1]), 1, held).acquired);
  ASSERT_TRUE(locks.mark_static_obstacle(at(s.static_obstacles[0]), held).is_free());  // what the actors do
  EXPECT_EQ(auditor.check_locks(locks, held, s.starts, flying), 0u);
  ASSERT_TRUE(locks.try_acquire(at({3, 3, 3}), 0, held).acquired);  // drone 0 holds a cell it is not in
  EXPECT_EQ(auditor.check_locks(locks, held, s.starts, flying), 1u);
  ASSERT_EQ(locks.release(at(s.starts[1]), 1, held), lockgrid::ReleaseResult::released);  // drone 1 holds nothing
  EXPECT_EQ(auditor.check_locks(locks, held, s.starts, flying), 2u);
  ASSERT_TRUE(locks.mark_static_obstacle(at({5, 0, 0}), held).is_free());  // no obstacle there
  EXPECT_EQ(auditor.check_locks(locks, held, s.starts, flying), 3u);
  EXPECT_EQ(auditor.lock_violations(), 6u);
}

// Sensing: every flying drone's location each tick; a static obstacle once, on the first tick a drone has
// it within range, whether the drone's box lies inside the zone or is cut by its edge; never again.
TEST(Sensing, AStaticObstacleIsReportedWhenFirstWithinRangeAndNeverAgainOnceKnown) {
  Scenario s;
  s.x = s.y = s.z = 6;
  s.sensing_range = 1;
  s.starts = {{1, 1, 1}, {5, 5, 5}};
  s.destinations = s.starts;
  s.static_obstacles = {{0, 0, 0}, {3, 3, 3}, {4, 4, 5}};
  World world(s);
  const std::vector<bool> flying(2, true);
  auto statics_sensed = [&](std::uint32_t tick, const std::vector<Cell>& drones) {
    std::vector<cep::Event> events;
    world.sense(tick, drones, flying, true, events);
    world.acknowledge([](lockgrid::CellIndex) { return true; });  // every report reached an approach that knows it now
    std::vector<std::uint32_t> names;
    for (const cep::Event& e : events) {
      if (e.type == cep::StreamType::SObsEvent) names.push_back(e.name);
    }
    EXPECT_EQ(std::count_if(events.begin(), events.end(), [](const cep::Event& e) { return e.type == cep::StreamType::DroneLocEvent; }), 2);
    return names;
  };
  // Drone 0's box (inside the zone) holds obstacle 0; drone 1's (cut by the zone's corner) obstacle 2.
  EXPECT_EQ(statics_sensed(0, {{1, 1, 1}, {5, 5, 5}}), (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(statics_sensed(1, {{1, 1, 1}, {5, 5, 5}}), (std::vector<std::uint32_t>{}));
  // Drone 0 moves next to obstacle 1; drone 1 moves along the edge, where obstacle 2 is again in range.
  EXPECT_EQ(statics_sensed(2, {{2, 2, 2}, {4, 5, 5}}), (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(statics_sensed(3, {{1, 1, 1}, {5, 5, 5}}), (std::vector<std::uint32_t>{}));
}

TEST(Scenario, ImpossibleScenariosAreRefusedNamingTheField) {
  Scenario s = paper_experiment(1, 1);
  auto refused = [](const Scenario& bad, const std::string& field) {
    try {
      validate(bad, "test.json");
      ADD_FAILURE() << "accepted a scenario with a bad " << field;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("test.json: " + field), std::string::npos) << e.what();
    }
  };
  Scenario two_on_one_start = s;
  two_on_one_start.starts[1] = two_on_one_start.starts[0];
  refused(two_on_one_start, "drones[1].start");
  Scenario destination_in_obstacle = s;
  destination_in_obstacle.destinations[2] = s.static_obstacles[0];
  refused(destination_in_obstacle, "drones[2].destination");
  Scenario outside = s;
  outside.static_obstacles.push_back({10, 0, 0});
  refused(outside, "static_obstacles[20]");
  Scenario too_close = s;
  too_close.safety.spacing_m = 5;  // below dis_s = 9 m
  refused(too_close, "safety.spacing_m");
  Scenario two_birds_in_a_cell = s;
  two_birds_in_a_cell.birds.initial = {{9, 9, 9}, {8, 9, 9}, {9, 9, 9}};
  two_birds_in_a_cell.birds.count = 3;
  refused(two_birds_in_a_cell, "moving_obstacles.initial[2]");
  Scenario walled = s;
  walled.static_obstacles.clear();
  walled.starts = {{0, 0, 0}};
  walled.destinations = {{5, 5, 5}};
  walled.birds.initial.clear();
  walled.static_obstacles = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  refused(walled, "drones[0].destination");
  Scenario crowded = s;  // 10^3 cells: 20 statics, 20 starts and their neighbours leave fewer than 900
  crowded.birds.initial.clear();
  crowded.birds.count = 900;
  refused(crowded, "moving_obstacles.count");
}

TEST(Birds, DrawnBirdsStartNeitherOnNorNextToADronesStart) {
  // A scenario that leaves the birds to the seed (no `initial`): dense drones, many birds. No bird may
  // start on a start or next to one (it could hit the drone before it has sensed anything), none on a
  // static obstacle, no two in one cell; and the takeoff is collision-free.
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  Scenario s = paper_experiment(1, seed % 1000 + 1);
  s.birds.initial.clear();
  s.birds.count = 300;
  validate(s, "drawn birds");
  World world(s);
  std::set<std::tuple<int, int, int>> near, birds;
  for (const Cell& start : s.starts) {
    near.insert({start.x, start.y, start.z});
    for (const Cell& step : lockgrid::kFaceSteps) near.insert({start.x + step.x, start.y + step.y, start.z + step.z});
  }
  for (const Bird& b : world.birds()) {
    EXPECT_FALSE(near.count({b.position.x, b.position.y, b.position.z})) << to_string(b.position);
    EXPECT_FALSE(world.is_static(b.position)) << to_string(b.position);
    EXPECT_TRUE(birds.insert({b.position.x, b.position.y, b.position.z}).second) << "two birds in " << to_string(b.position);
  }
  EXPECT_EQ(world.birds().size(), 300u);
}

TEST(Scenario, FilesAreReadAndMalformedOnesNamed) {
  const std::string path = ::testing::TempDir() + "swarmgrid_scenario_test.json";
  {
    std::ofstream f(path);
    f << R"({"zone": [6, 6, 3], "drones": [{"start": [0, 0, 0], "destination": [5, 5, 2]},
                                           {"start": [5, 0, 0], "destination": [0, 5, 2]}],
             "static_obstacles": [[2, 2, 1], [3, 3, 1]], "moving_obstacles": {"count": 2, "move_every": 5},
             "avoidance": {"hover_patience": 4}, "seed": 9})";
  }
  const Scenario s = load_scenario(path);
  EXPECT_EQ(s.starts.size(), 2u);
  EXPECT_EQ(s.navigation.hover_patience, 4u);
  EXPECT_EQ(run_proposed(s, RunConfig{}).nc, 0u);
  {
    std::ofstream f(path);
    f << R"({"zone": [6, 6, 3], "drones": [{"start": [0, 0], "destination": [5, 5, 2]}]})";
  }
  try {
    (void)load_scenario(path);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": drones[0].start"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(path);
    f << R"({"zone": [6, 6, 3], "drones": [], "colour": "blue"})";
  }
  EXPECT_THROW((void)load_scenario(path), ScenarioError);
  std::remove(path.c_str());
}

// Small files that ask for a lot, numbers that would wrap or truncate, fields of the wrong type: each is
// refused before anything is allocated, with the file, the field and the reason.
TEST(Scenario, HostileFieldsAreRefusedWithTheFieldAndTheReason) {
  const std::string path = ::testing::TempDir() + "swarmgrid_hostile_test.json";
  const auto error_of = [&](const std::string& json) {
    {
      std::ofstream f(path);
      f << json;
    }
    try {
      (void)load_scenario(path);
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      return what.substr(0, path.size()) == path ? what.substr(path.size() + 2) : what;
    }
    return std::string("(accepted)");
  };
  const std::string drone = R"("drones": [{"start": [0, 0, 0], "destination": [1, 0, 0]}])";
  EXPECT_EQ(error_of(R"({"zone": [4294967295, 4294967295, 1], )" + drone + "}"), "zone: more cells than a 32-bit cell index holds");
  EXPECT_EQ(error_of(R"({"zone": [65535, 65535, 1], )" + drone + "}"),
            "zone: the run needs about 81917 MiB (4294836225 cells, 1 drones, 0 birds), more than the 8192 MiB allowed (--max-memory)");
  EXPECT_EQ(error_of(R"({"zone": [4294967296, 1, 1], )" + drone + "}"), "zone[0]: must be an integer from 1 to 4294967295");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "max_ticks": -1, )" + drone + "}"), "max_ticks: must be an integer from 0 to 4294967295");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "seed": 1.5, )" + drone + "}"), "seed: must be an integer from 0 to 18446744073709551615");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "sensing_range": 1000000, )" + drone + "}"),
            "sensing_range: must be from 1 to 32 cells (a drone scans (2 R + 1)^3 cells)");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "sensing_range": 4294967296, )" + drone + "}"),
            "sensing_range: must be an integer from -2147483648 to 2147483647");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "lifelong": "yes", )" + drone + "}"), "lifelong: must be true or false");
  // Found by the scenario fuzz target (tests/fuzz/scenario/): a number beyond a double is the JSON
  // library's out_of_range, not its parse_error.
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "seed": 8E93333333, )" + drone + "}"),
            "not valid JSON ([json.exception.out_of_range.406] number overflow parsing '8E93333333')");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "name": 7, )" + drone + "}"), "name: must be a string");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "moving_obstacles": {"count": -3}, )" + drone + "}"),
            "moving_obstacles.count: must be an integer from 0 to 4294967295");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "moving_obstacles": [1, 2], )" + drone + "}"), "moving_obstacles: an object {count, move_every, initial}");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "safety": {"spacing_m": "ten"}, )" + drone + "}"), "safety.spacing_m: must be a number");
  EXPECT_EQ(error_of(R"({"zone": [4, 4, 4], "drones": [{"start": [0, 0, 4294967296], "destination": [1, 0, 0]}]})"),
            "drones[0].start: a cell is an array of three integers [x, y, z]");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace swarmgrid::runtime

namespace swarmgrid::runtime {
namespace {

TEST(RealTime, PacingTheTicksOnTheWallClockChangesNothingButTheWaiting) {
  Scenario s = paper_experiment(1, 2);
  s.tick_ms = 2;  // a short interval keeps the test quick; the pacing code is the same at 50 ms
  RunConfig simulated;
  RunConfig paced;
  paced.real_time = true;
  RunMetrics a, b;
  EXPECT_EQ(recording(s, simulated, &a), recording(s, paced, &b));
  EXPECT_EQ(a.arl, b.arl);
  EXPECT_EQ(a.ticks, b.ticks);
}

}  // namespace
}  // namespace swarmgrid::runtime
