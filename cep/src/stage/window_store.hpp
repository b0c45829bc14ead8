// One window over one stream (WindowStore): its ring of events, its unique-key replacement, its expiry, and
// its spatial index's rebuild in steps (the merge, window_store.cpp).
#pragma once

#include "stage/event_ring.hpp"
#include "stage/processing_order.hpp"
#include "stage/rebuild_copy.hpp"
#include "stage/window_index.hpp"
#include "swarmgrid/cep/stage.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <cstddef>
#include <limits>
#include <vector>
#include <stdexcept>
#include <unordered_map>

namespace swarmgrid::cep::internal {
constexpr std::uint64_t kNoSeq = 0;  // latest_by_name_ and latest_by_value_ store seq + 1; 0 means none
constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();  // replaced_by of a live event
constexpr std::uint64_t kNoRow = std::numeric_limits<std::uint64_t>::max();       // no row of blocks (the rebuild's counts)

// One window over one stream: a ring of events in arrival order (sequence numbers tail .. head-1 are live
// or replaced), plus, when a spatial query uses it, the block index above.
class WindowStore {
 public:
  WindowStore(StreamType stream, const WindowSpec& spec, std::int64_t ticks, const Zone& zone)
      : stream_(stream), spec_(spec), ticks_(ticks), grid_(zone),
        replaced_by_(spec.kind == WindowKind::unique ? 64 : 0, kNever), replaced_mask_(63) {}

  StreamType stream() const noexcept { return stream_; }
  const WindowSpec& spec() const noexcept { return spec_; }
  bool unique() const noexcept { return spec_.kind == WindowKind::unique; }
  std::size_t live() const noexcept { return live_; }
  std::uint64_t tail() const noexcept { return tail_; }
  std::uint64_t head() const noexcept { return head_; }
  std::uint64_t tick_first() const noexcept { return tick_first_; }  // the first seq of this tick's arrivals
  const Event& event(std::uint64_t seq) const noexcept { return ring_[seq]; }
  // Unique windows: the seq of the event that replaced this one (kNever if none).
  std::uint64_t replaced_by(std::uint64_t seq) const noexcept { return replaced_by_[seq & replaced_mask_]; }
  bool replaced(std::uint64_t seq) const noexcept { return replaced_by(seq) != kNever; }
  const EventRing& ring() const noexcept { return ring_; }
  bool spatial() const noexcept { return !owner().block_start_.empty(); }
  const BlockGrid& grid() const noexcept { return grid_; }
  // The index this window's events are in: its own, or its host's (share_index).
  const IndexColumns& entries() const noexcept { return owner().entries_; }
  const std::uint32_t* block_start() const noexcept { return owner().block_start_.data(); }
  // Its entries' tag in that index (the cell byte's bits 6-7): 0 unless it is a guest.
  std::uint8_t tag() const noexcept { return tag_; }
  bool shared() const noexcept { return host_ != nullptr || guest_ != nullptr; }
  const WindowStore* partner() const noexcept { return host_ ? host_ : guest_; }

  void make_spatial() {
    if (spatial()) return;
    block_start_.assign(grid_.blocks() + 1, 0);
    previous_start_.assign(grid_.blocks() + 1, 0);
    row_dropped_.assign(static_cast<std::size_t>(grid_.by) * static_cast<std::size_t>(grid_.bz), 0);
    rebuild_from_ring();
  }

  // SHARED INDEX: this window's index also holds `guest`'s entries, tagged 1 in the cell byte's bit 6 (its
  // own stay tagged 0), so that a probe of both windows with the same rows reads each row once (scan.hpp:
  // the paired scan). Both must be spatial time windows over the same zone, neither shared yet. The guest
  // drops its own index and reads this one (entries(), block_start()); this one rebuilds for both, at its
  // next begin_rebuild, from the two rings. A probe of either window keeps only its tag's entries.
  void share_index(WindowStore& guest) {
    assert(this != &guest && !shared() && !guest.shared() && !unique() && !guest.unique() && spatial() && guest.spatial());
    guest_ = &guest;
    guest.host_ = this;
    guest.tag_ = 1;
    guest.block_start_ = {};
    guest.previous_start_ = {};
    guest.entries_ = {};
    guest.previous_ = {};
    rebuild_from_ring_pending_ = true;
  }

  std::uint64_t block_of(const Event& e) const noexcept { return grid_.block_of(e); }

  // Start of tick t: drops events of a time window that arrived at t0 with t0 + ticks <= t; a unique
  // window reclaims the events replaced in earlier ticks.
  void expire(Tick t) {
    if (spec_.kind == WindowKind::time) {
      const bool by_rows = !row_dropped_.empty();  // spatial: the rebuild needs each row's count of the expired
      // The expired, counted per row by runs (they arrived in processing order, a row's one after another:
      // one add per run, not an increment per event, each waiting on the one before).
      std::uint64_t run_row = kNoRow, run_from = tail_;
      while (tail_ < head_ && static_cast<std::int64_t>(event(tail_).tick) + ticks_ <= static_cast<std::int64_t>(t)) {
        if (by_rows) {
          const std::uint64_t r = row_of(event(tail_));
          if (r != run_row) {
            if (run_row != kNoRow) row_dropped_[run_row] += static_cast<std::uint32_t>(tail_ - run_from);
            run_row = r;
            run_from = tail_;
          }
        }
        --live_;
        ++tail_;
      }
      if (run_row != kNoRow) row_dropped_[run_row] += static_cast<std::uint32_t>(tail_ - run_from);
    } else {
      while (tail_ < head_ && replaced(tail_)) ++tail_;
      if (head_ - tail_ > 2 * live_ + 1024) compact();
    }
    tick_first_ = head_;
  }

  // Makes room for `incoming` more events without moving any during the tick (matches point into them).
  void reserve(std::size_t incoming) {
    const std::uint64_t need = head_ - tail_ + incoming;
    // The index keeps 32-bit seqs, and the scan 32-bit ring offsets: make_room refuses 2^31 or more.
    ring_.make_room(tail_, head_, need);
    if (!unique() || need <= replaced_by_.size()) return;
    std::size_t cap = replaced_by_.size();
    while (cap < need) cap *= 2;
    BigVector<std::uint64_t> more_replaced(cap, kNever);
    const std::uint64_t new_mask = cap - 1;
    for (std::uint64_t s = tail_; s < head_; ++s) more_replaced[s & new_mask] = replaced_by_[s & replaced_mask_];
    replaced_by_ = std::move(more_replaced);
    replaced_mask_ = new_mask;
  }

  // Appends e to the ring (not yet to the index: the tick's rebuild, begin_rebuild, does that); returns
  // its seq. Its copy, event(seq), is stable until the next tick's reserve.
  std::uint64_t insert(const Event& e) {
    const std::uint64_t seq = head_++;
    assert(ring_.holds(tail_, seq) && (!unique() || seq - tail_ < replaced_by_.size()));
    if (unique()) replace_previous(e, seq);
    ring_[seq] = e;
    if (unique()) replaced_by_[seq & replaced_mask_] = kNever;
    ++live_;
    if (unique()) remember(e, seq);
    names_seen_ = std::max<std::uint64_t>(names_seen_, std::uint64_t{e.name} + 1);
    return seq;
  }

  // THE REBUILD, after this tick's inserts, in steps so that the stage can match while it rebuilds
  // (CepStage::Impl::run_tick): the merge of each row of blocks' entries still in the window and its
  // arrivals of this tick is written just before the first arrival whose probes read that row is matched,
  // and the rows that arrival reads are then in the core's cache, not in memory (a merge of the whole index
  // before any match wrote a window's worth of entries between a row's write and its first read).
  //
  // begin_rebuild(vector, slabs): does whatever needs no merge (a rebuild from the rings, which a unique
  // window takes every tick it changed; nothing for an unchanged window) and returns false, or makes room
  // for the merge and returns true; the index read from then on (entries(), block_start()) is the new one,
  // exact for the slabs [0, rebuilt_upto()) only (Slabs, above). rebuild_upto(u): merges slabs
  // [rebuilt_upto(), u). finish_rebuild(): merges the rest (the index is then whole again: the INVARIANT
  // above); a no-op when no merge is pending. vector: the survivors' copy (CopyKernel: the stage's kernel).
  //
  // Each row's place in the new index is known before any row is merged: its entries in the old index,
  // less those that expired since (counted per row as they expire, expire()), plus its arrivals of this
  // tick (counted per row here, from the ring: the arrivals come in processing order, so a row's arrivals
  // of one stream are consecutive in its ring). So the rows can be merged in any order, the processing
  // order's (bands), into an index laid out as before (blocks in x-fastest order, no gaps).
  //
  // INVARIANT while a merge is pending: block_start_ holds every row's first block's start, and the end
  // sentinel, in the new index; for the rows of the slabs merged, every block's start and their entries.
  // A row's end is the next row's first block's start, so a probe of a merged row reads only that row's
  // new entries. Entries of rows not yet merged are stale but readable (the vector loads that run past a
  // row's end ignore those lanes).
  bool begin_rebuild([[maybe_unused]] CopyKernel vector, const Slabs& slabs) {
    if (!spatial() || host_) return false;
    // The index's names narrow while every name its windows ever held is below 2^17 (IndexColumns); once
    // one is not, wide from then on (the switch rewrites the index from the rings).
    const bool narrow = names_seen_ <= IndexColumns::kNarrowNames && (!guest_ || guest_->names_seen_ <= IndexColumns::kNarrowNames);
    if (narrow != entries_.narrow()) {
      entries_.set_narrow(narrow);
      previous_.set_narrow(narrow);
      rebuild_from_ring_pending_ = true;
    }
    if (rebuild_from_ring_pending_) {
      rebuild_from_ring();
      return false;
    }
    // Nothing arrived, expired or was replaced since the last rebuild (a static obstacles' window, most
    // ticks): the index is already exact.
    const bool guest_same = !guest_ || (guest_->head_ == guest_->tick_first_ && guest_->tail_ == guest_->indexed_tail_);
    if (head_ == tick_first_ && tail_ == indexed_tail_ && !unique() && guest_same) return false;
    // A unique window drops the events replaced in an earlier tick, which it does not count per row: it is
    // rebuilt from its ring (a counting sort by block) whenever it changed.
    if (unique() || !count_arrivals(*this, 0) || (guest_ && !count_arrivals(*guest_, 1))) {
      rebuild_from_ring();
      return false;
    }
    indexed_tail_ = tail_;
    if (guest_) guest_->indexed_tail_ = guest_->tail_;
    // Every row's start in the new index: its old entries, less the expired, plus the arrivals.
    const std::uint64_t bx = static_cast<std::uint64_t>(grid_.bx), rows = static_cast<std::uint64_t>(grid_.by) * static_cast<std::uint64_t>(grid_.bz);
    block_start_.swap(previous_start_);  // block_start_: the new index's, written below and by the merge
    const std::uint32_t* const old = previous_start_.data();
    std::uint64_t total = 0;
    for (std::uint64_t r = 0; r < rows; ++r) {
      const std::uint64_t n = old[(r + 1) * bx] - old[r * bx] - row_dropped_[r] - (guest_ ? guest_->row_dropped_[r] : 0u) +
                              row_count_[0][r] + (guest_ ? row_count_[1][r] : 0u);
      block_start_[r * bx] = static_cast<std::uint32_t>(total);
      total += n;
    }
    // The merge writes exactly the old entries that are still live and the arrivals (checked here, before
    // any match, so that the limit never stops a tick half-matched).
    if (total > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
        head_ - tail_ > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()) ||
        (guest_ && guest_->head_ - guest_->tail_ > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))) {
      throw std::length_error("CEP stage: a window's index exceeds 2^31 events");
    }
    assert(total == (head_ - tail_) + (guest_ ? guest_->head_ - guest_->tail_ : 0));
    block_start_[rows * bx] = static_cast<std::uint32_t>(total);
    std::fill(row_dropped_.begin(), row_dropped_.end(), 0);
    if (guest_) std::fill(guest_->row_dropped_.begin(), guest_->row_dropped_.end(), 0);
    entries_.swap(previous_);  // entries_: the new index, written by the merge; previous_: the old one, read by it
    entries_.resize(total);
    merge_ = Merge{};
    merge_.pending = true;
#if SWARMGRID_CEP_X86_SIMD
    merge_.vector = vector;
#endif
    merge_.slabs = slabs;
    merge_.prefix = !guest_ || guest_->ticks_ == ticks_;
    merge_.tails[0] = static_cast<std::uint32_t>(tail_);
    merge_.spans[0] = static_cast<std::uint32_t>(head_ - tail_);
    if (guest_) {
      merge_.tails[1] = static_cast<std::uint32_t>(guest_->tail_);
      merge_.spans[1] = static_cast<std::uint32_t>(guest_->head_ - guest_->tail_);
    }
    return true;
  }
  std::uint64_t rebuilt_upto() const noexcept { return merge_.pending ? merge_.slab : std::numeric_limits<std::uint64_t>::max(); }
  void rebuild_upto(std::uint64_t u) {
    if (!merge_.pending) return;
    u = std::min(u, merge_.slabs.count());
    if (u <= merge_.slab) return;
    if (entries_.narrow()) {
      merge<true>(u);
    } else {
      merge<false>(u);
    }
  }
  void finish_rebuild() {
    if (!merge_.pending) return;
    rebuild_upto(merge_.slabs.count());
    merge_.pending = false;
  }

  // The full seq of an index entry (its low 32 bits): the one in [tail - 2^31, tail + 2^31) with them.
  std::uint64_t seq_of(std::uint32_t low) const noexcept {
    return tail_ + static_cast<std::uint64_t>(static_cast<std::int64_t>(static_cast<std::int32_t>(low - static_cast<std::uint32_t>(tail_))));
  }

 private:
  // A row of blocks (y, z) as the rebuild numbers them: y + by * z (its first block is row * bx).
  std::uint64_t row_of(const Event& e) const noexcept {
    return static_cast<std::uint64_t>(BlockGrid::block_coord(e.y, grid_.zone.y0)) +
           static_cast<std::uint64_t>(grid_.by) * static_cast<std::uint64_t>(BlockGrid::block_coord(e.z, grid_.zone.z0));
  }
  std::int32_t block_x(const Event& e) const noexcept { return BlockGrid::block_coord(e.x, grid_.zone.x0); }

  // This tick's arrivals of window w (this one, m = 0, or its guest, m = 1) per row: how many, and the
  // first one's place among them (row_count_[m], row_first_[m]). False if a row's arrivals are not
  // consecutive (arrivals not in the processing order): the caller then rebuilds from the rings.
  bool count_arrivals(const WindowStore& w, int m) {
    const std::size_t rows = static_cast<std::size_t>(grid_.by) * static_cast<std::size_t>(grid_.bz);
    auto& count = row_count_[m];
    auto& first = row_first_[m];
    count.assign(rows, 0);
    first.resize(rows);
    std::uint64_t row = kNoRow, from = w.tick_first_;
    for (std::uint64_t s = w.tick_first_; s < w.head_; ++s) {
      const std::uint64_t r = w.row_of(w.event(s));
      if (r == row) continue;
      if (row != kNoRow) count[row] = static_cast<std::uint32_t>(s - from);
      if (count[r] != 0) return false;  // this row's arrivals came earlier, apart
      first[r] = static_cast<std::uint32_t>(s - w.tick_first_);
      row = r;
      from = s;
    }
    if (row != kNoRow) count[row] = static_cast<std::uint32_t>(w.head_ - from);
    return true;
  }

  // A pending merge (begin_rebuild): the next slab, the slabs, and per tag the window's tail and span (low
  // 32 bits; < 2^31, begin_rebuild checks).
  struct Merge {
    bool pending = false;
    CopyKernel vector = CopyKernel::scalar;
    std::uint64_t slab = 0;
    Slabs slabs;
    std::uint32_t tails[2] = {0, 0}, spans[2] = {0, 0};
    // Every block's expired entries are a prefix of it: the index's windows expire at the same tick, and
    // each block holds its entries in arrival-tick order (the INVARIANT at the top).
    bool prefix = false;
  };

  // The rebuild's merge (begin_rebuild): slab by slab from merge_.slab to u, row by row, block by block,
  // the block's entries still in their window (read from previous_, the old index, at previous_start_),
  // then its arrivals of this tick (then, with kShared, the guest's), written to entries_ from the row's
  // start; sets block_start_. Within a block, each tag's entries stay in seq order. kVector: the survivors
  // copied 16 at a time (keep_live_avx512) or 8 (keep_live_avx2), inlined here so that a block costs no call
  // (merge_avx512, merge_avx2 and their shared forms compile this loop for the CPU's kernel). Nothing is written past a row's last entry: the
  // next row in memory may have been merged already (a band's first row, after the empty padding rows of
  // the plane below, is merged before the last band's rows of that plane).
  template <CopyKernel kVector, bool kShared, bool kNarrow>
  [[gnu::always_inline]] inline void merge_slabs(std::uint64_t u) {
    using Name = NameColumnT<kNarrow>;
    const std::uint32_t* const in_seq = previous_.seq();
    const Name* in_name;
    Name* out_name;
    if constexpr (kNarrow) {
      in_name = previous_.low();
      out_name = entries_.low();
    } else {
      in_name = previous_.name();
      out_name = entries_.name();
    }
    const std::uint8_t* const in_cell = previous_.cell();
    std::uint32_t* const out_seq = entries_.seq();
    std::uint8_t* const out_cell = entries_.cell();
    std::uint32_t* const starts = block_start_.data();
    const std::uint32_t* const old = previous_start_.data();
    // The merge's state in locals (registers) for the loop. Not as one copy of merge_: GCC copies such a
    // struct with 64-byte aligned vector stores to a stack slot it aligns itself, which AddressSanitizer's
    // fake stack (detect_stack_use_after_return) does not align.
    const std::uint32_t tails[2] = {merge_.tails[0], merge_.tails[1]}, spans[2] = {merge_.spans[0], merge_.spans[1]};
    const Slabs slabs = merge_.slabs;
    const std::int32_t bx = grid_.bx, by = grid_.by, bz = grid_.bz;
    const WindowStore* const guest = guest_;
    const bool prefix = merge_.prefix;
    for (std::uint64_t s = merge_.slab; s < u; ++s) {
      const auto k = static_cast<std::int32_t>(s / static_cast<std::uint64_t>(bz));
      const auto z = static_cast<std::int32_t>(s % static_cast<std::uint64_t>(bz));
      for (std::int32_t y = slabs.lo(k); y < slabs.hi(k); ++y) {
        const std::uint64_t r = static_cast<std::uint64_t>(y) + static_cast<std::uint64_t>(by) * static_cast<std::uint64_t>(z);
        const std::uint64_t b0 = r * static_cast<std::uint64_t>(bx);
        std::size_t out = starts[b0], in = old[b0];
        [[maybe_unused]] const std::size_t row_end = starts[b0 + static_cast<std::uint64_t>(bx)];  // the next row's start
        std::uint64_t mine = tick_first_ + row_first_[0][r];
        const std::uint64_t mine_end = mine + row_count_[0][r];
        std::int32_t mine_x = mine < mine_end ? block_x(event(mine)) : bx;
        std::uint64_t theirs = 0, theirs_end = 0;
        std::int32_t theirs_x = bx;
        if constexpr (kShared) {
          theirs = guest->tick_first_ + row_first_[1][r];
          theirs_end = theirs + row_count_[1][r];
          if (theirs < theirs_end) theirs_x = guest->block_x(guest->event(theirs));
        }
        for (std::int32_t x = 0; x < bx; ++x) {
          const std::uint64_t b = b0 + static_cast<std::uint64_t>(x);
          const std::size_t end = old[b + 1];
          starts[b] = static_cast<std::uint32_t>(out);
#if SWARMGRID_CEP_X86_SIMD
          if constexpr (kVector == CopyKernel::avx512) {
            out = keep_live_avx512<kShared, kNarrow>(in_seq, in_name, in_cell, in, end, out_seq, out_name, out_cell, out, tails, spans);
            in = end;
          } else if constexpr (kVector == CopyKernel::avx2) {
            out = prefix ? keep_suffix_avx2<kShared, kNarrow>(in_seq, in_name, in_cell, in, end, out_seq, out_name, out_cell, out, row_end,
                                                              tails, spans)
                         : keep_live_avx2<kShared, kNarrow>(in_seq, in_name, in_cell, in, end, out_seq, out_name, out_cell, out, row_end,
                                                            tails, spans);
          }
#endif
          // Survivors, one at a time: those still in their window (seq >= tail, in 32 bits: an expired
          // entry is at most one window below the tail, so its difference wraps to >= 2^31 > span). With
          // prefix, the expired are the block's first entries and the rest is copied untested.
          auto live = [&](std::size_t i) {
            const unsigned tag = kShared ? (in_cell[i] >> 6) & 1u : 0u;
            return static_cast<std::uint32_t>(in_seq[i] - tails[tag]) < spans[tag];
          };
          if (prefix) {
            while (in != end && !live(in)) ++in;
          }
          for (; in != end; ++in) {
            if (!prefix && !live(in)) continue;
            assert(live(in));
            out_seq[out] = in_seq[in];
            out_name[out] = in_name[in];
            out_cell[out] = in_cell[in];
            ++out;
          }
          for (; mine_x == x; mine_x = ++mine < mine_end ? block_x(event(mine)) : bx) entries_.set(out++, entry_of(mine));
          if constexpr (kShared) {
            for (; theirs_x == x; theirs_x = ++theirs < theirs_end ? guest->block_x(guest->event(theirs)) : bx) {
              entries_.set(out++, guest->entry_of(theirs));
            }
          }
        }
        assert(out == starts[b0 + static_cast<std::uint64_t>(bx)] && mine == mine_end && (!kShared || theirs == theirs_end));
      }
    }
    merge_.slab = u;
  }
#if SWARMGRID_CEP_X86_SIMD
  template <bool kNarrow>
  __attribute__((target(SWARMGRID_AVX512), flatten)) void merge_avx512(std::uint64_t u) { merge_slabs<CopyKernel::avx512, false, kNarrow>(u); }
  template <bool kNarrow>
  __attribute__((target(SWARMGRID_AVX512), flatten)) void merge_shared_avx512(std::uint64_t u) {
    merge_slabs<CopyKernel::avx512, true, kNarrow>(u);
  }
  template <bool kNarrow>
  __attribute__((target(SWARMGRID_AVX2), flatten)) void merge_avx2(std::uint64_t u) { merge_slabs<CopyKernel::avx2, false, kNarrow>(u); }
  template <bool kNarrow>
  __attribute__((target(SWARMGRID_AVX2), flatten)) void merge_shared_avx2(std::uint64_t u) { merge_slabs<CopyKernel::avx2, true, kNarrow>(u); }
#endif

  template <bool kNarrow>
  void merge(std::uint64_t u) {
#if SWARMGRID_CEP_X86_SIMD
    if (merge_.vector == CopyKernel::avx512) return guest_ ? merge_shared_avx512<kNarrow>(u) : merge_avx512<kNarrow>(u);
    if (merge_.vector == CopyKernel::avx2) return guest_ ? merge_shared_avx2<kNarrow>(u) : merge_avx2<kNarrow>(u);
#endif
    if (guest_) {
      merge_slabs<CopyKernel::scalar, true, kNarrow>(u);
    } else {
      merge_slabs<CopyKernel::scalar, false, kNarrow>(u);
    }
  }

  // An event's index entry (its cell byte carries this window's tag).
  BlockEntry entry_of(std::uint64_t seq) const noexcept {
    const Event& e = ring_[seq];
    return BlockEntry{static_cast<std::uint32_t>(seq), e.name, static_cast<std::uint8_t>(grid_.cell_of(e) | static_cast<unsigned>(tag_ << 6))};
  }

  // The index from the ring's events in [tail, head) that are live or replaced this tick, and the guest's
  // (a counting sort by block; used when the index is made or first shared, and after a unique window
  // renumbered its events).
  void rebuild_from_ring() {
    rebuild_from_ring_pending_ = false;
    indexed_tail_ = tail_;
    if (guest_) guest_->indexed_tail_ = guest_->tail_;
    std::fill(row_dropped_.begin(), row_dropped_.end(), 0);  // the index holds exactly the live events again
    if (guest_) std::fill(guest_->row_dropped_.begin(), guest_->row_dropped_.end(), 0);
    const std::uint64_t blocks = grid_.blocks();
    std::fill(block_start_.begin(), block_start_.end(), 0);
    auto visible = [](const WindowStore& w, std::uint64_t s) { return !w.unique() || w.replaced_by_[s & w.replaced_mask_] >= w.tick_first_; };
    const WindowStore* const members[2] = {this, guest_};
    for (const WindowStore* w : members) {
      if (!w) continue;
      for (std::uint64_t s = w->tail_; s < w->head_; ++s) {
        if (visible(*w, s)) ++block_start_[block_of(w->event(s)) + 1];
      }
    }
    for (std::uint64_t b = 0; b < blocks; ++b) block_start_[b + 1] += block_start_[b];
    entries_.resize(block_start_[blocks]);
    std::vector<std::uint32_t> fill(block_start_.begin(), block_start_.end() - 1);
    // Each block's entries in arrival-tick order (with a guest, both windows' events merged by tick, mine
    // first within a tick, as the merge appends a tick's arrivals: the INVARIANT at the top), so each tag's
    // in seq order.
    const std::uint64_t guest_head = guest_ ? guest_->head_ : 0;
    std::uint64_t s0 = tail_, s1 = guest_ ? guest_->tail_ : 0;
    auto place = [&](const WindowStore& w, std::uint64_t s) {
      if (visible(w, s)) entries_.set(fill[block_of(w.event(s))]++, w.entry_of(s));
    };
    while (s0 < head_ || s1 < guest_head) {
      if (s1 == guest_head || (s0 < head_ && event(s0).tick <= guest_->event(s1).tick)) {
        place(*this, s0++);
      } else {
        place(*guest_, s1++);
      }
    }
  }

  std::int64_t key_of(const Event& e) const noexcept { return property_value(e, spec_.unique_key); }

  void replace_previous(const Event& e, std::uint64_t seq) {
    const std::int64_t key = key_of(e);
    std::uint64_t previous = kNoSeq;
    if (spec_.unique_key == Property::name) {
      const auto k = static_cast<std::size_t>(key);
      if (k < latest_by_name_.size()) previous = latest_by_name_[k];
    } else if (auto it = latest_by_value_.find(key); it != latest_by_value_.end()) {
      previous = it->second;
    }
    if (previous != kNoSeq && previous > tail_ && !replaced(previous - 1)) {
      replaced_by_[(previous - 1) & replaced_mask_] = seq;
      --live_;
    }
  }

  void remember(const Event& e, std::uint64_t seq) {
    const std::int64_t key = key_of(e);
    if (spec_.unique_key == Property::name) {
      const auto k = static_cast<std::size_t>(key);
      if (k >= latest_by_name_.size()) latest_by_name_.resize(std::max<std::size_t>(k + 1, latest_by_name_.size() * 2), kNoSeq);
      latest_by_name_[k] = seq + 1;
    } else {
      latest_by_value_[key] = seq + 1;
    }
  }

  // Unique windows only, at the start of a tick: copies the live events to fresh sequence numbers (all
  // above the old ones) and marks the index for a rebuild from the ring.
  void compact() {
    std::vector<Event> keep;
    keep.reserve(live_);
    for (std::uint64_t s = tail_; s < head_; ++s) {
      if (!replaced(s)) keep.push_back(event(s));
    }
    tail_ = head_;
    live_ = 0;
    latest_by_name_.assign(latest_by_name_.size(), kNoSeq);
    latest_by_value_.clear();
    reserve(keep.size());
    for (const Event& e : keep) insert(e);
    rebuild_from_ring_pending_ = true;
  }

  StreamType stream_;
  WindowSpec spec_;
  std::int64_t ticks_;
  BlockGrid grid_;
  EventRing ring_;                        // the events, by seq
  BigVector<std::uint64_t> replaced_by_;  // a ring by seq & replaced_mask_; unique windows only (kNever: live)
  std::uint64_t replaced_mask_;
  std::uint64_t tail_ = 0;
  std::uint64_t head_ = 0;
  std::uint64_t tick_first_ = 0;
  std::size_t live_ = 0;
  BigVector<std::uint32_t> block_start_;        // spatial only: blocks + 1 offsets into entries_
  BigVector<std::uint32_t> previous_start_;     // spatial only: previous_'s block starts (the merge reads them)
  std::vector<std::uint32_t> row_dropped_;      // spatial only: per row, entries expired since the last rebuild
  std::vector<std::uint32_t> row_count_[2], row_first_[2];  // this tick's arrivals per row (count_arrivals)
  IndexColumns entries_, previous_;             // spatial only: the index, and the previous tick's (the merge reads it)
  Merge merge_;                                 // spatial only: the rebuild in steps (begin_rebuild)
  bool rebuild_from_ring_pending_ = false;
  std::uint64_t indexed_tail_ = 0;              // spatial only: the tail when the index was last rebuilt
  WindowStore* guest_ = nullptr;                // share_index: the window whose entries this index also holds
  WindowStore* host_ = nullptr;                 // share_index: the window whose index holds this one's
  std::uint8_t tag_ = 0;                        // this window's entries' tag in the index (1: a guest)
  const WindowStore& owner() const noexcept { return host_ ? *host_ : *this; }
  std::uint64_t names_seen_ = 0;                // the largest name id inserted, + 1 (the index's name width)
  std::vector<std::uint64_t> latest_by_name_;   // unique by a name: seq + 1 per name id
  std::unordered_map<std::int64_t, std::uint64_t> latest_by_value_;  // unique by another property
};

}  // namespace swarmgrid::cep::internal
