// Sanitizer canaries: deliberate bugs that the sanitizer build must report. They prove that the sanitizer
// runs in CI are live (instrumented, not silenced by options or suppressions): CTest passes these only if
// the expected report appears in the output (stress/CMakeLists.txt).
//
//   sanitizer_canary race       two threads write a plain int with no synchronization (TSan)
//   sanitizer_canary overflow   a heap buffer read one past its end (ASan)
//   sanitizer_canary shift      a signed shift past the width (UBSan)
//   sanitizer_canary tbb_task_race  two oneTBB tasks of one task_group write a plain int (TSan, with the
//                               oneTBB suppression of stress/tsan.supp in force)
//   sanitizer_canary queue_race an event's payload written by the producer after it was queued and read
//                               by the consumer after the dequeue (TSan: the queue must not hide it)

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <thread>

#include <concurrentqueue/concurrentqueue.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

namespace {

int unsynchronized = 0;  // the deliberate race: written by two threads with no happens-before between them

int race() {
  std::thread a([] { for (int i = 0; i < 1000; ++i) unsynchronized = unsynchronized + 1; });
  std::thread b([] { for (int i = 0; i < 1000; ++i) unsynchronized = unsynchronized + 1; });
  a.join();
  b.join();
  return unsynchronized > 0 ? 0 : 1;
}

int payload[64];  // the deliberate race: written after the enqueue, read after the dequeue

int queue_race() {
  moodycamel::ConcurrentQueue<int> queue;
  std::thread producer([&] {
    moodycamel::ProducerToken token(queue);
    for (int i = 0; i < 64; ++i) {
      queue.enqueue(token, i);
      payload[i] = i;  // too late: the consumer may already be reading it
    }
  });
  long sum = 0;
  for (int got = 0; got < 64;) {
    int i = 0;
    if (queue.try_dequeue(i)) {
      sum += payload[i];
      ++got;
    }
  }
  producer.join();
  return sum >= 0 ? 0 : 1;
}

int shared_by_tasks = 0;  // the deliberate race: incremented by two tasks with nothing between them

int tbb_task_race() {
  if (tbb::info::default_concurrency() < 2) {
    std::printf("canary skipped: oneTBB runs one thread on this machine, two tasks cannot race\n");
    return 0;
  }
  tbb::task_arena arena(2);
  for (int round = 0; round < 50; ++round) {
    // Both tasks wait (a bounded while) until both have started, so that they run on two threads. The
    // handshake is relaxed on purpose: relaxed atomics create no happens-before, so the race stays a race.
    std::atomic<int> started{0};
    arena.execute([&] {
      tbb::task_group group;
      for (int t = 0; t < 2; ++t) {
        group.run([&started] {
          started.fetch_add(1, std::memory_order_relaxed);  // relaxed: must not synchronize the two tasks
          const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
          // relaxed: as above
          while (started.load(std::memory_order_relaxed) < 2 && std::chrono::steady_clock::now() < give_up) {
            std::this_thread::yield();
          }
          for (int i = 0; i < 1000; ++i) shared_by_tasks = shared_by_tasks + 1;
        });
      }
      group.wait();
    });
  }
  return shared_by_tasks > 0 ? 0 : 1;
}

int overflow(int n) {
  auto buffer = std::make_unique<int[]>(static_cast<std::size_t>(n));
  volatile int* p = buffer.get();
  return p[n];  // one past the end
}

int shift(int by) {
  volatile int one = 1;
  return one << by;  // by = 40: undefined
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: sanitizer_canary race|queue_race|tbb_task_race|overflow|shift\n");
    return 2;
  }
  if (std::strcmp(argv[1], "race") == 0) return race();
  if (std::strcmp(argv[1], "queue_race") == 0) return queue_race();
  if (std::strcmp(argv[1], "tbb_task_race") == 0) return tbb_task_race();
  if (std::strcmp(argv[1], "overflow") == 0) return overflow(argc + 6);
  if (std::strcmp(argv[1], "shift") == 0) return shift(argc + 38);
  std::fprintf(stderr, "sanitizer_canary: unknown canary '%s'\n", argv[1]);
  return 2;
}
