// bench_lockgrid: acquire + release on the lock table, side by side in one run with
//   RawCas        a raw compare-and-swap + release store loop on a plain std::atomic<uint32_t> array of the
//                 same size with the same access pattern (the machine's limit),
//   LockGrid      the atomic lock table (lockgrid/include/swarmgrid/lockgrid/lock_grid.hpp),
//   StripedMutex  the lock-based reference (striped_mutex_lock_grid.hpp, 1024 stripes).
//
// Access patterns (the case name's second part), each with 1 and 2 threads:
//   contended_64         64 cells shared by all threads, random cells
//   own_half_2^20        2^20 cells (4 MB), each thread in its own half (spatial affinity, no sharing)
//   shared_2^20          2^20 cells, every thread anywhere (cache lines bounce between cores)
//   own_half_10^8        10^8 cells (400 MB, in DRAM), each thread in its own half, 2^22 random cells
// An operation is one try_acquire of a cell and, if it succeeded, the release of that cell. Under
// contention an attempt can fail (the other thread holds the cell); the `acquired` counter says how often
// the attempts succeeded. Every implementation sees exactly the same sequence of cells per thread.
//
// Reproduce: build/release/bench/bench_lockgrid --benchmark_format=json --benchmark_out=lockgrid.json
//            /usr/bin/python3 bench/lockgrid_ratios.py lockgrid.json        (docs/lockgrid.md)

#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "swarmgrid/lockgrid/lockgrid.hpp"

namespace {

using swarmgrid::lockgrid::CellIndex;
using swarmgrid::lockgrid::DroneId;
using swarmgrid::lockgrid::GridShape;
using swarmgrid::lockgrid::LockGrid;
using swarmgrid::lockgrid::ReleaseResult;
using swarmgrid::lockgrid::StripedMutexLockGrid;

// The machine's limit: the same CAS and store the lock table does, with nothing around them.
class RawCasArray {
 public:
  explicit RawCasArray(std::uint64_t cells) : cells_(cells) {}
  bool acquire_release(CellIndex c, std::uint32_t word) {
    std::uint32_t expected = 0;
    // acq_rel / acquire, the orderings LockGrid uses, so that the comparison is like for like.
    if (!cells_[c].compare_exchange_strong(expected, word, std::memory_order_acq_rel, std::memory_order_acquire)) {
      return false;
    }
    cells_[c].store(0, std::memory_order_release);  // release: as LockGrid's release store
    return true;
  }

 private:
  std::vector<std::atomic<std::uint32_t>> cells_;
};

template <class Table>
bool acquire_release(Table& table, CellIndex c, DroneId d) {
  if (!table.try_acquire(c, d).acquired) return false;
  return table.release(c, d) == ReleaseResult::released;
}

bool acquire_release(RawCasArray& raw, CellIndex c, DroneId d) { return raw.acquire_release(c, d + 1); }

enum class Pattern { contended_64, own_half_2e20, shared_2e20, own_half_1e8 };

std::uint64_t cells_of(Pattern p) {
  switch (p) {
    case Pattern::contended_64: return 64;
    case Pattern::own_half_2e20:
    case Pattern::shared_2e20: return 1u << 20;
    case Pattern::own_half_1e8: return 100'000'000;
  }
  return 0;
}

GridShape shape_of(std::uint64_t cells) {
  if (cells == 64) return GridShape(4, 4, 4);
  if (cells == (1u << 20)) return GridShape(128, 128, 64);
  return GridShape(1000, 1000, 100);
}

// Per thread, a fixed sequence of cells (so every implementation sees the same one).
std::vector<CellIndex> cell_sequence(Pattern p, int thread, int threads) {
  const std::uint64_t cells = cells_of(p);
  std::uint64_t lo = 0;
  std::uint64_t hi = cells;
  if (p == Pattern::own_half_2e20 || p == Pattern::own_half_1e8) {
    lo = cells * static_cast<std::uint64_t>(thread) / static_cast<std::uint64_t>(threads);
    hi = cells * static_cast<std::uint64_t>(thread + 1) / static_cast<std::uint64_t>(threads);
  }
  std::mt19937_64 rng(0x5eed0000u + static_cast<unsigned>(thread));
  // 2^16 cells per thread for the in-cache patterns; 2^22 (4 M distinct cache lines at most) for the DRAM
  // one, so that it really misses the caches instead of cycling through a cached subset.
  std::vector<CellIndex> seq(p == Pattern::own_half_1e8 ? (1u << 22) : (1u << 16));
  for (auto& c : seq) c = static_cast<CellIndex>(lo + rng() % (hi - lo));
  return seq;
}

// The tables, built once before any benchmark runs (so that no thread races with the set-up).
template <class Table>
Table& table_for(Pattern p) {
  static std::unique_ptr<Table> tables[4];
  auto& t = tables[static_cast<int>(p)];
  if (!t) {
    if constexpr (std::is_same_v<Table, RawCasArray>) {
      t = std::make_unique<Table>(cells_of(p));
    } else {
      t = std::make_unique<Table>(shape_of(cells_of(p)));
    }
  }
  return *t;
}

template <class Table>
void BM_AcquireRelease(benchmark::State& state, Pattern p) {
  Table& table = table_for<Table>(p);
  const auto seq = cell_sequence(p, state.thread_index(), state.threads());
  const auto me = static_cast<DroneId>(state.thread_index());
  std::size_t i = 0;
  std::int64_t acquired = 0;
  for (auto _ : state) {
    acquired += acquire_release(table, seq[i], me) ? 1 : 0;
    i = (i + 1) & (seq.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["acquired"] = benchmark::Counter(static_cast<double>(acquired), benchmark::Counter::kAvgIterations);
}

void register_all() {
  struct P {
    Pattern p;
    const char* name;
  };
  const P patterns[] = {{Pattern::contended_64, "contended_64"},
                        {Pattern::own_half_2e20, "own_half_2^20"},
                        {Pattern::shared_2e20, "shared_2^20"},
                        {Pattern::own_half_1e8, "own_half_10^8"}};
  for (const P& p : patterns) {
    // Build every table now, single-threaded, before the benchmark threads exist.
    (void)table_for<RawCasArray>(p.p);
    (void)table_for<LockGrid>(p.p);
    (void)table_for<StripedMutexLockGrid>(p.p);
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark((std::string("RawCas/") + p.name).c_str(), BM_AcquireRelease<RawCasArray>, p.p)
          ->Threads(threads)->UseRealTime();
      benchmark::RegisterBenchmark((std::string("LockGrid/") + p.name).c_str(), BM_AcquireRelease<LockGrid>, p.p)
          ->Threads(threads)->UseRealTime();
      benchmark::RegisterBenchmark((std::string("StripedMutex/") + p.name).c_str(),
                                   BM_AcquireRelease<StripedMutexLockGrid>, p.p)
          ->Threads(threads)->UseRealTime();
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
