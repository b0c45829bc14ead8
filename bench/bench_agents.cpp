// The guided step's distance fields (agents/distance_field.hpp): what a newly known obstacle costs a field
// (the decremental repair), against searching the field again, on a 2D map (64 x 64, MovingAI's size) and
// a 3D zone (40^3). Obstacles are added one at a time at random cells, up to 20% of the zone, over the
// field of a destination at the zone's corner; the counters say how many cells a repair changed.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "swarmgrid/agents/distance_field.hpp"

namespace {

using swarmgrid::agents::DistanceField;
using swarmgrid::agents::KnownMap;
using swarmgrid::lockgrid::CellIndex;
using swarmgrid::lockgrid::GridShape;

GridShape shape_of(const benchmark::State& state) {
  return state.range(0) == 2 ? GridShape(64, 64, 1) : GridShape(40, 40, 40);
}

// The cells to block, in order (never the destination, cell 0).
std::vector<CellIndex> obstacles(const GridShape& shape) {
  std::mt19937_64 rng(7);
  std::vector<CellIndex> cells;
  for (CellIndex c = 1; c < shape.cell_count(); ++c) cells.push_back(c);
  std::shuffle(cells.begin(), cells.end(), rng);
  cells.resize(static_cast<std::size_t>(shape.cell_count() / 5));
  return cells;
}

// Runs `per_obstacle(known, field, cell)` for each cell of `cells` in turn, over a fresh map and the field
// of cell 0, timed from the first obstacle on; returns the obstacles done.
template <class F>
std::uint64_t block_each(benchmark::State& state, const GridShape& shape, const std::vector<CellIndex>& cells, F per_obstacle) {
  std::uint64_t done = 0;
  for (auto _ : state) {
    state.PauseTiming();
    KnownMap known(shape);
    DistanceField field(known, 0);
    state.ResumeTiming();
    for (const CellIndex c : cells) {
      known.add(c);
      per_obstacle(known, field, c);
    }
    done += cells.size();
    benchmark::DoNotOptimize(field.at(static_cast<CellIndex>(shape.cell_count() - 1)));
  }
  return done;
}

void BM_RepairPerObstacle(benchmark::State& state) {
  const GridShape shape = shape_of(state);
  const std::vector<CellIndex> cells = obstacles(shape);
  std::uint64_t changed = 0;
  const std::uint64_t repaired = block_each(state, shape, cells, [&](const KnownMap& known, DistanceField& field, CellIndex c) {
    const CellIndex one[] = {c};
    changed += field.block(known, one);
  });
  state.counters["ns_per_obstacle"] = benchmark::Counter(static_cast<double>(repaired), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["cells_changed_per_obstacle"] = static_cast<double>(changed) / static_cast<double>(repaired);
}
BENCHMARK(BM_RepairPerObstacle)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

// The same obstacles with a fresh breadth-first search after each (what the repair saves).
void BM_SearchPerObstacle(benchmark::State& state) {
  const GridShape shape = shape_of(state);
  std::vector<CellIndex> cells = obstacles(shape);
  cells.resize(std::min<std::size_t>(cells.size(), 200));  // 200 searches are enough to time one
  const std::uint64_t searched = block_each(state, shape, cells, [](const KnownMap& known, DistanceField& field, CellIndex) { field.rebuild(known); });
  state.counters["ns_per_obstacle"] = benchmark::Counter(static_cast<double>(searched), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SearchPerObstacle)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
