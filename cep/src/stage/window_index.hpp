// The spatial index of a window: blocks of 4 x 4 x 4 cells, the index's columns (IndexColumns) and the zone's
// block grid (BlockGrid), the one place that maps cells to blocks.
#pragma once

#include "swarmgrid/cep/stage.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <cstddef>
#include <limits>
#include <vector>
#include <type_traits>

#include "huge_pages.hpp"

namespace swarmgrid::cep::internal {

// The stage's large arrays: on transparent huge pages where the kernel gives them (huge_pages.hpp).
template <class T>
using BigVector = std::vector<T, detail::HugePageAllocator<T>>;


// THE SPATIAL INDEX of a window: the zone cut into blocks of 4 x 4 x 4 cells (x fastest), and the window's
// events as one array of entries sorted by block, and within a block by seq (block_start_[b] ..
// block_start_[b + 1] are block b's), held as three columns (IndexColumns, 7 or 9 bytes an entry): the event's
// seq, its low 32 bits (which locate it in the ring and identify it), its name (for the residual `A.droneName !=
// B.droneName` without touching the event; 16 bits and one more in the cell byte while the names fit) and its
// cell within the block (0..63, x fastest). A probe reads
// rows of x-adjacent blocks, each a contiguous run, and keeps the entries whose cell is in its block's
// 64-bit mask of the cells the query's offsets reach.
//
// The index is rebuilt once per tick, after expiry and after the tick's arrivals entered the ring, by a
// merge row of blocks by row: each block's surviving entries, then its new ones (the arrivals are in the
// processing order, so a row's come one after another, in block order), in steps between the arrivals'
// probes, each a little ahead of the rows they read, in the processing order's bands (Bands, Slabs;
// WindowStore::begin_rebuild, CepStage::Impl::run_tick). Every row's place is known before the merge
// starts, so the rows are merged in that order into one array laid out as ever (blocks x fastest). That
// costs a copy of the window per tick (7 or 9 bytes per live event), and it buys what a per-block growable
// bucket did not: the window in one array, neighbouring blocks next to each other, no header to chase, and
// probes in processing order that stream through it.
//
// VISIBILITY within a tick: the index holds the whole tick's arrivals while they are matched, and Esper's
// rule is that an arrival matches what arrived before it (and itself). Arrivals are processed in the
// order of stage.hpp and enter every store in that order, so for the event being matched, a store's events
// that arrived before it are exactly those with seq < its horizon in that store (stage.cpp: horizon()). A
// unique window's event replaced during this tick stays visible to the arrivals before its replacement:
// visible iff seq < horizon <= replaced_by.
//
// INVARIANT (after rebuild, during a tick): the index holds exactly the live events of the window plus
// those a unique window replaced during this tick, in (block, seq) order; while the merge is in steps, so
// do the rows it has reached, which are every row a probe of the tick's next arrival reads. A shared index
// (share_index) holds each block's entries of both windows in (arrival tick, tag, seq) order: the merge
// appends a tick's arrivals after the survivors, the host's first, and the rebuild from the rings merges
// the two by tick. So each tag's entries are in seq order, and when both windows are as long, a block's
// expired entries are its first ones (the merge copies the rest untested: Merge::prefix).
constexpr std::int32_t kBlockSide = 4;
constexpr std::int32_t kBlockShift = 2;

// An entry of the index, as its three columns hold it.
struct BlockEntry {
  std::uint32_t seq;  // the low 32 bits of the event's seq (seq_of() restores the rest)
  NameId name;
  std::uint8_t cell;  // within the block: lx + 4 * (ly + 4 * lz)
};

// The index's entries as columns (7 bytes an entry with narrow names, 9 with wide), so that a probe's scan
// reads only the cells and the names, 8 or 64 at a time, and the seqs of the hits. A seq is kept as its low 32 bits: the events of a
// window (and those expired at the start of this tick, until the rebuild drops them) span fewer than 2^31
// seqs (begin_rebuild checks), so seq - tail is exact in 32-bit unsigned arithmetic. kPad elements past
// the end stay readable, for the vector loads that run over the end of the last block's run (64 cells,
// names or seqs from the run's last step).
class IndexColumns {
 public:
  static constexpr std::size_t kPad = 64;
  // NARROW NAMES: while every name in the index is below 2^17 (kNarrowNames; interned names are dense, so
  // a window of fewer than 131,072 entities), a name is kept as its low 16 bits in a 16-bit column and its
  // bit 16 in the cell byte's bit 7 (7 bytes an entry instead of 9, and half the name lines a probe reads).
  // The cell byte is then: bits 0-5 the cell, bit 6 the tag (share_index), bit 7 the name's bit 16.
  static constexpr NameId kNarrowNames = NameId{1} << 17;
  static constexpr std::uint8_t kNameBit = 0x80;
  static constexpr std::uint8_t kTagBit = 0x40;  // the cell byte's bit 6: a guest's entry (share_index)
  std::size_t size() const noexcept { return size_; }
  bool narrow() const noexcept { return narrow_; }
  // Switches the name column's width; the entries are then to be rewritten (rebuild_from_ring).
  void set_narrow(bool on) {
    narrow_ = on;
    if (on) {
      name_ = {};
    } else {
      low_ = {};
    }
  }
  // Growing, the columns take an eighth more than asked, not the vector's double: the index of a large
  // window is rebuilt every tick at about the same size, into one of two such sets of columns (at 10^6
  // drones 270 MB each; doubled, the two took 900 MB).
  void resize(std::size_t n) {
    size_ = n;
    fit(seq_, n);
    if (narrow_) {
      fit(low_, n);
    } else {
      fit(name_, n);
    }
    fit(cell_, n);
  }
  // e.cell: the cell and the tag (bits 0-6).
  void set(std::size_t i, const BlockEntry& e) noexcept {
    seq_[i] = e.seq;
    if (narrow_) {
      assert(e.name < kNarrowNames);
      low_[i] = static_cast<std::uint16_t>(e.name);
      cell_[i] = static_cast<std::uint8_t>(e.cell | ((e.name >> 16) << 7));
    } else {
      name_[i] = e.name;
      cell_[i] = e.cell;
    }
  }
  // A narrow entry's whole name, from its 16-bit value and its cell byte.
  static NameId whole_name(std::uint16_t low, std::uint8_t cell) noexcept { return low | (static_cast<NameId>(cell & kNameBit) << 9); }
  // The entry with its whole name, and its cell byte without the name's bit.
  BlockEntry get(std::size_t i) const noexcept {
    if (narrow_) return {seq_[i], whole_name(low_[i], cell_[i]), static_cast<std::uint8_t>(cell_[i] & ~kNameBit)};
    return {seq_[i], name_[i], cell_[i]};
  }
  const std::uint32_t* seq() const noexcept { return seq_.data(); }
  const NameId* name() const noexcept { return name_.data(); }        // wide only
  const std::uint16_t* low() const noexcept { return low_.data(); }   // narrow only
  const std::uint8_t* cell() const noexcept { return cell_.data(); }
  std::uint32_t* seq() noexcept { return seq_.data(); }
  NameId* name() noexcept { return name_.data(); }
  std::uint16_t* low() noexcept { return low_.data(); }
  std::uint8_t* cell() noexcept { return cell_.data(); }
  void swap(IndexColumns& o) noexcept {
    std::swap(size_, o.size_);
    std::swap(narrow_, o.narrow_);
    seq_.swap(o.seq_);
    name_.swap(o.name_);
    low_.swap(o.low_);
    cell_.swap(o.cell_);
  }

 private:
  template <class T>
  static void fit(BigVector<T>& column, std::size_t n) {
    if (n + kPad > column.capacity()) column.reserve(n + n / 8 + kPad);
    column.resize(n + kPad, 0);
  }

  std::size_t size_ = 0;
  bool narrow_ = true;
  BigVector<std::uint32_t> seq_;
  BigVector<NameId> name_;          // wide
  BigVector<std::uint16_t> low_;    // narrow
  BigVector<std::uint8_t> cell_;
};

// Where an event is in the index: its block (coordinates, and linear x fastest) and its cell in the block.
struct BlockPos {
  std::int32_t b[3];
  std::uint64_t block;
  std::uint32_t cell;  // lx + 4 * (ly + 4 * lz)
};

// The zone's blocks: the one place that maps cells to blocks (the windows' indexes, the processing order
// and the probes all use it). The zone's blocks are surrounded by kBlockPad layers of blocks that hold no
// event, so that a probe reaching up to kBlockPad blocks beyond its arrival's block reads only blocks of
// the grid, whatever the arrival: every arrival is interior to the paper's queries (reach 1), and none
// takes the clipped path (Orientation::reach_lo, Task::interior_at).
constexpr std::int32_t kBlockPad = 1;
struct BlockGrid {
  Zone zone;
  std::int32_t bx = 1, by = 1, bz = 1;  // blocks per axis, the padding included
  explicit BlockGrid(const Zone& z = {})
      : zone(z),
        bx((z.x + kBlockSide - 1) / kBlockSide + 2 * kBlockPad),
        by((z.y + kBlockSide - 1) / kBlockSide + 2 * kBlockPad),
        bz((z.z + kBlockSide - 1) / kBlockSide + 2 * kBlockPad) {}
  std::uint64_t blocks() const noexcept {
    return static_cast<std::uint64_t>(bx) * static_cast<std::uint64_t>(by) * static_cast<std::uint64_t>(bz);
  }
  static std::uint32_t cell_in_block(std::int32_t lx, std::int32_t ly, std::int32_t lz) noexcept {
    return static_cast<std::uint32_t>(lx + kBlockSide * (ly + kBlockSide * lz));
  }
  std::uint64_t linear(std::int32_t x, std::int32_t y, std::int32_t z) const noexcept {
    return static_cast<std::uint64_t>(x) +
           static_cast<std::uint64_t>(bx) * (static_cast<std::uint64_t>(y) + static_cast<std::uint64_t>(by) * static_cast<std::uint64_t>(z));
  }
  // A cell coordinate's block coordinate along its axis (origin: the zone's corner there; the padding counted).
  static std::int32_t block_coord(std::int32_t v, std::int32_t origin) noexcept { return ((v - origin) >> kBlockShift) + kBlockPad; }
  // For an event inside the zone.
  std::uint64_t block_of(const Event& e) const noexcept {
    return linear(block_coord(e.x, zone.x0), block_coord(e.y, zone.y0), block_coord(e.z, zone.z0));
  }
  std::uint32_t cell_of(const Event& e) const noexcept {
    return cell_in_block((e.x - zone.x0) & (kBlockSide - 1), (e.y - zone.y0) & (kBlockSide - 1), (e.z - zone.z0) & (kBlockSide - 1));
  }
  // The block and cell of a cell inside the zone.
  BlockPos position(std::int32_t x, std::int32_t y, std::int32_t z) const noexcept {
    BlockPos p{{block_coord(x, zone.x0), block_coord(y, zone.y0), block_coord(z, zone.z0)},
               0,
               cell_in_block((x - zone.x0) & (kBlockSide - 1), (y - zone.y0) & (kBlockSide - 1), (z - zone.z0) & (kBlockSide - 1))};
    p.block = linear(p.b[0], p.b[1], p.b[2]);
    return p;
  }
  BlockPos position(const Event& e) const noexcept { return position(e.x, e.y, e.z); }
};

// A name column's element: 16-bit narrow, 32-bit wide (IndexColumns).
template <bool kNarrow>
using NameColumnT = std::conditional_t<kNarrow, std::uint16_t, NameId>;

}  // namespace swarmgrid::cep::internal
