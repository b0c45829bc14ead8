// bench_cep: events per second through the CEP stage, against the reference evaluator and against ingest
// alone, for 10^3 to 10^6 live drones, in one run.
//
// The swarm (bench_swarm.hpp, shared with cep_ticks) keeps the density of the paper's Experiment 4: 80 cells
// per drone, half as many birds and static obstacles as drones. Windows are the paper's (1 sec = 20 ticks of
// 50 ms), warmed to steady state before measuring.
//
// Cases (the number is the count of live drones):
//   Stage/PaperQueries/N   the three paper queries on one stage: push (one producer) + drain + admit + order +
//                          windows + spatial joins + sinks (count matches); all events of a tick
//   Stage/PaperQueriesAvx2Scan/N, Stage/PaperQueriesPortableScan/N   the same with StageConfig::scan = avx2
//                          or portable instead of the best kernel the CPU has (AVX-512 where it has it),
//                          for the comparison in the same run (skipped on a CPU without the kernel)
//   Stage/PaperQueriesWholeTickSink/N   the same with StageConfig::sink_batch = 0: each query's matches of a
//                          tick handed over in one call at its end (the buffer grows with the tick) instead of
//                          in calls of 8,192 (the default), for the comparison in the same run
//   Stage/PaperQueriesWholeRebuild/N   the same with StageConfig::rebuild_chunk = 0: each window's index
//                          rebuilt whole before the tick's first arrival is matched, instead of in steps of
//                          256 blocks between the probes (the default), for the comparison in the same run
//   Stage/PaperQueriesOneBand/N   the same with the arrivals ordered in one band, plane by plane over the whole
//                          zone (StageConfig::band_rows = SIZE_MAX) instead of the stage's choice, bands of 16
//                          rows of blocks at 10^6 drones (band_rows_of), for the comparison in the same run
//   Stage/PaperQueriesReadingSink/N   the same with sinks that read every match (both events' names and x,
//                          summed) instead of counting them (MatchBatch::size()): what a sink that uses its
//                          matches, such as the prediction sinks, adds, for the comparison in the same run
//   Stage/PaperQueriesPredictionSinks/N   the same with the prediction sinks (PredictionSinks: Algorithm 1's
//                          rules, the queries' matches turned into each drone's hazards) and their publish()
//                          after each tick, as the runtime runs them: the stage in real use
//   Stage/Listing1/N       the same, with Listing 1 only (the drone-drone self-join)
//   Reference/Listing1/N   the brute-force reference on Listing 1, its windows primed with the same 19
//                          ticks of history; a measured tick carries 200 drones' reports (its cost per
//                          event is the window scan, whatever the number of arrivals)
//   Ingest/N               push and drain alone, no processing (after 3 warm-up ticks)
//
// The stage cases also report where an event's time went, in ns per event (StagePhaseTimes): ns_drain,
// ns_admit, ns_order, ns_insert, ns_index, ns_match, ns_sink (the rest is the push).
//
// Reproduce: build/release/bench/bench_cep --benchmark_repetitions=3 --benchmark_format=json --benchmark_out=cep.json
//            /usr/bin/python3 bench/cep_table.py cep.json     (the medians; docs/cep-speed.md)

#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_swarm.hpp"
#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/cep/reference.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace {

using namespace swarmgrid::cep;
using swarmgrid::bench::Swarm;
using swarmgrid::bench::kWarmTicks;

// sink_batch: StageConfig::sink_batch (0: the tick's matches in one call per query).
// rebuild_chunk: StageConfig::rebuild_chunk (0: each index rebuilt whole before the tick's matching).
// band_rows: StageConfig::band_rows (0: the stage's choice for the zone, band_rows_of).
// sinks: count the matches, read every match (both events), or the prediction sinks (all_queries only).
enum class Sinks { count, read, predict };
void run_stage(benchmark::State& state, bool all_queries, ScanKernel kernel = ScanKernel::best,
               std::size_t sink_batch = StageConfig{}.sink_batch, std::size_t rebuild_chunk = StageConfig{}.rebuild_chunk,
               std::size_t band_rows = StageConfig{}.band_rows, Sinks sinks = Sinks::count) {
  if (!scan_kernel_supported(kernel)) {
    state.SkipWithError(("this CPU cannot run the " + std::string(to_string(kernel)) + " scan kernel").c_str());
    return;
  }
  const std::int64_t n = state.range(0);
  Swarm swarm(n);
  StageConfig config{swarm.zone(), 50, 1u << 23};
  config.scan = kernel;
  config.sink_batch = sink_batch;
  config.rebuild_chunk = rebuild_chunk;
  config.band_rows = band_rows;
  CepStage stage(config);
  state.SetLabel(std::string(to_string(stage.scan_kernel())));
  std::uint64_t matches = 0;
  std::int64_t checksum = 0;
  auto count = [&](const MatchBatch& b) { matches += b.size(); };
  auto read_all = [&](const MatchBatch& b) {
    for (const Match& m : b.matches()) {
      checksum += static_cast<std::int64_t>(m.a->name) + m.a->x + static_cast<std::int64_t>(m.b->name) + m.b->x;
      ++matches;
    }
  };
  const Sink sink = sinks == Sinks::read ? Sink(read_all) : Sink(count);
  std::unique_ptr<PredictionSinks> predict;
  if (sinks == Sinks::predict) {
    predict = std::make_unique<PredictionSinks>(stage, nullptr);  // its own three queries
  } else {
    for (int listing = 1; listing <= (all_queries ? 3 : 1); ++listing) stage.add_query(parse_epl(paper_query_text(listing)), sink);
  }
  auto producer = stage.queue().make_producer();
  Tick t = 0;
  for (; t < kWarmTicks; ++t) {
    const auto events = swarm.tick(t, !all_queries);
    producer.push_bulk(events.data(), events.size());
    stage.process_tick(t);
    if (predict) predict->publish();
  }
  std::int64_t events_done = 0;
  matches = 0;
  const std::uint64_t matches_before = stage.counters().matches;
  std::uint64_t hazards = 0;
  const StagePhaseTimes before = stage.phase_times();
  for (auto _ : state) {
    state.PauseTiming();
    const auto events = swarm.tick(t, !all_queries);
    state.ResumeTiming();
    producer.push_bulk(events.data(), events.size());
    stage.process_tick(t++);
    if (predict) {
      predict->publish();
      hazards += predict->current()->size();
    }
    events_done += static_cast<std::int64_t>(events.size());
  }
  if (predict) matches = stage.counters().matches - matches_before;
  state.SetItemsProcessed(events_done);
  // Where an event's time went (ns per event, the measured ticks only).
  const StagePhaseTimes& after = stage.phase_times();
  const double per = 1.0 / static_cast<double>(std::max<std::int64_t>(events_done, 1));
  state.counters["ns_drain"] = (after.drain_ns - before.drain_ns) * per;
  state.counters["ns_admit"] = (after.admit_ns - before.admit_ns) * per;
  state.counters["ns_order"] = (after.order_ns - before.order_ns) * per;
  state.counters["ns_insert"] = (after.insert_ns - before.insert_ns) * per;
  state.counters["ns_index"] = (after.index_ns - before.index_ns) * per;
  state.counters["ns_match"] = (after.match_ns - before.match_ns) * per;
  state.counters["ns_sink"] = (after.sink_ns - before.sink_ns) * per;
  state.counters["matches_per_event"] = static_cast<double>(matches) / static_cast<double>(std::max<std::int64_t>(events_done, 1));
  state.counters["window_events"] = static_cast<double>(stage.window_events());
  if (predict) state.counters["hazards_per_event"] = static_cast<double>(hazards) / static_cast<double>(std::max<std::int64_t>(events_done, 1));
  benchmark::DoNotOptimize(checksum);
}

void BM_StagePaperQueries(benchmark::State& state) { run_stage(state, true); }
void BM_StageListing1(benchmark::State& state) { run_stage(state, false); }
void BM_StagePaperQueriesReadingSink(benchmark::State& state) {
  run_stage(state, true, ScanKernel::best, StageConfig{}.sink_batch, StageConfig{}.rebuild_chunk, StageConfig{}.band_rows, Sinks::read);
}
void BM_StagePaperQueriesPredictionSinks(benchmark::State& state) {
  run_stage(state, true, ScanKernel::best, StageConfig{}.sink_batch, StageConfig{}.rebuild_chunk, StageConfig{}.band_rows, Sinks::predict);
}
void BM_StagePaperQueriesAvx2(benchmark::State& state) { run_stage(state, true, ScanKernel::avx2); }
void BM_StagePaperQueriesPortable(benchmark::State& state) { run_stage(state, true, ScanKernel::portable); }
void BM_StagePaperQueriesWholeTick(benchmark::State& state) { run_stage(state, true, ScanKernel::best, 0); }
void BM_StagePaperQueriesWholeRebuild(benchmark::State& state) {
  run_stage(state, true, ScanKernel::best, StageConfig{}.sink_batch, 0);
}
void BM_StagePaperQueriesOneBand(benchmark::State& state) {
  run_stage(state, true, ScanKernel::best, StageConfig{}.sink_batch, StageConfig{}.rebuild_chunk, std::numeric_limits<std::size_t>::max());
}

void BM_ReferenceListing1(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  Swarm swarm(n);
  const StageConfig config{swarm.zone(), 50, 1u << 23};
  ReferenceEvaluator reference(config, parse_epl(paper_query_text(1)));
  Tick t = 0;
  for (; t < kWarmTicks - 1; ++t) reference.prime(t, swarm.tick(t, true));
  std::int64_t events_done = 0;
  std::uint64_t matches = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto events = swarm.tick(t, true, 200);
    state.ResumeTiming();
    matches += reference.process_tick(t++, events).size();
    events_done += static_cast<std::int64_t>(events.size());
  }
  state.SetItemsProcessed(events_done);
  state.counters["matches_per_event"] = static_cast<double>(matches) / static_cast<double>(std::max<std::int64_t>(events_done, 1));
}

void BM_Ingest(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  Swarm swarm(n);
  EventQueue queue(1u << 23);
  auto producer = queue.make_producer();
  std::vector<Event> drained;
  Tick t = 0;
  // Warm up as the stage cases do: the queue's blocks are allocated by the first fills and reused after.
  for (; t < 3; ++t) {
    const auto events = swarm.tick(t);
    producer.push_bulk(events.data(), events.size());
    drained.clear();
    queue.drain(drained);
  }
  std::int64_t events_done = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto events = swarm.tick(t++);
    drained.clear();
    drained.reserve(events.size());
    state.ResumeTiming();
    producer.push_bulk(events.data(), events.size());
    queue.drain(drained);
    benchmark::DoNotOptimize(drained.data());
    events_done += static_cast<std::int64_t>(events.size());
  }
  state.SetItemsProcessed(events_done);
}

}  // namespace

// MinTime 2 s: at 10^6 drones a tick takes about a second, and one iteration is too noisy on a shared VM.
BENCHMARK(BM_StagePaperQueries)->Name("Stage/PaperQueries")->RangeMultiplier(10)->Range(1000, 1000000)->MinTime(2.0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StagePaperQueriesAvx2)->Name("Stage/PaperQueriesAvx2Scan")->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StagePaperQueriesPortable)->Name("Stage/PaperQueriesPortableScan")->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StagePaperQueriesWholeTick)->Name("Stage/PaperQueriesWholeTickSink")->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StagePaperQueriesWholeRebuild)->Name("Stage/PaperQueriesWholeRebuild")->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StagePaperQueriesOneBand)->Name("Stage/PaperQueriesOneBand")->Arg(1000000)->MinTime(2.0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StagePaperQueriesReadingSink)->Name("Stage/PaperQueriesReadingSink")->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StagePaperQueriesPredictionSinks)->Name("Stage/PaperQueriesPredictionSinks")->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StageListing1)->Name("Stage/Listing1")->RangeMultiplier(10)->Range(1000, 1000000)->MinTime(2.0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferenceListing1)->Name("Reference/Listing1")->Arg(1000)->Arg(10000)->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ingest)->Name("Ingest")->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
