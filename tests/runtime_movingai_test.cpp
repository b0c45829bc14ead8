// MovingAI in and out (runtime/movingai.hpp): maps and scenarios read into a scenario, malformed files
// refused naming the file, line and column, a run written as a MAPF result file that the judge accepts and
// a doctored one it does not; and the guided approach on a MovingAI instance and on the structured
// scenarios of scenarios/: every drone arrives, collision-free.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/movingai.hpp"
#include "swarmgrid/runtime/scenario.hpp"

#ifndef SWARMGRID_SOURCE_DIR
#error "SWARMGRID_SOURCE_DIR: the project's source tree, for data/ and scenarios/"
#endif

namespace swarmgrid::runtime {
namespace {

const std::string kData = std::string(SWARMGRID_SOURCE_DIR) + "/data/movingai/";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

GridMap2D map_of(const std::string& text) {
  std::istringstream in(text);
  return parse_movingai_map(in, "m.map");
}

TEST(MovingAi, AMapAndItsScenarioBecomeAZoneOfLayersWithTheAgentsOnTheFirst) {
  const GridMap2D map = read_movingai_map(kData + "maze-32-32-2.map");
  EXPECT_EQ(map.width, 32u);
  EXPECT_EQ(map.height, 32u);
  std::size_t blocked = 0;
  for (const std::uint8_t b : map.blocked) blocked += b;
  EXPECT_GT(blocked, 0u);
  const std::vector<MapfAgent> agents = read_movingai_scen(kData + "maze-32-32-2-random-1.scen", map, 10);
  ASSERT_EQ(agents.size(), 10u);
  const Scenario s = movingai_scenario(map, agents, 3, false, "maze");
  EXPECT_EQ(s.x, 32u);
  EXPECT_EQ(s.z, 3u);
  EXPECT_EQ(s.static_obstacles.size(), 3 * blocked) << "every blocked cell extruded through the three layers";
  EXPECT_EQ(s.birds.count, 0u);
  EXPECT_EQ(s.starts[0], (Cell{static_cast<std::int32_t>(agents[0].sx), static_cast<std::int32_t>(agents[0].sy), 0}));
  EXPECT_FALSE(s.known_map);
  std::int64_t longest = 0;
  for (std::size_t i = 0; i < s.starts.size(); ++i) longest = std::max(longest, shortest_path_length(s, s.starts[i], s.destinations[i]));
  EXPECT_EQ(s.max_ticks, 10 * longest);
}

TEST(MovingAi, MalformedMapsAreRefusedNamingTheLineAndColumn) {
  EXPECT_EQ(error_of([] { map_of("type octile\nheight 2\nwidth 3\nmap\n..@\n.x.\n"); }),
            "m.map:6:2: column 2: 'x' is not a map cell (free: . G S; blocked: @ O T W)");
  EXPECT_EQ(error_of([] { map_of("type octile\nheight 2\nwidth 3\nmap\n..@\n..\n"); }), "m.map:6: row 1 has 2 cells, not 3");
  EXPECT_EQ(error_of([] { map_of("type octile\nheight 2\nwidth 3\nmap\n..@\n"); }), "m.map:6: the file ends before the last row of the map");
  EXPECT_EQ(error_of([] { map_of("type grid\n"); }), "m.map:1: expected 'type octile', read 'type grid'");
  EXPECT_EQ(error_of([] { map_of("type octile\nheight -4\n"); }), "m.map:2: height: '-4' is not a whole number from 1 to 16777216");
  EXPECT_EQ(error_of([] { map_of("type octile\nheight 65536\nwidth 65536\n"); }),
            "m.map:3: the map has 4294967296 cells, more than the 16777216 read");
  EXPECT_EQ(error_of([] { map_of("type octile\nheight 1\nwidth 2\nmap\n..\nextra\n"); }), "m.map:6: text after the map's last row");
  EXPECT_EQ(error_of([] { (void)read_movingai_map("/nonexistent.map"); }), "/nonexistent.map: cannot read the map file");
}

TEST(MovingAi, MalformedScenariosAreRefusedNamingTheLine) {
  const GridMap2D map = map_of("type octile\nheight 2\nwidth 3\nmap\n..@\n...\n");
  const auto scen = [&](const std::string& text, std::size_t n) {
    std::istringstream in(text);
    return parse_movingai_scen(in, "s.scen", map, n);
  };
  EXPECT_EQ(scen("version 1\n0\tm.map\t3\t2\t0\t0\t1\t1\t1.4\n", 1).size(), 1u);
  EXPECT_EQ(error_of([&] { scen("version 2\n", 1); }), "s.scen:1: expected 'version 1', read 'version 2'");
  EXPECT_EQ(error_of([&] { scen("version 1\n0\tm.map\t4\t2\t0\t0\t1\t1\t1\n", 1); }),
            "s.scen:2: the scenario is for a 4 x 2 map, m.map is 3 x 2");
  EXPECT_EQ(error_of([&] { scen("version 1\n0\tm.map\t3\t2\t2\t0\t1\t1\t1\n", 1); }), "s.scen:2: start (2,0) is a blocked cell of m.map");
  EXPECT_EQ(error_of([&] { scen("version 1\n0\tm.map\t3\t2\t0\t0\t1\t5\t1\n", 1); }), "s.scen:2: goal (1,5) is outside the map");
  EXPECT_EQ(error_of([&] { scen("version 1\n0\tm.map\t3\t2\t0\t0\t1\n", 1); }),
            "s.scen:2: expected 9 tab-separated fields (bucket, map, width, height, start x, start y, goal x, goal y, length), read 7");
  EXPECT_EQ(error_of([&] { scen("version 1\n0\tm.map\t3\t2\tz\t0\t1\t1\t1\n", 1); }), "s.scen:2: start x: 'z' is not a whole number");
  EXPECT_EQ(error_of([&] { scen("version 1\n0\tm.map\t3\t2\t0\t0\t1\t1\t1\n", 2); }), "s.scen:2: has 1 agents, 2 were asked for");
}

// A guided run of 20 agents on maze-32-32-2 with the map known, written as a MAPF result: solved, and the
// judge finds nothing; the same file with one agent jumping, or two on one cell, has problems.
TEST(MovingAi, AGuidedRunIsWrittenAsAResultTheJudgeAcceptsAndADoctoredOneFails) {
  const GridMap2D map = read_movingai_map(kData + "maze-32-32-2.map");
  const Scenario s = movingai_scenario(map, read_movingai_scen(kData + "maze-32-32-2-random-1.scen", map, 20), 1, true, "maze x20");
  MapfRun run;
  run.map_file = "maze-32-32-2.map";
  run.solver = "guided";
  run.goals = s.destinations;
  run.steps.push_back(s.starts);
  StaticMap paths(s);
  for (std::size_t i = 0; i < s.starts.size(); ++i) run.lower_bounds.push_back(paths.shortest_path_length(s.starts[i], s.destinations[i]));
  RunConfig c;
  c.on_tick = [&](std::uint32_t, const std::vector<Cell>& p) { run.steps.push_back(p); };
  const RunMetrics m = approaches::run_approach("guided", s, c);
  EXPECT_EQ(m.nc, 0u);
  EXPECT_EQ(m.completion, 1.0);
  std::ostringstream out;
  write_mapf_result(out, run);
  const std::string text = out.str();
  EXPECT_NE(text.find("solved=1\n"), std::string::npos);
  std::ostringstream report;
  std::istringstream good(text);
  EXPECT_EQ(validate_mapf_result(good, kData + "result.txt", "", report), 0u) << report.str();
  // Doctored: timestep 1's first agent moved three cells away.
  std::string jumped = text;
  const std::size_t line1 = jumped.find("\n1:(") + 4;
  jumped.replace(line1, jumped.find(')', line1) - line1, std::to_string(s.starts[0].x + 3) + "," + std::to_string(s.starts[0].y));
  std::istringstream bad(jumped);
  std::ostringstream bad_report;
  EXPECT_GT(validate_mapf_result(bad, kData + "result.txt", "", bad_report), 0u);
  EXPECT_NE(bad_report.str().find("agent 0 jumps"), std::string::npos) << bad_report.str();
}

Scenario structured(const std::string& file) {
  return load_scenario(std::string(SWARMGRID_SOURCE_DIR) + "/scenarios/" + file);
}

// The paper's random instances never need a detour; these do. In deterministic mode (seeds 1 to 3) every
// drone arrives, NC 0; in concurrent mode the tiles' races change who asks whom first, and what must hold
// whatever the schedule is the safety: NC 0 and no lock violation (completion is measured in docs/results.md).
TEST(Guided, OnTheStructuredScenariosEveryDroneArrivesCollisionFree) {
  for (const std::string file : {"wall-gaps.json", "corridor.json", "rooms.json"}) {
    for (const RunMode mode : {RunMode::deterministic, RunMode::concurrent}) {
      for (std::uint64_t seed = 1; seed <= (mode == RunMode::deterministic ? 3u : 1u); ++seed) {
        SCOPED_TRACE(file + " seed " + std::to_string(seed) + " (replay: swarmgrid run --scenario scenarios/" + file +
                     " --approach guided --seed " + std::to_string(seed) + " --mode " + to_string(mode) + ")");
        Scenario s = structured(file);
        s.seed = seed;
        RunConfig c;
        c.mode = mode;
        c.threads = 2;
        const RunMetrics m = approaches::run_approach("guided", s, c);
        EXPECT_EQ(m.nc, 0u) << "U2UC " << m.u2uc << " SOC " << m.soc << " MOC " << m.moc;
        EXPECT_EQ(m.lock_violations, 0u);
        if (mode == RunMode::deterministic) {
          EXPECT_EQ(m.completion, 1.0);
        }
      }
    }
  }
}

// Deterministic mode stays a replay with giving way: the same trajectories for 1 and 2 threads and 1 and 3
// tiles (a request chain is ordered as the steps of its drones are: every asker of a drone is its face
// neighbour, within distance 2 of it and of the other askers).
TEST(Guided, DeterministicModeIsTheSameRunWhateverTheThreadsAndTiles) {
  for (const Scenario& s : {paper_experiment(4, 3), structured("wall-gaps.json")}) {
    std::string reference;
    for (const unsigned threads : {1u, 2u}) {
      for (const std::uint32_t tiles : {1u, 3u}) {
        std::ostringstream out;
        RunConfig c;
        c.threads = threads;
        c.tiles = tiles;
        c.trajectories = &out;
        (void)approaches::run_approach("guided", s, c);
        if (reference.empty()) {
          reference = out.str();
          continue;
        }
        EXPECT_TRUE(out.str() == reference) << s.name << ": " << threads << " threads, " << tiles << " tiles";
      }
    }
  }
}

}  // namespace
}  // namespace swarmgrid::runtime
