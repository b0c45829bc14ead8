// The stage's event ring (cep/src/stage/event_ring.hpp): a sliding window of seqs over a ring that turns
// into chunks past 2^16 events. Checked: every live seq reads back what was written, also through the
// 32-bit seqs and chunk table a match run keeps (detail::RunCursor::event_of); an event never moves between
// two make_room calls and, once chunked, not across them either; the memory held follows the live events
// (no doubling) on the way up and back down.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <cstdint>
#include <random>
#include <unordered_map>
#include <vector>

#include "stage/event_ring.hpp"
#include "swarmgrid/cep/detail/match_run.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::cep::internal {
namespace {

Event stamp(std::uint64_t seq) {
  Event e;
  e.name = static_cast<NameId>(seq * 2654435761u);
  e.tick = static_cast<Tick>(seq >> 3);
  e.x = static_cast<std::int32_t>(seq);
  e.time = static_cast<std::int64_t>(seq) * 7;
  return e;
}

// What a match run reads for a 32-bit seq.
const Event* through_a_run(const EventRing& ring, std::uint64_t seq) {
  detail::MatchRun run{};
  run.chunks = ring.table();
  run.table_mask = static_cast<std::uint16_t>(ring.table_mask());
  run.shift = static_cast<std::uint8_t>(ring.shift());
  run.count = 1;
  unsigned char bytes[detail::MatchRun::kBytes + 8] = {};
  const auto low = static_cast<std::uint32_t>(seq);
  std::memcpy(bytes + detail::MatchRun::kBytes, &low, sizeof low);
  return detail::RunCursor::event_of(bytes, run, 0);
}

// A window of `length` ticks whose arrivals per tick follow `per_tick`; checks the ring after each tick.
void slide(const std::vector<std::uint64_t>& per_tick, std::size_t length) {
  EventRing ring;
  std::vector<std::uint64_t> tick_head;  // head after each tick
  std::uint64_t tail = 0, head = 0;
  std::unordered_map<std::uint64_t, const Event*> where;  // a few live seqs' addresses, once chunked
  for (std::size_t t = 0; t < per_tick.size(); ++t) {
    if (t >= length) tail = tick_head[t - length];
    const bool chunked_before = ring.shift() == EventRing::kMaxShift;
    ring.make_room(tail, head, head - tail + per_tick[t]);
    if (chunked_before) {
      for (const auto& [seq, at] : where) {
        if (seq >= tail) {
          ASSERT_EQ(&ring[seq], at) << "a chunked ring moved seq " << seq << " at tick " << t;
        }
      }
    }
    std::erase_if(where, [&](const auto& kv) { return kv.first < tail; });
    const std::uint64_t first = head;
    for (std::uint64_t i = 0; i < per_tick[t]; ++i, ++head) {
      ASSERT_TRUE(ring.holds(tail, head));
      ring[head] = stamp(head);
    }
    // Written this tick: still where they were written (no make_room in between).
    if (head > first) {
      ASSERT_EQ(ring[first].x, stamp(first).x);
      if (ring.shift() == EventRing::kMaxShift) where.emplace(first, &ring[first]);
    }
    tick_head.push_back(head);
    for (std::uint64_t s = tail; s < head; ++s) {
      const Event& e = ring[s];
      ASSERT_EQ(e.name, stamp(s).name) << "seq " << s << " at tick " << t;
      ASSERT_EQ(e.x, stamp(s).x) << "seq " << s << " at tick " << t;
      ASSERT_EQ(through_a_run(ring, s), &e) << "seq " << s << " at tick " << t;
    }
    // Memory: a plain ring is the next power of two above the live events (below 2^16); chunks are the
    // live events' blocks, one per 2^16 events, plus the spare and the partial blocks at both ends.
    const std::uint64_t live = head - tail;
    const std::size_t chunk_bytes = (std::size_t{1} << EventRing::kMaxShift) * sizeof(Event);
    if (ring.shift() == EventRing::kMaxShift) {
      EXPECT_LE(ring.bytes(), (live / (std::uint64_t{1} << EventRing::kMaxShift) + 3) * chunk_bytes) << "tick " << t;
    }
  }
}

TEST(EventRing, SmallWindowsStayOnePowerOfTwoRing) {
  slide(std::vector<std::uint64_t>(50, 100), 20);
  EventRing ring;
  ring.make_room(0, 0, 3000);
  EXPECT_EQ(ring.shift(), 12u);
  EXPECT_EQ(ring.table_mask(), 0u);
}

TEST(EventRing, GrowsIntoChunksAndShrinksBackWithoutMovingThem) {
  // Up from a few events a tick to 3 x 2^16 and back, with a window of 5 ticks: the ring goes through
  // every plain size, turns into chunks (the live seqs across a block boundary at that moment, for some
  // of the seeds), grows its table and hands chunks back.
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  std::mt19937_64 rng(seed);
  std::vector<std::uint64_t> per_tick;
  for (std::uint64_t n = 7; n < 200000; n = n * 3 / 2 + rng() % 97) per_tick.push_back(n);
  for (int i = 0; i < 12; ++i) per_tick.push_back(150000 + rng() % 50000);
  for (std::uint64_t n = 200000; n > 10; n = n * 2 / 3) per_tick.push_back(n);
  for (int i = 0; i < 8; ++i) per_tick.push_back(rng() % 5);
  slide(per_tick, 5);
}

TEST(EventRing, TurningIntoChunksAcrossABlockBoundaryKeepsBothParts) {
  // A window of two ticks of 16,000 events stays a ring of 2^15; at the sixth tick the live seqs 64,000 ..
  // 79,999 straddle blocks 0 and 1 when 30,000 more make it 2^16 events, chunked.
  slide({16000, 16000, 16000, 16000, 16000, 30000, 70000, 0, 0}, 2);
}

TEST(EventRing, RefusesAWindowOf2To31Events) {
  EventRing ring;
  EXPECT_THROW(ring.make_room(0, 0, (std::uint64_t{1} << 31) + 1), std::length_error);
}

}  // namespace
}  // namespace swarmgrid::cep::internal
