// A query's matches of one tick as runs (MatchBuffer), which the scan kernels write straight into.
#pragma once

#include "swarmgrid/cep/stage.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>

#include "huge_pages.hpp"
#include "stage/event_ring.hpp"

namespace swarmgrid::cep::internal {

// The matches of one query, as runs (stage.hpp, detail::MatchRun): an arriving event and the seqs it
// matched in the other window. A probe opens a run (room for its seqs, which the scan kernels write
// straight into it, then filter in place), then closes it with its header, or drops it if it kept no seq.
class MatchBuffer {
 public:
  using Run = detail::MatchRun;
  MatchBuffer() = default;
  MatchBuffer(const MatchBuffer&) = delete;
  MatchBuffer& operator=(const MatchBuffer&) = delete;
  ~MatchBuffer() {
    if (data_) detail::deallocate_large(data_, capacity_);
  }
  void clear() noexcept {
    used_ = 0;
    matches_ = 0;
  }
  std::size_t size() const noexcept { return matches_; }  // matches (not runs, not seqs)
  MatchView view() const noexcept { return {data_, data_ + used_, matches_}; }

  // The seq area of the run being written, with room for `seqs` of them plus kSlack (the vector kernels
  // store whole vectors past the last seq). Seqs written by an earlier call for the same run are kept.
  std::uint32_t* open(std::size_t seqs) {
    const std::size_t need = used_ + Run::kBytes + 4 * (seqs + kSlack);
    if (need > capacity_) grow(need);
    return reinterpret_cast<std::uint32_t*>(data_ + used_ + Run::kBytes);
  }
  // Ends the open run with its first `count` seqs (none: nothing is kept), holding `matches` matches;
  // fresh_from: the other window's first seq of this tick (Run::fresh_from).
  // ring: the other window's events (null for a one-stream match).
  void close(const Event* me, const EventRing* ring, std::uint32_t flags, std::size_t count, std::size_t matches,
             std::uint64_t fresh_from) noexcept {
    if (count == 0) return;
    // The header built in place, field by field (a copy of one built beside it was read back as one
    // 32-byte load of four smaller stores, which the CPU cannot forward: a stall per run).
    new (data_ + used_) Run{me,
                            ring ? ring->table() : nullptr,
                            static_cast<std::uint32_t>(count),
                            flags,
                            static_cast<std::uint32_t>(fresh_from),
                            static_cast<std::uint16_t>(ring ? ring->table_mask() : 0),
                            static_cast<std::uint8_t>(ring ? ring->shift() : 0)};
    used_ += Run::bytes(static_cast<std::uint32_t>(count));
    matches_ += matches;
  }

  static constexpr std::size_t kSlack = 64;

 private:
  void grow(std::size_t need) {
    const std::size_t cap = std::max<std::size_t>({capacity_ * 2, need, 4096});
    auto* bigger = static_cast<unsigned char*>(detail::allocate_large(cap));
    if (data_) {
      std::memcpy(bigger, data_, capacity_);  // the whole buffer: the open run's seqs too
      detail::deallocate_large(data_, capacity_);
    }
    data_ = bigger;
    capacity_ = cap;
  }
  unsigned char* data_ = nullptr;
  std::size_t used_ = 0;      // bytes of closed runs
  std::size_t capacity_ = 0;  // bytes
  std::size_t matches_ = 0;
};

}  // namespace swarmgrid::cep::internal
