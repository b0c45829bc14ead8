// Golden cases for the CEP stage: small streams with the expected matches written out by hand, one for
// each edge of the semantics (window boundary and expiry, both orientations of a self-join, late,
// duplicate and out-of-range events, every bracket form of `in`, unique windows, the paper's queries on a
// few drones), each checked on the stage and on the reference evaluator.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <iterator>
#include <limits>
#include <random>
#include <ranges>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "swarmgrid/cep/reference.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep {
namespace {

// A match as (first name, first tick, second name, second tick).
using Pair = std::tuple<NameId, Tick, NameId, Tick>;

Event drone(NameId n, Tick t, int x, int y, int z) { return Event::of(DroneLocEvent{n, x, y, z, 50 * t}, t); }
Event sobs(NameId n, Tick t, int x, int y, int z) { return Event::of(SObsEvent{n, x, y, z}, t); }
Event mobs(NameId n, Tick t, int x, int y, int z) { return Event::of(MObsEvent{n, x, y, z, 50 * t}, t); }

// Runs a query on the stage and on the reference, tick by tick, and checks both against `expected`
// (per tick, as sorted lists).
class Golden {
 public:
  explicit Golden(const std::string& epl, Zone zone = {10, 10, 10})
      : config_{zone, 50, 1024}, stage_(config_), reference_(config_, parse_epl(epl)) {
    id_ = stage_.add_query(parse_epl(epl), [this](const MatchBatch& b) {
      if (b.first_of_tick()) got_.clear();
      std::size_t read = 0;
      for (const Match& m : b.matches()) {
        got_.emplace_back(m.a->name, m.a->tick, m.b ? m.b->name : 0, m.b ? m.b->tick : 0);
        ++read;
      }
      EXPECT_EQ(read, b.size()) << "the batch's size is the number of matches its range yields";
      for (Arrived need : {Arrived::a, Arrived::b, Arrived::both}) {
        auto& into = arrived_[static_cast<std::size_t>(need)];
        if (b.first_of_tick()) into.clear();
        for (const Match& m : b.arrived_matches(need)) into.emplace_back(m.a->name, m.a->tick, m.b ? m.b->name : 0, m.b ? m.b->tick : 0);
      }
    });
  }

  // The last tick's arrived_matches(need), sorted.
  std::vector<Pair> arrived(Arrived need) {
    auto got = arrived_[static_cast<std::size_t>(need)];
    std::sort(got.begin(), got.end());
    return got;
  }

  void tick(Tick t, std::vector<Event> events, std::vector<Pair> expected) {
    SCOPED_TRACE("tick " + std::to_string(t));
    auto& producer = producer_for_test();
    for (const Event& e : events) ASSERT_TRUE(producer.push(e));
    stage_.process_tick(t);
    std::sort(got_.begin(), got_.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(got_, expected) << "stage";
    std::vector<Pair> ref;
    for (const ReferenceMatch& m : reference_.process_tick(t, events)) {
      ref.emplace_back(m.a.name, m.a.tick, m.has_b ? m.b.name : 0, m.has_b ? m.b.tick : 0);
    }
    std::sort(ref.begin(), ref.end());
    EXPECT_EQ(ref, expected) << "reference";
  }

  CepStage& stage() { return stage_; }
  QueryId id() const { return id_; }

 private:
  EventQueue::Producer& producer_for_test() {
    if (!producer_) producer_.emplace(stage_.queue().make_producer());
    return *producer_;
  }
  StageConfig config_;
  CepStage stage_;
  ReferenceEvaluator reference_;
  QueryId id_ = 0;
  std::vector<Pair> got_;
  std::vector<Pair> arrived_[3];  // by Arrived
  std::optional<EventQueue::Producer> producer_;
};

// Two ticks of window (100 ms at 50 ms a tick); neighbours along x.
constexpr const char* kNeighboursAlongX =
    "select A.droneName as a, B.droneName as b from DroneLocEvent.win:time(100 msec) A, "
    "DroneLocEvent.win:time(100 msec) B where A.droneName != B.droneName and A.x in [B.x-1:B.x+1] "
    "and A.y = B.y and A.z = B.z";

TEST(CepGolden, SelfJoinEmitsBothOrientationsOnce) {
  Golden g(kNeighboursAlongX);
  g.tick(0, {drone(0, 0, 4, 4, 4), drone(1, 0, 5, 4, 4), drone(2, 0, 7, 4, 4)},
         {{0, 0, 1, 0}, {1, 0, 0, 0}});
}

TEST(CepGolden, WindowHoldsAnEventUntilItsDurationAndExpiresItBeforeThatTicksArrivals) {
  Golden g(kNeighboursAlongX);
  g.tick(0, {drone(0, 0, 0, 0, 0)}, {});
  // Drone 0's tick-0 event is still in the window at tick 1 (0 + 2 > 1).
  g.tick(1, {drone(1, 1, 1, 0, 0)}, {{0, 0, 1, 1}, {1, 1, 0, 0}});
  // At tick 2 it has expired (0 + 2 <= 2) before drone 2 arrives next to where it was; drone 1's tick-1
  // event is still there.
  g.tick(2, {drone(2, 2, 0, 0, 0)}, {{2, 2, 1, 1}, {1, 1, 2, 2}});
  // Nothing at tick 3: drone 1's event expired at 3, drone 2's still in but alone.
  g.tick(3, {drone(3, 3, 9, 9, 9)}, {});
}

TEST(CepGolden, AnEventNeverPairsWithItselfOrItsOwnHistoryWhenNamesMustDiffer) {
  Golden g(kNeighboursAlongX);
  g.tick(0, {drone(0, 0, 3, 3, 3)}, {});
  g.tick(1, {drone(0, 1, 4, 3, 3)}, {});  // next to its own previous position: same name, no match
}

// MatchBatch::arrived_matches keeps the matches whose events named by `need` arrived in the batch's tick,
// in both orientations of a self-join and with the arriving event as a or as b.
TEST(CepGolden, ArrivedMatchesKeepTheMatchesWhoseNamedEventsArrivedThisTick) {
  using V = std::vector<Pair>;
  auto sorted = [](V v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  Golden g(kNeighboursAlongX);  // a two-tick window
  g.tick(0, {drone(0, 0, 1, 0, 0), drone(1, 0, 2, 0, 0)}, {{0, 0, 1, 0}, {1, 0, 0, 0}});
  for (Arrived need : {Arrived::a, Arrived::b, Arrived::both}) EXPECT_EQ(g.arrived(need), sorted({{0, 0, 1, 0}, {1, 0, 0, 0}}));
  // Both again at tick 1: drone 0 (first, by cell) meets drone 1's tick-0 report; drone 1 meets both of
  // drone 0's.
  g.tick(1, {drone(0, 1, 1, 0, 0), drone(1, 1, 2, 0, 0)},
         {{0, 1, 1, 0}, {1, 0, 0, 1}, {1, 1, 0, 0}, {0, 0, 1, 1}, {1, 1, 0, 1}, {0, 1, 1, 1}});
  EXPECT_EQ(g.arrived(Arrived::a), sorted({{0, 1, 1, 0}, {1, 1, 0, 0}, {1, 1, 0, 1}, {0, 1, 1, 1}}));
  EXPECT_EQ(g.arrived(Arrived::b), sorted({{1, 0, 0, 1}, {0, 0, 1, 1}, {1, 1, 0, 1}, {0, 1, 1, 1}}));
  EXPECT_EQ(g.arrived(Arrived::both), sorted({{1, 1, 0, 1}, {0, 1, 1, 1}}));

  Golden birds(paper_query_text(3).data());  // drones (A) and birds (O), one second
  birds.tick(0, {mobs(3, 0, 5, 5, 5)}, {});
  // The bird (a stream before the drones') sees none of the tick's drones; the drone sees both its reports.
  birds.tick(1, {mobs(3, 1, 5, 5, 5), drone(0, 1, 5, 5, 7)}, {{0, 1, 3, 0}, {0, 1, 3, 1}});
  EXPECT_EQ(birds.arrived(Arrived::a), sorted({{0, 1, 3, 0}, {0, 1, 3, 1}}));
  EXPECT_EQ(birds.arrived(Arrived::b), (V{{0, 1, 3, 1}}));
  EXPECT_EQ(birds.arrived(Arrived::both), (V{{0, 1, 3, 1}}));
  // The bird alone: its report meets the drone's older ones, the arriving event as b.
  birds.tick(2, {mobs(3, 2, 5, 5, 6)}, {{0, 1, 3, 2}});
  EXPECT_EQ(birds.arrived(Arrived::a), V{});
  EXPECT_EQ(birds.arrived(Arrived::b), (V{{0, 1, 3, 2}}));
  EXPECT_EQ(birds.arrived(Arrived::both), V{});
}

TEST(CepGolden, SelfJoinWithoutANameConditionPairsAnEventWithItselfOnce) {
  Golden g("select A.x from DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec) B "
           "where A.x = B.x and A.y = B.y and A.z = B.z");
  g.tick(0, {drone(0, 0, 1, 1, 1)}, {{0, 0, 0, 0}});
  g.tick(1, {drone(1, 1, 1, 1, 1)}, {{1, 1, 0, 0}, {0, 0, 1, 1}, {1, 1, 1, 1}});
}

TEST(CepGolden, LateEventsAreCountedAndNeverMatched) {
  Golden g(kNeighboursAlongX);
  g.tick(0, {drone(0, 0, 0, 0, 0)}, {});
  g.tick(1, {drone(1, 0, 1, 0, 0)}, {});  // stamped tick 0, arriving at tick 1: late
  EXPECT_EQ(g.stage().counters().late, 1u);
}

TEST(CepGolden, EarlyEventsWaitForTheirTick) {
  Golden g(kNeighboursAlongX);
  g.tick(0, {drone(0, 0, 0, 0, 0), drone(1, 1, 1, 0, 0)}, {});  // drone 1's event is stamped tick 1
  g.tick(1, {}, {{0, 0, 1, 1}, {1, 1, 0, 0}});
  EXPECT_EQ(g.stage().counters().early, 1u);
}

TEST(CepGolden, DuplicatesAreCountedAndTheFirstIsKept) {
  Golden g(kNeighboursAlongX);
  g.tick(0, {drone(0, 0, 0, 0, 0), drone(0, 0, 8, 8, 8), drone(1, 0, 1, 0, 0)}, {{0, 0, 1, 0}, {1, 0, 0, 0}});
  EXPECT_EQ(g.stage().counters().duplicates, 1u);
}

TEST(CepGolden, AStaticObstacleIsReportedOnce) {
  Golden g(paper_query_text(2).data());
  g.tick(0, {sobs(7, 0, 2, 2, 2)}, {});
  g.tick(1, {sobs(7, 1, 2, 2, 2), drone(0, 1, 2, 2, 3)}, {{0, 1, 7, 0}});
  EXPECT_EQ(g.stage().counters().duplicates, 1u);
  EXPECT_EQ(g.stage().window_events(), 2u);  // one static obstacle, one drone location
}

TEST(CepGolden, OutOfRangeCoordinatesAreCountedAndDropped) {
  Golden g(kNeighboursAlongX, Zone{4, 4, 4});
  g.tick(0, {drone(0, 0, 3, 0, 0), drone(1, 0, 4, 0, 0), drone(2, 0, -1, 0, 0)}, {});
  EXPECT_EQ(g.stage().counters().out_of_range, 2u);
}

TEST(CepGolden, EveryBracketFormOfInMatchesAsEsperDefinesIt) {
  // Drone 0 at x = 0 and drone 1 at x = 1 (same y, z); each orientation has A.x - B.x = -1 or +1.
  struct Case {
    const char* range;
    std::vector<Pair> expected;
  };
  const std::vector<Case> cases = {
      {"[B.x-1:B.x+1]", {{0, 0, 1, 0}, {1, 0, 0, 0}}},
      {"(B.x-1:B.x+1)", {}},
      {"[B.x-1:B.x+1)", {{0, 0, 1, 0}}},  // A.x - B.x in [-1, 1): only A = 0, B = 1
      {"(B.x-1:B.x+1]", {{1, 0, 0, 0}}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.range);
    Golden g(std::string("select A.x from DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec) B "
                         "where A.droneName != B.droneName and A.x in ") +
             c.range + " and A.y = B.y and A.z = B.z");
    EXPECT_EQ(g.stage().plan(g.id()).kind, PlanKind::spatial);
    g.tick(0, {drone(0, 0, 0, 5, 5), drone(1, 0, 1, 5, 5)}, c.expected);
  }
}

TEST(CepGolden, PaperQuery1OnAFewDrones) {
  Golden g(paper_query_text(1).data());
  EXPECT_EQ(g.stage().plan(g.id()).kind, PlanKind::spatial);
  EXPECT_EQ(g.stage().plan(g.id()).offsets, 61u);  // 125 offsets of the 5x5x5 box minus 4x4x4 off every axis plane
  // Differences (second - first): 0-1 (2,0,0) close; 0-2 (1,1,1) in the box but on no common plane;
  // 0-3 (2,0,-2) close (same y); 0-4 (3,0,0) out of range; 1-2 (-1,1,1) no common plane; 1-3 (0,0,-2)
  // close; 1-4 (1,0,0) close; 2-3 (1,-1,-3) out of range; 2-4 (2,-1,-1) no common plane; 3-4 (1,0,2) close.
  g.tick(0, {drone(0, 0, 4, 4, 4), drone(1, 0, 6, 4, 4), drone(2, 0, 5, 5, 5), drone(3, 0, 6, 4, 2), drone(4, 0, 7, 4, 4)},
         {{0, 0, 1, 0}, {1, 0, 0, 0}, {0, 0, 3, 0}, {3, 0, 0, 0}, {1, 0, 3, 0}, {3, 0, 1, 0}, {1, 0, 4, 0}, {4, 0, 1, 0},
          {3, 0, 4, 0}, {4, 0, 3, 0}});
}

TEST(CepGolden, PaperQuery2FindsDronesNextToADetectedStaticObstacleForAnHour) {
  Golden g(paper_query_text(2).data());
  EXPECT_EQ(g.stage().plan(g.id()).offsets, 19u);  // 27 minus the 8 corners
  g.tick(0, {sobs(9, 0, 2, 2, 2)}, {});
  g.tick(5, {drone(0, 5, 2, 2, 3), drone(1, 5, 3, 3, 2), drone(2, 5, 3, 3, 3), drone(3, 5, 2, 2, 4)},
         {{0, 5, 9, 0}, {1, 5, 9, 0}});
  g.tick(6, {}, {});
  g.tick(100, {drone(4, 100, 1, 2, 2)}, {{4, 100, 9, 0}});  // the obstacle is still known 5 s later
}

TEST(CepGolden, PaperQuery3FollowsAMovingObstacleForOneSecond) {
  Golden g(paper_query_text(3).data());
  g.tick(0, {mobs(3, 0, 5, 5, 5)}, {});
  g.tick(10, {drone(0, 10, 5, 5, 7)}, {{0, 10, 3, 0}});
  g.tick(20, {drone(1, 20, 5, 5, 7)}, {});  // the bird's tick-0 report expired at tick 20
}

TEST(CepGolden, UniqueWindowKeepsOnlyTheLatestEventPerKey) {
  Golden g("select A.droneName as a, O.obstacleName as o from DroneLocEvent.std:unique(droneName) A, "
           "MObsEvent.std:unique(obstacleName) O where A.x = O.x and A.y = O.y and A.z in [O.z-1:O.z+1]");
  EXPECT_EQ(g.stage().plan(g.id()).kind, PlanKind::spatial);
  g.tick(0, {mobs(0, 0, 0, 0, 0)}, {});
  g.tick(1, {mobs(0, 1, 5, 5, 5)}, {});
  g.tick(2, {drone(0, 2, 0, 0, 1)}, {});             // next to where the bird was: replaced, no match
  g.tick(3, {drone(1, 3, 5, 5, 4)}, {{1, 3, 0, 1}});
  g.tick(90, {mobs(0, 90, 5, 5, 5)}, {{1, 3, 0, 90}});  // a unique window has no time limit
  EXPECT_EQ(g.stage().window_events(), 3u);             // drone 0, drone 1, bird 0 (latest)
}

TEST(CepGolden, OneStreamQueriesFilterEachEvent) {
  Golden g("select A.droneName as a from DroneLocEvent.win:time(1 sec) A where A.z >= 8 or A.x = 0");
  EXPECT_EQ(g.stage().plan(g.id()).kind, PlanKind::general);
  g.tick(0, {drone(0, 0, 0, 1, 1), drone(1, 0, 1, 1, 9), drone(2, 0, 1, 1, 1)}, {{0, 0, 0, 0}, {1, 0, 0, 0}});
}

TEST(CepGolden, AQueryOutsideTheSpatialShapeRunsOnTheGeneralPath) {
  Golden g("select A.x from DroneLocEvent.win:time(1 sec) A, SObsEvent.win:time(1 hour) O "
           "where A.x = O.x and A.y = 3");
  EXPECT_EQ(g.stage().plan(g.id()).kind, PlanKind::general);
  g.tick(0, {sobs(0, 0, 2, 0, 0), drone(0, 0, 2, 3, 9), drone(1, 0, 2, 4, 9)}, {{0, 0, 0, 0}});
}

TEST(CepGolden, ABoxWiderThanTheZoneIsClippedToItAndLosesNoMatch) {
  // [B.y - 4 : B.y + 625] on a zone 6 cells high: every y difference of two events in the zone is within
  // +-5, so the box is [-4, 5] and the query stays spatial (the fuzzer's 10-second compile, before).
  Golden g("select A.droneName as a, B.droneName as b from DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec) B "
           "where A.droneName != B.droneName and A.x in [B.x-3:B.x+2] and A.y in [B.y-4:B.y+625] and A.z in [B.z-2:B.z+2]",
           Zone{6, 6, 6});
  EXPECT_EQ(g.stage().plan(g.id()).kind, PlanKind::spatial);
  // A.y - B.y = 5 (in the box), and -5 (outside it: only the pair one way round).
  g.tick(0, {drone(0, 0, 1, 5, 1), drone(1, 0, 1, 0, 1)}, {{0, 0, 1, 0}});
}

TEST(CepGolden, SelectItemsAreEvaluatedByColumnName) {
  StageConfig config{{10, 10, 10}, 50, 64};
  CepStage stage(config);
  std::vector<std::int64_t> row;
  stage.add_query(parse_epl(paper_query_text(1)), [&](const MatchBatch& b) {
    for (const Match& m : b.matches()) {
      if (b.value(m, b.column("aName")) == 1) {
        for (std::size_t c = 0; c < 8; ++c) row.push_back(b.value(m, c));
      }
    }
    EXPECT_THROW((void)b.column("nope"), std::out_of_range);
  });
  const Event events[] = {drone(0, 0, 1, 2, 3), drone(1, 0, 1, 2, 4)};
  stage.process_tick(0, events);
  EXPECT_EQ(row, (std::vector<std::int64_t>{1, 1, 2, 4, 0, 1, 2, 3}));
}

TEST(CepStage, UnsupportedQueriesAreRefusedWithAPosition) {
  CepStage stage(StageConfig{{4, 4, 4}, 50, 64});
  try {
    stage.add_query(parse_epl("select A.x from DroneLocEvent.win:time(1 sec) A, SObsEvent.win:time(1 sec) B, "
                              "MObsEvent.win:time(1 sec) C"),
                    {});
    FAIL();
  } catch (const EplError& e) {
    EXPECT_EQ(e.pos().column, 79u) << e.what();  // the third stream, MObsEvent
  }
  EXPECT_THROW(stage.add_query(parse_epl("select A.x from DroneLocEvent.win:time(10 msec) A"), {}), EplError);
}

// The phase times are laps of one clock inside process_tick: a tick adds to each phase what it spent there,
// so the tick's additions sum to no more than the call took (measured around it), none is negative (the
// totals accumulate, never reset), and the drain's total moves only on a tick that drains the queue.
TEST(CepStage, PhaseTimesPartitionEachTickAndDrainCountsOnlyWhenTheQueueIsDrained) {
  CepStage stage(StageConfig{Zone{20, 20, 20}, 50, 1024});
  std::size_t matches = 0;
  stage.add_query(parse_epl(paper_query_text(1)), [&](const MatchBatch& b) { matches += b.size(); });
  auto phases = [](const StagePhaseTimes& p) {
    return std::array<double, 7>{p.drain_ns, p.admit_ns, p.order_ns, p.insert_ns, p.index_ns, p.match_ns, p.sink_ns};
  };
  auto timed = [&](auto&& call) {
    const auto before = phases(stage.phase_times());
    const auto start = std::chrono::steady_clock::now();
    call();
    const double wall = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
    const auto after = phases(stage.phase_times());
    double added = 0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      EXPECT_GE(after[i], before[i]) << "phase " << i << " was reset";
      added += after[i] - before[i];
    }
    EXPECT_LE(added, wall) << "the phases counted time outside the call";
    return after[0] - before[0];  // what the drain added
  };
  const std::vector<Event> events = {Event::of(DroneLocEvent{1, 5, 5, 5, 0}, 0), Event::of(DroneLocEvent{2, 6, 5, 5, 0}, 0)};
  EXPECT_EQ(timed([&] { stage.process_tick(0, events); }), 0.0);  // handed in: nothing drained
  EXPECT_GT(matches, 0u);
  auto producer = stage.queue().make_producer();
  ASSERT_TRUE(producer.push(Event::of(DroneLocEvent{1, 5, 5, 6, 50}, 1)));
  EXPECT_GT(timed([&] { stage.process_tick(1); }), 0.0);  // from the queue
  const std::vector<Event> later = {Event::of(DroneLocEvent{1, 5, 5, 7, 100}, 2)};
  EXPECT_EQ(timed([&] { stage.process_tick(2, later); }), 0.0);  // handed in again: the drain's total stays
}

static_assert(std::forward_iterator<MatchView::iterator>);
static_assert(std::ranges::forward_range<MatchView>);

// StageConfig::sink_batch: a query's matches reach its sink in calls of whole arrivals, each made once the
// buffer holds sink_batch or more (the last of the tick with the rest, even none), flagged first and last of
// the tick; their union, in order, is what one call per tick (sink_batch 0) carries.
TEST(CepStage, SinkBatchesCarryWholeArrivalsAndTogetherTheTicksMatches) {
  struct Call {
    Tick tick;
    bool first, last;
    std::vector<std::pair<NameId, NameId>> pairs;
  };
  auto run = [](std::size_t sink_batch) {
    StageConfig config{Zone{12, 12, 12}, 50, 4096};
    config.sink_batch = sink_batch;
    CepStage stage(config);
    std::vector<Call> calls;
    stage.add_query(parse_epl(paper_query_text(1)), [&](const MatchBatch& b) {
      Call c{b.tick(), b.first_of_tick(), b.last_of_tick(), {}};
      for (const Match& m : b.matches()) c.pairs.emplace_back(m.a->name, m.b->name);
      calls.push_back(std::move(c));
    });
    for (Tick t = 0; t < 6; ++t) {
      std::vector<Event> events;
      // Eight drones in a 2x2x2 cube, moving together one cell a tick; nothing reports at tick 4.
      for (NameId d = 0; d < 8 && t != 4; ++d) {
        events.push_back(Event::of(DroneLocEvent{d, static_cast<std::int32_t>(3 + t + d % 2), 3 + static_cast<std::int32_t>(d / 2 % 2),
                                                 3 + static_cast<std::int32_t>(d / 4), 50 * t},
                                   t));
      }
      stage.process_tick(t, events);
    }
    return calls;
  };
  const std::vector<Call> whole = run(0), parts = run(4);
  ASSERT_EQ(whole.size(), 6u);  // one call per tick, with all its matches, even tick 4's none
  for (Tick t = 0; t < 6; ++t) {
    EXPECT_EQ(whole[t].tick, t);
    EXPECT_TRUE(whole[t].first && whole[t].last);
  }
  EXPECT_TRUE(whole[4].pairs.empty() && !whole[5].pairs.empty());
  // A drone's arrival here matches at most 7 drones x 6 reports x 2 orientations.
  constexpr std::size_t kMostPerArrival = 7 * 6 * 2;
  std::vector<std::vector<std::pair<NameId, NameId>>> gathered(6);
  std::size_t mid_tick_calls = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Call& c = parts[i];
    ASSERT_LT(c.tick, 6);
    EXPECT_EQ(c.first, i == 0 || parts[i - 1].tick != c.tick) << "call " << i;
    EXPECT_EQ(c.last, i + 1 == parts.size() || parts[i + 1].tick != c.tick) << "call " << i;
    if (!c.last) {
      ++mid_tick_calls;
      EXPECT_GE(c.pairs.size(), 4u) << "a call before the tick's last is made only once sink_batch matches are held";
    }
    EXPECT_LT(c.pairs.size(), 4 + kMostPerArrival) << "a call holds whole arrivals beyond sink_batch - 1, one at most";
    gathered[static_cast<std::size_t>(c.tick)].insert(gathered[static_cast<std::size_t>(c.tick)].end(), c.pairs.begin(), c.pairs.end());
  }
  EXPECT_GT(mid_tick_calls, 5u);
  for (Tick t = 0; t < 6; ++t) EXPECT_EQ(gathered[static_cast<std::size_t>(t)], whole[t].pairs) << "tick " << t;
}

// THE PROCESSING ORDER (stage.hpp): within one stream, the 4x4x4 block of the zone (from the zone's corner)
// in bands of StageConfig::band_rows rows of blocks, band by band, each plane by plane, row by row, x
// fastest; then the cell in the block, then the name, whatever order the events came in. Seen through
// one-stream queries, whose sinks get one match per arrival, in processing order. On every way the stage
// orders a tick: a small grid (one counting sort by rank), with bands of 8 rows (one band: the grid has 7
// rows), of 1 and of the stage's choice (0); a
// grid of 280,908 blocks with 30,000 events (by slab of the order first, a band's plane, then by rank
// within each: the counts per block of the whole grid would not stay in the core's cache), bands of 8 and
// 3 rows; and the same grid with 3,000 (a comparison sort). band_rows 0 is the stage's choice (band_rows_of):
// one band on the small zone, bands of 16 rows on the large one (its planes hold 102 x 102 blocks).
TEST(CepStage, EachStreamsArrivalsAreProcessedInBandBlockCellAndNameOrderOnEveryGrid) {
  EXPECT_EQ(band_rows_of(StageConfig{{20, 20, 20}}), std::numeric_limits<std::size_t>::max());
  EXPECT_EQ(band_rows_of(StageConfig{{400, 400, 100}}), 16u);
  EXPECT_EQ(band_rows_of(StageConfig{{200, 200, 200}}), std::numeric_limits<std::size_t>::max());  // bench_cep's 10^5 drones
  EXPECT_EQ(band_rows_of(StageConfig{{431, 431, 431}}), 16u);                                      // and its 10^6
  StageConfig three{{400, 400, 100}};
  three.band_rows = 3;
  EXPECT_EQ(band_rows_of(three), 3u);
  struct Case {
    Zone zone;
    int drones;
    std::size_t band_rows;
  };
  for (const Case& c : {Case{{20, 20, 20, -3, 2, 0}, 500, 8}, Case{{20, 20, 20, -3, 2, 0}, 500, 1}, Case{{20, 20, 20, -3, 2, 0}, 500, 0},
                        Case{{400, 400, 100, 5, 0, -7}, 20000, 0}, Case{{400, 400, 100, 5, 0, -7}, 20000, 3},
                        Case{{400, 400, 100, 5, 0, -7}, 2000, 8}}) {
    SCOPED_TRACE(std::to_string(c.zone.x) + "x" + std::to_string(c.zone.y) + "x" + std::to_string(c.zone.z) + " cells, " +
                 std::to_string(c.drones) + " drones, bands of " + std::to_string(c.band_rows) + " block rows");
    const Zone& z = c.zone;
    std::mt19937_64 rng(11);
    auto coord = [&](std::int32_t low, std::int32_t side) { return low + static_cast<std::int32_t>(rng() % static_cast<unsigned>(side)); };
    std::vector<Event> events;
    for (int d = 0; d < c.drones; ++d) {
      events.push_back(Event::of(DroneLocEvent{static_cast<NameId>(d), coord(z.x0, z.x), coord(z.y0, z.y), coord(z.z0, z.z), 0}, 0));
    }
    for (int b = 0; b < c.drones / 2; ++b) {
      events.push_back(Event::of(MObsEvent{static_cast<NameId>(b), coord(z.x0, z.x), coord(z.y0, z.y), coord(z.z0, z.z), 0}, 0));
    }
    // Several events in one cell, with names out of order.
    for (NameId d : {static_cast<NameId>(c.drones + 2), static_cast<NameId>(c.drones), static_cast<NameId>(c.drones + 1)}) {
      events.push_back(Event::of(DroneLocEvent{d, z.x0 + 5, z.y0 + 6, z.z0 + 7, 0}, 0));
    }
    std::shuffle(events.begin(), events.end(), rng);
    StageConfig config{z, 50, 1u << 16};
    config.band_rows = c.band_rows;
    CepStage stage(config);
    std::vector<Event> seen[2];
    for (int s = 0; s < 2; ++s) {
      stage.add_query(parse_epl(s == 0 ? "select A.droneName from DroneLocEvent.win:time(1 sec) A"
                                       : "select O.obstacleName from MObsEvent.win:time(1 sec) O"),
                      [&seen, s](const MatchBatch& b) {
                        for (const Match& m : b.matches()) seen[s].push_back(*m.a);
                      });
    }
    stage.process_tick(0, events);
    // The rule, from the zone's geometry: the band of the block's row (block rows counted from 1: row 0 is
    // the stage's padding), then the block by plane, row and x, then the cell, then the name.
    auto key = [&](const Event& e) {
      const std::int32_t x = e.x - z.x0, y = e.y - z.y0, w = e.z - z.z0;
      const std::size_t band = static_cast<std::size_t>(y / 4 + 1) / band_rows_of(config);
      return std::tuple{band, w / 4, y / 4, x / 4, (x % 4) + 4 * ((y % 4) + 4 * (w % 4)), e.name};
    };
    for (int s = 0; s < 2; ++s) {
      const StreamType type = s == 0 ? StreamType::DroneLocEvent : StreamType::MObsEvent;
      std::vector<Event> want;
      std::copy_if(events.begin(), events.end(), std::back_inserter(want), [&](const Event& e) { return e.type == type; });
      std::sort(want.begin(), want.end(), [&](const Event& a, const Event& b) { return key(a) < key(b); });
      ASSERT_EQ(seen[s].size(), want.size());
      for (std::size_t i = 0; i < want.size(); ++i) {
        ASSERT_EQ(key(seen[s][i]), key(want[i])) << "stream " << s << ", arrival " << i;
      }
    }
  }
}

// A sink that throws mid-tick: process_tick lets the exception out, and the next tick's matches are what a
// stage whose sink never threw emits (the windows hold the interrupted tick's events).
TEST(CepStage, AfterASinkThrowsMidTickTheNextTickRunsNormally) {
  auto run = [](bool throw_once) {
    StageConfig config{Zone{12, 12, 12}, 50, 4096};
    config.sink_batch = 4;
    config.rebuild_chunk = 1;  // the sink throws while the index is still being rebuilt in steps
    CepStage stage(config);
    bool armed = throw_once;
    std::vector<std::pair<NameId, NameId>> got;
    stage.add_query(parse_epl(paper_query_text(1)), [&](const MatchBatch& b) {
      if (armed && b.tick() == 1) {
        armed = false;
        throw std::runtime_error("sink failed");
      }
      if (b.first_of_tick()) got.clear();
      for (const Match& m : b.matches()) got.emplace_back(m.a->name, m.b->name);
    });
    for (Tick t = 0; t < 3; ++t) {
      std::vector<Event> events;
      // Two groups of 8 close drones, 7 cells apart along z: the far group's blocks are beyond what the
      // index rebuild has reached when the sink throws on the near group's first matches.
      for (NameId d = 0; d < 16; ++d) {
        events.push_back(Event::of(DroneLocEvent{d, static_cast<std::int32_t>(3 + t + d % 2), 3 + static_cast<std::int32_t>(d / 2 % 2),
                                                 3 + static_cast<std::int32_t>(d / 4 % 2 + 7 * (d / 8)), 50 * t},
                                   t));
      }
      if (throw_once && t == 1) {
        EXPECT_THROW(stage.process_tick(t, events), std::runtime_error);
      } else {
        stage.process_tick(t, events);
      }
    }
    return got;  // tick 2's matches
  };
  const auto normal = run(false), after_throw = run(true);
  EXPECT_FALSE(normal.empty());
  EXPECT_EQ(after_throw, normal);
}

// On the vector kernels (AVX-512, AVX2), a drone's Listing 1 probe (the drone window) and Listing 3 probe
// (the birds' window) have the same rows: the two windows share an index and the probes run as one paired
// scan. Listing 2's rows differ (a 3x3x3 box), so it pairs with neither; the portable kernel does not pair
// (the differential suite checks what paired scans emit).
TEST(CepStage, ThePaperQueriesOneAndThreePairTheirDroneProbesOnTheVectorKernels) {
  for (ScanKernel kernel : {ScanKernel::avx512, ScanKernel::avx2, ScanKernel::portable}) {
    if (!scan_kernel_supported(kernel)) continue;
    SCOPED_TRACE(std::string(to_string(kernel)));
    StageConfig config{{20, 20, 20}, 50, 1024};
    config.scan = kernel;
    CepStage stage(config);
    QueryId ids[3];
    for (int listing = 1; listing <= 3; ++listing) ids[listing - 1] = stage.add_query(parse_epl(paper_query_text(listing)), {});
    const bool pairs = kernel != ScanKernel::portable;
    EXPECT_EQ(stage.plan(ids[0]).paired_with, pairs ? std::vector<QueryId>{ids[2]} : std::vector<QueryId>{});
    EXPECT_EQ(stage.plan(ids[2]).paired_with, pairs ? std::vector<QueryId>{ids[0]} : std::vector<QueryId>{});
    EXPECT_TRUE(stage.plan(ids[1]).paired_with.empty());
  }
}

TEST(CepStage, AScanKernelTheCpuCannotRunIsRefusedAndBestResolvesToOneItCan) {
  const CepStage best(StageConfig{Zone{8, 8, 8}, 50, 64});
  EXPECT_NE(best.scan_kernel(), ScanKernel::best);
  EXPECT_TRUE(scan_kernel_supported(best.scan_kernel()));
  for (ScanKernel k : {ScanKernel::avx512, ScanKernel::avx2, ScanKernel::portable}) {
    StageConfig c{Zone{8, 8, 8}, 50, 64};
    c.scan = k;
    if (scan_kernel_supported(k)) {
      EXPECT_EQ(CepStage(c).scan_kernel(), k);
    } else {
      try {
        CepStage refused(c);
        ADD_FAILURE() << "an unsupported kernel was accepted: " << to_string(k);
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(std::string(to_string(k))), std::string::npos) << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace swarmgrid::cep
