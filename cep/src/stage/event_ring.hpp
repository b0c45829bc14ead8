// EventRing: a window's events by sequence number, in chunks, so that a large window neither doubles nor
// copies itself when it grows.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "huge_pages.hpp"
#include "swarmgrid/cep/events.hpp"

namespace swarmgrid::cep::internal {

// LAYOUT: the event of seq s is chunk[(s >> shift) & table_mask][s & ((1 << shift) - 1)]. A chunk holds
// 2^shift events. While the window is small there is one chunk (table_mask 0) and the ring is a plain
// power-of-two ring: growing doubles it and copies the live events, as a vector would. Once a chunk reaches
// kMaxShift (2^16 events, 2 MiB: one huge page), chunks are added instead and never move: a window of n
// events holds ceil(n / 2^16) + 1 chunks, not the next power of two above n plus, while it grows, the
// half-size copy it is growing from (at 10^6 drones the drone window's 20 M events took a 1 GiB ring and
// its 0.5 GiB predecessor at once). The chunks wholly before the tail are handed back at the next
// make_room; one is kept spare so that a window in steady state maps nothing per tick.
//
// STABILITY: an event's copy does not move between two make_room calls (the stage matches only between
// them), and a chunk never moves at all; the table of chunk pointers may be reallocated by make_room.
//
// The table's slot of block k (the seqs k * 2^shift .. (k + 1) * 2^shift - 1) is k & table_mask; the live
// blocks span at most table_mask + 1 consecutive k, so no two share a slot. table_mask + 1 is at most 2^16
// (a window holds fewer than 2^31 events, 2^15 chunks), so the low 32 bits of a seq locate its event too
// (detail::MatchRun keeps 32-bit seqs).
class EventRing {
 public:
  static constexpr unsigned kFirstShift = 6;  // 64 events
  static constexpr unsigned kMaxShift = 16;   // 2^16 events of 32 bytes: 2 MiB

  EventRing() { table_.push_back(allocate(kFirstShift)); }
  ~EventRing() { release_all(); }
  EventRing(const EventRing&) = delete;  // a window owns its ring in place (the stage holds windows by pointer)
  EventRing& operator=(const EventRing&) = delete;

  Event& operator[](std::uint64_t seq) noexcept { return table_[(seq >> shift_) & table_mask_][seq & chunk_mask()]; }
  const Event& operator[](std::uint64_t seq) const noexcept { return table_[(seq >> shift_) & table_mask_][seq & chunk_mask()]; }

  // What detail::MatchRun keeps to read an event from a 32-bit seq.
  const Event* const* table() const noexcept { return table_.data(); }
  std::uint32_t table_mask() const noexcept { return static_cast<std::uint32_t>(table_mask_); }
  unsigned shift() const noexcept { return shift_; }
  // True if seq (at or after tail) has a slot (assertions).
  bool holds(std::uint64_t tail, std::uint64_t seq) const noexcept {
    if (shift_ < kMaxShift) return seq - tail < chunk_events();
    return (seq >> shift_) >= first_block_ && (seq >> shift_) < first_block_ + blocks_;
  }
  // Bytes of events held (the chunks, the spare included).
  std::size_t bytes() const noexcept { return (blocks_ + (spare_ ? 1 : 0)) * chunk_events() * sizeof(Event); }

  // Makes seqs tail .. tail + need - 1 addressable, keeping the events of tail .. head - 1 (head: the next
  // seq to be written); the seqs before tail are dropped.
  void make_room(std::uint64_t tail, std::uint64_t head, std::uint64_t need) {
    if (need > (std::uint64_t{1} << 31)) throw std::length_error("CEP stage: a window would hold more than 2^31 events");
    need = std::max<std::uint64_t>(need, 1);
    if (shift_ < kMaxShift) {  // a plain ring
      if (need <= chunk_events()) return;
      unsigned shift = shift_;
      while (shift < kMaxShift && (std::uint64_t{1} << shift) < need) ++shift;
      Event* bigger = allocate(shift);
      const std::uint64_t bigger_mask = (std::uint64_t{1} << shift) - 1;
      for (std::uint64_t s = tail; s < head; ++s) bigger[s & bigger_mask] = (*this)[s];
      deallocate(table_[0], shift_);
      table_[0] = bigger;
      shift_ = shift;
      if (shift_ < kMaxShift) return;
      // Chunked from here on: the one chunk becomes block tail >> shift's, and if tail .. head - 1 reach
      // into the next block (fewer than 2^16 of them, so the two parts do not overlap in the chunk), that
      // block's part moves to a chunk of its own.
      first_block_ = tail >> shift_;
      blocks_ = 1;
      if (head > tail && ((head - 1) >> shift_) != first_block_) split_first_chunk(head);
    }
    // Hand back the chunks of the blocks before tail's (one kept spare).
    const std::uint64_t tail_block = tail >> shift_;
    while (blocks_ > 0 && first_block_ < tail_block) {
      Event*& slot = table_[first_block_ & table_mask_];
      if (spare_) {
        deallocate(slot, shift_);
      } else {
        spare_ = slot;
      }
      slot = nullptr;
      ++first_block_;
      --blocks_;
    }
    if (blocks_ == 0) first_block_ = tail_block;
    const std::uint64_t last_block = (tail + need - 1) >> shift_;
    grow_table(last_block - first_block_ + 1);
    for (std::uint64_t k = first_block_ + blocks_; k <= last_block; ++k, ++blocks_) {
      Event*& slot = table_[k & table_mask_];
      assert(!slot);
      if (spare_) {
        slot = spare_;
        spare_ = nullptr;
      } else {
        slot = allocate(shift_);
      }
    }
  }

 private:
  std::uint64_t chunk_events() const noexcept { return std::uint64_t{1} << shift_; }
  std::uint64_t chunk_mask() const noexcept { return chunk_events() - 1; }

  static Event* allocate(unsigned shift) {
    return static_cast<Event*>(detail::allocate_large((std::size_t{1} << shift) * sizeof(Event)));
  }
  static void deallocate(Event* p, unsigned shift) noexcept {
    if (p) detail::deallocate_large(p, (std::size_t{1} << shift) * sizeof(Event));
  }

  // The one chunk (block first_block_'s) also holds the first seqs of the next block, up to head - 1, at
  // their ring slots (below the older block's): they move to the next block's own chunk.
  void split_first_chunk(std::uint64_t head) {
    grow_table(2);
    Event* const older = table_[first_block_ & table_mask_];
    Event* const newer = allocate(shift_);
    const std::uint64_t newer_block = first_block_ + 1;
    assert(((head - 1) >> shift_) == newer_block);
    for (std::uint64_t s = newer_block << shift_; s < head; ++s) newer[s & chunk_mask()] = older[s & chunk_mask()];
    table_[newer_block & table_mask_] = newer;
    blocks_ = 2;
  }

  // A table of at least `span` slots (a power of two), the live blocks re-placed.
  void grow_table(std::uint64_t span) {
    std::uint64_t size = table_mask_ + 1;
    while (size < span) size *= 2;
    if (size == table_mask_ + 1) return;
    std::vector<Event*> bigger(size, nullptr);
    for (std::uint64_t k = first_block_; k < first_block_ + blocks_; ++k) bigger[k & (size - 1)] = table_[k & table_mask_];
    table_ = std::move(bigger);
    table_mask_ = size - 1;
  }

  void release_all() noexcept {
    for (Event*& p : table_) {
      deallocate(p, shift_);
      p = nullptr;
    }
    deallocate(spare_, shift_);
    spare_ = nullptr;
  }

  std::vector<Event*> table_;       // chunk pointers by block & table_mask_ (null: no chunk)
  std::uint64_t table_mask_ = 0;
  unsigned shift_ = kFirstShift;    // log2 of a chunk's events
  std::uint64_t first_block_ = 0;   // the oldest block with a chunk
  std::uint64_t blocks_ = 1;        // blocks with a chunk: first_block_ .. first_block_ + blocks_ - 1
  Event* spare_ = nullptr;          // a full-size chunk kept for the next block
};

}  // namespace swarmgrid::cep::internal
