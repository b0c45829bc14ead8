// The processing order (processing_order.hpp): the sort of a tick's events into it, and the bands' height
// the stage chooses for a zone (band_rows_of).
#include "stage/processing_order.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace swarmgrid::cep {

std::size_t band_rows_of(const StageConfig& config) noexcept {
  if (config.band_rows != 0) return config.band_rows;
  const internal::BlockGrid grid(config.zone);  // the zone's blocks, its padding included
  return static_cast<std::uint64_t>(grid.bx) * static_cast<std::uint64_t>(grid.by) > 4096 ? 16 : std::numeric_limits<std::size_t>::max();
}

namespace internal {

// sort()'s last pass: each (block, stream) group of `ordered`, already in block and stream order, by
// cell, then name. order_keys[i] is ordered[i]'s group and cell (order_key_of), written by the pass that
// put the event there, so that this pass does not work out an event's block again.
void ProcessingOrder::in_cell_and_name_order() {
  const std::size_t n = ordered.size();
  // Each (block, stream) group's events by cell, then name: an insertion sort over the whole array
  // (no ties: names are unique within a stream's tick). Only an event that belongs before the previous
  // one moves, and an event never passes one of another group (the groups are already in order), so
  // the common case, an event of its own group or the next of its group in order, is one comparison
  // that the CPU predicts (a loop over the groups mispredicted its exit at almost every group). The
  // names are compared only between events of one group and cell.
  auto before = [&](std::uint64_t key, NameId name, std::size_t j) {
    return key < order_keys[j] || (key == order_keys[j] && name < ordered[j].name);
  };
  for (std::size_t i = 1; i < n; ++i) {
    const std::uint64_t key = order_keys[i];
    if (!before(key, ordered[i].name, i - 1)) continue;
    const Event e = ordered[i];
    std::size_t j = i;
    do {
      ordered[j] = ordered[j - 1];
      order_keys[j] = order_keys[j - 1];
      --j;
    } while (j > 0 && before(key, e.name, j - 1));
    ordered[j] = e;
    order_keys[j] = key;
  }
}

// The group and cell of an event whose block's rank is `rank` (in_cell_and_name_order): the rank, then the
// stream's order, then the cell within the block (below 2^32 blocks: 40 bits).
std::uint64_t ProcessingOrder::order_key_of(const Event& e, std::uint64_t rank) const noexcept {
  return (rank * kStreamTypes + static_cast<std::uint64_t>(stream_order(e.type))) << 6 | grid.cell_of(e);
}

// An event's block's place in the processing order (Bands).
std::uint64_t ProcessingOrder::rank_of(const Event& e) const noexcept {
  return bands.rank(BlockGrid::block_coord(e.x, grid.zone.x0), BlockGrid::block_coord(e.y, grid.zone.y0),
                    BlockGrid::block_coord(e.z, grid.zone.z0));
}

// The processing order (stage.hpp): the block index's 4x4x4 blocks in bands of block rows, each band plane
// by plane, row by row, x fastest (Bands::rank), then the stream, then the cell within the block, then the
// name, by a counting sort by rank (linear in the events and the blocks; std::sort was 13% of a tick at
// 10^5 drones and grows with log n; on a large grid by slab first) and an insertion pass over each
// block's few events. Probes in this order stream through the index, a band's planes at a time, and each
// store's arrivals of one row come one after another, which its index rebuild relies on
// (WindowStore::begin_rebuild).
void ProcessingOrder::sort(std::span<const Event> admitted, const std::size_t (&stream_count)[kStreamTypes]) {
  const std::size_t n = admitted.size();
  const std::uint64_t blocks = grid.blocks();
  ordered.resize(n);
  order_keys.resize(n);
  auto primary_of = [&](const Event& e) { return rank_of(e) * kStreamTypes + static_cast<std::uint64_t>(stream_order(e.type)); };
  const bool counting = blocks <= 16 * static_cast<std::uint64_t>(n) + 65536 && blocks < (std::uint64_t{1} << 32);
  const std::uint64_t per_slab = static_cast<std::uint64_t>(grid.bx) * static_cast<std::uint64_t>(bands.rows);  // at most
  if (counting && blocks > kOrderCountsInCache && per_slab <= kOrderCountsInCache) {
    // A LARGE GRID, whose counts per block would not stay in the core's cache (at 10^6 drones 1.4 M
    // blocks, 5.6 MB of counts, and the events scattered at random over 48 MB): two stable passes that
    // each stay within it. First by slab of the order (a band's plane, Bands) and stream: a count per
    // (slab, stream), the events copied in order to as many places as there are slabs and streams, each
    // written in sequence; then each slab's events, now stream by stream, by rank within the slab, a
    // count per block of one slab, scattered within the slab's part of `ordered`. The result is the
    // counting sort's below (stable by rank, a block's events stream by stream), then put in cell and
    // name order by the same insertion pass.
    const std::uint64_t slabs = bands.slabs();
    auto bucket_of = [&](const Event& e) {
      return bands.slab(BlockGrid::block_coord(e.y, grid.zone.y0), BlockGrid::block_coord(e.z, grid.zone.z0)) * kStreamTypes +
             static_cast<std::uint64_t>(stream_order(e.type));
    };
    slab_counts.assign(slabs * kStreamTypes + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++slab_counts[bucket_of(admitted[i]) + 1];
    for (std::size_t c = 1; c < slab_counts.size(); ++c) slab_counts[c] += slab_counts[c - 1];
    staged.resize(n);
    for (std::size_t i = 0; i < n; ++i) staged[slab_counts[bucket_of(admitted[i])]++] = admitted[i];
    // slab_counts[c] is now where bucket c ends: slab p's events are [slab_counts[3p - 1], slab_counts[3p + 2]).
    key_counts.resize(per_slab + 1);
    std::size_t lo = 0;
    for (std::uint64_t p = 0; p < slabs; ++p) {
      const std::size_t hi = slab_counts[p * kStreamTypes + kStreamTypes - 1];
      if (lo == hi) continue;
      std::fill(key_counts.begin(), key_counts.end(), 0);
      const auto band = static_cast<std::int32_t>(p / static_cast<std::uint64_t>(grid.bz));
      const auto plane = static_cast<std::int32_t>(p % static_cast<std::uint64_t>(grid.bz));
      const std::uint64_t first_rank = bands.rank(0, band * bands.rows, plane);
      for (std::size_t i = lo; i < hi; ++i) ++key_counts[rank_of(staged[i]) - first_rank + 1];
      key_counts[0] = static_cast<std::uint32_t>(lo);
      for (std::uint64_t c = 1; c <= per_slab; ++c) key_counts[c] += key_counts[c - 1];
      for (std::size_t i = lo; i < hi; ++i) {
        const std::uint64_t rank = rank_of(staged[i]);
        const std::uint32_t to = key_counts[rank - first_rank]++;
        ordered[to] = staged[i];
        order_keys[to] = order_key_of(staged[i], rank);
      }
      lo = hi;
    }
    in_cell_and_name_order();
  } else if (counting) {
    // A stable counting sort by rank of 8-byte keys (the block's rank, and where the event is in `admitted`)
    // whose input is in stream order (a first pass places each stream's keys after the earlier streams'),
    // so that a block's events come stream by stream; its counts are one per block (in the core's cache at
    // 10^5 drones, where one per block and stream were not). The events are copied to their places, so
    // that the probes read them in order instead of each waiting on a random load, and each (block,
    // stream) group's few events are then put in cell and name order in place.
    std::size_t at[kStreamTypes + 1] = {0, 0, 0, 0};  // by stream order: where each stream's keys start
    for (std::size_t s = 0; s < kStreamTypes; ++s) at[stream_order(static_cast<StreamType>(s)) + 1] = stream_count[s];
    for (std::size_t k = 1; k <= kStreamTypes; ++k) at[k] += at[k - 1];
    block_keys.resize(n);
    key_counts.assign(blocks + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const Event& e = admitted[i];
      const auto rank = static_cast<std::uint32_t>(rank_of(e));
      block_keys[at[stream_order(e.type)]++] = {rank, static_cast<std::uint32_t>(i)};
      ++key_counts[rank + 1];
    }
    for (std::uint64_t c = 1; c <= blocks; ++c) key_counts[c] += key_counts[c - 1];
    // The events themselves scattered to their places: the keys are read in order, and within a stream
    // their events too (admitted in order, skipping the other streams'); the random accesses are stores,
    // which do not hold the core up as the gather of a key-sorted array's events did.
    for (const BlockKey& k : block_keys) {
      const std::uint32_t to = key_counts[k.primary]++;
      ordered[to] = admitted[k.index];
      order_keys[to] = order_key_of(admitted[k.index], k.primary);
    }
    in_cell_and_name_order();
  } else {  // few events in a large zone: the counts would cost more than a comparison sort
    keys.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Event& e = admitted[i];
      keys[i] = {primary_of(e),
                 static_cast<std::uint64_t>(grid.cell_of(e)) << 32 | e.name, static_cast<std::uint32_t>(i)};
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return a.primary != b.primary ? a.primary < b.primary : a.secondary < b.secondary;
    });
    for (std::size_t i = 0; i < n; ++i) ordered[i] = admitted[keys[i].index];
  }
}

}  // namespace internal
}  // namespace swarmgrid::cep
