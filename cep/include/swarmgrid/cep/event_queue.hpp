#pragma once
// EventQueue: the bounded MPSC ingest of the CEP stage, on moodycamel::ConcurrentQueue.
//
// PROTOCOL: every producing worker thread (a UAV worker, an obstacle detector) owns one Producer, which
// owns one moodycamel producer token: one token per worker thread, not per drone, so that the consumer
// scans a handful of sub-queues rather than a million. The stage's single consumer drains everything
// queued so far in bulk (drain()).
//
// ORDER: FIFO per producer only. Events of different producers interleave in any order; the stage never
// assumes a global order and sorts each tick's events by its own stated rule (stage.hpp).
//
// BOUND: at most `capacity` events are queued at once. A push that would exceed it is refused: push()
// returns false, nothing is queued, and the refusal is counted (dropped_full). The producer decides what a
// refusal means (the simulator treats it as a lost sensor reading and reports the count). The bound is
// kept by an admission counter beside the queue: a producer reserves its slots before enqueueing and the
// consumer returns them after draining, so the count of queued events never exceeds the capacity.
//
// THREAD SAFETY: Producer::push may run concurrently with other producers' pushes and with drain(); one
// Producer must not be used by two threads at once. drain() has one caller at a time (single consumer).

#include <atomic>
#include <concurrentqueue/concurrentqueue.h>
#include <cstdint>
#include <memory>
#include <vector>

#include "swarmgrid/cep/events.hpp"

namespace swarmgrid::cep {

class EventQueue {
 public:
  struct Counters {
    std::uint64_t pushed = 0;        // events admitted into the queue
    std::uint64_t dropped_full = 0;  // events refused because the queue was at capacity
    std::uint64_t drained = 0;       // events handed to the consumer
  };

  explicit EventQueue(std::size_t capacity);
  EventQueue(const EventQueue&) = delete;
  EventQueue& operator=(const EventQueue&) = delete;

  class Producer {
   public:
    // Queues e, or refuses it (false) when the queue is full.
    bool push(const Event& e);
    // Queues the first events of [events, events + n) up to the capacity left; returns how many were queued
    // (the rest are refused and counted).
    std::size_t push_bulk(const Event* events, std::size_t n);

   private:
    friend class EventQueue;
    explicit Producer(EventQueue& q) : queue_(&q), token_(q.queue_) {}
    EventQueue* queue_;
    moodycamel::ProducerToken token_;
  };

  // One per producing thread. The Producer must not outlive the queue.
  Producer make_producer() { return Producer(*this); }

  // Appends the events queued when the call began (at most that many: a drain always ends, however fast
  // producers push) to `out`; returns how many. Single consumer.
  std::size_t drain(std::vector<Event>& out);

  std::size_t capacity() const noexcept { return capacity_; }
  // A snapshot; exact once producers and consumer are quiescent.
  Counters counters() const noexcept;

 private:
  std::size_t reserve(std::size_t n) noexcept;

  // Slots the queue allocates up front (32 bytes each); it grows by blocks beyond them as pushes need. Up
  // front only what a small swarm's tick needs: a run constructs its queues anew, and touching a large
  // preallocation cost more than the paper's whole experiment.
  static constexpr std::size_t kInitialSlots = 1u << 12;
  const std::size_t capacity_;
  moodycamel::ConcurrentQueue<Event> queue_;
  moodycamel::ConsumerToken consumer_token_;
  std::atomic<std::int64_t> queued_{0};           // admitted and not yet drained
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> dropped_full_{0};
  std::atomic<std::uint64_t> drained_{0};
};

}  // namespace swarmgrid::cep
