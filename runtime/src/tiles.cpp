// The tile runner (tiles.hpp): one task per tile on a oneTBB task arena.
#include "swarmgrid/runtime/tiles.hpp"

#include <algorithm>
#include <atomic>

#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#if defined(SWARMGRID_TSAN)
#include <sanitizer/tsan_interface.h>
// In the TSan runtime, not declared by GCC 12's <sanitizer/tsan_interface.h>: pause and resume the recording
// of the calling thread's memory accesses.
extern "C" void __tsan_ignore_thread_begin();
extern "C" void __tsan_ignore_thread_end();
#endif

namespace swarmgrid::runtime {

namespace {

// oneTBB is not instrumented, so ThreadSanitizer cannot see that a worker starts a task after the spawning
// thread prepared it, nor that wait() returns after the task finished (docs/toolchain.md).
// These annotations state exactly those two hand-offs, at the one place where the runtime spawns work;
// everything else the actors share (the lock table, the hazard snapshot) is checked by TSan as usual.
// The tokens are namespace-scope objects, not captures: a task must be able to name its token before it
// reads anything its spawner wrote. Its own closure is the exception TSan cannot be told about: oneTBB
// copies the functor into the task after the spawner's release, so the task copies its captures into
// locals with TSan's recording paused (task_begins .. closure_read), and nothing else.
#if defined(SWARMGRID_TSAN)
char g_to_task;    // released by the spawner before run(), acquired first thing in the task
char g_from_task;  // released last thing in the task, acquired by the spawner after wait()
#endif

struct TaskHandOff {
  static void before_spawn() {
#if defined(SWARMGRID_TSAN)
    __tsan_release(&g_to_task);
#endif
  }
  static void task_begins() {
#if defined(SWARMGRID_TSAN)
    __tsan_acquire(&g_to_task);
    __tsan_ignore_thread_begin();
#endif
  }
  static void closure_read() {
#if defined(SWARMGRID_TSAN)
    __tsan_ignore_thread_end();
#endif
  }
  static void task_ends() {
#if defined(SWARMGRID_TSAN)
    __tsan_release(&g_from_task);
#endif
  }
  static void after_wait() {
#if defined(SWARMGRID_TSAN)
    __tsan_acquire(&g_from_task);
#endif
  }
};

}  // namespace

struct TileRunner::Impl {
  explicit Impl(unsigned threads) : arena(static_cast<int>(threads)) {}
  tbb::task_arena arena;
  // Tasks in flight and the most seen at once. Relaxed: a count, no data is handed over through it (the
  // task_group's spawn and wait order everything else); read after run() returns.
  std::atomic<unsigned> in_flight{0};
  std::atomic<unsigned> most{0};
};

// Relaxed: a count read after run() returned, whose task_group wait ordered every task's update before it.
unsigned TileRunner::max_concurrency() const noexcept { return std::max(1u, impl_->most.load(std::memory_order_relaxed)); }

void run_tiles(TileRunner* runner, std::size_t n, const std::function<void(std::size_t)>& f) {
  if (runner) {
    runner->run(n, f);
  } else {
    for (std::size_t i = 0; i < n; ++i) f(i);
  }
}

TileRunner::TileRunner(unsigned threads) : threads_(std::max(1u, threads)), impl_(std::make_unique<Impl>(threads_)) {}
TileRunner::~TileRunner() = default;

void TileRunner::run(std::size_t n, const std::function<void(std::size_t)>& f) {
  if (threads_ == 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  // One task per tile. task_group rather than parallel_for: its hand-offs are the ones TaskHandOff states
  // for ThreadSanitizer; parallel_for's internal tree of nodes is synchronized inside the uninstrumented
  // library and would be reported.
  impl_->arena.execute([&] {
    tbb::task_group group;
    for (std::size_t i = 0; i < n; ++i) {
      TaskHandOff::before_spawn();
      group.run([&f, i, this] {
        TaskHandOff::task_begins();
        const std::function<void(std::size_t)>& work = f;  // the captures, copied while paused
        const std::size_t tile = i;
        Impl& impl = *impl_;
        TaskHandOff::closure_read();
        const unsigned now = impl.in_flight.fetch_add(1, std::memory_order_relaxed) + 1;  // relaxed: a count
        // The most tasks seen at once: a maximum of counts, no data handed over through it.
        unsigned seen = impl.most.load(std::memory_order_relaxed);  // relaxed: the CAS loop's first guess
        while (now > seen && !impl.most.compare_exchange_weak(seen, now, std::memory_order_relaxed)) {  // relaxed: as above
        }
        work(tile);
        impl.in_flight.fetch_sub(1, std::memory_order_relaxed);  // relaxed: a count, as the fetch_add
        TaskHandOff::task_ends();
      });
    }
    group.wait();
  });
  TaskHandOff::after_wait();
}

}  // namespace swarmgrid::runtime
