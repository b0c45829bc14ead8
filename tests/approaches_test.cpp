// Every approach of the registry (approaches/registry.hpp), flown through the one Pilot interface in the
// same tick loop: a seeded run repeats tick for tick, no approach enters a static obstacle it knew or
// sensed, the offline judge finds in its recording exactly the collisions the auditor counted (no illegal
// move), and the metrics carry its name. The registry refuses a name it does not know, naming those it does.

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>

#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/recording.hpp"
#include "swarmgrid/runtime/validate.hpp"

namespace swarmgrid::approaches {
namespace {

class EveryApproach : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryApproach, ASeededRunRepeatsAndTheJudgeSeesTheCollisionsTheAuditorCounts) {
  for (auto [experiment, seed] : {std::pair{1, 2u}, std::pair{3, 4u}}) {
    SCOPED_TRACE("experiment " + std::to_string(experiment) + " seed " + std::to_string(seed));
    const runtime::Scenario s = runtime::paper_experiment(experiment, seed);
    Registry registry;
    Approach& approach = registry.find(GetParam());
    // Budgets reduced for CI; the full table is the main job's.
    const std::map<std::string, std::uint32_t> reduced{{"rrtstar-iterations", 300}, {"pso-iterations", 30}};
    for (const Parameter& p : approach.parameters()) {
      if (auto it = reduced.find(p.flag); it != reduced.end()) *p.value = it->second;
    }
    runtime::RunConfig ca;
    runtime::RunConfig cb = ca;
    std::ostringstream a, b;
    ca.trajectories = &a;
    cb.trajectories = &b;
    const runtime::RunMetrics ma = run(approach, s, ca);
    const runtime::RunMetrics mb = run(approach, s, cb);
    EXPECT_EQ(ma.approach, GetParam());
    EXPECT_EQ(a.str(), b.str());
    EXPECT_EQ(ma.arl, mb.arl);
    EXPECT_EQ(ma.nc, mb.nc);
    EXPECT_EQ(ma.lock_violations, 0u);
    EXPECT_EQ(ma.soc, 0u) << "a static obstacle known or sensed was entered";
    EXPECT_GT(ma.arrived, 0u);
    EXPECT_GE(ma.arl, ma.lb_arl);
    std::ostringstream header;
    runtime::write_recording_header(header, s, "test");
    std::istringstream recording(header.str() + a.str());
    std::ostringstream report;
    EXPECT_EQ(runtime::validate_recording(recording, GetParam(), report).problems, ma.nc) << report.str();
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryApproach, ::testing::ValuesIn(Registry().names()),
                         [](const auto& p) { return p.param; });

TEST(Registry, NamesAreUniqueAndAnUnknownOneIsRefusedNamingTheKnownOnes) {
  const Registry registry;
  const std::vector<std::string> names = registry.names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "proposed") << "the paper's system leads the tables";
  try {
    (void)registry.find("astar");
    FAIL() << "an unknown approach was found";
  } catch (const std::invalid_argument& e) {
    for (const std::string& n : names) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
  // Every parameter a command-line flag sets is bound, and its default lies in its range.
  for (const auto& a : registry.all()) {
    for (const Parameter& p : a->parameters()) {
      ASSERT_NE(p.value, nullptr) << a->name() << "." << p.key;
      if (!p.flag.empty()) {
        EXPECT_GE(*p.value, p.min) << p.flag;
        EXPECT_LE(*p.value, p.max) << p.flag;
      }
    }
  }
}

}  // namespace
}  // namespace swarmgrid::approaches
