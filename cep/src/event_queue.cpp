#include "swarmgrid/cep/event_queue.hpp"

#include <algorithm>
#include <iterator>

namespace swarmgrid::cep {

EventQueue::EventQueue(std::size_t capacity)
    : capacity_(capacity), queue_(std::min<std::size_t>(capacity, kInitialSlots)), consumer_token_(queue_) {}

std::size_t EventQueue::reserve(std::size_t n) noexcept {
  const auto want = static_cast<std::int64_t>(n);
  const auto cap = static_cast<std::int64_t>(capacity_);
  // Relaxed: the counter is only an admission bound; the events themselves are published by the queue's own
  // release/acquire pairs (enqueue / dequeue), which the counter neither needs nor provides.
  const std::int64_t before = queued_.fetch_add(want, std::memory_order_relaxed);
  const std::int64_t admitted = std::clamp<std::int64_t>(cap - before, 0, want);
  if (admitted < want) {
    queued_.fetch_sub(want - admitted, std::memory_order_relaxed);  // relaxed: as above, give back the excess
    dropped_full_.fetch_add(static_cast<std::uint64_t>(want - admitted), std::memory_order_relaxed);  // a tally
  }
  if (admitted > 0) pushed_.fetch_add(static_cast<std::uint64_t>(admitted), std::memory_order_relaxed);  // a tally
  return static_cast<std::size_t>(admitted);
}

bool EventQueue::Producer::push(const Event& e) {
  if (queue_->reserve(1) == 0) return false;
  // enqueue allocates a block when the producer's current one is full; it fails only if allocation fails.
  if (!queue_->queue_.enqueue(token_, e)) throw std::bad_alloc();
  return true;
}

std::size_t EventQueue::Producer::push_bulk(const Event* events, std::size_t n) {
  const std::size_t admitted = queue_->reserve(n);
  if (admitted > 0 && !queue_->queue_.enqueue_bulk(token_, events, admitted)) throw std::bad_alloc();
  return admitted;
}

std::size_t EventQueue::drain(std::vector<Event>& out) {
  // Take at most what was admitted when the drain began, so that producers pushing as fast as we drain
  // cannot keep one drain going forever; what arrives meanwhile waits for the next one. Relaxed: a bound,
  // the dequeues themselves synchronize with the enqueues.
  const auto budget = static_cast<std::size_t>(std::max<std::int64_t>(queued_.load(std::memory_order_relaxed), 0));
  std::size_t total = 0;
  // The events appended as they are dequeued (room reserved once), not into slots value-initialized first:
  // that was a write pass over the whole tick's events (6.4 MB a tick at 10^5 drones) before the copy.
  out.reserve(out.size() + budget);
  while (total < budget) {
    const std::size_t chunk = std::min<std::size_t>(budget - total, 4096);
    const std::size_t got = queue_.try_dequeue_bulk(consumer_token_, std::back_inserter(out), chunk);
    total += got;
    if (got == 0) break;
  }
  if (total > 0) {
    // Relaxed: returns admission slots (see reserve); the drained events were synchronized by the dequeue.
    queued_.fetch_sub(static_cast<std::int64_t>(total), std::memory_order_relaxed);
    drained_.fetch_add(total, std::memory_order_relaxed);  // relaxed: a tally
  }
  return total;
}

EventQueue::Counters EventQueue::counters() const noexcept {
  // Relaxed: tallies; exact once the threads that update them have been joined or otherwise synchronized.
  const auto pushed = pushed_.load(std::memory_order_relaxed);
  const auto dropped = dropped_full_.load(std::memory_order_relaxed);  // relaxed: a tally, as above
  const auto drained = drained_.load(std::memory_order_relaxed);       // relaxed: a tally, as above
  return {pushed, dropped, drained};
}

}  // namespace swarmgrid::cep
