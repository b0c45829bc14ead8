// Stress proof that no two agents ever hold, or are ever in, the same cell.
//
// Plain std::thread workers (not the scheduler under test), started together by a spin barrier. Each worker
// drives a set of agents doing random walks with the paper's protocol: hold the current cell, try_acquire a
// random face neighbour, move, release the previous cell. Agents of different workers race on the table.
//
// The independent checker does not trust the lock table: a per-cell occupancy counter that an agent
// increments on entering a cell and decrements on leaving it. Entering a cell whose counter is not zero is
// a violation (two agents in one cell, or a swap: each would enter the other's still-occupied cell). Every
// agent also counts the cells it holds (never more than two) and its moves (every case asserts that moves
// happened, so a case where nobody moves cannot pass, except the ones whose property is that nobody can).
// Which agents moved during the race depends on the OS scheduler as much as on the protocol, so the
// fraction of agents that move is asserted on rounds of one attempt per agent in turn after the race (the
// protocol's liveness under a fair schedule), not on the race itself.
//
// Workload: SWARMGRID_STRESS_SCALE (see tests/support/swarmgrid/testing/seed.hpp). At scale 1 each case does
// about 2*10^5 attempts; SWARMGRID_STRESS_SCALE=500 runs about 10^8 attempts per large case.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "swarmgrid/lockgrid/lockgrid.hpp"
#include "swarmgrid/testing/seed.hpp"
#include "swarmgrid/testing/spin_barrier.hpp"

namespace swarmgrid::lockgrid {
namespace {

using swarmgrid::testing::scaled;
using swarmgrid::testing::SpinBarrier;

struct StressCase {
  std::string name;
  GridShape shape;
  std::uint32_t agents;
  std::uint32_t threads;
  std::uint64_t attempts_per_agent;  // at scale 1
  std::uint32_t static_obstacles = 0;
  bool moves_possible = true;        // false: the property is that nobody can move (a head-on swap)
  bool obstacle_marker_thread = false;
  // The protocol is wait-free per operation but not starvation-free (an agent may lose every race for
  // a free cell), so a case asserts that at least this fraction of its agents moved in the fair rounds,
  // not all of them.
  double min_moving_fraction = 0.95;
};

std::ostream& operator<<(std::ostream& os, const StressCase& c) { return os << c.name; }

struct AgentStats {
  std::uint64_t attempts = 0;
  std::uint64_t moves = 0;
  std::uint64_t refused_by_drone = 0;
  std::uint64_t refused_by_obstacle = 0;
};

struct Violations {
  std::atomic<std::uint64_t> count{0};
  std::mutex mutex;
  std::string first;  // guarded by mutex
  void report(const std::string& what) {
    // relaxed: a tally read after the workers are joined (the join synchronizes).
    if (count.fetch_add(1, std::memory_order_relaxed) == 0) {
      std::lock_guard lock(mutex);
      first = what;
    }
  }
};

template <class Table>
void run_case(const StressCase& c) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  SCOPED_TRACE("case " + c.name);

  Table table(c.shape);
  const auto cells = static_cast<CellIndex>(c.shape.cell_count());
  ASSERT_LE(c.agents + c.static_obstacles, cells);

  // Independent checker: how many agents are physically in each cell.
  std::vector<std::atomic<std::int32_t>> occupancy(cells);

  // Seeded placement: distinct start cells for agents, then the detected static obstacles.
  std::vector<CellIndex> order(cells);
  std::iota(order.begin(), order.end(), CellIndex{0});
  std::mt19937_64 placement(seed);
  std::shuffle(order.begin(), order.end(), placement);
  std::vector<CellIndex> position(c.agents);
  for (std::uint32_t a = 0; a < c.agents; ++a) {
    position[a] = order[a];
    ASSERT_TRUE(table.try_acquire(position[a], a).acquired);
    occupancy[position[a]].store(1, std::memory_order_relaxed);  // relaxed: before the threads start
  }
  for (std::uint32_t o = 0; o < c.static_obstacles; ++o) {
    ASSERT_TRUE(table.mark_static_obstacle(order[c.agents + o]).is_free());
  }

  const std::uint64_t attempts = scaled(c.attempts_per_agent, 200);
  std::vector<AgentStats> stats(c.agents);
  Violations violations;
  std::atomic<bool> agents_done{false};
  SpinBarrier barrier(c.threads + (c.obstacle_marker_thread ? 1 : 0));

  // One attempt of agent a (the protocol: acquire next, move, release previous), counted in s.
  auto step = [&](std::uint32_t a, std::mt19937_64& rng, AgentStats& s) {
    ++s.attempts;
    const CellIndex current = position[a];
    const auto next_cell = c.shape.neighbour(c.shape.cell_of(current), kFaceSteps[rng() % kFaceSteps.size()]);
    if (!next_cell) return;  // the zone's boundary: hover this round
    const CellIndex next = c.shape.index_of(*next_cell);
    const AcquireResult r = table.try_acquire(next, a);
    if (!r.acquired) {
      if (r.holder.is_free() || r.holder.is(a)) {
        violations.report("agent " + std::to_string(a) + " was refused cell " + std::to_string(next) +
                          " but the table named holder " + to_string(r.holder));
      }
      ++(r.holder.is_obstacle() ? s.refused_by_obstacle : s.refused_by_drone);
      return;  // hover: keep the current cell, try again next round
    }
    // Now holding two cells: current and next.
    if (!table.owner(current).is(a) || !table.owner(next).is(a)) {
      violations.report("agent " + std::to_string(a) + " does not own both its current and next cell");
    }
    // Move: enter next (must be empty), then leave current. acq_rel: the counters form the checker's own
    // happens-before chain between successive occupants of a cell, independent of the table's orderings.
    const std::int32_t before = occupancy[next].fetch_add(1, std::memory_order_acq_rel);
    if (before != 0) {
      violations.report("agent " + std::to_string(a) + " entered cell " + std::to_string(next) + " holding " +
                        std::to_string(before) + " other agent(s)");  // vertex or swap collision
    }
    occupancy[current].fetch_sub(1, std::memory_order_acq_rel);  // acq_rel: see the fetch_add above
    if (table.release(current, a) != ReleaseResult::released) {
      violations.report("agent " + std::to_string(a) + " could not release its previous cell " +
                        std::to_string(current));
    }
    position[a] = next;
    ++s.moves;
  };
  auto worker = [&](std::uint32_t t) {
    std::mt19937_64 rng(seed ^ (0x9E3779B97F4A7C15ull * (t + 1)));
    barrier.arrive_and_wait();
    for (std::uint64_t round = 0; round < attempts; ++round) {
      for (std::uint32_t a = t; a < c.agents; a += c.threads) step(a, rng, stats[a]);
    }
  };

  // Detects static obstacles while the agents fly: marks random cells; a cell held by a drone stays the drone's.
  std::vector<CellIndex> marked;
  auto marker = [&] {
    std::mt19937_64 rng(seed ^ 0xABCDEF);
    barrier.arrive_and_wait();
    // acquire: pairs with the release store after the agents' join, only to stop the loop.
    while (!agents_done.load(std::memory_order_acquire) && marked.size() < cells / 8) {
      const auto cell = static_cast<CellIndex>(rng() % cells);
      const Owner before = table.mark_static_obstacle(cell);
      if (before.is_free()) marked.push_back(cell);
      std::this_thread::yield();
    }
  };

  std::vector<std::thread> threads;
  for (std::uint32_t t = 0; t < c.threads; ++t) threads.emplace_back(worker, t);
  std::thread marker_thread;
  if (c.obstacle_marker_thread) marker_thread = std::thread(marker);
  for (auto& th : threads) th.join();
  agents_done.store(true, std::memory_order_release);  // release: see the marker's acquire load
  if (marker_thread.joinable()) marker_thread.join();

  {
    std::lock_guard lock(violations.mutex);
    ASSERT_EQ(violations.count.load(std::memory_order_relaxed), 0u)  // relaxed: after join
        << "first violation: " << violations.first;
  }

  // End state: each agent holds exactly its position; occupancy matches; marked obstacles are intact.
  std::vector<int> held_by_agent(c.agents, 0);
  for (CellIndex cell = 0; cell < cells; ++cell) {
    const Owner o = table.owner(cell);
    const auto occupants = occupancy[cell].load(std::memory_order_relaxed);  // relaxed: after join
    ASSERT_LE(occupants, 1) << "cell " << cell;
    if (o.is_drone()) {
      ASSERT_LT(o.drone_id(), c.agents);
      ++held_by_agent[o.drone_id()];
      ASSERT_EQ(position[o.drone_id()], cell) << "cell held by a drone that is not in it";
      ASSERT_EQ(occupants, 1);
    } else {
      ASSERT_EQ(occupants, 0) << "cell " << cell << " occupied but " << to_string(o);
    }
  }
  for (CellIndex cell : marked) ASSERT_TRUE(table.owner(cell).is_obstacle());
  std::uint64_t total_moves = 0;
  std::uint64_t total_attempts = 0;
  std::uint32_t agents_that_moved = 0;
  for (std::uint32_t a = 0; a < c.agents; ++a) {
    ASSERT_EQ(held_by_agent[a], 1) << "agent " << a << " holds " << held_by_agent[a] << " cells at the end";
    ASSERT_EQ(stats[a].attempts, attempts) << "agent " << a;
    total_moves += stats[a].moves;
    total_attempts += stats[a].attempts;
    if (c.moves_possible) {
      if (stats[a].moves > 0) ++agents_that_moved;
    } else {
      ASSERT_EQ(stats[a].moves, 0u) << "agent " << a << " moved where no move is possible";
      ASSERT_GT(stats[a].refused_by_drone, 0u) << "agent " << a << " never even tried";
    }
  }
  if (c.moves_possible) {
    ASSERT_GT(total_moves, 0u);
    // Liveness under a fair schedule: which agents moved while the threads raced depends on the OS
    // scheduler too (under load, one thread may spend all its attempts while its neighbours are descheduled
    // and the free cells lie elsewhere), so the fraction is checked on rounds of one attempt per agent in
    // turn, after the race: every agent with a free neighbour somewhere in the rounds gets to take it.
    std::mt19937_64 rng(seed ^ 0xFA1Full);
    std::vector<AgentStats> fair(c.agents);
    for (std::uint64_t round = 0; round < attempts; ++round) {
      for (std::uint32_t a = 0; a < c.agents; ++a) step(a, rng, fair[a]);
    }
    std::uint32_t moved_fairly = 0;
    for (const AgentStats& f : fair) moved_fairly += f.moves > 0 ? 1 : 0;
    ASSERT_EQ(violations.count.load(std::memory_order_relaxed), 0u) << violations.first;  // relaxed: one thread now
    ASSERT_GE(moved_fairly, static_cast<std::uint32_t>(std::ceil(c.min_moving_fraction * c.agents)))
        << moved_fairly << " of " << c.agents << " agents moved in " << attempts << " fair rounds (" << agents_that_moved
        << " while the threads raced)";
  }
  ::testing::Test::RecordProperty("attempts", std::to_string(total_attempts));
  ::testing::Test::RecordProperty("moves", std::to_string(total_moves));
  std::printf("[ stats    ] %s: %llu attempts, %llu moves, seed %llu\n", c.name.c_str(),
              static_cast<unsigned long long>(total_attempts), static_cast<unsigned long long>(total_moves),
              static_cast<unsigned long long>(seed));
}

const std::vector<StressCase>& cases() {
  static const std::vector<StressCase> all = {
      // The tightest: two agents on two cells; each can only try the other's cell (a head-on swap).
      {"HeadOnSwap_2x1x1_2agents", GridShape(2, 1, 1), 2, 2, 100000, 0, false},
      // Two agents and one free cell between them: both race for it, head-on.
      {"HeadOnRace_3x1x1_2agents", GridShape(3, 1, 1), 2, 2, 100000, 0, true, false, 0.5},
      // Three agents rotating through one free cell of a square.
      {"Rotation_2x2x1_3agents", GridShape(2, 2, 1), 3, 3, 100000, 0, true, false, 0.5},
      // A small dense cube, more agents than threads.
      {"Dense_3x3x3_20agents", GridShape(3, 3, 3), 20, 4, 10000, 0, true, false, 0.8},
      // Obstacles, some detected before and some marked while the agents fly.
      {"Obstacles_8x8x4_64agents", GridShape(8, 8, 4), 64, 4, 3000, 32, true, true, 0.8},
      // Thousands of agents on a large grid.
      {"Large_64x64x16_4096agents", GridShape(64, 64, 16), 4096, 4, 50},
      // Thousands of agents packed at 50% density.
      {"Packed_16x16x16_2048agents", GridShape(16, 16, 16), 2048, 8, 100},
  };
  return all;
}

class AtomicLockGridStress : public ::testing::TestWithParam<StressCase> {};
class StripedMutexLockGridStress : public ::testing::TestWithParam<StressCase> {};

TEST_P(AtomicLockGridStress, NoCellEverHasTwoAgents) { run_case<LockGrid>(GetParam()); }
TEST_P(StripedMutexLockGridStress, NoCellEverHasTwoAgents) { run_case<StripedMutexLockGrid>(GetParam()); }

auto case_name = [](const ::testing::TestParamInfo<StressCase>& info) { return info.param.name; };
INSTANTIATE_TEST_SUITE_P(Cases, AtomicLockGridStress, ::testing::ValuesIn(cases()), case_name);
INSTANTIATE_TEST_SUITE_P(Cases, StripedMutexLockGridStress, ::testing::ValuesIn(cases()), case_name);

}  // namespace
}  // namespace swarmgrid::lockgrid
