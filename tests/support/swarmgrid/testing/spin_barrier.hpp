#pragma once
// A spin barrier that starts a fixed number of std::threads together, so that a stress case's threads
// really overlap instead of running one after another as they are created.

#include <atomic>
#include <cstddef>
#include <thread>

namespace swarmgrid::testing {

class SpinBarrier {
 public:
  explicit SpinBarrier(std::size_t parties) : parties_(parties) {}

  // Single use: returns once all parties have arrived.
  void arrive_and_wait() noexcept {
    // acq_rel: each arrival publishes the arriving thread's set-up and, as the last one, acquires everybody's.
    arrived_.fetch_add(1, std::memory_order_acq_rel);
    // acquire: pairs with the other threads' increments, so their set-up writes are visible after the wait.
    while (arrived_.load(std::memory_order_acquire) < parties_) std::this_thread::yield();
  }

 private:
  const std::size_t parties_;
  std::atomic<std::size_t> arrived_{0};
};

}  // namespace swarmgrid::testing
