// Differential test: on random seeded streams the fast stage (spatial joins, shared indexed windows) and
// the brute-force reference evaluator emit the same matches, tick by tick, for every query below: the
// paper's three, variations on their shape (unique windows, every bracket form, offsets written with '+'),
// and queries that run on the general path. The streams include duplicates, late, early and out-of-range
// events, so that the admission rules are compared too.

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "swarmgrid/cep/reference.hpp"
#include "swarmgrid/cep/stage.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::cep {
namespace {

using Key = std::tuple<int, NameId, Tick, int, int, int>;
using MatchKey = std::pair<Key, Key>;

Key key_of(const Event& e) { return {static_cast<int>(e.type), e.name, e.tick, e.x, e.y, e.z}; }

const char* const kQueries[] = {
    nullptr,  // the paper's listings 1-3 are added from paper_query_text
    "select A.droneName from DroneLocEvent.std:unique(droneName) A, DroneLocEvent.win:time(300 msec) B "
    "where A.droneName != B.droneName and A.x in [B.x-1:B.x+1] and A.y in [B.y-1:B.y+1] and A.z in [B.z-1:B.z+1]",
    "select A.droneName from DroneLocEvent.win:time(400 msec) A, MObsEvent.std:unique(obstacleName) O "
    "where A.x in (O.x-2:O.x+2] and A.y in [O.y-1:O.y+1) and A.z = O.z and not (A.x = O.x and A.y = O.y)",
    "select A.droneName from DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec) B "
    "where A.x + 1 in [B.x : B.x + 3] and A.y = B.y - 1 and A.z in [B.z - 1 : B.z] and A.droneName != B.droneName",
    "select A.droneName from DroneLocEvent.win:time(500 msec) A, SObsEvent.win:time(1 hour) O "
    "where A.x = O.x and A.y < O.y",  // general path: y and z unbounded
    "select A.droneName from DroneLocEvent.win:time(200 msec) A, MObsEvent.win:time(200 msec) O "
    "where (A.x = O.x and A.y = O.y) or A.z = 0",  // general path: a disjunction at the top
    "select A.droneName from DroneLocEvent.win:time(1 sec) A where A.x in [2:5) and A.z != 1",
    "select A.x from SObsEvent.win:time(1 hour) A, MObsEvent.win:time(150 msec) B "
    "where A.x in [B.x-1:B.x+1] and A.y in [B.y-1:B.y+1] and A.z in [B.z-1:B.z+1]",
    // A box 19 cells wide in x: rows of up to 6 index blocks, split into rows of at most 4 and clipped at
    // both ends of the zone.
    "select A.droneName from DroneLocEvent.win:time(250 msec) A, DroneLocEvent.win:time(250 msec) B "
    "where A.droneName != B.droneName and A.x in [B.x-9:B.x+9] and A.y in [B.y-1:B.y+1] and A.z = B.z",
    // A box 11 cells tall in y and z: its rows reach 2 blocks beyond the arrival's there, past the one layer of
    // empty blocks around the zone, so an arrival near the zone's edge takes the clipped path (the paper's
    // boxes, which reach 1 block, never do: Task::always_interior).
    "select A.droneName from DroneLocEvent.win:time(300 msec) A, MObsEvent.win:time(300 msec) O "
    "where A.x in [O.x-1:O.x+1] and A.y in [O.y-5:O.y+5] and A.z in [O.z-5:O.z+5]",
    // Listing 3's shape over a drones' window of one tick: every drone expires at the next tick, before its
    // arrivals are matched, so a bird's probe finds no drone and a drone's finds the birds of 20 ticks.
    "select A.droneName from DroneLocEvent.win:time(50 msec) A, MObsEvent.win:time(1 sec) O "
    "where A.x in [O.x-2:O.x+2] and A.y in [O.y-2:O.y+2] and A.z in [O.z-2:O.z+2] and (A.x = O.x or A.y = O.y or A.z = O.z)",
    // Ranges written high bound first, which Esper swaps (each bound keeping its bracket): the spatial
    // compiler's box and the reference's evaluation must agree on it.
    "select A.droneName from DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec) B "
    "where A.droneName != B.droneName and A.x in [B.x+1:B.x-1] and A.y in [B.y+2:B.y-2) and A.z = B.z",
};

// Two queries of Listing 3's shape over a 2-second birds' window and the static obstacles' window: on a
// vector kernel (AVX-512 or AVX2) a drone's probes of the two run as one paired scan (the windows share an index), beside
// the paper's Listing 1 and 3 pair; the static obstacles' window is then probed alone, tagged, by Listing 2.
const char* const kPairedShape[] = {
    "select A.droneName from DroneLocEvent.win:time(1 sec) A, MObsEvent.win:time(2 sec) O where A.x in [O.x-2:O.x+2] "
    "and A.y in [O.y-2:O.y+2] and A.z in [O.z-2:O.z+2] and (A.x = O.x or A.y = O.y or A.z = O.z)",
    "select A.droneName from DroneLocEvent.win:time(1 sec) A, SObsEvent.win:time(1 hour) O where A.x in [O.x-2:O.x+2] "
    "and A.y in [O.y-2:O.y+2] and A.z in [O.z-2:O.z+2] and (A.x = O.x or A.y = O.y or A.z = O.z)",
};

// The name an entity reports (its stream, its index, the tick); null: its index.
using NameMap = std::function<NameId(StreamType, std::size_t, Tick)>;

struct World {
  Zone zone;
  std::vector<std::array<int, 3>> drones, birds, statics;
  NameMap names;
  NameId name(StreamType s, std::size_t i, Tick t) const { return names ? names(s, i, t) : static_cast<NameId>(i); }
};

std::vector<Event> random_tick(World& w, Tick t, std::mt19937_64& rng) {
  std::vector<Event> out;
  auto step = [&](std::array<int, 3>& p) {
    const int axis = static_cast<int>(rng() % 3);
    const int dir = rng() % 2 ? 1 : -1;
    const int low = axis == 0 ? w.zone.x0 : axis == 1 ? w.zone.y0 : w.zone.z0;
    const int side = axis == 0 ? w.zone.x : axis == 1 ? w.zone.y : w.zone.z;
    p[static_cast<std::size_t>(axis)] = std::clamp(p[static_cast<std::size_t>(axis)] + dir, low, low + side - 1);
  };
  for (std::size_t d = 0; d < w.drones.size(); ++d) {
    if (rng() % 3 != 0) step(w.drones[d]);
    auto& p = w.drones[d];
    out.push_back(Event::of(DroneLocEvent{w.name(StreamType::DroneLocEvent, d, t), p[0], p[1], p[2], 50 * t}, t));
  }
  for (std::size_t b = 0; b < w.birds.size(); ++b) {
    if (rng() % 5 == 0) step(w.birds[b]);
    auto& p = w.birds[b];
    if (rng() % 4 != 0) out.push_back(Event::of(MObsEvent{w.name(StreamType::MObsEvent, b, t), p[0], p[1], p[2], 50 * t}, t));
  }
  // Static obstacles are reported when first seen; some twice (duplicates), once much later.
  for (std::size_t s = 0; s < w.statics.size(); ++s) {
    if (rng() % 15 == 0) {
      auto& p = w.statics[s];
      out.push_back(Event::of(SObsEvent{w.name(StreamType::SObsEvent, s, t), p[0], p[1], p[2]}, t));
    }
  }
  // Noise: a duplicate drone report, a late one, an early one, an out-of-range one.
  if (!out.empty() && rng() % 2 == 0) {
    Event dup = out[rng() % out.size()];
    dup.x = static_cast<std::int32_t>(rng() % static_cast<unsigned>(w.zone.x));
    out.push_back(dup);
  }
  if (t > 0 && rng() % 3 == 0) out.push_back(Event::of(DroneLocEvent{0, 1, 1, 1, 0}, t - 1));
  if (rng() % 4 == 0) out.push_back(Event::of(DroneLocEvent{static_cast<NameId>(w.drones.size()), 3, 3, 1, 0}, t + 1 + static_cast<Tick>(rng() % 3)));
  if (rng() % 4 == 0) out.push_back(Event::of(MObsEvent{99, w.zone.x0 + w.zone.x, w.zone.y0, w.zone.z0, 0}, t));
  std::shuffle(out.begin(), out.end(), rng);  // the queue gives no global order
  return out;
}

// One world: a zone and how many entities fly in it.
struct Setup {
  Zone zone;
  int drones, birds, statics;
};
// A small zone (every entity near every other, 2x2x1 index blocks) and a larger one whose corner is not
// at the origin and whose sides are not multiples of the 4-cell index blocks (partial blocks, probes
// across block boundaries and the zone's edges).
constexpr Setup kSmall{{8, 8, 4, 0, 0, 0}, 14, 5, 10};
constexpr Setup kLarge{{13, 11, 9, -2, -1, 3}, 45, 15, 30};
// A sparse one: few birds and static obstacles in a zone of 3,072 cells, so that the stage's cell filter in
// front of the probes of those windows stays on (their events cover under a quarter of the cells) while
// drones fly in and out of their reach.
constexpr Setup kSparse{{16, 16, 12, 0, -4, 0}, 60, 8, 24};
// A wide one, of 13 x 13 x 13 index blocks (the padding included): more than StageConfig::rebuild_chunk's
// default step, so that the indexes are rebuilt in several steps a tick.
constexpr Setup kWide{{44, 43, 41, -3, 0, 2}, 600, 200, 300};

// The setup's entities at random cells of its zone.
World make_world(const Setup& setup, std::mt19937_64& rng) {
  World w;
  w.zone = setup.zone;
  const Zone& z = setup.zone;
  auto random_cell = [&] {
    return std::array<int, 3>{z.x0 + int(rng() % unsigned(z.x)), z.y0 + int(rng() % unsigned(z.y)), z.z0 + int(rng() % unsigned(z.z))};
  };
  for (int d = 0; d < setup.drones; ++d) w.drones.push_back(random_cell());
  for (int b = 0; b < setup.birds; ++b) w.birds.push_back(random_cell());
  for (int s = 0; s < setup.statics; ++s) w.statics.push_back(random_cell());
  return w;
}

// Every batch's arrived_matches(need), for each need: exactly its matches whose events named by need have
// the batch's tick (read from the events), in the same order. A one-stream match (no b) counts its b as
// arrived. `filtered` counts the matches some need left out, so that a run can show the check was not empty.
void expect_arrived_matches_filter_by_tick(const MatchBatch& b, std::size_t& filtered) {
  for (Arrived need : {Arrived::a, Arrived::b, Arrived::both}) {
    std::vector<std::pair<const Event*, const Event*>> want, got;
    for (const Match& m : b.matches()) {
      const bool a_now = m.a->tick == b.tick(), b_now = !m.b || m.b->tick == b.tick();
      const bool keep = need == Arrived::a ? a_now : need == Arrived::b ? b_now : a_now && b_now;
      if (keep) {
        want.emplace_back(m.a, m.b);
      } else {
        ++filtered;
      }
    }
    for (const Match& m : b.arrived_matches(need)) got.emplace_back(m.a, m.b);
    EXPECT_EQ(got, want) << "tick " << b.tick() << ", need " << static_cast<int>(need);
  }
}

// A sink that keeps the tick's matches as keys in `into` (gathered over the tick's calls), and checks each
// batch's arrived_matches (above).
Sink collect_into(std::vector<MatchKey>& into, std::size_t* filtered = nullptr) {
  return [&into, filtered](const MatchBatch& b) {
    if (b.first_of_tick()) into.clear();
    for (const Match& m : b.matches()) into.emplace_back(key_of(*m.a), m.b ? key_of(*m.b) : Key{});
    std::size_t left_out = 0;
    expect_arrived_matches_filter_by_tick(b, left_out);
    if (filtered) *filtered += left_out;
  };
}

// A stream is drawn from `seed`; a stream on which the query never matches would prove nothing (a sparse
// zone's birds may never come near its static obstacles), so up to kAttempts streams are drawn, each from
// the seed derived from the one before, until one has matches. Replay: SWARMGRID_SEED is the test's base
// seed (traced by the TEST); the stream's own seed is traced here.
constexpr int kAttempts = 16;
std::uint64_t next_stream_seed(std::uint64_t seed) { return seed * 6364136223846793005ull + 1442695040888963407ull; }

std::string describe(const Setup& setup, ScanKernel kernel, std::size_t sink_batch, std::size_t rebuild_chunk, std::size_t band_rows) {
  return std::string(&setup == &kSmall ? "small zone" : &setup == &kLarge ? "large zone" : "sparse zone") + ", " +
         std::string(to_string(kernel)) + " scan kernel, sink_batch " + std::to_string(sink_batch) + ", rebuild_chunk " +
         std::to_string(rebuild_chunk) + ", band_rows " + std::to_string(band_rows);
}

// sink_batch: StageConfig::sink_batch (a small one hands the matches over in many calls within each tick).
// rebuild_chunk: StageConfig::rebuild_chunk. These zones have 48 to 180 index blocks, fewer than the
// default's 256: 1 (a step before almost every arrival) makes the arrivals read indexes merged only just
// past their probes' reach, every tick; 0 rebuilds them whole first. band_rows: StageConfig::band_rows; these
// zones have 5 to 7 rows of blocks, fewer than the default's 8: 2 makes the arrivals run in several bands,
// whose edges the rebuild's halo rows must serve (Slabs, stage/processing_order.hpp); 0, the stage's choice, is one band here.
StageConfig config_for(const World& w, ScanKernel kernel, std::size_t sink_batch, std::size_t rebuild_chunk, std::size_t band_rows) {
  StageConfig config{w.zone, 50, 4096};
  config.scan = kernel;
  config.sink_batch = sink_batch;
  config.rebuild_chunk = rebuild_chunk;
  config.band_rows = band_rows;
  return config;
}

// A spatial query added to a running stage indexes the events its windows already hold: from the tick
// after it is added, it emits what the same query emits on a stage that had it from the start. The windows
// exist before (a general-path query over the same streams and windows creates them), so the late query's
// index is built from the ring mid-stream (make_spatial), not from an empty window.
void run_added_late(const std::string& late, const std::string& carrier, Tick add_at, std::uint64_t seed) {
  SCOPED_TRACE("stream seed " + std::to_string(seed));
  SCOPED_TRACE(late);
  std::mt19937_64 rng(seed);
  World w = make_world(kLarge, rng);
  const StageConfig config{w.zone, 50, 4096};
  CepStage from_start(config), added(config);
  std::vector<MatchKey> want, got;
  from_start.add_query(parse_epl(late), collect_into(want));
  added.add_query(parse_epl(carrier), [](const MatchBatch&) {});
  std::size_t compared = 0;
  for (Tick t = 0; t < 70; ++t) {
    const std::vector<Event> events = random_tick(w, t, rng);
    from_start.process_tick(t, events);
    added.process_tick(t, events);
    if (t == add_at) {
      const QueryId id = added.add_query(parse_epl(late), collect_into(got));
      ASSERT_EQ(added.plan(id).kind, PlanKind::spatial);
    } else if (t > add_at) {
      std::sort(want.begin(), want.end());
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, want) << "tick " << t;
      compared += got.size();
    }
  }
  EXPECT_GT(compared, 0u) << "no match compared: the test would prove nothing";
}

TEST(CepDifferential, ASpatialQueryAddedToARunningStageIndexesTheEventsItsWindowsHold) {
  const auto base = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(base));  // the streams' seeds derive from it
  // Listing 1 over windows a general-path query created.
  run_added_late(std::string(paper_query_text(1)),
                 "select A.droneName from DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec) B "
                 "where A.x = B.x and A.y < B.y",
                 12, base);
  // A unique window, added late: its ring holds events replaced in earlier ticks by then.
  run_added_late(kQueries[1],
                 "select A.droneName from DroneLocEvent.std:unique(droneName) A, DroneLocEvent.win:time(300 msec) B "
                 "where A.x = B.x and A.y < B.y",
                 40, base + 1);
}

// The queries on ONE stage (one query: the differential case proper; several: as PredictionSinks and the
// runtime use it, the paper's three sharing the drone window, one store and one index probed by two queries,
// an arrival running the tasks of every query over its stream, batches handed over per query), each against
// its own reference, tick by tick, for `ticks` ticks.
void run_together(const std::vector<std::string>& epls, std::uint64_t seed, const Setup& setup, ScanKernel kernel, std::size_t sink_batch,
                  Tick ticks = 60, const NameMap& names = nullptr, std::size_t rebuild_chunk = 1, std::size_t band_rows = 2) {
  SCOPED_TRACE(describe(setup, kernel, sink_batch, rebuild_chunk, band_rows));
  for (int attempt = 0; attempt < kAttempts; ++attempt, seed = next_stream_seed(seed)) {
    SCOPED_TRACE("stream seed " + std::to_string(seed) + " (attempt " + std::to_string(attempt + 1) + ")");
    std::mt19937_64 rng(seed);
    World w = make_world(setup, rng);
    w.names = names;
    const StageConfig config = config_for(w, kernel, sink_batch, rebuild_chunk, band_rows);
    CepStage stage(config);
    if (kernel != ScanKernel::best) {
      ASSERT_EQ(stage.scan_kernel(), kernel);
    }
    std::vector<ReferenceEvaluator> references;
    std::vector<std::vector<MatchKey>> fast(epls.size());
    std::vector<std::size_t> filtered(epls.size(), 0);
    std::vector<QueryId> ids;
    for (std::size_t q = 0; q < epls.size(); ++q) {
      ids.push_back(stage.add_query(parse_epl(epls[q]), collect_into(fast[q], &filtered[q])));
      references.emplace_back(config, parse_epl(epls[q]));
    }
    std::vector<std::size_t> total(epls.size(), 0);
    for (Tick t = 0; t < ticks; ++t) {
      const std::vector<Event> events = random_tick(w, t, rng);
      stage.process_tick(t, events);
      for (std::size_t q = 0; q < epls.size(); ++q) {
        std::vector<MatchKey> slow;
        for (const ReferenceMatch& m : references[q].process_tick(t, events)) slow.emplace_back(key_of(m.a), m.has_b ? key_of(m.b) : Key{});
        std::sort(fast[q].begin(), fast[q].end());
        std::sort(slow.begin(), slow.end());
        ASSERT_EQ(fast[q].size(), slow.size()) << "tick " << t << ", query " << q;
        ASSERT_EQ(fast[q], slow) << "tick " << t << ", query " << q;
        total[q] += slow.size();
      }
    }
    // A query that never matched on this stream: the stream proves nothing for it, draw another.
    if (!std::all_of(total.begin(), total.end(), [](std::size_t n) { return n > 0; })) continue;
    // Every spatial query (windows of several ticks) had matches arrived_matches left out.
    for (std::size_t q = 0; q < epls.size(); ++q) {
      if (stage.plan(ids[q]).kind == PlanKind::spatial) {
        EXPECT_GT(filtered[q], 0u) << "query " << q;
      }
    }
    EXPECT_GT(stage.counters().duplicates, 0u);
    EXPECT_GT(stage.counters().late, 0u);
    EXPECT_GT(stage.counters().out_of_range, 0u);
    return;
  }
  ADD_FAILURE() << kAttempts << " streams left some query without a match: the comparison would prove nothing for it";
}

void run_differential(const std::string& epl, std::uint64_t seed, const Setup& setup, ScanKernel kernel, std::size_t sink_batch,
                      std::size_t rebuild_chunk = 1, std::size_t band_rows = 2) {
  SCOPED_TRACE(epl);
  run_together({epl}, seed, setup, kernel, sink_batch, 80, nullptr, rebuild_chunk, band_rows);
}

TEST(CepDifferential, QueriesSharingAStageEachEmitWhatTheirReferenceEmits) {
  const auto base = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(base));  // the streams' seeds derive from it
  std::vector<std::string> epls;
  for (int listing = 1; listing <= 3; ++listing) epls.emplace_back(paper_query_text(listing));
  epls.emplace_back(kQueries[1]);  // a unique window over the drones beside the shared time window
  epls.emplace_back(kQueries[4]);  // a general-path query over the same windows' streams
  for (const char* q : kPairedShape) epls.emplace_back(q);  // a second paired scan (the vector kernels)
  for (ScanKernel kernel : {ScanKernel::avx512, ScanKernel::avx2, ScanKernel::portable}) {
    if (!scan_kernel_supported(kernel)) continue;
    run_together(epls, base + 7000, kSmall, kernel, 3);
    run_together(epls, base + 7100, kLarge, kernel, StageConfig{}.sink_batch);
    run_together(epls, base + 7200, kSparse, kernel, 5, 60, nullptr, 2);
  }
}

// Listing 3 added before Listing 1, then a self-join of the birds of the same 5x5x5 shape: a drone's
// probes of the birds' window (first) and of the drones' (second) pair, the birds' window the host (tag 0);
// a bird's probes of the drones' window (first, now the guest: tag 1) and of the birds' pair too, so that
// paired scan's first run is the guest's (TwoRuns::first_is_guest), which the paper's order never gives.
TEST(CepDifferential, APairedScanWhoseFirstRunIsTheGuestsEmitsWhatItsReferencesEmit) {
  const auto base = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(base));
  const std::vector<std::string> epls = {
      std::string(paper_query_text(3)), std::string(paper_query_text(1)),
      "select A.obstacleName from MObsEvent.win:time(1 sec) A, MObsEvent.win:time(1 sec) B where A.obstacleName != B.obstacleName "
      "and A.x in [B.x-2:B.x+2] and A.y in [B.y-2:B.y+2] and A.z in [B.z-2:B.z+2] and (A.x = B.x or A.y = B.y or A.z = B.z)"};
  for (ScanKernel kernel : {ScanKernel::avx512, ScanKernel::avx2}) {
    if (!scan_kernel_supported(kernel)) continue;
    SCOPED_TRACE(std::string(to_string(kernel)) + " scan kernel");
    StageConfig config{Zone{12, 12, 12}, 50, 4096};
    config.scan = kernel;
    CepStage stage(config);
    std::vector<QueryId> ids;
    for (const std::string& e : epls) ids.push_back(stage.add_query(parse_epl(e), [](const MatchBatch&) {}));
    // Each query pairs with the others: the drones' pair (Listings 3 and 1), the birds' (Listing 3 and the birds' self-join).
    ASSERT_EQ(stage.plan(ids[0]).paired_with, (std::vector<QueryId>{ids[1], ids[2]}));
    ASSERT_EQ(stage.plan(ids[2]).paired_with, std::vector<QueryId>{ids[0]});
    run_together(epls, base + 7300, kSmall, kernel, 3);
    run_together(epls, base + 7400, kLarge, kernel, StageConfig{}.sink_batch);
  }
}

// The indexes rebuilt in steps while the arrivals are matched (StageConfig::rebuild_chunk) emit the same
// matches in the same order as indexes rebuilt whole before the tick's first arrival: on a zone of 2,197
// index blocks (the differential zones have at most 180, fewer than the default step of 256), for steps
// of 1, 7 and 256 blocks against 0, the paper's three queries, a box 19 cells wide (rows of 4 blocks) and a
// unique window on one stage, on every kernel.
TEST(CepDifferential, IndexesRebuiltInStepsWhileMatchingEmitWhatWholeRebuildsEmit) {
  const auto base = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(base));
  std::vector<std::string> epls;
  for (int listing = 1; listing <= 3; ++listing) epls.emplace_back(paper_query_text(listing));
  epls.emplace_back(kQueries[8]);  // the box 19 cells wide
  epls.emplace_back(kQueries[1]);  // a unique window
  using Emitted = std::tuple<Tick, std::size_t, Key, Key>;  // tick, query, the match
  for (ScanKernel kernel : {ScanKernel::avx512, ScanKernel::avx2, ScanKernel::portable}) {
    if (!scan_kernel_supported(kernel)) continue;
    // Bands of 8 block rows (the zone's 13 rows are 2 bands, and the 19-cell box reaches 3 rows
    // into the next one) and of 1 row (every row a band, each the halo of the one before).
    for (const std::size_t band_rows : {std::size_t{8}, std::size_t{1}}) {
      SCOPED_TRACE(std::string(to_string(kernel)) + " scan kernel, band_rows " + std::to_string(band_rows));
      std::vector<std::vector<Emitted>> emitted;
      for (const std::size_t chunk : std::initializer_list<std::size_t>{0, 1, 7, 256}) {
        std::mt19937_64 rng(base + 9700);
        World w = make_world(kWide, rng);
        StageConfig config{w.zone, 50, 1u << 16};
        config.scan = kernel;
        config.rebuild_chunk = chunk;
        config.band_rows = band_rows;
        CepStage stage(config);
        std::vector<Emitted>& out = emitted.emplace_back();
        for (std::size_t q = 0; q < epls.size(); ++q) {
          stage.add_query(parse_epl(epls[q]), [&out, q](const MatchBatch& b) {
            for (const Match& m : b.matches()) out.emplace_back(b.tick(), q, key_of(*m.a), m.b ? key_of(*m.b) : Key{});
          });
        }
        for (Tick t = 0; t < 24; ++t) stage.process_tick(t, random_tick(w, t, rng));
        ASSERT_GT(out.size(), 10000u) << "too few matches to compare: the test would prove nothing";
        if (emitted.size() > 1) {
          ASSERT_EQ(out.size(), emitted[0].size()) << "rebuild_chunk " << chunk;
          EXPECT_TRUE(out == emitted[0]) << "rebuild_chunk " << chunk << ": other matches, or the same in another order";
        }
      }
    }
  }
}

// Two windows that start sharing an index mid-stream (a query added to a running stage pairs a scan with
// one of an earlier query's: the index is rebuilt from both windows' rings): the earlier query keeps
// emitting what its reference emits, every tick, and the added one, from the tick after it is added, what
// the same query emits on a stage that had it from the start. On each vector kernel the CPU has (they pair
// scans), else on the portable one (which does not: the queries are then checked alone).
void added_query_pairs_mid_stream(std::uint64_t seed, ScanKernel kernel);

TEST(CepDifferential, WindowsThatStartSharingAnIndexMidStreamEmitWhatTheirReferencesEmit) {
  const auto base = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(base));
  std::vector<ScanKernel> kernels;
  for (ScanKernel k : {ScanKernel::avx512, ScanKernel::avx2}) {
    if (scan_kernel_supported(k)) kernels.push_back(k);
  }
  if (kernels.empty()) kernels.push_back(ScanKernel::portable);
  for (ScanKernel kernel : kernels) {
    SCOPED_TRACE(std::string(to_string(kernel)) + " scan kernel");
    added_query_pairs_mid_stream(base + 9000, kernel);
  }
}

void added_query_pairs_mid_stream(std::uint64_t seed, ScanKernel kernel) {
  SCOPED_TRACE("stream seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  World w = make_world(kLarge, rng);
  StageConfig config{w.zone, 50, 4096};
  config.scan = kernel;
  const std::string first(paper_query_text(1)), late(paper_query_text(3));
  CepStage stage(config), from_start(config);
  ReferenceEvaluator reference(config, parse_epl(first));
  std::vector<MatchKey> got_first, got_late, want_late;
  const QueryId id_first = stage.add_query(parse_epl(first), collect_into(got_first));
  // The birds' window exists from the start (a general-path query over it), so the added query's windows
  // hold the same history as the other stage's.
  stage.add_query(parse_epl("select A.droneName from DroneLocEvent.win:time(1 sec) A, MObsEvent.win:time(1 sec) O "
                            "where A.x = O.x and A.y < O.y"),
                  [](const MatchBatch&) {});
  from_start.add_query(parse_epl(late), collect_into(want_late));
  constexpr Tick kAddAt = 15;
  const bool pairs = kernel != ScanKernel::portable;
  std::size_t compared_first = 0, compared_late = 0;
  for (Tick t = 0; t < 60; ++t) {
    const std::vector<Event> events = random_tick(w, t, rng);
    stage.process_tick(t, events);
    from_start.process_tick(t, events);
    std::vector<MatchKey> slow;
    for (const ReferenceMatch& m : reference.process_tick(t, events)) slow.emplace_back(key_of(m.a), m.has_b ? key_of(m.b) : Key{});
    std::sort(got_first.begin(), got_first.end());
    std::sort(slow.begin(), slow.end());
    ASSERT_EQ(got_first, slow) << "tick " << t << ", the first query";
    compared_first += slow.size();
    if (t == kAddAt) {
      const QueryId id_late = stage.add_query(parse_epl(late), collect_into(got_late));
      if (pairs) {
        ASSERT_EQ(stage.plan(id_first).paired_with, std::vector<QueryId>{id_late});
      }
    } else if (t > kAddAt) {
      std::sort(got_late.begin(), got_late.end());
      std::sort(want_late.begin(), want_late.end());
      ASSERT_EQ(got_late, want_late) << "tick " << t << ", the added query";
      compared_late += got_late.size();
    }
  }
  EXPECT_GT(compared_first, 0u) << "the first query never matched: the test would prove nothing";
  EXPECT_GT(compared_late, 0u) << "the added query never matched: the test would prove nothing";
}

// The index keeps names below 2^17 as 16 bits plus the cell byte's bit 7 (narrow), wider ones whole. Names
// here: pairs of drones (and of birds) whose names differ only in bit 16 (the narrow test must tell them
// apart); birds' names equal to drones' (a test across streams must find them equal); from tick 25 half
// the drones report under names of 2^20 and more (new entities: the drones' index turns wide mid-stream,
// and a drone so named probes the birds' index, still narrow, whose names none can equal, though bird 0's
// has the same low 17 bits).
TEST(CepDifferential, NamesAcrossTheNarrowNameColumnsBoundEmitWhatTheirReferencesEmit) {
  const auto base = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(base));
  std::vector<std::string> epls;
  for (int listing = 1; listing <= 3; ++listing) epls.emplace_back(paper_query_text(listing));
  epls.emplace_back("select A.droneName from DroneLocEvent.win:time(500 msec) A, MObsEvent.win:time(500 msec) O "
                    "where A.droneName != O.obstacleName and A.x in [O.x-1:O.x+1] and A.y in [O.y-1:O.y+1] and A.z in [O.z-1:O.z+1]");
  const NameMap names = [](StreamType s, std::size_t i, Tick t) {
    const auto pair = static_cast<NameId>(i / 2 + (i % 2) * 65536);  // i = 2k and 2k + 1: k and k + 2^16
    // Renamed: names whose low 17 bits are 0, which the narrow test would take for bird 0's if it compared
    // only those.
    if (s == StreamType::DroneLocEvent && t >= 25 && i % 2 == 0) return (NameId{1} << 20) + (static_cast<NameId>(i) << 17);
    return pair;
  };
  std::vector<ScanKernel> kernels;
  for (ScanKernel k : {ScanKernel::avx512, ScanKernel::avx2, ScanKernel::portable}) {
    if (scan_kernel_supported(k)) kernels.push_back(k);
  }
  for (ScanKernel kernel : kernels) {
    run_together(epls, base + 9500, kSmall, kernel, 3, 50, names);
    run_together(epls, base + 9600, kLarge, kernel, StageConfig{}.sink_batch, 50, names);
  }
}

TEST(CepDifferential, StageAndReferenceEmitTheSameMatchesOnRandomStreams) {
  const auto base = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(base));  // the streams' seeds derive from it
  std::vector<std::string> queries;
  for (int listing = 1; listing <= 3; ++listing) queries.emplace_back(paper_query_text(listing));
  for (const char* q : kQueries) {
    if (q) queries.emplace_back(q);
  }
  // Every scan kernel this CPU can run (the portable one always).
  std::vector<ScanKernel> kernels;
  for (ScanKernel k : {ScanKernel::avx512, ScanKernel::avx2, ScanKernel::portable}) {
    if (scan_kernel_supported(k)) kernels.push_back(k);
  }
  std::cout << "[ scan kernels ]";
  for (ScanKernel k : kernels) std::cout << ' ' << to_string(k);
  std::cout << '\n';
  for (std::size_t i = 0; i < queries.size(); ++i) {
    for (std::uint64_t run = 0; run < 2; ++run) {
      for (ScanKernel kernel : kernels) {
        // The second small run hands matches over 3 at a time (many calls per tick), the others in one call;
        // it rebuilds the indexes whole before matching, in one band, the others in steps of one block and
        // in bands of 2 rows of blocks.
        run_differential(queries[i], base + 1000 * i + run, kSmall, kernel, run == 0 ? StageConfig{}.sink_batch : 3, run == 0 ? 1 : 0,
                         run == 0 ? 2 : 0);
        if (run == 0) run_differential(queries[i], base + 1000 * i + 100, kLarge, kernel, StageConfig{}.sink_batch);
        if (run == 0) run_differential(queries[i], base + 1000 * i + 200, kSparse, kernel, StageConfig{}.sink_batch);
      }
    }
  }
}

}  // namespace
}  // namespace swarmgrid::cep
