// bench_runtime: T, the wall-clock compute of a whole run of the paper's experiments (Table 3), in the
// deterministic and the concurrent mode, one seed per iteration (seeds 1 to 10 in turn). T is the run's own
// measure (RunMetrics::t_ms: the flight, from building the World to the last tick), reported as manual time;
// scenario generation and the metrics computed after the flight (the lower bounds' shortest paths) are not
// part of it.
//
// Reproduce: build/release/bench/bench_runtime --benchmark_format=json --benchmark_out=runtime.json
//            (docs/results.md)

#include <benchmark/benchmark.h>

#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/run_config.hpp"

namespace {

using namespace swarmgrid::runtime;

void BM_Experiment(benchmark::State& state) {
  const int experiment = static_cast<int>(state.range(0));
  RunConfig config;
  config.mode = state.range(1) == 0 ? RunMode::deterministic : RunMode::concurrent;
  config.threads = static_cast<unsigned>(state.range(2));
  std::uint64_t seed = 1;
  std::uint64_t collisions = 0, ticks = 0;
  const swarmgrid::approaches::Registry registry;
  const swarmgrid::approaches::Approach& proposed = registry.find("proposed");
  for (auto _ : state) {
    state.PauseTiming();
    const Scenario s = paper_experiment(experiment, seed);  // generation is not part of T
    seed = seed % 10 + 1;
    state.ResumeTiming();
    const RunMetrics m = swarmgrid::approaches::run(proposed, s, config);
    state.SetIterationTime(m.t_ms / 1000.0);  // T as the run measures it: the flight, not the metrics after it
    collisions += m.nc;
    ticks += m.ticks;
  }
  state.counters["nc"] = static_cast<double>(collisions);
  state.counters["ticks_per_run"] = static_cast<double>(ticks) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(BM_Experiment)
    ->ArgNames({"experiment", "concurrent", "threads"})
    ->ArgsProduct({{1, 2, 3, 4}, {0}, {1}})
    ->ArgsProduct({{1, 2, 3, 4}, {1}, {1, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
