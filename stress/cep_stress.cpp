// Stress: several producer threads push events into the CEP stage's MPSC queue while the stage runs its
// ticks on another thread and reader threads load the published hazard snapshots. Checks that no event
// is lost (pushed = drained, and every push was admitted or counted as refused), that the stage's admission
// accounts for every drained event, and that readers always see a complete snapshot.
//
// Under ThreadSanitizer this also proves the stage's hand-offs are race-free. The queue's own fences need
// no suppression here (stress/tsan.supp, docs/toolchain.md); the canary stress.sanitizer_canary.queue_race
// shows that a race on an event's payload handed through the queue is reported.

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/testing/seed.hpp"
#include "swarmgrid/testing/spin_barrier.hpp"

namespace swarmgrid::cep {
namespace {

using swarmgrid::testing::scaled;

struct Run {
  std::uint32_t producers;
  std::size_t capacity;
  std::uint32_t drones_per_producer;
  std::uint64_t rounds;  // at scale 1
};

void run(const Run& r) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  const Zone zone{16, 16, 8};
  CepStage stage(StageConfig{zone, 50, r.capacity});
  PredictionSinks sinks(stage, nullptr);
  const std::uint64_t rounds = scaled(r.rounds, 20);

  std::atomic<Tick> clock{0};       // the tick producers stamp their events with
  std::atomic<bool> done{false};
  std::atomic<std::uint32_t> round_done{0};  // producers that have pushed the current tick's events
  std::vector<std::uint64_t> offered(r.producers, 0), accepted(r.producers, 0);
  swarmgrid::testing::SpinBarrier barrier(r.producers + 2);

  auto producer = [&](std::uint32_t p) {
    EventQueue::Producer q = stage.queue().make_producer();
    std::mt19937_64 rng(seed + p);
    barrier.arrive_and_wait();
    for (std::uint64_t round = 0; round < rounds; ++round) {
      // Acquire: pairs with the stage thread's release of the next tick, so stamps follow the clock.
      const Tick t = clock.load(std::memory_order_acquire);
      for (std::uint32_t d = 0; d < r.drones_per_producer; ++d) {
        const auto name = static_cast<NameId>(p * r.drones_per_producer + d);
        Event e = Event::of(DroneLocEvent{name, static_cast<std::int32_t>(rng() % 17), static_cast<std::int32_t>(rng() % 16),
                                          static_cast<std::int32_t>(rng() % 8), 0},
                            t + static_cast<Tick>(rng() % 2));  // some early; the x = 16 ones are out of range
        if (t > 0 && rng() % 16 == 0) e.tick = t - 1;          // and some late
        ++offered[p];
        if (q.push(e)) ++accepted[p];
      }
      if (rng() % 4 == 0) {
        Event batch[8];
        for (auto& e : batch) e = Event::of(MObsEvent{static_cast<NameId>(rng() % 10), 1, 1, 1, 0}, t);
        offered[p] += 8;
        accepted[p] += q.push_bulk(batch, 8);
      }
      // One round per tick, in lockstep with the stage as in the simulator: say this round is pushed, then
      // wait for the stage to move on (a plain thread may wait; a TBB task may not).
      round_done.fetch_add(1, std::memory_order_acq_rel);  // acq_rel: publishes this round's pushes' order
      // acquire: as above.
      while (clock.load(std::memory_order_acquire) == t) std::this_thread::yield();
    }
  };

  std::uint64_t ticks_run = 0;
  auto consumer = [&] {
    barrier.arrive_and_wait();
    Tick t = 0;
    // acquire: pairs with the release store after the producers are joined (end of the run).
    while (!done.load(std::memory_order_acquire)) {
      // Wait for every producer's round of this tick (acquire: pairs with their acq_rel increments), or
      // for the end of the run.
      while (round_done.load(std::memory_order_acquire) < r.producers && !done.load(std::memory_order_acquire)) {
        std::this_thread::yield();
      }
      round_done.store(0, std::memory_order_relaxed);  // relaxed: the producers wait for the clock below first
      stage.process_tick(t);
      sinks.publish();
      ++ticks_run;
      clock.store(++t, std::memory_order_release);  // release: see the producers' acquire load
    }
    stage.process_tick(t);  // the rest
    sinks.publish();
  };

  std::atomic<std::uint64_t> snapshots_read{0};
  auto reader = [&] {
    // acquire: as the consumer's loop condition.
    while (!done.load(std::memory_order_acquire)) {
      const auto s = sinks.current();
      std::size_t n = 0;
      for (NameId d = 0; d < 64; ++d) n += s->for_drone(d).size();
      ASSERT_LE(n, s->size());
      snapshots_read.fetch_add(1, std::memory_order_relaxed);  // relaxed: a tally read after join
    }
  };

  std::vector<std::thread> threads;
  for (std::uint32_t p = 0; p < r.producers; ++p) threads.emplace_back(producer, p);
  std::thread stage_thread(consumer);
  std::thread reader_thread(reader);
  barrier.arrive_and_wait();
  for (auto& t : threads) t.join();
  done.store(true, std::memory_order_release);  // release: ends the consumer's and reader's loops
  stage_thread.join();
  reader_thread.join();

  std::uint64_t total_offered = 0, total_accepted = 0;
  for (std::uint32_t p = 0; p < r.producers; ++p) {
    total_offered += offered[p];
    total_accepted += accepted[p];
  }
  const auto q = stage.queue().counters();
  const auto& c = stage.counters();
  EXPECT_EQ(q.pushed, total_accepted);
  EXPECT_EQ(q.pushed + q.dropped_full, total_offered);  // every offer was queued or counted as refused
  EXPECT_EQ(q.drained, q.pushed);                        // nothing left behind, nothing lost
  EXPECT_EQ(c.drained, q.drained);
  // Every drained event was admitted, dropped by a counted rule, or is still held for a later tick.
  EXPECT_EQ(c.admitted + c.late + c.out_of_range + c.duplicates + c.unknown_names + c.early_dropped + c.held, c.drained)
      << "admitted " << c.admitted << " late " << c.late << " out of range " << c.out_of_range << " duplicates "
      << c.duplicates << " early " << c.early;
  EXPECT_GT(c.admitted, 0u);
  EXPECT_GT(c.out_of_range, 0u);
  EXPECT_GT(ticks_run, 0u);
  if (r.capacity < 1000) {
    EXPECT_GT(q.dropped_full, 0u) << "the small queue was never full";
  }
  std::printf("[ stats    ] %llu offered, %llu queued, %llu refused (full), %llu ticks, %llu matches, %llu snapshots read\n",
              static_cast<unsigned long long>(total_offered), static_cast<unsigned long long>(q.pushed),
              static_cast<unsigned long long>(q.dropped_full), static_cast<unsigned long long>(ticks_run),
              static_cast<unsigned long long>(c.matches),
              static_cast<unsigned long long>(snapshots_read.load(std::memory_order_relaxed)));  // relaxed: after join
}

TEST(CepStress, NoEventIsLostWithFourProducers) { run({4, 1u << 20, 8, 400}); }
TEST(CepStress, AFullQueueRefusesAndCountsWithEightProducers) { run({8, 64, 8, 400}); }

}  // namespace
}  // namespace swarmgrid::cep

namespace swarmgrid::cep {
namespace {

// Ingest under real concurrency: producers push without pause, events of every stream stamped with the
// stage's current tick, while the stage thread runs process_tick back to back, so drains overlap pushes.
// Every stream's count is conserved: what producers offered was queued or refused; what was queued was
// drained; what was drained was admitted, rejected by a counted rule, or is held (StageCounters' per-stream
// accounts). It fails if no tick ever drained events while producers were still pushing.
TEST(CepIngestStress, ProducersPushWhileTheStageRunsAndEveryStreamIsConserved) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  constexpr std::uint32_t kProducers = 3;
  const std::uint64_t per_producer = swarmgrid::testing::scaled(60000, 3000);
  CepStage stage(StageConfig{Zone{16, 16, 8}, 50, 4096});
  PredictionSinks sinks(stage, nullptr);
  std::atomic<Tick> clock{0};
  std::atomic<std::uint32_t> pushing{kProducers};
  std::array<std::array<std::uint64_t, 3>, kProducers> offered{}, queued{};
  swarmgrid::testing::SpinBarrier barrier(kProducers + 1);
  auto producer = [&](std::uint32_t p) {
    EventQueue::Producer q = stage.queue().make_producer();
    std::mt19937_64 rng(seed * 31 + p);
    barrier.arrive_and_wait();
    for (std::uint64_t i = 0; i < per_producer; ++i) {
      // acquire: pairs with the stage thread's release of each new tick, so stamps follow its clock.
      const Tick t = clock.load(std::memory_order_acquire);
      const auto x = static_cast<std::int32_t>(rng() % 17), y = static_cast<std::int32_t>(rng() % 16), z = static_cast<std::int32_t>(rng() % 8);
      const auto name = static_cast<NameId>(p * 1000 + rng() % 1000);
      Event e;
      switch (rng() % 3) {
        case 0: e = Event::of(DroneLocEvent{name, x, y, z, 0}, t); break;
        case 1: e = Event::of(SObsEvent{name, x, y, z}, t); break;  // repeats are counted duplicates
        default: e = Event::of(MObsEvent{name, x, y, z, 0}, t); break;
      }
      if (rng() % 8 == 0) e.tick = t + 1;  // early: held for the next tick
      const auto s = static_cast<std::size_t>(e.type);
      ++offered[p][s];
      if (q.push(e)) ++queued[p][s];
      if (i % 16 == 15) std::this_thread::yield();  // let the stage thread in: drains interleave with pushes
    }
    pushing.fetch_sub(1, std::memory_order_release);  // release: this producer's pushes happen before
  };
  std::vector<std::thread> threads;
  for (std::uint32_t p = 0; p < kProducers; ++p) threads.emplace_back(producer, p);
  barrier.arrive_and_wait();
  Tick t = 0;
  std::uint64_t overlapped = 0;  // ticks that drained events while a producer was still pushing
  // acquire: pairs with the producers' release decrements, so the final drain sees every push.
  while (pushing.load(std::memory_order_acquire) > 0) {
    const std::uint64_t before = stage.counters().drained;
    stage.process_tick(t);
    sinks.publish();
    // acquire: as the loop's condition (a producer still pushing after this tick drained).
    if (stage.counters().drained > before && pushing.load(std::memory_order_acquire) > 0) ++overlapped;
    clock.store(++t, std::memory_order_release);  // release: see the producers' acquire load
  }
  for (auto& th : threads) th.join();
  stage.process_tick(t);  // what was pushed after the last tick above
  sinks.publish();
  const StageCounters& c = stage.counters();
  const auto q = stage.queue().counters();
  EXPECT_EQ(q.drained, q.pushed);
  EXPECT_GT(overlapped, 0u) << "no tick drained while producers pushed: the run was not concurrent";
  static constexpr const char* kNames[] = {"DroneLocEvent", "SObsEvent", "MObsEvent"};
  std::uint64_t refused = 0;
  for (std::size_t s = 0; s < 3; ++s) {
    std::uint64_t off = 0, in = 0;
    for (std::uint32_t p = 0; p < kProducers; ++p) {
      off += offered[p][s];
      in += queued[p][s];
    }
    refused += off - in;
    EXPECT_GT(in, 0u) << kNames[s];
    EXPECT_EQ(c.drained_of[s], in) << kNames[s] << ": drained against queued";
    EXPECT_EQ(c.admitted_of[s] + c.rejected_of[s] + c.held_of[s], c.drained_of[s]) << kNames[s];
    EXPECT_GT(c.admitted_of[s], 0u) << kNames[s];
  }
  EXPECT_EQ(q.dropped_full, refused);
  std::printf("[ stats    ] %llu ticks, %llu of them draining while producers pushed, %llu refused (full)\n",
              static_cast<unsigned long long>(t), static_cast<unsigned long long>(overlapped), static_cast<unsigned long long>(refused));
}

}  // namespace
}  // namespace swarmgrid::cep
