// The processing order of a tick's arrivals (stage.hpp, step 3): the bands of block rows (Bands), the
// rebuild's slabs (Slabs), the streams' order, and the sort that puts a tick's events in that order
// (ProcessingOrder, processing_order.cpp).
#pragma once

#include "stage/window_index.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <cstddef>
#include <limits>
#include <vector>
#include <span>

namespace swarmgrid::cep::internal {

// The streams' order within a block (stage.hpp, step 3).
inline int stream_order(StreamType s) {
  switch (s) {
    case StreamType::SObsEvent: return 0;
    case StreamType::MObsEvent: return 1;
    case StreamType::DroneLocEvent: return 2;
  }
  return 3;
}

// THE PROCESSING ORDER'S BANDS (stage.hpp, step 3; StageConfig::band_rows): the grid's block rows (y, the
// padding included) in bands of `rows` rows (the last band may be narrower), each band swept plane by plane
// (z), and within a plane row by row (y), block by block (x). rank(): a block's place in that order, 0 ..
// blocks - 1. One band (rows >= by) is the blocks' own x-fastest order. Why bands: an arrival's probes read
// the rows of blocks around it in its own plane and the planes beside it; swept over whole planes, the
// plane below was written (merged) a whole plane of the index earlier, 2.6 MB at 10^6 drones, more than the
// core's L2; within a band of 16 rows it is ~380 KB back.
struct Bands {
  std::int32_t rows = 1;   // block rows per band
  std::int32_t count = 1;  // bands
  std::int32_t bx = 1, by = 1, bz = 1;
  std::vector<std::int32_t> band_of_y;     // per block row: its band
  std::vector<std::uint64_t> rank_of_row;  // per block row y: the rank of block (0, y, 0)
  std::vector<std::uint64_t> plane_step;   // per block row y: its band's blocks per plane (rows of the band * bx)
  Bands() = default;
  Bands(const BlockGrid& g, std::size_t band_rows) : bx(g.bx), by(g.by), bz(g.bz) {
    rows = band_rows >= static_cast<std::size_t>(by) ? by : static_cast<std::int32_t>(std::max<std::size_t>(band_rows, 1));
    count = (by + rows - 1) / rows;
    band_of_y.resize(static_cast<std::size_t>(by));
    rank_of_row.resize(static_cast<std::size_t>(by));
    plane_step.resize(static_cast<std::size_t>(by));
    for (std::int32_t y = 0; y < by; ++y) {
      const std::int32_t k = y / rows, y0 = k * rows, h = std::min(rows, by - y0);
      band_of_y[static_cast<std::size_t>(y)] = k;
      rank_of_row[static_cast<std::size_t>(y)] = static_cast<std::uint64_t>(y0) * static_cast<std::uint64_t>(bx) * static_cast<std::uint64_t>(bz) +
                                                static_cast<std::uint64_t>(y - y0) * static_cast<std::uint64_t>(bx);
      plane_step[static_cast<std::size_t>(y)] = static_cast<std::uint64_t>(h) * static_cast<std::uint64_t>(bx);
    }
  }
  // Block (x, y, z)'s place in the processing order.
  std::uint64_t rank(std::int32_t x, std::int32_t y, std::int32_t z) const noexcept {
    const auto yy = static_cast<std::size_t>(y);
    return rank_of_row[yy] + static_cast<std::uint64_t>(z) * plane_step[yy] + static_cast<std::uint64_t>(x);
  }
  // The (band, plane) of block row y and plane z, as band * bz + z: the order's slabs, in processing order.
  std::uint64_t slab(std::int32_t y, std::int32_t z) const noexcept {
    return static_cast<std::uint64_t>(band_of_y[static_cast<std::size_t>(y)]) * static_cast<std::uint64_t>(bz) + static_cast<std::uint64_t>(z);
  }
  std::uint64_t slabs() const noexcept { return static_cast<std::uint64_t>(count) * static_cast<std::uint64_t>(bz); }
};

// THE REBUILD'S SLABS (WindowStore::begin_rebuild): the merge of an index runs in the processing order's
// slabs, each the rows of one band in one plane, and also the first `halo` rows of the next band (halo: the
// farthest row, along y, that a probe reads from its arrival's block, Impl::compile), so that an arrival in
// a band's last row finds the next band's first row merged. Slab s = band k * bz + plane z merges block
// rows [lo(k), hi(k)) of plane z: band k's rows beyond the previous band's halo, through its own halo.
// The slabs partition the grid's rows. Before an arrival in band k and plane z is matched, slabs up to
// k * bz + z + (the farthest plane a probe reads) are merged: its band's planes it reads, and every earlier
// band whole.
struct Slabs {
  const Bands* bands = nullptr;
  std::int32_t halo = 0;
  std::int32_t lo(std::int32_t k) const noexcept { return k == 0 ? 0 : std::min(bands->by, k * bands->rows + halo); }
  std::int32_t hi(std::int32_t k) const noexcept {
    return k == bands->count - 1 ? bands->by : std::min(bands->by, (k + 1) * bands->rows + halo);
  }
  std::uint64_t count() const noexcept { return bands->slabs(); }
};

// THE SORT of a tick's admitted events into the processing order (stage.hpp, step 3): by the rank of their
// block (Bands::rank), then the stream, then the cell within the block, then the name. The stage reads the
// result, events(), for its inserts and its arrivals.
class ProcessingOrder {
 public:
  ProcessingOrder(const BlockGrid& g, const Bands& b) : grid(g), bands(b) {}
  // Puts `admitted` (stream_count[s] of them of each stream s) in the processing order.
  void sort(std::span<const Event> admitted, const std::size_t (&stream_count)[kStreamTypes]);
  const BigVector<Event>& events() const noexcept { return ordered; }

 private:
  void in_cell_and_name_order();
  std::uint64_t order_key_of(const Event& e, std::uint64_t rank) const noexcept;
  std::uint64_t rank_of(const Event& e) const noexcept;

  const BlockGrid& grid;
  const Bands& bands;
  struct Key {
    std::uint64_t primary;    // stream order * (blocks in the zone) + the event's block
    std::uint64_t secondary;  // cell within the block << 32 | name id
    std::uint32_t index;      // into admitted
  };
  BigVector<Key> keys;                        // sort()'s comparison sort (few events in a large zone)
  struct BlockKey {
    std::uint32_t primary;  // the event's block's rank (Bands)
    std::uint32_t index;    // into admitted
  };
  BigVector<BlockKey> block_keys;  // sort()'s counting sort
  BigVector<std::uint32_t> key_counts;
  BigVector<Event> ordered;  // the admitted events in processing order, contiguous
  BigVector<std::uint64_t> order_keys;  // sort(): ordered[i]'s group and cell (order_key_of)
  BigVector<Event> staged;   // sort() on large grids: the events by slab of the order (Bands), then stream
  // sort(): grids of more blocks than this (their counts over 1 MB, the core's L2) are ordered by slab first.
  static constexpr std::uint64_t kOrderCountsInCache = std::uint64_t{1} << 18;
  std::vector<std::uint32_t> slab_counts;  // sort() on large grids: per (slab, stream)
};

}  // namespace swarmgrid::cep::internal
