// cep_ticks: a fixed number of the bench's ticks (bench_swarm.hpp) through a CEP stage running the paper's
// three queries, for instruction counts: where bench_cep measures time, which a shared VM makes noisy,
// callgrind counts the instructions of the same work exactly, run after run. The measured ticks run in
// measured_ticks(), after kWarmTicks ticks that bring the windows to steady state, so that callgrind can
// count them alone:
//
//   valgrind --tool=callgrind --toggle-collect='*measured_ticks*' build/release/bench/cep_ticks --drones 10000 --ticks 10
//
// (docs/cep-speed.md). Prints the scan kernel, the events and the matches of the measured ticks. With
// --sinks predict the queries are PredictionSinks' and publish() runs after each tick (as in the runtime), and
// it prints the hazards' drone-entity pairs instead of the matches.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_swarm.hpp"
#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace {

using namespace swarmgrid::cep;

struct Totals {
  std::uint64_t events = 0, matches = 0;
};

// The measured ticks (a function of its own, not inlined, for callgrind's --toggle-collect).
// after_tick runs after each tick's process_tick (PredictionSinks::publish with --sinks predict).
template <class Producer, class AfterTick>
[[gnu::noinline]] Totals measured_ticks(CepStage& stage, Producer& producer, const std::vector<std::vector<Event>>& ticks, Tick first,
                                        const std::uint64_t& matches, AfterTick after_tick) {
  Totals out;
  const std::uint64_t before = matches;
  Tick t = first;
  for (const auto& events : ticks) {
    producer.push_bulk(events.data(), events.size());
    stage.process_tick(t++);
    after_tick();
    out.events += events.size();
  }
  out.matches = matches - before;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cep_ticks: the bench's ticks through the CEP stage, for instruction counts (callgrind)"};
  std::int64_t drones = 10000;
  int ticks = 10;
  std::string scan = "best";
  app.add_option("--drones", drones, "live drones")->check(CLI::Range(std::int64_t{1}, std::int64_t{10000000}))->capture_default_str();
  app.add_option("--ticks", ticks, "ticks measured, after the warm-up's 20")->check(CLI::Range(1, 100000))->capture_default_str();
  std::map<std::string, ScanKernel> kernels;  // by the names to_string gives them
  for (ScanKernel k : {ScanKernel::best, ScanKernel::avx512, ScanKernel::avx2, ScanKernel::portable}) kernels.emplace(to_string(k), k);
  app.add_option("--scan", scan, "scan kernel (StageConfig::scan)")->check(CLI::IsMember(kernels))->capture_default_str();
  std::size_t band_rows = 0;
  app.add_option("--band-rows", band_rows, "StageConfig::band_rows (0: the stage's choice for the zone)")->capture_default_str();
  std::string sinks = "count";
  app.add_option("--sinks", sinks, "count: sinks that count the matches; predict: PredictionSinks, publish() after each tick")
      ->check(CLI::IsMember({"count", "predict"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const ScanKernel kernel = kernels.at(scan);
  if (!scan_kernel_supported(kernel)) {
    std::fprintf(stderr, "cep_ticks: --scan %s: this CPU or build cannot run that kernel\n", scan.c_str());
    return 2;
  }
  swarmgrid::bench::Swarm swarm(drones);
  StageConfig config{swarm.zone(), 50, 1u << 23};
  config.scan = kernel;
  config.band_rows = band_rows;
  CepStage stage(config);
  std::uint64_t matches = 0;  // with --sinks predict: the hazards' drone-entity pairs (PredictionSinks::Counts)
  std::unique_ptr<PredictionSinks> predict;
  if (sinks == "predict") {
    predict = std::make_unique<PredictionSinks>(stage, nullptr);
  } else {
    for (int listing = 1; listing <= 3; ++listing) {
      stage.add_query(parse_epl(paper_query_text(listing)), [&](const MatchBatch& b) { matches += b.size(); });
    }
  }
  auto after_tick = [&] {
    if (!predict) return;
    predict->publish();
    const auto c = predict->last_counts();
    matches += c.drone_pairs + c.static_pairs + c.moving_pairs;
  };
  auto producer = stage.queue().make_producer();
  Tick t = 0;
  for (; t < swarmgrid::bench::kWarmTicks; ++t) {
    const auto events = swarm.tick(t);
    producer.push_bulk(events.data(), events.size());
    stage.process_tick(t);
    after_tick();
  }
  // The measured ticks' events made first, so that making them is not counted.
  std::vector<std::vector<Event>> measured;
  for (int i = 0; i < ticks; ++i) measured.push_back(swarm.tick(t + static_cast<Tick>(i)));
  const auto begin = std::chrono::steady_clock::now();
  const Totals done = measured_ticks(stage, producer, measured, t, matches, after_tick);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  // The rate is the measured ticks' wall time (push, drain and process, as bench_cep's stage cases), for a
  // quick look; bench_cep is the measurement (repetitions, phase times).
  std::printf("cep_ticks: %lld drones, %d ticks, scan kernel %s: %llu events, %llu %s, %.3f M events/s\n", static_cast<long long>(drones),
              ticks, std::string(to_string(stage.scan_kernel())).c_str(), static_cast<unsigned long long>(done.events),
              static_cast<unsigned long long>(done.matches), predict ? "hazard pairs" : "matches", static_cast<double>(done.events) / seconds / 1e6);
  return 0;
}
