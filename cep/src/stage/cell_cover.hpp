// The cell filter in front of a spatial probe of a sparse window (CellCover).
#pragma once

#include "stage/window_index.hpp"
#include "stage/window_store.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace swarmgrid::cep::internal {

// A conservative filter in front of a spatial probe of a sparse window: bit a is set if an arrival at cell a
// may find a candidate there, i.e. some event of the other window (live, or gone since the last rebuild of
// the bits) lies at one of the query's offsets from a. A clear bit proves the probe would find nothing, and
// the probe is skipped. Kept while the window's events could cover under a quarter of the zone's cells
// (each covers as many cells as the query has offsets; the static obstacles' window at the paper's density
// covers ~11%), dropped (bits freed) above a half (a drone window covers every cell): 1 bit per cell of the
// padded block grid while kept, and never kept for a grid of more than kMaxCells cells. The bits are in
// block order, one 64-bit word per index block (bit: the cell within the block), so that arrivals, which
// come in block order, read them in order. Brought up to date once per tick,
// after the tick's inserts and before any arrival is matched, so this tick's arrivals are in it too (a
// superset of what any arrival's horizon lets it see).
class CellCover {
 public:
  static constexpr std::uint64_t kMaxCells = std::uint64_t{1} << 30;  // 128 MiB of bits at most
  bool active() const noexcept { return !bits_.empty(); }
  bool may_find(const BlockPos& at) const noexcept { return (bits_[at.block] >> at.cell) & 1u; }

  // back: the offsets from a candidate's cell to the cells of the arrivals that find it.
  void update(const WindowStore& other, const BlockGrid& grid, const std::vector<std::array<std::int32_t, 3>>& back) {
    const Zone& zone = grid.zone;
    if (grid.blocks() * 64 > kMaxCells) return;  // the bits would outweigh what they save
    const double covered = static_cast<double>(other.live()) * static_cast<double>(back.size()) / static_cast<double>(zone.cells());
    if (active() && covered > 0.5) {
      bits_ = {};
      return;
    }
    const bool stale = other.tail() - rebuilt_tail_ > other.live() + 1024;  // many of its events have left
    if (!active() || stale) {
      if (covered > 0.25) return;
      bits_.assign(static_cast<std::size_t>(grid.blocks()), 0);
      covered_upto_ = other.tail();
      rebuilt_tail_ = other.tail();
    }
    for (std::uint64_t s = std::max(covered_upto_, other.tail()); s < other.head(); ++s) add(other.event(s), grid, back);
    covered_upto_ = other.head();
  }

 private:
  void add(const Event& e, const BlockGrid& grid, const std::vector<std::array<std::int32_t, 3>>& back) {
    for (const auto& d : back) {
      const std::int32_t x = e.x + d[0], y = e.y + d[1], z = e.z + d[2];
      if (!grid.zone.contains(x, y, z)) continue;
      const BlockPos at = grid.position(x, y, z);
      bits_[at.block] |= std::uint64_t{1} << at.cell;
    }
  }

  std::vector<std::uint64_t> bits_;
  std::uint64_t covered_upto_ = 0;  // the other window's events with seq below this are in the bits
  std::uint64_t rebuilt_tail_ = 0;  // its tail when the bits were last rebuilt
};

}  // namespace swarmgrid::cep::internal
