// Relacy model of the lock table's memory orderings.
//
// The real code paths of BasicLockGrid (lockgrid/include/swarmgrid/lockgrid/lock_grid.hpp) run here with a
// Relacy atomic in place of std::atomic, under Relacy's C++ memory model, which explores thread
// interleavings and the values each load may legally return. The protocol's steps stay separate operations:
// choose a neighbour (a scheduler-chosen random choice), CAS-acquire it, enter it (touch the cell's payload),
// release the previous cell. Nothing is wrapped into one atomic step.
//
// The payload: every cell has a plain (non-atomic) record that a drone reads and writes only while it
// holds the cell: the id of its last visitor. Relacy reports a data race on it unless every holder's
// accesses happen-before the next holder's, which is exactly what the acquire and release orderings of the
// protocol must provide. Mutual exclusion itself is asserted (RL_ASSERT) on a per-cell occupancy count.
//
// The program checks the real orderings (must pass) and then each weakened variant (must be caught):
//   - release store relaxed,
//   - acquiring CAS relaxed (success and failure).
// Exit status 0 only if the real orderings pass and every weakening is caught.

// The project's headers (and <atomic>) come first: relacy.hpp defines macros that break <atomic> after it.
#include <cstdio>
#include <cstdlib>

#include "swarmgrid/lockgrid/lock_grid.hpp"

#include <relacy/relacy.hpp>

// relacy.hpp rewrites std::memory_order_* into its own through macros; this model maps the orderings itself
// (to_relacy below), so the macros go.
#undef memory_order_relaxed  // not an ordering in use: relacy's macro goes
#undef memory_order_consume  // not an ordering in use: relacy's macro goes
#undef memory_order_acquire  // not an ordering in use: relacy's macro goes
#undef memory_order_release  // not an ordering in use: relacy's macro goes
#undef memory_order_acq_rel  // not an ordering in use: relacy's macro goes
#undef memory_order_seq_cst  // not an ordering in use: relacy's macro goes

namespace {

using swarmgrid::lockgrid::BasicLockGrid;
using swarmgrid::lockgrid::CellIndex;
using swarmgrid::lockgrid::DroneId;
using swarmgrid::lockgrid::GridShape;
using swarmgrid::lockgrid::ProtocolOrders;
using swarmgrid::lockgrid::ReleaseResult;

rl::memory_order to_relacy(std::memory_order mo) {
  switch (mo) {
    case std::memory_order_relaxed: return rl::mo_relaxed;  // the same ordering, in Relacy's terms
    case std::memory_order_consume: return rl::mo_consume;  // the same ordering, in Relacy's terms
    case std::memory_order_acquire: return rl::mo_acquire;  // the same ordering, in Relacy's terms
    case std::memory_order_release: return rl::mo_release;  // the same ordering, in Relacy's terms
    case std::memory_order_acq_rel: return rl::mo_acq_rel;  // the same ordering, in Relacy's terms
    case std::memory_order_seq_cst: return rl::mo_seq_cst;  // the same ordering, in Relacy's terms
  }
  return rl::mo_seq_cst;
}

// The subset of std::atomic's interface that BasicLockGrid uses, on a Relacy atomic.
template <class T>
class RelacyAtomic {
 public:
  RelacyAtomic() = default;
  T load(std::memory_order mo) const { return value_($).load(to_relacy(mo)); }
  void store(T v, std::memory_order mo) { value_($).store(v, to_relacy(mo)); }
  bool compare_exchange_strong(T& expected, T desired, std::memory_order success, std::memory_order failure) {
    return value_($).compare_exchange_strong(expected, desired, to_relacy(success), to_relacy(failure));
  }

 private:
  mutable rl::atomic<T> value_;
};

// The deliberately wrong orderings the model must catch.
struct WeakReleaseStore : ProtocolOrders {
  static constexpr std::memory_order release_store = std::memory_order_relaxed;  // wrong on purpose
};
struct WeakAcquireCas : ProtocolOrders {
  static constexpr std::memory_order acquire_success = std::memory_order_relaxed;  // wrong on purpose
  static constexpr std::memory_order acquire_failure = std::memory_order_relaxed;  // wrong on purpose
};

constexpr unsigned kDrones = 3;
constexpr unsigned kCells = 5;   // a line of cells: 0 1 2 3 4
constexpr unsigned kSteps = 3;   // attempts per drone

template <class Orders>
struct HandOverModel : rl::test_suite<HandOverModel<Orders>, kDrones> {
  using Grid = BasicLockGrid<RelacyAtomic, Orders>;
  Grid* grid = nullptr;
  rl::var<int> last_visitor[kCells];     // the payload: touched only by the cell's holder
  rl::atomic<int> occupancy[kCells];     // the model's own mutual-exclusion check
  CellIndex position[kDrones] = {};      // each drone's own; read only by its thread

  void before() {
    grid = new Grid(GridShape(kCells, 1, 1));
    for (unsigned c = 0; c < kCells; ++c) {
      last_visitor[c]($) = -1;
      occupancy[c]($).store(0, rl::mo_relaxed);  // relaxed: before() runs alone
    }
    // Drones start on cells 0, 2, 4, each holding its cell (takeoff).
    for (DroneId d = 0; d < kDrones; ++d) {
      position[d] = 2 * d;
      RL_ASSERT(grid->try_acquire(position[d], d).acquired);
      occupancy[position[d]]($).store(1, rl::mo_relaxed);  // relaxed: before() runs alone
    }
  }

  void after() { delete grid; }

  void thread(unsigned index) {
    const auto d = static_cast<DroneId>(index);
    for (unsigned step = 0; step < kSteps; ++step) {
      const CellIndex current = position[d];
      // Step 1, choose: the scheduler explores both directions.
      const bool right = rl::rand(2) == 1;
      if ((!right && current == 0) || (right && current == kCells - 1)) continue;  // boundary: hover
      const CellIndex next = right ? current + 1 : current - 1;
      // Step 2, CAS-acquire.
      if (!grid->try_acquire(next, d).acquired) continue;  // held: hover
      // Step 3, move: enter next (it must be empty), use its payload, leave current.
      // relaxed: the model's counters only detect a double entry, they must not add synchronization.
      RL_ASSERT(occupancy[next]($).fetch_add(1, rl::mo_relaxed) == 0);
      const int previous_visitor = last_visitor[next]($);   // written by the cell's previous holder
      (void)previous_visitor;  // the read is the point: it races unless the hand-over orders it
      last_visitor[next]($) = static_cast<int>(d);
      occupancy[current]($).fetch_sub(1, rl::mo_relaxed);  // relaxed: see fetch_add above
      last_visitor[current]($) = static_cast<int>(d);        // the leaving holder's last word on its cell
      // Step 4, release the previous cell.
      RL_ASSERT(grid->release(current, d) == ReleaseResult::released);
      position[d] = next;
    }
  }
};

template <class Orders>
bool check(const char* name, rl::scheduler_type_e scheduler, rl::iteration_t iterations) {
  rl::test_params params;
  params.search_type = scheduler;
  params.iteration_count = iterations;
  params.output_history = false;
  std::printf("--- %s\n", name);
  std::fflush(stdout);
  const bool ok = rl::simulate<HandOverModel<Orders>>(params);
  std::printf("--- %s: %s (%s after %llu iterations)\n", name, ok ? "no error found" : "error found",
              params.test_result == rl::test_result_success ? "success" : rl::test_result_str(params.test_result),
              static_cast<unsigned long long>(params.stop_iteration));
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  // Iterations of the random scheduler for each variant (a larger number searches longer).
  const rl::iteration_t iterations = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 200000;
  bool all_as_expected = true;

  if (!check<ProtocolOrders>("protocol orderings, random scheduler", rl::random_scheduler_type, iterations)) {
    std::printf("FAIL: the protocol's own orderings were reported\n");
    all_as_expected = false;
  }
  if (!check<ProtocolOrders>("protocol orderings, context-bound full search", rl::fair_context_bound_scheduler_type,
                             iterations)) {
    std::printf("FAIL: the protocol's own orderings were reported\n");
    all_as_expected = false;
  }
  if (check<WeakReleaseStore>("weakened: release store relaxed", rl::random_scheduler_type, iterations)) {
    std::printf("FAIL: a relaxed release store was not caught\n");
    all_as_expected = false;
  }
  if (check<WeakAcquireCas>("weakened: acquiring CAS relaxed", rl::random_scheduler_type, iterations)) {
    std::printf("FAIL: a relaxed acquiring CAS was not caught\n");
    all_as_expected = false;
  }
  std::printf(all_as_expected ? "relacy model: all as expected\n" : "relacy model: FAILED\n");
  return all_as_expected ? 0 : 1;
}
