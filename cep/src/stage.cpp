#include "swarmgrid/cep/stage.hpp"

#include <algorithm>
#include <chrono>
#include <array>
#include <bit>
#include <cassert>
#include <limits>
#include <map>
#include <new>
#include <optional>
#include <stdexcept>
#include <unordered_map>

// SWARMGRID_CEP_NO_SIMD: the portable kernel only, as on a CPU other than x86-64 (cep/CMakeLists.txt compiles
// this file so too, so that the build without the vector kernels is checked on every build).
#if !defined(SWARMGRID_CEP_NO_SIMD) && defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SWARMGRID_CEP_X86_SIMD 1
#include <immintrin.h>
#if defined(SWARMGRID_CEP_EMULATE_AVX512)
// A test build whose avx512 kernels run on AVX2 through emulated intrinsics (avx512_emulation.hpp): the
// kernels' code is compiled for what the whole file is compiled for.
#include "avx512_emulation.hpp"
#define SWARMGRID_AVX512 "avx2,bmi,bmi2,popcnt"
#else
// What the AVX-512 kernels need (scan_kernel_supported checks the same at run time).
#define SWARMGRID_AVX512 "avx512f,avx512bw,avx512vl,avx512vbmi,avx512vbmi2,bmi,bmi2,popcnt"
#endif
// What the AVX2 kernels need (the same).
#define SWARMGRID_AVX2 "avx2,bmi,bmi2,popcnt"
#else
#define SWARMGRID_CEP_X86_SIMD 0
#endif

#include "huge_pages.hpp"
#include "paper_queries.hpp"  // generated from cep/queries/*.epl

namespace swarmgrid::cep {

std::string_view paper_query_text(int listing) {
  switch (listing) {
    case 1: return detail::kPaperQuery1;
    case 2: return detail::kPaperQuery2;
    case 3: return detail::kPaperQuery3;
    default: throw std::out_of_range("the paper has listings 1, 2 and 3, not " + std::to_string(listing));
  }
}

std::int64_t MatchBatch::value(const Match& m, std::size_t column) const noexcept {
  const Event* tuple[2] = {m.a, m.b};
  return evaluate(*query_, query_->select[column].expr, tuple);
}

std::size_t MatchBatch::column(std::string_view name) const {
  for (std::size_t i = 0; i < query_->select.size(); ++i) {
    if (query_->select[i].name == name) return i;
  }
  throw std::out_of_range("query " + query_->file + " has no select item named '" + std::string(name) + "'");
}

namespace {

// The stage's large arrays: on transparent huge pages where the kernel gives them (huge_pages.hpp).
template <class T>
using BigVector = std::vector<T, detail::HugePageAllocator<T>>;

constexpr std::uint64_t kNoSeq = 0;  // latest_by_name_ and latest_by_value_ store seq + 1; 0 means none
constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();  // replaced_by of a live event
constexpr std::uint64_t kNotInStore = std::numeric_limits<std::uint64_t>::max();  // "no seq": not a copy of me
constexpr std::uint64_t kNoRow = std::numeric_limits<std::uint64_t>::max();       // no row of blocks (the rebuild's counts)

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
  void resize(std::size_t n) {
    size_ = n;
    seq_.resize(n + kPad, 0);
    if (narrow_) {
      low_.resize(n + kPad, 0);
    } else {
      name_.resize(n + kPad, 0);
    }
    cell_.resize(n + kPad, 0);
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

// The rebuild's copy of the survivors (WindowStore::merge_slabs): one at a time, or the AVX2 or AVX-512
// vector copy (keep_live_avx2, keep_live_avx512), as the stage's scan kernel (the CPU has it).
enum class CopyKernel : std::uint8_t { scalar, avx2, avx512 };
constexpr CopyKernel copy_kernel_for(ScanKernel k) noexcept {
  return k == ScanKernel::avx512 ? CopyKernel::avx512 : k == ScanKernel::avx2 ? CopyKernel::avx2 : CopyKernel::scalar;
}

// A name column's element: 16-bit narrow, 32-bit wide (IndexColumns).
template <bool kNarrow>
using NameColumnT = std::conditional_t<kNarrow, std::uint16_t, NameId>;

#if SWARMGRID_CEP_X86_SIMD
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"  // GCC 12's AVX-512 headers (see the scan kernels below)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// A time window's rebuild, 16 entries a step: copies the entries [in, end) still in their window (seq - tail
// < span, with kShared the tail and span of the entry's tag, bit 6 of its cell byte) to out.. and returns the
// new out. Writes nothing past the entries it keeps; reads up to 15 past end. kNarrow: the names are the narrow column's 16-bit values (IndexColumns).
template <bool kShared, bool kNarrow>
inline __attribute__((target(SWARMGRID_AVX512))) std::size_t keep_live_avx512(
    const std::uint32_t* in_seq, const NameColumnT<kNarrow>* in_name, const std::uint8_t* in_cell, std::size_t in, std::size_t end,
    std::uint32_t* out_seq, NameColumnT<kNarrow>* out_name, std::uint8_t* out_cell, std::size_t out, const std::uint32_t (&tails)[2],
    const std::uint32_t (&spans)[2]) noexcept {
  const __m512i t0 = _mm512_set1_epi32(static_cast<int>(tails[0])), limit0 = _mm512_set1_epi32(static_cast<int>(spans[0]));
  const __m512i t1 = _mm512_set1_epi32(static_cast<int>(tails[1])), limit1 = _mm512_set1_epi32(static_cast<int>(spans[1]));
  const __m128i guest_bit = _mm_set1_epi8(IndexColumns::kTagBit);
  for (; in < end; in += 16) {
    const auto valid = static_cast<__mmask16>(_bzhi_u32(0xFFFFu, static_cast<unsigned>(std::min<std::size_t>(end - in, 16))));
    const __m512i seq = _mm512_loadu_si512(in_seq + in);
    const __m128i cell = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in_cell + in));
    __m512i t = t0, limit = limit0;
    if constexpr (kShared) {
      const __mmask16 guest = _mm_test_epi8_mask(cell, guest_bit);
      t = _mm512_mask_blend_epi32(guest, t0, t1);
      limit = _mm512_mask_blend_epi32(guest, limit0, limit1);
    }
    const __mmask16 keep = _mm512_mask_cmplt_epu32_mask(valid, _mm512_sub_epi32(seq, t), limit);
    // Stored under a mask of the kept count: nothing is written past them (the rows are merged out of
    // memory order, WindowStore::merge_slabs, so a store past a row's end could land in a row already
    // merged, across empty padding rows).
    const unsigned kept = static_cast<unsigned>(std::popcount(static_cast<unsigned>(keep)));
    const auto lanes = static_cast<__mmask16>(_bzhi_u32(0xFFFFu, kept));
    _mm512_mask_storeu_epi32(out_seq + out, lanes, _mm512_maskz_compress_epi32(keep, seq));
    if constexpr (kNarrow) {
      _mm256_mask_storeu_epi16(out_name + out, lanes,
                               _mm256_maskz_compress_epi16(keep, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_name + in))));
    } else {
      _mm512_mask_storeu_epi32(out_name + out, lanes, _mm512_maskz_compress_epi32(keep, _mm512_loadu_si512(in_name + in)));
    }
    _mm_mask_storeu_epi8(out_cell + out, lanes, _mm_maskz_compress_epi8(keep, cell));
    out += kept;
  }
  return out;
}

// kLanePositions[m]: the positions of m's set bits, packed one per byte from the lowest (the AVX2 kernels'
// compress: a step's kept lanes moved to the front by a permute or a byte shuffle with these indices).
constexpr std::array<std::uint64_t, 256> make_lane_positions() {
  std::array<std::uint64_t, 256> t{};
  for (unsigned m = 0; m < 256; ++m) {
    std::uint64_t packed = 0;
    unsigned k = 0;
    for (unsigned bit = 0; bit < 8; ++bit) {
      if (m & (1u << bit)) packed |= static_cast<std::uint64_t>(bit) << (8 * k++);
    }
    t[m] = packed;
  }
  return t;
}
constexpr std::array<std::uint64_t, 256> kLanePositions = make_lane_positions();

// The lanes of v whose bit is set in `bits` (8 bits), moved to the front in order (a permute whose indices
// are kLanePositions[bits]); the lanes past them hold lane 0 (a whole-vector store puts them past the
// caller's cursor, in room it owns).
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) __m256i lanes_to_front_avx2(__m256i v, unsigned bits) noexcept {
  return _mm256_permutevar8x32_epi32(v, _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(kLanePositions[bits]))));
}

// The first k (0 <= k <= 8) of 8 32-bit lanes, all ones (the lanes of a last, partial step).
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) __m256i first_lanes_avx2(std::size_t k) noexcept {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(k)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}
// below_avx2: x < y, unsigned, in each 32-bit lane, y given biased (bias_avx2: y ^ 2^31). AVX2 compares
// signed only, and biasing both sides by 2^31 turns the unsigned order into the signed one.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) __m256i bias_avx2(__m256i v) noexcept {
  return _mm256_xor_si256(v, _mm256_set1_epi32(static_cast<int>(0x80000000u)));
}
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) __m256i below_avx2(__m256i x, __m256i y_biased) noexcept {
  return _mm256_cmpgt_epi32(y_biased, bias_avx2(x));
}

// The AVX2 rebuild's test of whether an entry is still in its window (keep_live_avx2, keep_suffix_avx2):
// seq - tail < span, with kShared the tail and span of the entry's tag (bit 6 of its cell byte), unsigned
// (the span biased by 2^31 for AVX2's signed compare, below_avx2).
struct LiveTestAvx2 {
  __m256i t0, limit0, t1, limit1, guest_bit;
};
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) LiveTestAvx2 live_test_avx2(const std::uint32_t (&tails)[2],
                                                                                                const std::uint32_t (&spans)[2]) noexcept {
  return {_mm256_set1_epi32(static_cast<int>(tails[0])), bias_avx2(_mm256_set1_epi32(static_cast<int>(spans[0]))),
          _mm256_set1_epi32(static_cast<int>(tails[1])), bias_avx2(_mm256_set1_epi32(static_cast<int>(spans[1]))),
          _mm256_set1_epi32(IndexColumns::kTagBit)};
}
// The live lanes (all ones) of the 8 entries whose seqs are seq and whose cell bytes are cell's low 8.
template <bool kShared>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) __m256i live_lanes_avx2(const LiveTestAvx2& test, __m256i seq,
                                                                                           __m128i cell) noexcept {
  __m256i t = test.t0, span = test.limit0;
  if constexpr (kShared) {
    const __m256i guest = _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_cvtepu8_epi32(cell), test.guest_bit), test.guest_bit);
    t = _mm256_blendv_epi8(test.t0, test.t1, guest);
    span = _mm256_blendv_epi8(test.limit0, test.limit1, guest);
  } else {
    (void)cell;
  }
  return below_avx2(_mm256_sub_epi32(seq, t), span);
}

// The same with AVX2, 8 entries a step, for a block's entries [in, end): the test of keep_live_avx512
// (unsigned, biased by 2^31 for AVX2's signed compare), the kept lanes moved to the front by a permute of
// the seqs (and of wide names) and byte shuffles of the cells (and of narrow names) whose indices are the
// step's keep mask's lane positions (kLanePositions), each stored whole: a step writes 8 entries from
// out, past those it keeps. So a step runs only while out + 8 <= limit (the end of the row being merged:
// what lies past it may be merged already); the caller copies the rest one at a time. Returns the new
// out, and in where it stopped.
template <bool kShared, bool kNarrow>
inline __attribute__((target(SWARMGRID_AVX2))) std::size_t keep_live_avx2(
    const std::uint32_t* in_seq, const NameColumnT<kNarrow>* in_name, const std::uint8_t* in_cell, std::size_t& in, std::size_t end,
    std::uint32_t* out_seq, NameColumnT<kNarrow>* out_name, std::uint8_t* out_cell, std::size_t out, std::size_t limit,
    const std::uint32_t (&tails)[2], const std::uint32_t (&spans)[2]) noexcept {
  const LiveTestAvx2 test = live_test_avx2(tails, spans);
  for (; in < end && out + 8 <= limit; in = std::min(in + 8, end)) {
    const __m256i valid = first_lanes_avx2(std::min<std::size_t>(end - in, 8));
    const __m256i seq = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_seq + in));
    const __m128i cell = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(in_cell + in));
    const __m256i live = _mm256_and_si256(valid, live_lanes_avx2<kShared>(test, seq, cell));
    const auto keep = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(live)));
    const __m128i pos = _mm_cvtsi64_si128(static_cast<long long>(kLanePositions[keep]));  // 8 lane indices, one a byte
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_seq + out), _mm256_permutevar8x32_epi32(seq, _mm256_cvtepu8_epi32(pos)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out_cell + out), _mm_shuffle_epi8(cell, pos));
    if constexpr (kNarrow) {
      // lane p's two bytes are 2p and 2p + 1
      const __m128i twice = _mm_add_epi8(pos, pos);
      const __m128i bytes = _mm_unpacklo_epi8(twice, _mm_add_epi8(twice, _mm_set1_epi8(1)));
      const __m128i names = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in_name + in));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out_name + out), _mm_shuffle_epi8(names, bytes));
    } else {
      const __m256i names = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_name + in));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_name + out), _mm256_permutevar8x32_epi32(names, _mm256_cvtepu8_epi32(pos)));
    }
    out += static_cast<std::size_t>(std::popcount(keep));
  }
  return out;
}

// 16 entries copied as they are, from `from` to `to` (keep_suffix_avx2's step): two vectors of seqs, one or two
// of names, one of cells.
template <bool kNarrow>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void copy16_avx2(const std::uint32_t* in_seq, const NameColumnT<kNarrow>* in_name,
                                                                                     const std::uint8_t* in_cell, std::size_t from,
                                                                                     std::uint32_t* out_seq, NameColumnT<kNarrow>* out_name,
                                                                                     std::uint8_t* out_cell, std::size_t to) noexcept {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_seq + to), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_seq + from)));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_seq + to + 8),
                      _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_seq + from + 8)));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_name + to), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_name + from)));
  if constexpr (!kNarrow) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_name + to + 8),
                        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_name + from + 8)));
  }
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out_cell + to), _mm_loadu_si128(reinterpret_cast<const __m128i*>(in_cell + from)));
}

// The same for an index whose blocks hold their entries in arrival-tick order and whose windows expire at
// the same tick (WindowStore::merge_slabs: merge_.prefix): a block's expired entries are then a prefix of
// it, so the survivors are [first live, end), copied as they are, 16 entries a step (two vectors of seqs,
// one or two of names, one of cells), no compress. The first live entry is found 8 at a time (the live
// lanes of a step are its last ones: the first is the step's lowest set bit). A copy step writes 16
// entries from out, past the survivors; so it runs only while out + 16 <= limit (the row's end, as in
// keep_live_avx2), and the rest is copied one at a time; up to 48 survivors are copied in three steps
// without a test. Reads up to 47 past end (the column's kPad). Returns the new out; in is end.
template <bool kShared, bool kNarrow>
inline __attribute__((target(SWARMGRID_AVX2))) std::size_t keep_suffix_avx2(
    const std::uint32_t* in_seq, const NameColumnT<kNarrow>* in_name, const std::uint8_t* in_cell, std::size_t& in, std::size_t end,
    std::uint32_t* out_seq, NameColumnT<kNarrow>* out_name, std::uint8_t* out_cell, std::size_t out, std::size_t limit,
    const std::uint32_t (&tails)[2], const std::uint32_t (&spans)[2]) noexcept {
  const LiveTestAvx2 test = live_test_avx2(tails, spans);
  // The expired prefix: a block holds ~1.2 entries of its oldest tick at 10^5 drones, so one step almost
  // always finds the first live entry.
  while (in < end) {
    const std::size_t k = std::min<std::size_t>(end - in, 8);
    const __m256i seq = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in_seq + in));
    const __m128i cell = kShared ? _mm_loadl_epi64(reinterpret_cast<const __m128i*>(in_cell + in)) : _mm_setzero_si128();
    const auto live = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(live_lanes_avx2<kShared>(test, seq, cell))));
    // tzcnt of the live lanes with a bit set at k: the first live lane, or k when none of the k is
    const unsigned first = static_cast<unsigned>(std::countr_zero(live | (1u << k)));
    in += first;
    if (first < k) break;
  }
  const std::size_t n = end - in;
  // A block of at most kFixed survivors, whose fixed steps fit before the row's end: copied in kFixed / 16 steps.
  constexpr std::size_t kFixed = 48;
  static_assert(kFixed % 16 == 0 && kFixed - 1 <= IndexColumns::kPad, "the fixed steps read up to kFixed - 1 past the block");
  if (n <= kFixed && out + kFixed <= limit) [[likely]] {
    // Three steps whatever n is (up to 47 entries written past the survivors, which the block's arrivals and
    // the next blocks overwrite): the loop below exits after one, two or three steps depending on the
    // block's size, a branch mispredicted about once in three blocks at 10^5 drones (callgrind's model:
    // the merge's mispredictions 260 k -> 190 k a tick; ns_index 30.9 -> 29.1 in ab_pair's 8 rounds).
    // A block holds at most 48 survivors 94% of the time there (131,513 of 140,608 blocks a tick); the others
    // take the loop.
    for (std::size_t j = 0; j < kFixed; j += 16) copy16_avx2<kNarrow>(in_seq, in_name, in_cell, in + j, out_seq, out_name, out_cell, out + j);
    in = end;
    return out + n;
  }
  std::size_t i = 0;
  for (; i < n && out + i + 16 <= limit; i += 16) copy16_avx2<kNarrow>(in_seq, in_name, in_cell, in + i, out_seq, out_name, out_cell, out + i);
  for (; i < n; ++i) {  // within 16 of the row's end
    out_seq[out + i] = in_seq[in + i];
    out_name[out + i] = in_name[in + i];
    out_cell[out + i] = in_cell[in + i];
  }
  in = end;
  return out + n;
}
#pragma GCC diagnostic pop
#endif

// One window over one stream: a ring of events in arrival order (sequence numbers tail .. head-1 are live
// or replaced), plus, when a spatial query uses it, the block index above.
class WindowStore {
 public:
  WindowStore(StreamType stream, const WindowSpec& spec, std::int64_t ticks, const Zone& zone)
      : stream_(stream), spec_(spec), ticks_(ticks), grid_(zone), events_(64),
        replaced_by_(spec.kind == WindowKind::unique ? 64 : 0, kNever), mask_(63) {}

  StreamType stream() const noexcept { return stream_; }
  const WindowSpec& spec() const noexcept { return spec_; }
  bool unique() const noexcept { return spec_.kind == WindowKind::unique; }
  std::size_t live() const noexcept { return live_; }
  std::uint64_t tail() const noexcept { return tail_; }
  std::uint64_t head() const noexcept { return head_; }
  std::uint64_t tick_first() const noexcept { return tick_first_; }  // the first seq of this tick's arrivals
  const Event& event(std::uint64_t seq) const noexcept { return events_[seq & mask_]; }
  // Unique windows: the seq of the event that replaced this one (kNever if none).
  std::uint64_t replaced_by(std::uint64_t seq) const noexcept { return replaced_by_[seq & mask_]; }
  bool replaced(std::uint64_t seq) const noexcept { return replaced_by(seq) != kNever; }
  const Event* events_data() const noexcept { return events_.data(); }
  std::uint64_t mask() const noexcept { return mask_; }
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
  // own stay tagged 0), so that a probe of both windows with the same rows reads each row once (stage.cpp:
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
    if (need <= events_.size()) return;
    std::size_t cap = events_.size();
    while (cap < need) cap *= 2;
    // The index keeps 32-bit seqs, and the scan 32-bit ring offsets.
    if (cap > (std::uint64_t{1} << 31)) throw std::length_error("CEP stage: a window would hold more than 2^31 events");
    BigVector<Event> more_events(cap);
    BigVector<std::uint64_t> more_replaced(unique() ? cap : 0, kNever);
    const std::uint64_t new_mask = cap - 1;
    for (std::uint64_t s = tail_; s < head_; ++s) {
      more_events[s & new_mask] = events_[s & mask_];
      if (unique()) more_replaced[s & new_mask] = replaced_by_[s & mask_];
    }
    events_ = std::move(more_events);
    replaced_by_ = std::move(more_replaced);
    mask_ = new_mask;
  }

  // Appends e to the ring (not yet to the index: the tick's rebuild, begin_rebuild, does that); returns
  // its seq. Its copy, event(seq), is stable until the next tick's reserve.
  std::uint64_t insert(const Event& e) {
    assert(head_ - tail_ < events_.size());
    const std::uint64_t seq = head_++;
    if (unique()) replace_previous(e, seq);
    events_[seq & mask_] = e;
    if (unique()) replaced_by_[seq & mask_] = kNever;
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
    const Event& e = events_[seq & mask_];
    return BlockEntry{static_cast<std::uint32_t>(seq), e.name, static_cast<std::uint8_t>(grid_.cell_of(e) | (tag_ << 6))};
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
    auto visible = [](const WindowStore& w, std::uint64_t s) { return !w.unique() || w.replaced_by_[s & w.mask_] >= w.tick_first_; };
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
      replaced_by_[(previous - 1) & mask_] = seq;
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
  BigVector<Event> events_;  // ring, by seq & mask_
  BigVector<std::uint64_t> replaced_by_;  // ring, parallel to events_; unique windows only (kNever: live)
  std::uint64_t mask_;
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

// What one orientation probes from an arriving event at one position within its block: a row of up to
// kRowBlocks neighbouring blocks along x (contiguous in the index, so one run of entries), as the block
// offset of its first block, and per block the 64-bit mask of that block's cells the query's offsets reach.
constexpr std::int32_t kRowBlocks = 4;
struct RowProbe {
  std::int32_t dbx, dby, dbz;  // the first block's offset
  std::int32_t len;            // blocks dbx .. dbx + len - 1
  std::int64_t delta;          // dbx + BX * (dby + BY * dbz)
  // Per block of the row, bit k: cell k is at a kept offset from the arrival. Padded with zeros to
  // 2 * kRowBlocks - 1 so that the 4 masks from any block of the row on can be loaded at once.
  std::uint64_t mask[2 * kRowBlocks - 1];
  std::uint8_t upto[kRowBlocks - 1];  // min(m, len) for m = 1..3: where split m - 1 is, unclipped
};

// One way an arriving event takes part in a query: it fills position `arrive` (0 = first stream item,
// 1 = second) and the candidates come from the window of the other position.
struct Orientation {
  int arrive = 0;
  std::size_t other_store = 0;
  bool skip_self = false;  // the second orientation of a self-join: the pair (e, e) was already considered
  // A self-join over one shared window whose offsets and residual are symmetric: both orientations find
  // the same candidates, so one probe emits (e, f) and (f, e), and (e, e) once.
  bool mirrored = false;
  bool short_rows = false;  // spatial: every row spans at most 2 blocks (boxes up to 5 cells along x)
  // Spatial: for each position of the arriving event within its block (0..63), the rows of blocks to
  // read, probes[probe_start[p] .. probe_start[p + 1]).
  std::vector<RowProbe> probes;
  std::uint32_t probe_start[kBlockSide * kBlockSide * kBlockSide + 1] = {};
  // The block offsets every row stays within (per axis): an arrival whose block plus these is inside the
  // zone probes every row whole, without clipping.
  std::int32_t reach_lo[3] = {0, 0, 0}, reach_hi[3] = {0, 0, 0};
  // Spatial: the offsets from a candidate back to the arrivals that find it, and the filter built on them.
  std::vector<std::array<std::int32_t, 3>> back;
  CellCover cover;
  // How its matches' runs read (detail::MatchRun): both orientations per seq, or me as the first or second.
  std::uint32_t run_flags() const noexcept {
    return mirrored ? detail::MatchRun::kMirrored : arrive == 0 ? detail::MatchRun::kFirst : 0u;
  }
};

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
  void close(const Event* me, const Event* ring, std::uint64_t mask, std::uint32_t flags, std::size_t count, std::size_t matches,
             std::uint64_t fresh_from) noexcept {
    if (count == 0) return;
    // The header built in place, field by field (a copy of one built beside it was read back as one
    // 32-byte load of four smaller stores, which the CPU cannot forward: a stall per run).
    new (data_ + used_) Run{me, ring, static_cast<std::uint32_t>(mask), static_cast<std::uint32_t>(count), flags,
                            static_cast<std::uint32_t>(fresh_from)};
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

struct CompiledQuery {
  QueryId id = 0;
  Query query;
  Sink sink;
  QueryPlan plan;
  std::size_t store[2] = {0, 0};
  std::vector<std::int32_t> residual;   // conditions checked per candidate (spatial path)
  bool residual_is_distinct_names = false;
  std::vector<Orientation> by_stream[kStreamTypes];  // orientations an arriving event of each stream takes
  MatchBuffer batch;
  bool delivered = false;  // this tick's first sink call was made
};

// ---- compile-time analysis of the where clause ----

struct Linear {
  std::uint8_t alias;
  Property axis;
  std::int64_t k;
};

bool is_axis(Property p) { return p == Property::x || p == Property::y || p == Property::z; }
int axis_index(Property p) { return p == Property::x ? 0 : p == Property::y ? 1 : 2; }

std::optional<std::int64_t> constant(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  switch (n.kind) {
    case ExprKind::integer: return n.value;
    case ExprKind::negate:
      if (auto a = constant(q, n.a)) return -*a;
      return std::nullopt;
    case ExprKind::add:
    case ExprKind::subtract: {
      auto a = constant(q, n.a);
      auto b = constant(q, n.b);
      if (!a || !b) return std::nullopt;
      return n.kind == ExprKind::add ? *a + *b : *a - *b;
    }
    default: return std::nullopt;
  }
}

// alias.axis + k, or nothing.
std::optional<Linear> linear(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  if (n.kind == ExprKind::property) {
    if (!is_axis(n.property)) return std::nullopt;
    return Linear{n.alias, n.property, 0};
  }
  if (n.kind == ExprKind::add || n.kind == ExprKind::subtract) {
    if (auto l = linear(q, n.a)) {
      if (auto c = constant(q, n.b)) {
        l->k += n.kind == ExprKind::add ? *c : -*c;
        return l;
      }
    }
    if (n.kind == ExprKind::add) {
      if (auto c = constant(q, n.a)) {
        if (auto l = linear(q, n.b)) {
          l->k += *c;
          return l;
        }
      }
    }
  }
  return std::nullopt;
}

// True if node i depends only on coordinate differences of the two events (so that its value at offset d
// is its value with the first event at the origin and the second at d).
bool offset_evaluable(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  auto same_axis = [&](std::initializer_list<std::int32_t> terms) {
    std::optional<Property> axis;
    bool any_linear = false;
    for (std::int32_t t : terms) {
      if (auto l = linear(q, t)) {
        if (axis && *axis != l->axis) return false;
        axis = l->axis;
        any_linear = true;
      } else if (!constant(q, t)) {
        return false;
      }
    }
    // Either every term is alias.axis + k on one axis, or all are constants.
    if (!any_linear) return true;
    for (std::int32_t t : terms) {
      if (!linear(q, t)) return false;
    }
    return true;
  };
  switch (n.kind) {
    case ExprKind::logical_and:
    case ExprKind::logical_or: return offset_evaluable(q, n.a) && offset_evaluable(q, n.b);
    case ExprKind::logical_not: return offset_evaluable(q, n.a);
    case ExprKind::equal:
    case ExprKind::not_equal:
    case ExprKind::less:
    case ExprKind::less_equal:
    case ExprKind::greater:
    case ExprKind::greater_equal:
      return q.node(n.a).type == ValueType::integer && same_axis({n.a, n.b});
    case ExprKind::in_range: return same_axis({n.a, n.b, n.c});
    default: return false;
  }
}

struct Bound {
  int axis;
  std::int64_t lo, hi;  // first.axis - second.axis in [lo, hi]
};

// A conjunct that bounds (first - second) on one axis: `P.c + k0 in [Q.c + k1 : Q.c + k2]` or
// `P.c + k1 = Q.c + k2`, with P and Q the two different aliases.
std::optional<Bound> bound_of(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  std::optional<Linear> p, lo, hi;
  std::int64_t lo_adjust = 0, hi_adjust = 0;
  if (n.kind == ExprKind::in_range) {
    p = linear(q, n.a);
    lo = linear(q, n.b);
    hi = linear(q, n.c);
    lo_adjust = n.low_inclusive ? 0 : 1;
    hi_adjust = n.high_inclusive ? 0 : -1;
  } else if (n.kind == ExprKind::equal) {
    p = linear(q, n.a);
    lo = hi = linear(q, n.b);
  } else {
    return std::nullopt;
  }
  if (!p || !lo || !hi) return std::nullopt;
  if (p->axis != lo->axis || p->axis != hi->axis || lo->alias != hi->alias || p->alias == lo->alias) {
    return std::nullopt;
  }
  // P.c + k0 in [Q.c + k1 + lo_adjust, Q.c + k2 + hi_adjust]  =>  P.c - Q.c in [k1 + la - k0, k2 + ha - k0]
  std::int64_t l = lo->k + lo_adjust - p->k;
  std::int64_t h = hi->k + hi_adjust - p->k;
  if (p->alias == 1) {  // normalise to first (alias 0) minus second (alias 1)
    std::swap(l, h);
    l = -l;
    h = -h;
  }
  return Bound{axis_index(p->axis), l, h};
}

void flatten_and(const Query& q, std::int32_t i, std::vector<std::int32_t>& out) {
  const ExprNode& n = q.node(i);
  if (n.kind == ExprKind::logical_and) {
    flatten_and(q, n.a, out);
    flatten_and(q, n.b, out);
  } else {
    out.push_back(i);
  }
}

std::int64_t ticks_of(const WindowSpec& w, std::int64_t tick_ms) {
  if (w.kind != WindowKind::time) return 0;
  return (w.duration_ms + tick_ms - 1) / tick_ms;
}

int stream_order(StreamType s) {
  switch (s) {
    case StreamType::SObsEvent: return 0;
    case StreamType::MObsEvent: return 1;
    case StreamType::DroneLocEvent: return 2;
  }
  return 3;
}

// One row of a probe as the scan sees it: entries [first, end) of the index, the blocks' boundaries inside
// it (split[m] is where the row's block m + 1 starts; unused ones are `end`, so no entry selects a block
// past the row) and each block's cell mask (mask[0 .. 3] readable; those past the row are never selected).
struct RowRun {
  std::size_t first, end;
  std::uint32_t split[kRowBlocks - 1];
  const std::uint64_t* mask;
};

// The index's names as the kernels read them (IndexColumns): 32-bit (wide), or narrow, each name's low 16
// bits in a 16-bit column and its bit 16 in the cell byte's bit 7.
struct NameView {
  const NameId* wide;        // null when narrow
  const std::uint16_t* low;  // narrow
  NameId at(std::size_t i, std::uint8_t cell) const noexcept {
    return wide ? wide[i] : IndexColumns::whole_name(low[i], cell);
  }
};
inline NameView names_of(const IndexColumns& c) noexcept { return c.narrow() ? NameView{nullptr, c.low()} : NameView{c.name(), nullptr}; }

// Appends to hits[n..] the seq (low 32 bits) of every entry of the row whose cell is in its block's mask
// and, with kDistinct, whose name is not my_name; returns the new n. No branch on the data: every entry's
// seq is written and the cursor advances by whether it is a hit. The caller leaves room for end - first +
// 64 more. Three forms, chosen at run time by the CPU (StageConfig::scan):
//   - portable: one entry a step;
//   - AVX2: 8 entries a step: each lane picks its 32-bit mask word by block and cell / 32 with a permute and
//     shifts it by cell % 32; the step's hit bits then pick, from a table, the lanes whose seqs to store;
//   - AVX-512 (F, BW, VL, VBMI, VBMI2): 64 entries a step, one byte each: the row's four 64-bit masks are one
//     32-byte table, an entry's bit in it is byte 8 * block + cell / 8, bit cell % 8 (two byte permutes and
//     a byte test give the 64 hit bits, the block being added from the splits as lane masks); the hit
//     lanes are compressed as bytes and their seqs picked by permutes (row_hits_avx512).
// The vector forms read up to 63 entries past the row (IndexColumns::kPad); lanes past it are cleared.
template <bool kDistinct>
[[gnu::always_inline]] inline std::size_t row_hits_portable(const RowRun& r, const std::uint8_t* cell, NameView name,
                                                            const std::uint32_t* seq, NameId my_name, std::uint32_t* hits,
                                                            std::size_t n) noexcept {
  for (std::size_t idx = r.first; idx < r.end; ++idx) {
    const unsigned block = static_cast<unsigned>(idx >= r.split[0]) + static_cast<unsigned>(idx >= r.split[1]) +
                           static_cast<unsigned>(idx >= r.split[2]);
    std::uint64_t take = r.mask[block] >> (cell[idx] & 63u);  // bits 6-7: the tag and a narrow name's bit 16
    if (kDistinct) take &= static_cast<std::uint64_t>(name.at(idx, cell[idx]) != my_name);
    hits[n] = seq[idx];
    n += take & 1u;
  }
  return n;
}

#if SWARMGRID_CEP_X86_SIMD
// GCC 12's AVX-512 headers build their "undefined" registers as `__m512i __Y = __Y;`, which -Wuninitialized
// reports wherever they are inlined (a false positive of GCC 12); silenced from here to the last vector kernel.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// kTagged: only the entries of tag `tag` (a shared index, share_index).
template <bool kDistinct, bool kTagged>
__attribute__((target(SWARMGRID_AVX2))) std::size_t row_hits_avx2(const RowRun& r, const std::uint8_t* cell, NameView name,
                                                                 const std::uint32_t* seq, NameId my_name, std::uint8_t tag,
                                                                 std::uint32_t* hits, std::size_t n) noexcept {
  // The 4 masks as 8 32-bit words, low half first (little-endian): word 2 * block + cell / 32.
  const __m256i words = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r.mask));
  // idx >= split  <=>  idx > split - 1 (signed: the index holds fewer than 2^31 entries, begin_rebuild checks)
  const __m256i s0 = _mm256_set1_epi32(static_cast<int>(r.split[0]) - 1);
  const __m256i s1 = _mm256_set1_epi32(static_cast<int>(r.split[1]) - 1);
  const __m256i s2 = _mm256_set1_epi32(static_cast<int>(r.split[2]) - 1);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i low5 = _mm256_set1_epi32(31), low6 = _mm256_set1_epi32(63);
  const __m256i name_bit = _mm256_set1_epi32(IndexColumns::kNameBit);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i me = _mm256_set1_epi32(static_cast<int>(my_name));
  const __m256i tag_bit = _mm256_set1_epi32(IndexColumns::kTagBit), my_tag = _mm256_set1_epi32(tag ? IndexColumns::kTagBit : 0);
  for (std::size_t at = r.first; at < r.end; at += 8) {
    const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(at)), lanes);
    // -1 per split passed, so block = -(sum)
    const __m256i sum = _mm256_add_epi32(_mm256_add_epi32(_mm256_cmpgt_epi32(idx, s0), _mm256_cmpgt_epi32(idx, s1)), _mm256_cmpgt_epi32(idx, s2));
    const __m256i byte = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(cell + at)));
    const __m256i c = _mm256_and_si256(byte, low6);  // the cell (bits 6-7: the tag and a narrow name's bit 16)
    const __m256i w = _mm256_permutevar8x32_epi32(words, _mm256_sub_epi32(_mm256_srli_epi32(c, 5), _mm256_add_epi32(sum, sum)));
    __m256i take = _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_srlv_epi32(w, _mm256_and_si256(c, low5)), one), one);
    if (kTagged) take = _mm256_and_si256(take, _mm256_cmpeq_epi32(_mm256_and_si256(byte, tag_bit), my_tag));
    if (kDistinct) {
      const __m256i nm = name.wide ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(name.wide + at))
                                   : _mm256_or_si256(_mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(name.low + at))),
                                                     _mm256_slli_epi32(_mm256_and_si256(byte, name_bit), 9));
      take = _mm256_andnot_si256(_mm256_cmpeq_epi32(nm, me), take);
    }
    auto m = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(take)));
    m &= (1u << std::min<std::size_t>(r.end - at, 8)) - 1;  // lanes past the row (min: no branch)
    const __m256i seqs = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(seq + at));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(hits + n), lanes_to_front_avx2(seqs, m));
    n += static_cast<std::size_t>(std::popcount(m));
  }
  return n;
}

// A 64-byte table, byte i = f(i).
template <class F>
constexpr std::array<std::uint8_t, 64> byte_table(F f) {
  std::array<std::uint8_t, 64> t{};
  for (unsigned i = 0; i < 64; ++i) t[i] = static_cast<std::uint8_t>(f(i));
  return t;
}
// The bit and the byte of cell i in a block's 64-bit mask, and lane i itself (what the AVX-512 kernel
// compresses into the hit list).
alignas(64) constexpr std::array<std::uint8_t, 64> kBitOf = byte_table([](unsigned i) { return 1u << (i % 8); });
alignas(64) constexpr std::array<std::uint8_t, 64> kByteOf = byte_table([](unsigned i) { return i / 8; });
alignas(64) constexpr std::array<std::uint8_t, 64> kLaneBytes = byte_table([](unsigned i) { return i; });

// The lanes j of a 64-entry step starting at `at` with at + j >= split.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) std::uint64_t lanes_from(std::uint32_t split, std::size_t at) noexcept {
  const std::int64_t d = std::clamp<std::int64_t>(static_cast<std::int64_t>(split) - static_cast<std::int64_t>(at), 0, 64);
  return ~_bzhi_u64(~std::uint64_t{0}, static_cast<unsigned>(d));  // bzhi keeps all 64 bits when d = 64
}

// The seqs at 16 of a step's lanes (bytes 0..63) from its 64 seqs s0..s3: a permute of two of the four
// vectors each, chosen by the lane's bit 5.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) __m512i pick16(__m512i s0, __m512i s1, __m512i s2, __m512i s3,
                                                                                     __m128i lanes) noexcept {
  const __m512i j = _mm512_cvtepu8_epi32(lanes);
  const __m512i low = _mm512_permutex2var_epi32(s0, j, s1), high = _mm512_permutex2var_epi32(s2, j, s3);
  return _mm512_mask_blend_epi32(_mm512_test_epi32_mask(j, _mm512_set1_epi32(32)), low, high);
}

// The pieces of one 64-entry step of the AVX-512 row kernels. hit_lanes: from the entries' cells c and each
// one's byte in the row's mask table, the lanes within `inside` whose bit (cell % 8 of that byte) is set.
// The cell's low 6 bits index the tables; its bits 6-7 are the entry's tag in a shared index (share_index).
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) __mmask64 hit_lanes(__m512i c, __m512i byte, __mmask64 inside,
                                                                                          __m512i table, __m512i bit_of) noexcept {
  return _mm512_mask_test_epi8_mask(inside, _mm512_permutexvar_epi8(byte, table), _mm512_permutexvar_epi8(c, bit_of));
}

// The lanes of `lanes` whose entry has the tag `tag_bits` (the tag << 6, in every byte; bit 7 is a narrow
// name's, IndexColumns).
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) __mmask64 with_tag(__mmask64 lanes, __m512i c,
                                                                                         __m512i tag_bits) noexcept {
  return _mm512_mask_testn_epi8_mask(lanes, _mm512_xor_si512(c, tag_bits), _mm512_set1_epi8(IndexColumns::kTagBit));
}

// My name as the AVX-512 name test compares it: as 32-bit lanes (a wide column); its low 16 bits as 16-bit
// lanes and its bit 16 as every byte's bit 7 (a narrow one); all: every lane differs (a narrow column and a
// name of 2^17 or more, which none of its names can be).
struct MyName {
  __m512i wide, low, bit;
  __mmask64 all;
};
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) MyName my_name_of(NameId n, const NameView& v) noexcept {
  return {_mm512_set1_epi32(static_cast<int>(n)), _mm512_set1_epi16(static_cast<short>(n & 0xFFFFu)),
          _mm512_set1_epi8(static_cast<char>(((n >> 16) & 1u) << 7)),
          !v.wide && n >= IndexColumns::kNarrowNames ? ~__mmask64{0} : __mmask64{0}};
}

// The lanes of the 64 entries from `at` (cells c) whose name is not mine.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) __mmask64 names_differ(const NameView& v, std::size_t at, __m512i c,
                                                                                             const MyName& me) noexcept {
  if (v.wide) {
    const NameId* const name = v.wide + at;
    const __mmask16 d0 = _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(name), me.wide);
    const __mmask16 d1 = _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(name + 16), me.wide);
    const __mmask16 d2 = _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(name + 32), me.wide);
    const __mmask16 d3 = _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(name + 48), me.wide);
    return _mm512_kunpackd(_mm512_kunpackw(d3, d2), _mm512_kunpackw(d1, d0));
  }
  const __mmask32 lo = _mm512_cmpneq_epi16_mask(_mm512_loadu_si512(v.low + at), me.low);
  const __mmask32 hi = _mm512_cmpneq_epi16_mask(_mm512_loadu_si512(v.low + at + 32), me.low);
  const __mmask64 bit16 = _mm512_test_epi8_mask(_mm512_xor_si512(c, me.bit), _mm512_set1_epi8(static_cast<char>(IndexColumns::kNameBit)));
  return _kor_mask64(_kor_mask64(_mm512_kunpackd(hi, lo), bit16), me.all);
}

// The hit lanes m compressed as bytes and their seqs picked by permutes from the step's 64 seqs s0..s3,
// appended at hits[n..]; returns the new n.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) std::size_t append_hits(__mmask64 m, __m512i lane_bytes, __m512i s0,
                                                                                              __m512i s1, __m512i s2, __m512i s3,
                                                                                              std::uint32_t* hits, std::size_t n) noexcept {
  const __m512i packed = _mm512_maskz_compress_epi8(m, lane_bytes);
  _mm512_storeu_si512(hits + n, pick16(s0, s1, s2, s3, _mm512_castsi512_si128(packed)));
  const auto count = static_cast<std::size_t>(std::popcount(static_cast<std::uint64_t>(m)));
  if (count > 16) [[unlikely]] {
    _mm512_storeu_si512(hits + n + 16, pick16(s0, s1, s2, s3, _mm512_extracti32x4_epi32(packed, 1)));
    _mm512_storeu_si512(hits + n + 32, pick16(s0, s1, s2, s3, _mm512_extracti32x4_epi32(packed, 2)));
    _mm512_storeu_si512(hits + n + 48, pick16(s0, s1, s2, s3, _mm512_extracti32x4_epi32(packed, 3)));
  }
  return n + count;
}

// The same, the 64 seqs read from `seq`.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) std::size_t append_hits(__mmask64 m, __m512i lane_bytes,
                                                                                              const std::uint32_t* seq, std::uint32_t* hits,
                                                                                              std::size_t n) noexcept {
  return append_hits(m, lane_bytes, _mm512_loadu_si512(seq), _mm512_loadu_si512(seq + 16), _mm512_loadu_si512(seq + 32),
                     _mm512_loadu_si512(seq + 48), hits, n);
}

// One window's hits of a 64-entry step whose cell hits are m (entries c, at name and seq): with kTagged only
// entries of my window's tag, with kDistinct only names not mine; their seqs appended at hits[n..]; returns
// the new n. The row kernels' step, general (row_hits_avx512) and short (OneWindowHits).
template <bool kDistinct, bool kTagged>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) std::size_t window_hits(
    __mmask64 m, __m512i c, __m512i lane_bytes, const MyName& me, __m512i tag_bits, const NameView& names, std::size_t at,
    const std::uint32_t* seq, std::uint32_t* hits, std::size_t n) noexcept {
  if (kTagged) m = with_tag(m, c, tag_bits);
  if (kDistinct) m = _kand_mask64(m, names_differ(names, at, c, me));
  return append_hits(m, lane_bytes, seq, hits, n);
}

// The AVX-512 kernel: the step's hit lanes are compressed as bytes in one instruction, and their seqs
// picked, 16 at a time, from the step's 64 seqs (4 vectors) by two permutes and a blend; a step has more
// than 16 hits rarely (at the bench's density a row of the drone window holds ~32 entries and ~5 hits). A
// row of at most 64 entries (almost all of them) is one step whose block boundaries need no clamping.
// tag: my window's tag in a shared index (kTagged).
template <bool kDistinct, bool kTagged>
__attribute__((target(SWARMGRID_AVX512))) std::size_t row_hits_avx512(const RowRun& r, const std::uint8_t* cell, const NameView& name,
                                                                     const std::uint32_t* seq, NameId my_name, std::uint8_t tag,
                                                                     std::uint32_t* hits, std::size_t n) noexcept {
  const __m512i table = _mm512_zextsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(r.mask)));
  const __m512i bit_of = _mm512_load_si512(kBitOf.data());
  const __m512i byte_of = _mm512_load_si512(kByteOf.data());
  const __m512i lane_bytes = _mm512_load_si512(kLaneBytes.data());
  const __m512i eight = _mm512_set1_epi8(8);
  const MyName me = my_name_of(my_name, name);
  const __m512i tag_bits = _mm512_set1_epi8(static_cast<char>(tag << 6));
  const bool one_step = r.end - r.first <= 64;
  for (std::size_t at = r.first; at < r.end; at += 64) {
    std::uint64_t from[3];
    if (one_step) {  // at == first <= split <= end <= first + 64
      for (unsigned m = 0; m < 3; ++m) from[m] = ~_bzhi_u64(~std::uint64_t{0}, static_cast<unsigned>(r.split[m] - at));
    } else {
      for (unsigned m = 0; m < 3; ++m) from[m] = lanes_from(r.split[m], at);
    }
    const __m512i c = _mm512_loadu_si512(cell + at);
    __m512i byte = _mm512_permutexvar_epi8(c, byte_of);  // cell / 8, then + 8 per block boundary passed
    byte = _mm512_mask_add_epi8(byte, from[0], byte, eight);
    byte = _mm512_mask_add_epi8(byte, from[1], byte, eight);
    byte = _mm512_mask_add_epi8(byte, from[2], byte, eight);
    const __mmask64 inside = _bzhi_u64(~std::uint64_t{0}, static_cast<unsigned>(std::min<std::size_t>(r.end - at, 64)));
    n = window_hits<kDistinct, kTagged>(hit_lanes(c, byte, inside, table, bit_of), c, lane_bytes, me, tag_bits, name, at, seq + at, hits, n);
  }
  return n;
}

// Up to 16 short rows of an interior arrival from `probe` (its block's entry in the block starts at
// at_block): each row's first entry, its second block's first and its end, read directly (no clipping:
// the arrival is interior); and room made in `hits` once for every entry they hold.
struct ShortRows {
  static constexpr std::size_t kMost = 16;
  std::size_t rows = 0, total = 0;
  std::uint32_t first[kMost], split[kMost], end[kMost];
};
template <class Hits>
[[gnu::always_inline]] inline ShortRows read_short_rows(const RowProbe* probe, const RowProbe* last, const std::uint32_t* at_block,
                                                        Hits& hits) {
  ShortRows out;
  out.rows = std::min<std::size_t>(static_cast<std::size_t>(last - probe), ShortRows::kMost);
  for (std::size_t r = 0; r < out.rows; ++r) {
    const std::uint32_t* const s = at_block + probe[r].delta;
    out.first[r] = s[0];
    out.split[r] = s[1];
    out.end[r] = s[probe[r].len];
    out.total += out.end[r] - out.first[r];
  }
  hits.reserve(out.total);
  return out;
}

// The short rows [probe, last) of an interior arrival (rows of at most 2 blocks: StageConfig's boxes up to
// 5 cells wide along x, the paper's), its block's entry in the block starts at `at_block`: each row's three
// offsets read directly (no clipping), 16 rows at a time, the hits' room made once for them
// (hits.reserve), then each row's entries [first, end), the second block from split, as one 64-entry step
// (or more for a row of more than 64 entries): the cells' bytes in the row's table of two masks (16 bytes;
// one boundary added) and the hit lanes, handed to `hits(at, c, m)` (one window's hits, OneWindowHits, or a
// paired scan's two, TwoWindowHits).
template <class Hits>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) void short_rows_avx512(const RowProbe* probe, const RowProbe* last,
                                                                                             const std::uint32_t* at_block,
                                                                                             const std::uint8_t* cell, Hits& hits) noexcept {
  const __m512i bit_of = _mm512_load_si512(kBitOf.data());
  const __m512i byte_of = _mm512_load_si512(kByteOf.data());
  const __m512i eight = _mm512_set1_epi8(8);
  while (probe != last) {
    const ShortRows batch = read_short_rows(probe, last, at_block, hits);
    const std::uint32_t *const first = batch.first, *const split = batch.split, *const end = batch.end;
    for (std::size_t r = 0; r < batch.rows; ++r) {
      const __m512i table = _mm512_castsi128_si512(_mm_loadu_si128(reinterpret_cast<const __m128i*>(probe[r].mask)));  // bytes 0..15
      if (end[r] - first[r] <= 64) [[likely]] {  // one step: split - first and end - first are at most 64
        const __m512i c = _mm512_loadu_si512(cell + first[r]);
        const __m512i index = _mm512_permutexvar_epi8(c, byte_of);
        const __m512i byte = _mm512_mask_add_epi8(index, ~_bzhi_u64(~std::uint64_t{0}, split[r] - first[r]), index, eight);
        hits(first[r], c, hit_lanes(c, byte, _bzhi_u64(~std::uint64_t{0}, end[r] - first[r]), table, bit_of));
        continue;
      }
      for (std::size_t at = first[r]; at < end[r]; at += 64) {
        const __m512i c = _mm512_loadu_si512(cell + at);
        const __m512i index = _mm512_permutexvar_epi8(c, byte_of);
        const __m512i byte = _mm512_mask_add_epi8(index, lanes_from(split[r], at), index, eight);
        const __mmask64 inside = _bzhi_u64(~std::uint64_t{0}, static_cast<unsigned>(std::min<std::size_t>(end[r] - at, 64)));
        hits(at, c, hit_lanes(c, byte, inside, table, bit_of));
      }
    }
    probe += batch.rows;
  }
}

// Where a short-row kernel's hits go (OneWindowHits and TwoWindowHits, and their AVX2 forms): the
// index's names and seqs, and the open run of one window's probe (OneRun) or of a paired scan's two
// (TwoRuns, first_is_guest: the first run's window is the guest), with the hits written so far; reserve:
// room for `more` hits in each.
struct OneRun {
  MatchBuffer* batch;
  NameView name;
  const std::uint32_t* seq;
  std::uint32_t* hits;
  std::size_t n;
  void reserve(std::size_t more) { hits = batch->open(n + more); }
};
struct TwoRuns {
  MatchBuffer* batch[2];
  NameView name;
  const std::uint32_t* seq;
  std::uint32_t* hits[2];
  std::size_t n[2];
  bool first_is_guest;
  void reserve(std::size_t more) {
    hits[0] = batch[0]->open(n[0] + more);
    hits[1] = batch[1]->open(n[1] + more);
  }
};

// One window's hits of a short row's step (with kTagged only its tag's entries; with kDistinct only names
// not mine), appended to the batch's open run.
template <bool kDistinct, bool kTagged>
struct OneWindowHits : OneRun {
  MyName me;
  __m512i tag_bits, lane_bytes;
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) void operator()(std::size_t at, __m512i c, __mmask64 m) noexcept {
    n = window_hits<kDistinct, kTagged>(m, c, lane_bytes, me, tag_bits, name, at, seq + at, hits, n);
  }
};

// A paired scan's hits of a short row's step (stage.cpp: the paired scan): the row's entries of the host
// (tag 0) and of the guest (tag 1) split into the two windows' runs, each with its own name test.
// first_is_guest: the first run's window is the guest.
template <bool kDistinct1, bool kDistinct2>
struct TwoWindowHits : TwoRuns {
  MyName me;
  __m512i lane_bytes;
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX512))) void operator()(std::size_t at, __m512i c, __mmask64 m) noexcept {
    const __mmask64 guest = _mm512_test_epi8_mask(c, _mm512_set1_epi8(IndexColumns::kTagBit));
    const __mmask64 firsts = first_is_guest ? guest : _knot_mask64(guest);
    __mmask64 m1 = _kand_mask64(m, firsts), m2 = _kandn_mask64(firsts, m);
    if (kDistinct1 || kDistinct2) {
      const __mmask64 d = names_differ(name, at, c, me);
      if (kDistinct1) m1 = _kand_mask64(m1, d);
      if (kDistinct2) m2 = _kand_mask64(m2, d);
    }
    // The seqs read once for both (the hits' stores in between may alias them as far as the compiler knows).
    const __m512i s0 = _mm512_loadu_si512(seq + at), s1 = _mm512_loadu_si512(seq + at + 16);
    const __m512i s2 = _mm512_loadu_si512(seq + at + 32), s3 = _mm512_loadu_si512(seq + at + 48);
    n[0] = append_hits(m1, lane_bytes, s0, s1, s2, s3, hits[0], n[0]);
    n[1] = append_hits(m2, lane_bytes, s0, s1, s2, s3, hits[1], n[1]);
  }
};

// ---- The AVX2 forms of the short rows and of the paired scan ----
// The same steps as the AVX-512 short form (short_rows_avx512, OneWindowHits, TwoWindowHits), 32 entries
// a vector: a row's two masks are one 16-byte table (bytes 0-7 the first block's mask, 8-15 the second's),
// an entry's bit in it byte cell / 8 (+ 8 past the split), bit cell % 8, each looked up by a byte shuffle
// (vpshufb, within each 16-byte half: the table and the bit table are in both halves). A row of at most 64
// entries (three rows in four at 10^5 drones) is two vectors and one 64-bit hit mask, the others are
// steps of 64. A step's hits' seqs are then written 8 lanes at a time without a branch (compress_hits_avx2:
// a one-window probe, and a paired scan's first run) or one set bit at a time (append_hits_avx2: a paired
// scan's second run): at the paper's density a row has ~3 hits, half of the rows none, so a loop's exit and
// its test for none are mispredicted about once a step, which costs more than the 8 fixed steps where the
// run is dense enough (docs/cep-speed.md, session 11).

// The hit bits of the 32 entries whose cells are c: table as above (in both halves), bit_of byte i =
// 1 << (i % 8), second: 8 in the lanes past the row's split, 0 before it.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint32_t hit_bits_avx2(__m256i c, __m256i table, __m256i bit_of,
                                                                                                __m256i second) noexcept {
  // The cell's bits 6-7 (the tag, a narrow name's bit 16) are cleared before either lookup: vpshufb reads
  // an index's low 4 bits and gives 0 where its bit 7 is set.
  const __m256i bit = _mm256_shuffle_epi8(bit_of, _mm256_and_si256(c, _mm256_set1_epi8(0x0F)));
  // cell / 8: a 16-bit shift moves the next byte's low bits into bits 5-7, which the mask clears
  const __m256i eighth = _mm256_and_si256(_mm256_srli_epi16(c, 3), _mm256_set1_epi8(0x07));
  const __m256i t = _mm256_shuffle_epi8(table, _mm256_or_si256(eighth, second));
  return static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_and_si256(t, bit), bit)));
}

// kSecondBlock[64 - d + j] = 8 for lane j >= d, 0 below (0 <= d <= 64): the second block's offset in a
// row's table for the 64 lanes of a step whose split is at lane d, as two unaligned loads.
alignas(64) constexpr std::array<std::uint8_t, 128> kSecondBlock = [] {
  std::array<std::uint8_t, 128> t{};
  for (unsigned i = 64; i < 128; ++i) t[i] = 8;
  return t;
}();

// The 64-bit hit mask of a row's step of at most 64 entries (cells c0, c1) whose second block starts at its
// lane d and which holds n entries (0 <= d, n <= 64).
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint64_t row_one_step_avx2(__m256i c0, __m256i c1, std::size_t d,
                                                                                                    std::size_t n, __m256i table,
                                                                                                    __m256i bit_of) noexcept {
  const std::uint8_t* const second = kSecondBlock.data() + 64 - d;
  const std::uint64_t low = hit_bits_avx2(c0, table, bit_of, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(second)));
  const std::uint64_t high = hit_bits_avx2(c1, table, bit_of, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(second + 32)));
  return _bzhi_u64(low | (high << 32), static_cast<unsigned>(n));  // bzhi keeps all 64 bits when n = 64
}

// The lane of a step from `at` at which a row's second block (from split) starts, clamped to 0..64: a long
// row's later steps lie wholly past it, its earlier ones before it.
[[gnu::always_inline]] inline std::size_t split_lane(std::size_t split, std::size_t at) noexcept {
  return static_cast<std::size_t>(std::clamp<std::int64_t>(static_cast<std::int64_t>(split) - static_cast<std::int64_t>(at), 0, 64));
}

// The same for the 64 entries from `at` of a longer row [.., end) whose second block starts at split (the
// split's lane clamped, split_lane) and the length.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint64_t row_step_avx2(__m256i c0, __m256i c1, std::size_t at,
                                                                                                std::size_t split, std::size_t end,
                                                                                                __m256i table, __m256i bit_of) noexcept {
  return row_one_step_avx2(c0, c1, split_lane(split, at), std::min<std::size_t>(end - at, 64), table, bit_of);
}

// The hit bits of a long row's last entries [at, end), at most 32 (cells c0), whose second block starts
// at split: one vector.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint32_t row_half_step_avx2(__m256i c0, std::size_t at, std::size_t split,
                                                                                                     std::size_t end, __m256i table,
                                                                                                     __m256i bit_of) noexcept {
  const std::uint8_t* const second = kSecondBlock.data() + 64 - split_lane(split, at);
  const std::uint32_t bits = hit_bits_avx2(c0, table, bit_of, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(second)));
  return _bzhi_u32(bits, static_cast<unsigned>(end - at));
}

// The lanes of the 64 entries whose cells are c0, c1 holding a guest's entry (the tag bit, bit 6: doubled
// into bit 7, which movemask reads).
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint64_t guest_lanes_avx2(__m256i c0, __m256i c1) noexcept {
  const auto low = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_add_epi8(c0, c0)));
  const auto high = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_add_epi8(c1, c1)));
  return low | (static_cast<std::uint64_t>(high) << 32);
}

// The same for the 32 entries whose cells are c0.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint32_t guest_lanes_avx2(__m256i c0) noexcept {
  return static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_add_epi8(c0, c0)));
}

// My name as the AVX2 name test compares it (as MyName does for AVX-512).
struct MyNameAvx2 {
  __m256i wide, low, bit;
  std::uint64_t all;
};
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) MyNameAvx2 my_name_avx2(NameId n, const NameView& v) noexcept {
  return {_mm256_set1_epi32(static_cast<int>(n)), _mm256_set1_epi16(static_cast<short>(n & 0xFFFFu)),
          _mm256_set1_epi8(static_cast<char>(((n >> 16) & 1u) << 7)),
          !v.wide && n >= IndexColumns::kNarrowNames ? ~std::uint64_t{0} : std::uint64_t{0}};
}

// The lanes of the 32 entries from `at` (cells c) whose name is mine.
// kWide: v's names are the 32-bit column (v.wide), else the narrow one; a template parameter, so that a
// scan's steps do not test it (short_scan_avx2 and scan_pair_avx2 choose once per probe).
template <bool kWide>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint32_t names_same_avx2(const NameView& v, std::size_t at, __m256i c,
                                                                                                  const MyNameAvx2& me) noexcept {
  if constexpr (kWide) {
    std::uint32_t same = 0;
    for (unsigned k = 0; k < 4; ++k) {
      const __m256i eq = _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(v.wide + at + 8 * k)), me.wide);
      same |= static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(eq))) << (8 * k);
    }
    return same;
  }
  const __m256i e0 = _mm256_cmpeq_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(v.low + at)), me.low);
  const __m256i e1 = _mm256_cmpeq_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(v.low + at + 16)), me.low);
  // packs interleaves the halves (e0's 0-7, e1's 0-7, e0's 8-15, e1's 8-15); the 64-bit permute restores lane order
  const __m256i low_same = _mm256_permute4x64_epi64(_mm256_packs_epi16(e0, e1), 0xD8);
  // and bit 16 equal: bit 7 of c ^ my bit clear
  return static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_andnot_si256(_mm256_xor_si256(c, me.bit), low_same)));
}

// The lanes of the 64 entries from `at` (cells c0, c1) whose name is not mine.
template <bool kWide>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint64_t names_differ_avx2(const NameView& v, std::size_t at, __m256i c0,
                                                                                                    __m256i c1, const MyNameAvx2& me) noexcept {
  const std::uint64_t same =
      names_same_avx2<kWide>(v, at, c0, me) | (static_cast<std::uint64_t>(names_same_avx2<kWide>(v, at + 32, c1, me)) << 32);
  return ~same | me.all;
}

// The lanes of the 32 entries from `at` (cells c0) whose name is not mine.
template <bool kWide>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::uint32_t names_differ_avx2(const NameView& v, std::size_t at, __m256i c0,
                                                                                                    const MyNameAvx2& me) noexcept {
  return ~names_same_avx2<kWide>(v, at, c0, me) | static_cast<std::uint32_t>(me.all);
}

// The seqs seq[i] of the set bits i of m, appended at hits[n..] in order; returns the new n. One bit a
// step (tzcnt, then blsr clears it). Measured against writing 8 without a branch (bits past the last give
// tzcnt 64) and a longer loop only past 8, with a test for none first, and 4 without a branch: at the
// paper's density half the rows have no hit and a tenth more than 8 (the birds hover, so their rows hold
// clusters of 5), so the fixed steps were mostly wasted (0.86x against this loop at 10^5, docs/cep-speed.md), and
// the others were within the machine's noise of it.
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::size_t append_hits_avx2(std::uint64_t m, const std::uint32_t* seq,
                                                                                                 std::uint32_t* hits, std::size_t n) noexcept {
  for (; m != 0; m = _blsr_u64(m)) hits[n++] = seq[_tzcnt_u64(m)];
  return n;
}

// The same without a branch on m: 8 lanes a step over all 64, each step's hit seqs moved to the front by
// a permute whose indices come from its 8 bits (kLanePositions) and stored whole at hits + n (up to 8 past
// the new n: the run's slack). Reads seq[0, 64), within the column's kPad past a row's end. Unlike the fixed
// tzcnt steps above, it has no loop past 8 hits and no step per hit: 8 groups, whatever m holds.
// kGroups: the groups of 8 lanes m may have bits in (8: 64 lanes; 4: a 32-lane step, below).
template <unsigned kGroups = 8>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::size_t compress_hits_avx2(std::uint64_t m, const std::uint32_t* seq,
                                                                                                   std::uint32_t* hits, std::size_t n) noexcept {
#pragma GCC unroll 8
  for (unsigned g = 0; g < kGroups; ++g) {
    const auto bits = static_cast<unsigned>((m >> (8 * g)) & 0xFFu);
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(seq + 8 * g));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(hits + n), lanes_to_front_avx2(v, bits));
    n += static_cast<std::size_t>(std::popcount(bits));
  }
  return n;
}

// The short rows [probe, last) of an interior arrival, as short_rows_avx512 reads them (16 rows' offsets at
// a time, the hits' room made once for them), each row's 64-entry steps handed to `hits(at, c0, c1, m)`.
template <class Hits>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void short_rows_avx2(const RowProbe* probe, const RowProbe* last,
                                                                                         const std::uint32_t* at_block,
                                                                                         const std::uint8_t* cell, Hits& hits) noexcept {
  const __m256i bit_of = _mm256_load_si256(reinterpret_cast<const __m256i*>(kBitOf.data()));  // 1 << (i % 8), both halves
  while (probe != last) {
    const ShortRows batch = read_short_rows(probe, last, at_block, hits);
    const std::uint32_t *const first = batch.first, *const split = batch.split, *const end = batch.end;
    for (std::size_t r = 0; r < batch.rows; ++r) {
      const __m256i table = _mm256_broadcastsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(probe[r].mask)));
      if (end[r] - first[r] <= 64) [[likely]] {  // one step: split - first and end - first are at most 64
        const std::size_t at = first[r];
        const __m256i c0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cell + at));
        const __m256i c1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cell + at + 32));
        hits(at, c0, c1, row_one_step_avx2(c0, c1, split[r] - at, end[r] - at, table, bit_of));
        continue;
      }
      // A longer row: steps of 64, the last one of 32 lanes when at most 32 entries are left (a row of 65 to
      // 96 entries, most of the long ones at 10^5 drones, is a 64-lane step and a 32-lane one).
      for (std::size_t at = first[r]; at < end[r]; at += 64) {
        const __m256i c0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cell + at));
        if (end[r] - at <= 32) {
          hits.half(at, c0, row_half_step_avx2(c0, at, split[r], end[r], table, bit_of));
          break;
        }
        const __m256i c1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cell + at + 32));
        hits(at, c0, c1, row_step_avx2(c0, c1, at, split[r], end[r], table, bit_of));
      }
    }
    probe += batch.rows;
  }
}

// One window's hits of a short row's step (OneWindowHits' AVX2 form). kWide: the index's names are 32 bits
// wide (names_same_avx2); kGuest (with kTagged): my window is the guest (tag 1). Both are fixed for a probe,
// so they are template parameters, chosen once per probe (short_scan_avx2), not tested at every row.
template <bool kDistinct, bool kTagged, bool kWide, bool kGuest>
struct OneWindowHitsAvx2 : OneRun {
  MyNameAvx2 me;
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void operator()(std::size_t at, __m256i c0, __m256i c1,
                                                                                      std::uint64_t m) noexcept {
    take<8>(at, m, kTagged ? guest_lanes_avx2(c0, c1) : 0,
            kDistinct ? names_differ_avx2<kWide>(name, at, c0, c1, me) : ~std::uint64_t{0});
  }
  // A 32-lane step (a long row's last): the same for one vector.
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void half(std::size_t at, __m256i c0, std::uint32_t m) noexcept {
    take<4>(at, m, kTagged ? guest_lanes_avx2(c0) : 0u, kDistinct ? names_differ_avx2<kWide>(name, at, c0, me) : ~0u);
  }
  // Both: the step's hit lanes m (Mask: 64 or 32 of them, in kGroups compress groups) kept to my tag's
  // (g: the guest's lanes) and to the names not mine (differ), appended to the run.
  template <unsigned kGroups, class Mask>
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void take(std::size_t at, Mask m, Mask g, Mask differ) noexcept {
    if (kTagged) m &= kGuest ? g : ~g;
    n = compress_hits_avx2<kGroups>(m & differ, seq + at, hits, n);
  }
};

// A paired scan's hits of a short row's step (TwoWindowHits' AVX2 form). kWide: as OneWindowHitsAvx2's;
// kFirstIsGuest: TwoRuns::first_is_guest, as a template parameter (chosen once per probe).
template <bool kDistinct1, bool kDistinct2, bool kWide, bool kFirstIsGuest>
struct TwoWindowHitsAvx2 : TwoRuns {
  MyNameAvx2 me;
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void operator()(std::size_t at, __m256i c0, __m256i c1,
                                                                                      std::uint64_t m) noexcept {
    take<8>(at, m, guest_lanes_avx2(c0, c1),
            kDistinct1 || kDistinct2 ? names_differ_avx2<kWide>(name, at, c0, c1, me) : ~std::uint64_t{0});
  }
  // A 32-lane step (a long row's last): the same for one vector.
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void half(std::size_t at, __m256i c0, std::uint32_t m) noexcept {
    take<4>(at, m, guest_lanes_avx2(c0), kDistinct1 || kDistinct2 ? names_differ_avx2<kWide>(name, at, c0, me) : ~0u);
  }
  // Both: the step's hit lanes m (Mask: 64 or 32, kGroups compress groups) split by tag (g: the guest's
  // lanes) into the two runs, each kept to the names not mine (differ) if its query asks.
  template <unsigned kGroups, class Mask>
  [[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void take(std::size_t at, Mask m, Mask g, Mask differ) noexcept {
    const Mask firsts = kFirstIsGuest ? g : ~g;
    const Mask m1 = m & firsts & (kDistinct1 ? differ : ~Mask{0});
    const Mask m2 = m & ~firsts & (kDistinct2 ? differ : ~Mask{0});
    // The first run without a branch, the second with the loop: on the paper's pair (the first run
    // Listing 1's drone window, ~3.6 hits a row; the second the birds', ~1.9) that was 1.06x and 1.10x
    // faster than both loops at 10^5 drones (best of 10 alternating runs, two sets), and both without a
    // branch slower than both loops (docs/cep-speed.md, session 11).
    n[0] = compress_hits_avx2<kGroups>(m1, seq + at, hits[0], n[0]);
    n[1] = append_hits_avx2(m2, seq + at, hits[1], n[1]);
  }
};
#endif

// The row run of `row` for an arrival at `pos`, clipped to the zone; false if none of it is inside.
inline bool row_run(const RowProbe& row, const BlockPos& pos, const BlockGrid& g, const std::uint32_t* start, RowRun& run) noexcept {
  const std::int32_t* const b = pos.b;
  if (static_cast<std::uint32_t>(b[1] + row.dby) >= static_cast<std::uint32_t>(g.by) ||
      static_cast<std::uint32_t>(b[2] + row.dbz) >= static_cast<std::uint32_t>(g.bz)) {
    return false;
  }
  const std::int32_t x = b[0] + row.dbx;
  const std::int32_t j0 = std::max(0, -x), j1 = std::min(row.len - 1, g.bx - 1 - x);
  if (j0 > j1) return false;
  const auto nb = static_cast<std::uint64_t>(static_cast<std::int64_t>(pos.block) + row.delta + j0);
  const std::int32_t k = j1 - j0 + 1;
  run.first = start[nb];
  run.end = start[nb + static_cast<std::uint64_t>(k)];
  // Without a branch on k (which changes from row to row at the zone's edges): a split past the row is the
  // start of block k, the row's end.
  run.mask = row.mask + j0;
  // min(m, k) arithmetically: g++ compiles std::min here to a branch, which mispredicts.
  static_assert(kRowBlocks == 4);
  const std::uint32_t* const s = start + nb;
  auto upto = [k](std::int32_t m) {
    const std::int32_t d = m - k;
    return static_cast<std::size_t>(k + (d & (d >> 31)));
  };
  run.split[0] = s[upto(1)];
  run.split[1] = s[upto(2)];
  run.split[2] = s[upto(3)];
  return true;
}

// An interior arrival's row: never clipped (the caller checked the orientation's reach).
inline void row_run_interior(const RowProbe& row, std::uint64_t block, const std::uint32_t* start, RowRun& run) noexcept {
  const std::uint32_t* const s = start + static_cast<std::uint64_t>(static_cast<std::int64_t>(block) + row.delta);
  run.first = s[0];
  run.end = s[row.len];
  run.mask = row.mask;
  run.split[0] = s[row.upto[0]];
  run.split[1] = s[row.upto[1]];
  run.split[2] = s[row.upto[2]];
}

// The paper's shape over a time window: no residual condition but `A.name != B.name` (or none). Each row
// of blocks is a contiguous run of the index; the rows' hits (their seqs) are written straight into the
// query's match run (row_hits: no branch on the data), then filtered in place in one loop, and the run is
// closed with its header. A branch per entry on whether it is taken would mispredict on this data (at the
// paper's density a probe reads ~128 entries for ~15 hits). Whether a hit arrived before me (seq < horizon:
// only this tick's later arrivals do not) is folded into the cursor's advance, not branched on. Compiled
// once per kernel: with the portable loop inlined, and with the AVX2 and the AVX-512 kernels (the latter
// also filters 16 hits a step).
struct ScanArgs {
  MatchBuffer* batch;
  const Orientation* o;
  const Event* me;  // my copy in my window (what the matches point to)
  NameId my_name;
  std::uint64_t my_seq, horizon;
  const WindowStore* other;
  const RowProbe *probe, *last;  // a paired scan's second probe: unused (the first's rows are its rows)
  const BlockPos* pos;           // the arrival's block and cell
  bool interior;  // every row lies inside the (padded) grid: none is clipped
};

// What the filter of one probe's hits needs. Seqs are compared as offsets from the other window's tail
// in 32-bit arithmetic (IndexColumns: a window spans fewer than 2^31 seqs).
struct FilterArgs {
  std::uint32_t tail;     // the other window's tail, low 32 bits
  std::uint32_t visible;  // horizon - tail: a hit whose seq - tail is below it arrived before me (or is me)
  std::uint32_t mine;     // my own copy's seq in that window, low 32 bits (when has_self)
  bool has_self;          // that window holds my own copy (a self-join)
  bool mirrored;          // each kept seq is two matches, (me, me) one
  bool skip_self;         // drop my own copy (the second orientation of a self-join)
};

struct Kept {
  std::size_t seqs, matches;
};

// Keeps, in place and in order, the hits list[0, n) that arrived before me (and, with skip_self, are not
// me); returns how many and the matches they make.
[[gnu::always_inline]] inline Kept filter_portable(const FilterArgs& f, std::uint32_t* list, std::size_t n) noexcept {
  const std::size_t self_on = f.has_self ? 1u : 0u, skip = f.skip_self ? 1u : 0u;
  std::size_t w = 0, selves = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t seq = list[i];
    const std::size_t before = static_cast<std::uint32_t>(seq - f.tail) < f.visible ? 1u : 0u;  // or is me
    const std::size_t itself = (seq == f.mine ? 1u : 0u) & self_on & before;
    const std::size_t keep = before & (1u - (skip & itself));
    list[w] = seq;
    w += keep;
    selves += itself & keep;
  }
  return {w, f.mirrored ? 2 * w - selves : w};
}

#if SWARMGRID_CEP_X86_SIMD
// The same, 16 hits a step: the tests as vector compares, the kept seqs compressed in a register and stored
// whole (to the write cursor, never past the step's own 16: safe in place). Reads and writes up to 15 seqs
// past n (the run's slack).
__attribute__((target(SWARMGRID_AVX512))) Kept filter_avx512(const FilterArgs& f, std::uint32_t* list, std::size_t n) noexcept {
  const __m512i tail = _mm512_set1_epi32(static_cast<int>(f.tail));
  const __m512i visible = _mm512_set1_epi32(static_cast<int>(f.visible));
  const __m512i mine = _mm512_set1_epi32(static_cast<int>(f.mine));
  const unsigned self_on = f.has_self ? 0xFFFFu : 0u;
  std::size_t w = 0, selves = 0;
  for (std::size_t i = 0; i < n; i += 16) {
    const auto valid = static_cast<__mmask16>(_bzhi_u32(0xFFFFu, static_cast<unsigned>(std::min<std::size_t>(n - i, 16))));
    const __m512i v = _mm512_loadu_si512(list + i);
    const unsigned before = _mm512_mask_cmplt_epu32_mask(valid, _mm512_sub_epi32(v, tail), visible);
    const unsigned itself = _mm512_mask_cmpeq_epi32_mask(static_cast<__mmask16>(before), v, mine) & self_on;
    const unsigned keep = f.skip_self ? before & ~itself : before;
    _mm512_storeu_si512(list + w, _mm512_maskz_compress_epi32(static_cast<__mmask16>(keep), v));
    w += static_cast<std::size_t>(std::popcount(keep));
    selves += static_cast<std::size_t>(std::popcount(itself & keep));
  }
  return {w, f.mirrored ? 2 * w - selves : w};
}
#endif

#if SWARMGRID_CEP_X86_SIMD
// The same with AVX2, 8 hits a step: the seq - tail < visible test unsigned (both sides biased by 2^31 for
// the signed compare AVX2 has; an entry expired at this tick's start is below the tail and must fail it),
// the kept seqs moved to the low lanes by a permute whose indices come from the step's keep mask
// (kLanePositions) and stored whole at the write cursor (never past the step's own 8: safe in place).
// Reads and writes up to 7 seqs past n (the run's slack).
__attribute__((target(SWARMGRID_AVX2))) Kept filter_avx2(const FilterArgs& f, std::uint32_t* list, std::size_t n) noexcept {
  const __m256i tail = _mm256_set1_epi32(static_cast<int>(f.tail));
  const __m256i visible = bias_avx2(_mm256_set1_epi32(static_cast<int>(f.visible)));
  const __m256i mine = _mm256_set1_epi32(static_cast<int>(f.mine));
  const unsigned self_on = f.has_self ? 0xFFu : 0u;
  std::size_t w = 0, selves = 0;
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i valid = first_lanes_avx2(std::min<std::size_t>(n - i, 8));
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(list + i));
    const __m256i before_lanes = _mm256_and_si256(valid, below_avx2(_mm256_sub_epi32(v, tail), visible));
    const auto before = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(before_lanes)));
    const unsigned itself = before & static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(v, mine)))) & self_on;
    const unsigned keep = f.skip_self ? before & ~itself : before;
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(list + w), lanes_to_front_avx2(v, keep));
    w += static_cast<std::size_t>(std::popcount(keep));
    selves += static_cast<std::size_t>(std::popcount(itself & keep));
  }
  return {w, f.mirrored ? 2 * w - selves : w};
}

// The runs (OneRun, TwoRuns) of the probe `a` (its run open at list), and of the paired scan of a and b (a's window the host or
// the guest of the shared index both read; neither run holds a hit yet, and neither is opened before the
// first reserve makes room for the rows' entries: an open(0) of each first cost two more capacity tests a
// scan, 1.5 M instructions a tick at 10^5 drones).
inline OneRun one_run_of(const ScanArgs& a, std::uint32_t* list) {
  const IndexColumns& all = a.other->entries();
  return {a.batch, names_of(all), all.seq(), list, 0};
}
inline TwoRuns two_runs_of(const ScanArgs& a, const ScanArgs& b) {
  const IndexColumns& all = a.other->entries();
  return {{a.batch, b.batch}, names_of(all), all.seq(), {nullptr, nullptr}, {0, 0}, a.other->tag() == 1};
}

// An interior arrival's probe of one window whose rows are all short: its hits into the batch's open run
// (list: where it is after the last row's room was made); returns how many.
template <bool kDistinct, bool kTagged>
__attribute__((target(SWARMGRID_AVX512))) std::size_t short_scan_avx512(const ScanArgs& a, std::uint32_t*& list) noexcept {
  const OneRun run = one_run_of(a, list);
  OneWindowHits<kDistinct, kTagged> h{run, my_name_of(a.my_name, run.name), _mm512_set1_epi8(static_cast<char>(a.other->tag() << 6)),
                                      _mm512_load_si512(kLaneBytes.data())};
  short_rows_avx512(a.probe, a.last, a.other->block_start() + a.pos->block, a.other->entries().cell(), h);
  list = h.hits;
  return h.n;
}

// The same with the AVX2 kernel, its steps specialised (kWide, kGuest: OneWindowHitsAvx2) for the names'
// width and my tag, which short_scan_avx2 reads once per probe instead of every row testing them.
template <bool kDistinct, bool kTagged, bool kWide, bool kGuest>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) std::size_t short_scan_avx2(const ScanArgs& a, const OneRun& run,
                                                                                                std::uint32_t*& list) noexcept {
  OneWindowHitsAvx2<kDistinct, kTagged, kWide, kGuest> h{run, my_name_avx2(a.my_name, run.name)};
  short_rows_avx2(a.probe, a.last, a.other->block_start() + a.pos->block, a.other->entries().cell(), h);
  list = h.hits;
  return h.n;
}
template <bool kDistinct, bool kTagged>
__attribute__((target(SWARMGRID_AVX2))) std::size_t short_scan_avx2(const ScanArgs& a, std::uint32_t*& list) noexcept {
  const OneRun run = one_run_of(a, list);
  const bool wide = run.name.wide != nullptr;
  if constexpr (kTagged) {  // kGuest only means something for a tagged probe
    if (a.other->tag() == 1) {
      return wide ? short_scan_avx2<kDistinct, true, true, true>(a, run, list) : short_scan_avx2<kDistinct, true, false, true>(a, run, list);
    }
  }
  return wide ? short_scan_avx2<kDistinct, kTagged, true, false>(a, run, list) : short_scan_avx2<kDistinct, kTagged, false, false>(a, run, list);
}
#endif

enum class Kernel : std::uint8_t { portable, avx2, avx512 };

// The end of a probe: its hits list[0, n) filtered (those that arrived before me; the second orientation of
// a self-join drops me) and the run closed.
template <bool kMirrored, Kernel K>
[[gnu::always_inline]] inline void finish_probe(const ScanArgs& a, std::uint32_t* list, std::size_t n) {
  const WindowStore& other = *a.other;
  const FilterArgs f{static_cast<std::uint32_t>(other.tail()),
                     static_cast<std::uint32_t>(a.horizon - other.tail()),
                     static_cast<std::uint32_t>(a.my_seq),
                     a.my_seq != kNotInStore,
                     kMirrored,
                     a.o->skip_self};
  Kept kept;
  if (!kMirrored && a.my_seq == kNotInStore && a.horizon >= other.head()) {
    kept = {n, n};  // every hit arrived before me (a window over a stream processed before mine) and none is me
  } else
#if SWARMGRID_CEP_X86_SIMD
  if constexpr (K == Kernel::avx512) {
    kept = filter_avx512(f, list, n);
  } else if constexpr (K == Kernel::avx2) {
    kept = filter_avx2(f, list, n);
  } else {
    kept = filter_portable(f, list, n);
  }
#else
  kept = filter_portable(f, list, n);
#endif
  a.batch->close(a.me, other.events_data(), other.mask(), a.o->run_flags(), kept.seqs, kept.matches, other.tick_first());
}

// kTagged: the other window shares its index (share_index; the vector kernels only), and only its tag's
// entries count.
template <bool kMirrored, bool kDistinctNames, bool kTagged, Kernel K>
[[gnu::always_inline]] inline void scan_blocks(const ScanArgs& a) {
  static_assert(!kTagged || K != Kernel::portable, "only the vector kernels read a shared index");
  MatchBuffer& batch = *a.batch;
  const WindowStore& other = *a.other;
  const IndexColumns& all = other.entries();
  const std::uint32_t* const seqs = all.seq();
  const NameView names = names_of(all);
  const std::uint8_t* const cells = all.cell();
  const std::uint32_t* const start = other.block_start();
  const NameId my_name = a.my_name;
  const BlockGrid& g = other.grid();
  // First the hits of every row, into the open run (each row's loop is the only one whose exit depends on
  // the data), then one filter for the whole probe.
  std::size_t n = 0;
  std::uint32_t* list = batch.open(0);
  // An interior arrival whose rows are all short (the paper's boxes), on a vector kernel: each row's
  // three offsets read directly, no clipping, and the short form of the kernel.
#if SWARMGRID_CEP_X86_SIMD
  constexpr bool kShortForm = K != Kernel::portable;
#else
  constexpr bool kShortForm = false;
#endif
  if (kShortForm && a.interior && a.o->short_rows) {
#if SWARMGRID_CEP_X86_SIMD
    if constexpr (K == Kernel::avx512) {
      n = short_scan_avx512<kDistinctNames, kTagged>(a, list);
    } else {
      n = short_scan_avx2<kDistinctNames, kTagged>(a, list);
    }
#endif
  } else {
    RowRun run;
    for (const RowProbe* probe = a.probe; probe != a.last; ++probe) {
      if (a.interior) {
        row_run_interior(*probe, a.pos->block, start, run);
      } else if (!row_run(*probe, *a.pos, g, start, run)) {
        continue;  // beyond the zone
      }
      list = batch.open(n + (run.end - run.first));
#if SWARMGRID_CEP_X86_SIMD
      if constexpr (K == Kernel::avx512) {
        n = row_hits_avx512<kDistinctNames, kTagged>(run, cells, names, seqs, my_name, other.tag(), list, n);
      } else if constexpr (K == Kernel::avx2) {
        n = row_hits_avx2<kDistinctNames, kTagged>(run, cells, names, seqs, my_name, other.tag(), list, n);
      } else {
        n = row_hits_portable<kDistinctNames>(run, cells, names, seqs, my_name, list, n);
      }
#else
      n = row_hits_portable<kDistinctNames>(run, cells, names, seqs, my_name, list, n);
#endif
    }
  }
  finish_probe<kMirrored, K>(a, list, n);
}

template <bool kMirrored, bool kDistinctNames>
void scan_blocks_portable(const ScanArgs& a) {
  scan_blocks<kMirrored, kDistinctNames, false, Kernel::portable>(a);
}

#if SWARMGRID_CEP_X86_SIMD
template <bool kMirrored, bool kDistinctNames, bool kTagged>
__attribute__((target(SWARMGRID_AVX2), flatten)) void scan_blocks_avx2(const ScanArgs& a) {
  scan_blocks<kMirrored, kDistinctNames, kTagged, Kernel::avx2>(a);
}

// flatten: the row and filter kernels inlined (always_inline cannot cross scan_blocks, which has no target).
template <bool kMirrored, bool kDistinctNames, bool kTagged>
__attribute__((target(SWARMGRID_AVX512), flatten)) void scan_blocks_avx512(const ScanArgs& a) {
  scan_blocks<kMirrored, kDistinctNames, kTagged, Kernel::avx512>(a);
}

// THE PAIRED SCAN: one arrival's probes of two windows that share an index (share_index: a host, its entries
// tagged 0, and its guest, tagged 1) with the same rows (the same cell offsets: the drone's Listing 1 and
// Listing 3 probes), for an interior arrival whose rows are short, on a vector kernel: each row is read
// once, its hits split by tag into the two probes' runs (each with its own name test), and each probe is
// then filtered and closed as alone. a and b are the two probes' arguments (the same arrival, rows and block;
// a.other and b.other the two windows); the matches are those of the two probes run apart.
template <bool kMirrored1, bool kDistinct1, bool kMirrored2, bool kDistinct2>
__attribute__((target(SWARMGRID_AVX512), flatten)) void scan_pair_avx512(const ScanArgs& a, const ScanArgs& b) {
  const TwoRuns runs = two_runs_of(a, b);
  TwoWindowHits<kDistinct1, kDistinct2> h{runs, my_name_of(a.my_name, runs.name), _mm512_load_si512(kLaneBytes.data())};
  short_rows_avx512(a.probe, a.last, a.other->block_start() + a.pos->block, a.other->entries().cell(), h);
  finish_probe<kMirrored1, Kernel::avx512>(a, h.hits[0], h.n[0]);
  finish_probe<kMirrored2, Kernel::avx512>(b, h.hits[1], h.n[1]);
}

// The paired scan on the AVX2 kernel (TwoWindowHitsAvx2): its rows, then each run filtered and closed.
template <bool kMirrored1, bool kDistinct1, bool kMirrored2, bool kDistinct2, bool kWide, bool kFirstIsGuest>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void pair_rows_avx2(const ScanArgs& a, const ScanArgs& b,
                                                                                       const TwoRuns& runs) {
  TwoWindowHitsAvx2<kDistinct1, kDistinct2, kWide, kFirstIsGuest> h{runs, my_name_avx2(a.my_name, runs.name)};
  short_rows_avx2(a.probe, a.last, a.other->block_start() + a.pos->block, a.other->entries().cell(), h);
  finish_probe<kMirrored1, Kernel::avx2>(a, h.hits[0], h.n[0]);
  finish_probe<kMirrored2, Kernel::avx2>(b, h.hits[1], h.n[1]);
}
template <bool kMirrored1, bool kDistinct1, bool kMirrored2, bool kDistinct2>
__attribute__((target(SWARMGRID_AVX2), flatten)) void scan_pair_avx2(const ScanArgs& a, const ScanArgs& b) {
  const TwoRuns runs = two_runs_of(a, b);
  // The steps specialised for the names' width and which run is the guest's (TwoWindowHitsAvx2), chosen here
  // once instead of tested at every row.
  if (runs.name.wide != nullptr) {
    if (runs.first_is_guest) {
      pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, true, true>(a, b, runs);
    } else {
      pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, true, false>(a, b, runs);
    }
  } else if (runs.first_is_guest) {
    pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, false, true>(a, b, runs);
  } else {
    pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, false, false>(a, b, runs);
  }
}
#pragma GCC diagnostic pop
#endif

using ScanFn = void (*)(const ScanArgs&);
using PairScanFn = void (*)(const ScanArgs&, const ScanArgs&);

template <bool kMirrored, bool kDistinctNames>
ScanFn scan_for(ScanKernel kernel, bool tagged) {
#if SWARMGRID_CEP_X86_SIMD
  if (kernel == ScanKernel::avx512) {
    return tagged ? &scan_blocks_avx512<kMirrored, kDistinctNames, true> : &scan_blocks_avx512<kMirrored, kDistinctNames, false>;
  }
  if (kernel == ScanKernel::avx2) {
    return tagged ? &scan_blocks_avx2<kMirrored, kDistinctNames, true> : &scan_blocks_avx2<kMirrored, kDistinctNames, false>;
  }
#endif
  (void)kernel;
  (void)tagged;
  return &scan_blocks_portable<kMirrored, kDistinctNames>;
}

// The scan of an orientation: mirrored or not, with the name test or not, of a shared index or not (the
// vector kernels only: the stage shares indexes only for them), on this kernel.
ScanFn scan_for(bool mirrored, bool distinct_names, bool tagged, ScanKernel kernel) {
  if (mirrored) return distinct_names ? scan_for<true, true>(kernel, tagged) : scan_for<true, false>(kernel, tagged);
  return distinct_names ? scan_for<false, true>(kernel, tagged) : scan_for<false, false>(kernel, tagged);
}

#if SWARMGRID_CEP_X86_SIMD
template <bool kMirrored1, bool kDistinct1, bool kMirrored2, bool kDistinct2>
PairScanFn pair_scan_for(ScanKernel kernel) {
  return kernel == ScanKernel::avx512 ? &scan_pair_avx512<kMirrored1, kDistinct1, kMirrored2, kDistinct2>
                                      : &scan_pair_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2>;
}
template <bool kMirrored1, bool kDistinct1>
PairScanFn pair_scan_for(bool mirrored2, bool distinct2, ScanKernel kernel) {
  if (mirrored2) {
    return distinct2 ? pair_scan_for<kMirrored1, kDistinct1, true, true>(kernel) : pair_scan_for<kMirrored1, kDistinct1, true, false>(kernel);
  }
  return distinct2 ? pair_scan_for<kMirrored1, kDistinct1, false, true>(kernel) : pair_scan_for<kMirrored1, kDistinct1, false, false>(kernel);
}
// The paired scan of two orientations on a vector kernel (avx512 or avx2).
PairScanFn pair_scan_for(bool mirrored1, bool distinct1, bool mirrored2, bool distinct2, ScanKernel kernel) {
  if (mirrored1) {
    return distinct1 ? pair_scan_for<true, true>(mirrored2, distinct2, kernel) : pair_scan_for<true, false>(mirrored2, distinct2, kernel);
  }
  return distinct1 ? pair_scan_for<false, true>(mirrored2, distinct2, kernel) : pair_scan_for<false, false>(mirrored2, distinct2, kernel);
}
#endif

ScanKernel resolve(ScanKernel k) {
  if (!scan_kernel_supported(k)) {
    throw std::invalid_argument("CEP stage: the " + std::string(to_string(k)) + " scan kernel was requested (StageConfig::scan), " +
                                "but this CPU or build cannot run it");
  }
  if (k != ScanKernel::best) return k;
  for (ScanKernel c : {ScanKernel::avx512, ScanKernel::avx2}) {
    if (scan_kernel_supported(c)) return c;
  }
  return ScanKernel::portable;
}

}  // namespace

std::size_t band_rows_of(const StageConfig& config) noexcept {
  if (config.band_rows != 0) return config.band_rows;
  const BlockGrid grid(config.zone);  // the zone's blocks, its padding included
  return static_cast<std::uint64_t>(grid.bx) * static_cast<std::uint64_t>(grid.by) > 4096 ? 16 : std::numeric_limits<std::size_t>::max();
}

std::string_view to_string(ScanKernel k) noexcept {
  switch (k) {
    case ScanKernel::best: return "best";
    case ScanKernel::avx512: return "avx512";
    case ScanKernel::avx2: return "avx2";
    case ScanKernel::portable: return "portable";
  }
  return "unknown";
}

bool scan_kernel_supported(ScanKernel k) noexcept {
  switch (k) {
    case ScanKernel::best:
    case ScanKernel::portable: return true;
#if SWARMGRID_CEP_X86_SIMD
    case ScanKernel::avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
             __builtin_cpu_supports("popcnt");
    case ScanKernel::avx512:
#if defined(SWARMGRID_CEP_EMULATE_AVX512)
      return scan_kernel_supported(ScanKernel::avx2);  // emulated: what the AVX2 kernels need
#endif
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512vbmi") && __builtin_cpu_supports("avx512vbmi2") && __builtin_cpu_supports("bmi2") &&
             __builtin_cpu_supports("popcnt");
#else
    case ScanKernel::avx2:
    case ScanKernel::avx512: return false;
#endif
  }
  return false;
}

// Adds the time since the last lap (or construction) to a phase's total.
class Stopwatch {
 public:
  void lap(double& total) noexcept {
    const auto now = std::chrono::steady_clock::now();
    total += std::chrono::duration<double, std::nano>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

struct CepStage::Impl {
  StageConfig config;
  EventQueue queue;
  StageCounters counters;
  StagePhaseTimes phases;
  std::vector<std::unique_ptr<WindowStore>> stores;
  std::vector<std::unique_ptr<CompiledQuery>> queries;
  std::vector<std::size_t> stores_by_stream[kStreamTypes];
  // What an arrival of each stream does: one task per (query, orientation) over it, in query order,
  // resolved when a query is added so that an arrival does not walk the queries' structures (arrive()).
  // Kind::pair: two scans of windows sharing an index with the same rows (the task and its partner), run
  // as one paired scan where the arrival allows it (interior, neither window's cell filter active), else
  // one after the other.
  struct Task {
    enum class Kind : std::uint8_t { one_stream, general, scan, residual, pair };
    Kind kind;
    bool self;           // the other window is over my stream (a self-join): my own copy is a candidate
    bool last_of_query;  // the query's last task for this stream: its buffer may be handed over after it
    CompiledQuery* c;
    const Orientation* o;
    const WindowStore* mine;   // my window in the position I fill
    const WindowStore* other;  // the candidates' window
    ScanFn scan;               // Kind::scan and pair
    // Kind::scan and pair: the arrival's block b is interior (every row inside the padded grid) iff b[a] - lo[a] <=
    // span[a] in unsigned 32-bit arithmetic on each axis (lo = INT32_MIN, span = 0 when no block is interior).
    std::int32_t lo[3];
    std::uint32_t span[3];
    // Every arrival is interior: the rows reach at most kBlockPad blocks beyond the arrival's on each axis
    // (the paper's queries), and an arrival's block is inside the zone, which the padding surrounds.
    bool always_interior = false;
    std::uint32_t partner;  // Kind::pair: the second scan, partners[stream][partner]
    PairScanFn pair_scan;   // Kind::pair
    // What the k-th arrival of my stream this tick adds k to (set by begin_matching, once the tick's
    // arrivals are in the stores): my copy is mine->event(me_first + k); with self, my copy in the other
    // window is self_first + k; my horizon in the other window (horizon()) is horizon_first, plus k with
    // self (a window over my own stream).
    std::uint64_t me_first = 0, self_first = 0, horizon_first = 0;
    bool interior_at(const BlockPos& pos) const noexcept {
      if (always_interior) return true;
      return static_cast<std::uint32_t>(pos.b[0]) - static_cast<std::uint32_t>(lo[0]) <= span[0] &&
             static_cast<std::uint32_t>(pos.b[1]) - static_cast<std::uint32_t>(lo[1]) <= span[1] &&
             static_cast<std::uint32_t>(pos.b[2]) - static_cast<std::uint32_t>(lo[2]) <= span[2];
    }
  };
  std::vector<Task> plain_tasks[kStreamTypes];  // every query's tasks, unpaired (add_tasks)
  std::vector<Task> tasks[kStreamTypes];        // what arrivals run: plain_tasks with pairs joined (pair_tasks)
  std::vector<Task> partners[kStreamTypes];     // the pairs' second scans
  std::size_t stream_count[kStreamTypes] = {0, 0, 0};  // this tick's admitted events per stream (admit)
  std::vector<Event> drained;
  std::vector<Event> pending;         // early events, for later ticks
  std::vector<Event> admitted;
  struct Key {
    std::uint64_t primary;    // stream order * (blocks in the zone) + the event's block
    std::uint64_t secondary;  // cell within the block << 32 | name id
    std::uint32_t index;      // into admitted
  };
  BigVector<Key> keys;                        // order()'s comparison sort (few events in a large zone)
  struct BlockKey {
    std::uint32_t primary;  // the event's block's rank (Bands)
    std::uint32_t index;    // into admitted
  };
  BigVector<BlockKey> block_keys;  // order()'s counting sort
  BigVector<std::uint32_t> key_counts;
  BigVector<Event> ordered;  // the admitted events in processing order, contiguous
  BigVector<std::uint64_t> order_keys;  // order(): ordered[i]'s group and cell (order_key_of)
  BigVector<Event> staged;   // order() on large grids: the events by slab of the order (Bands), then stream
  // order(): grids of more blocks than this (their counts over 1 MB, the core's L2) are ordered by slab first.
  static constexpr std::uint64_t kOrderCountsInCache = std::uint64_t{1} << 18;
  std::vector<std::uint32_t> slab_counts;  // order() on large grids: per (slab, stream)
  // The indexes being rebuilt in steps this tick (run_tick), and the farthest block row (y) and plane (z) any
  // probe reads from its arrival's block (Impl::compile): the rebuild's halo (Slabs) and how many planes
  // ahead of an arrival the merge must be.
  std::vector<WindowStore*> rebuilding;
  std::int32_t halo = 0, reach_planes = 0;
  // Finishes the rebuilds on every way out of the tick (a sink that throws included), so that the indexes
  // start the next tick whole.
  struct FinishRebuilds {
    std::vector<WindowStore*>& stores;
    ~FinishRebuilds() {
      for (WindowStore* s : stores) s->finish_rebuild();
    }
  };
  std::vector<Tick> last_seen[kStreamTypes];  // tick + 1 at which each name was last admitted
  std::optional<Tick> last_tick;

  ScanKernel kernel;  // StageConfig::scan, best resolved for this CPU
  BlockGrid grid;     // the zone's index blocks, shared by every window
  Bands bands;        // the processing order's bands (StageConfig::band_rows)
  std::vector<std::uint32_t> found_seqs;   // a general or residual probe's kept seqs (low 32 bits), and
  std::size_t found_matches = 0;           // the matches they make (close_found)
  Tick tick_now = 0;                       // the tick being run
  double sink_in_match_ns = 0;             // this tick's sink calls made while matching

  explicit Impl(const StageConfig& c) : config(c), queue(c.queue_capacity), kernel(resolve(c.scan)), grid(c.zone), bands(grid, band_rows_of(c)) {
    if (c.zone.x <= 0 || c.zone.y <= 0 || c.zone.z <= 0) {
      throw std::invalid_argument("CEP stage: every side of the zone must be at least 1 cell");
    }
    if (c.tick_ms <= 0) throw std::invalid_argument("CEP stage: tick_ms must be positive");
  }

  std::size_t store_for(StreamType s, const WindowSpec& w) {
    for (std::size_t i = 0; i < stores.size(); ++i) {
      if (stores[i]->stream() == s && stores[i]->spec() == w) return i;
    }
    stores.push_back(std::make_unique<WindowStore>(s, w, ticks_of(w, config.tick_ms), config.zone));
    stores_by_stream[static_cast<std::size_t>(s)].push_back(stores.size() - 1);
    return stores.size() - 1;
  }

  QueryId add(Query q, Sink sink) {
    if (q.streams.size() > 2) {
      q.fail(q.streams[2].pos, "joins of more than two streams are not supported by this stage");
    }
    for (const auto& s : q.streams) {
      if (s.window.kind == WindowKind::time && s.window.duration_ms < config.tick_ms) {
        q.fail(s.pos, "the window is shorter than one tick (" + std::to_string(config.tick_ms) + " ms)");
      }
    }
    auto c = std::make_unique<CompiledQuery>();
    c->sink = std::move(sink);
    for (std::size_t i = 0; i < q.streams.size(); ++i) c->store[i] = store_for(q.streams[i].stream, q.streams[i].window);
    c->query = std::move(q);
    c->id = static_cast<QueryId>(queries.size());
    compile(*c);
    queries.push_back(std::move(c));
    const auto id = static_cast<QueryId>(queries.size() - 1);
    add_tasks(*queries.back());
    return id;
  }

  void add_tasks(CompiledQuery& c) {
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      auto& list = plain_tasks[s];
      const std::size_t before = list.size();
      for (const Orientation& o : c.by_stream[s]) {
        Task t{};
        t.c = &c;
        t.o = &o;
        t.mine = stores[c.store[o.arrive]].get();
        t.other = stores[o.other_store].get();
        t.self = t.other->stream() == static_cast<StreamType>(s);
        if (c.query.streams.size() == 1) {
          t.kind = Task::Kind::one_stream;
        } else if (c.plan.kind != PlanKind::spatial) {
          t.kind = Task::Kind::general;
        } else if (!t.other->unique() && (c.residual_is_distinct_names || c.residual.empty())) {
          t.kind = Task::Kind::scan;  // its scan function: pair_tasks()
          const std::int32_t blocks[3] = {grid.bx, grid.by, grid.bz};
          for (int a = 0; a < 3; ++a) {
            // interior: b + reach_lo >= 0 and b + reach_hi < blocks, i.e. b in [-reach_lo, blocks - 1 - reach_hi]
            const std::int64_t lo = -static_cast<std::int64_t>(o.reach_lo[a]);
            const std::int64_t hi = static_cast<std::int64_t>(blocks[a]) - 1 - o.reach_hi[a];
            t.lo[a] = static_cast<std::int32_t>(lo);
            // An empty range: no b passes (b - lo as unsigned is at most 2^31 + blocks < the span below).
            t.span[a] = hi >= lo ? static_cast<std::uint32_t>(hi - lo) : 0u;
            if (hi < lo) t.lo[a] = std::numeric_limits<std::int32_t>::min();
          }
          t.always_interior = std::all_of(std::begin(o.reach_lo), std::end(o.reach_lo), [](std::int32_t r) { return r >= -kBlockPad; }) &&
                              std::all_of(std::begin(o.reach_hi), std::end(o.reach_hi), [](std::int32_t r) { return r <= kBlockPad; });
        } else {
          t.kind = Task::Kind::residual;
        }
        list.push_back(t);
      }
      if (list.size() > before) list.back().last_of_query = true;
    }
    pair_tasks();
  }

  static bool same_rows(const Orientation& a, const Orientation& b) {
    if (a.probes.size() != b.probes.size() || !std::equal(std::begin(a.probe_start), std::end(a.probe_start), std::begin(b.probe_start))) {
      return false;
    }
    for (std::size_t i = 0; i < a.probes.size(); ++i) {
      const RowProbe &x = a.probes[i], &y = b.probes[i];
      if (x.dbx != y.dbx || x.dby != y.dby || x.dbz != y.dbz || x.len != y.len || x.delta != y.delta ||
          !std::equal(std::begin(x.mask), std::end(x.mask), std::begin(y.mask))) {
        return false;
      }
    }
    return true;
  }

  // Whether t and u (t first in its stream's plain tasks) can run as one paired scan: both scans with short
  // rows, the same rows, of two different time windows that share an index or can (neither shares one
  // yet), on a vector kernel (AVX-512 or AVX2); u the only task of its query for the stream (so that its
  // query's runs keep their order when it runs at t's place), t of another query.
  bool can_pair(const Task& t, const Task& u, std::size_t stream) const {
    if (kernel == ScanKernel::portable || t.kind != Task::Kind::scan || u.kind != Task::Kind::scan || t.c == u.c ||
        t.other == u.other || !t.o->short_rows || !u.o->short_rows || !same_rows(*t.o, *u.o)) {
      return false;
    }
    const bool time_windows = t.other->spec().kind == WindowKind::time && u.other->spec().kind == WindowKind::time;
    const bool shareable = t.other->partner() == u.other || (!t.other->shared() && !u.other->shared());
    const auto of_u = std::count_if(plain_tasks[stream].begin(), plain_tasks[stream].end(), [&](const Task& v) { return v.c == u.c; });
    return time_windows && shareable && of_u == 1;
  }

  // The tasks arrivals run, from plain_tasks: scans that can run as one paired scan are joined (their
  // windows made to share an index: an index stays shared once it is), and every scan's function chosen
  // for its window (of a shared index or not).
  void pair_tasks() {
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> second_of[kStreamTypes];  // per plain task: the plain task paired after it, or kNone
    for (auto& q : queries) q->plan.paired_with.clear();
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      const auto& plain = plain_tasks[s];
      second_of[s].assign(plain.size(), kNone);
      std::vector<bool> taken(plain.size(), false);
      for (std::size_t i = 0; i < plain.size(); ++i) {
        for (std::size_t j = i + 1; j < plain.size() && !taken[i]; ++j) {
          if (taken[j] || !can_pair(plain[i], plain[j], s)) continue;
          if (!plain[i].other->shared()) stores[plain[i].o->other_store]->share_index(*stores[plain[j].o->other_store]);
          second_of[s][i] = j;
          taken[i] = taken[j] = true;
          for (auto [x, y] : {std::pair{&plain[i], &plain[j]}, std::pair{&plain[j], &plain[i]}}) {
            auto& with = x->c->plan.paired_with;
            if (std::find(with.begin(), with.end(), y->c->id) == with.end()) with.push_back(y->c->id);
          }
        }
      }
    }
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      tasks[s].clear();
      partners[s].clear();
      std::vector<Task> plain = plain_tasks[s];
      for (Task& t : plain) {
        if (t.kind == Task::Kind::scan) t.scan = scan_for(t.o->mirrored, t.c->residual_is_distinct_names, t.other->shared(), kernel);
      }
      std::vector<bool> second(plain.size(), false);
      for (std::size_t j : second_of[s]) {
        if (j != kNone) second[j] = true;
      }
      for (std::size_t i = 0; i < plain.size(); ++i) {
        if (second[i]) continue;
        Task t = plain[i];
        if (const std::size_t j = second_of[s][i]; j != kNone) {
          const Task& u = plain[j];
          t.kind = Task::Kind::pair;
          t.partner = static_cast<std::uint32_t>(partners[s].size());
#if SWARMGRID_CEP_X86_SIMD
          t.pair_scan = pair_scan_for(t.o->mirrored, t.c->residual_is_distinct_names, u.o->mirrored, u.c->residual_is_distinct_names, kernel);
#endif
          partners[s].push_back(u);
        }
        tasks[s].push_back(t);
      }
    }
  }

  void compile(CompiledQuery& c) {
    const Query& q = c.query;
    if (q.streams.size() == 1) {
      Orientation o;
      o.arrive = 0;
      o.other_store = c.store[0];
      c.by_stream[static_cast<std::size_t>(q.streams[0].stream)].push_back(o);
      c.plan = {PlanKind::general, 0, "one stream: each arriving event is tested alone", {}};
      return;
    }
    // Two streams: try the spatial shape.
    std::vector<std::int32_t> conjuncts;
    if (q.where >= 0) flatten_and(q, q.where, conjuncts);
    std::int64_t lo[3], hi[3];
    bool bounded[3] = {false, false, false};
    std::vector<std::int32_t> coordinate_only;
    for (std::int32_t conj : conjuncts) {
      if (auto b = bound_of(q, conj)) {
        const int a = b->axis;
        lo[a] = bounded[a] ? std::max(lo[a], b->lo) : b->lo;
        hi[a] = bounded[a] ? std::min(hi[a], b->hi) : b->hi;
        bounded[a] = true;
      }
      if (offset_evaluable(q, conj)) {
        coordinate_only.push_back(conj);
      } else {
        c.residual.push_back(conj);
      }
    }
    const bool spatial = bounded[0] && bounded[1] && bounded[2];
    std::int64_t volume = 1;
    for (int a = 0; a < 3 && spatial; ++a) volume *= std::max<std::int64_t>(0, hi[a] - lo[a] + 1);
    const bool small_box = spatial && volume <= 32768;

    // Orientations: an event of stream s takes every position whose stream is s.
    for (int pos = 0; pos < 2; ++pos) {
      Orientation o;
      o.arrive = pos;
      o.other_store = c.store[1 - pos];
      const auto s = static_cast<std::size_t>(q.streams[static_cast<std::size_t>(pos)].stream);
      o.skip_self = pos == 1 && q.streams[0].stream == q.streams[1].stream;
      c.by_stream[s].push_back(o);
    }
    if (!small_box) {
      c.residual.clear();
      c.plan = {PlanKind::general, 0,
                spatial ? "general: the coordinate box is too large for a spatial probe"
                        : "general: the where clause does not bound the x, y and z differences of the two events",
                {}};
      return;
    }
    // Enumerate d = second - first over the box (first - second in [lo, hi]  =>  d in [-hi, -lo]) and keep
    // the offsets at which every coordinate-only condition holds.
    std::vector<std::array<std::int32_t, 3>> kept;
    Event first{}, second{};
    const Event* tuple[2] = {&first, &second};
    for (std::int64_t dz = -hi[2]; dz <= -lo[2]; ++dz) {
      for (std::int64_t dy = -hi[1]; dy <= -lo[1]; ++dy) {
        for (std::int64_t dx = -hi[0]; dx <= -lo[0]; ++dx) {
          second.x = static_cast<std::int32_t>(dx);
          second.y = static_cast<std::int32_t>(dy);
          second.z = static_cast<std::int32_t>(dz);
          bool ok = true;
          for (std::int32_t conj : coordinate_only) ok = ok && evaluate(q, conj, tuple) != 0;
          if (ok) kept.push_back({static_cast<std::int32_t>(dx), static_cast<std::int32_t>(dy), static_cast<std::int32_t>(dz)});
        }
      }
    }
    for (auto* s : {&stores[c.store[0]], &stores[c.store[1]]}) (*s)->make_spatial();
    const std::int64_t BX = grid.bx, BY = grid.by;
    auto floor_div = [](std::int32_t v) { return v >= 0 ? v / kBlockSide : -((-v + kBlockSide - 1) / kBlockSide); };
    for (auto& list : c.by_stream) {
      for (Orientation& o : list) {
        const int sign = o.arrive == 0 ? 1 : -1;  // arriving second: candidates at -d
        o.probes.clear();
        o.back.clear();
        for (const auto& d : kept) o.back.push_back({-sign * d[0], -sign * d[1], -sign * d[2]});
        // For each position p of the arriving event in its block, the candidate cells p + d, grouped by the
        // block they fall in (a std::map keeps the blocks in memory order, so a probe reads forwards).
        for (std::int32_t lz = 0; lz < kBlockSide; ++lz) {
          for (std::int32_t ly = 0; ly < kBlockSide; ++ly) {
            for (std::int32_t lx = 0; lx < kBlockSide; ++lx) {
              const std::uint32_t p = BlockGrid::cell_in_block(lx, ly, lz);
              std::map<std::array<std::int32_t, 3>, std::uint64_t> by_block;  // (dbz, dby, dbx) -> mask
              for (const auto& d : kept) {
                const std::int32_t cx = lx + sign * d[0], cy = ly + sign * d[1], cz = lz + sign * d[2];
                const std::int32_t dbx = floor_div(cx), dby = floor_div(cy), dbz = floor_div(cz);
                by_block[{dbz, dby, dbx}] |= std::uint64_t{1} << BlockGrid::cell_in_block(
                                                 cx - dbx * kBlockSide, cy - dby * kBlockSide, cz - dbz * kBlockSide);
              }
              o.probe_start[p] = static_cast<std::uint32_t>(o.probes.size());
              // Blocks with the same (dbz, dby) and consecutive dbx form a row (the map's order is the
              // index's memory order).
              for (const auto& [b, mask] : by_block) {
                RowProbe* row = o.probes.size() > o.probe_start[p] ? &o.probes.back() : nullptr;
                if (row && row->dbz == b[0] && row->dby == b[1] && row->dbx + row->len == b[2] && row->len < kRowBlocks) {
                  row->mask[row->len++] = mask;
                } else {
                  o.probes.push_back({b[2], b[1], b[0], 1, b[2] + BX * (b[1] + BY * static_cast<std::int64_t>(b[0])), {mask}, {}});
                }
              }
            }
          }
        }
        o.probe_start[kBlockSide * kBlockSide * kBlockSide] = static_cast<std::uint32_t>(o.probes.size());
        for (int a = 0; a < 3; ++a) {
          o.reach_lo[a] = std::numeric_limits<std::int32_t>::max();
          o.reach_hi[a] = std::numeric_limits<std::int32_t>::min();
        }
        o.short_rows = std::all_of(o.probes.begin(), o.probes.end(), [](const RowProbe& row) { return row.len <= 2; });
        for (RowProbe& row : o.probes) {
          for (int m = 1; m < kRowBlocks; ++m) row.upto[m - 1] = static_cast<std::uint8_t>(std::min(m, row.len));
          // run_tick's rebuild in steps: the farthest row (y) and plane (z) any probe reads from its arrival's block.
          halo = std::max({halo, row.dby, -row.dby});
          reach_planes = std::max({reach_planes, row.dbz, -row.dbz});
          const std::int32_t first_block[3] = {row.dbx, row.dby, row.dbz};
          const std::int32_t last_block[3] = {row.dbx + row.len - 1, row.dby, row.dbz};
          for (int a = 0; a < 3; ++a) {
            o.reach_lo[a] = std::min(o.reach_lo[a], first_block[a]);
            o.reach_hi[a] = std::max(o.reach_hi[a], last_block[a]);
          }
        }
      }
    }
    if (c.residual.size() == 1) {
      const ExprNode& n = q.node(c.residual[0]);
      if (n.kind == ExprKind::not_equal) {
        const ExprNode& l = q.node(n.a);
        const ExprNode& r = q.node(n.b);
        c.residual_is_distinct_names = l.kind == ExprKind::property && r.kind == ExprKind::property &&
                                       l.property == Property::name && r.property == Property::name && l.alias != r.alias;
      }
    }
    // Symmetric self-join over one shared window: probe once, emit both orientations.
    bool symmetric = c.store[0] == c.store[1] && (c.residual.empty() || c.residual_is_distinct_names);
    if (symmetric) {
      std::vector<std::array<std::int32_t, 3>> sorted = kept, negated;
      for (const auto& d : kept) negated.push_back({-d[0], -d[1], -d[2]});
      std::sort(sorted.begin(), sorted.end());
      std::sort(negated.begin(), negated.end());
      symmetric = sorted == negated;
    }
    if (symmetric) {
      auto& list = c.by_stream[static_cast<std::size_t>(q.streams[0].stream)];
      list.resize(1);
      list[0].mirrored = true;
    }
    c.plan = {PlanKind::spatial, kept.size(),
              "spatial: " + std::to_string(kept.size()) + " cell offsets probed per arriving event" +
                  (symmetric ? " (symmetric self-join: one probe for both orientations), " : ", ") +
                  std::to_string(c.residual.size()) + " condition(s) checked per candidate",
              {}};
  }

  void run_tick(Tick t, std::span<const Event> incoming) {
    if (last_tick && t <= *last_tick) {
      throw std::invalid_argument("CEP stage: tick " + std::to_string(t) + " after tick " + std::to_string(*last_tick) +
                                  " (ticks must increase)");
    }
    last_tick = t;
    Stopwatch watch;
    counters.drained += incoming.size();
    admit(t, incoming);
    watch.lap(phases.admit_ns);
    order();
    watch.lap(phases.order_ns);
    for (std::size_t s = 0; s < stores.size(); ++s) stores[s]->expire(t);
    // Reserve room for this tick's arrivals so that no slot moves while matches point into the windows.
    for (auto& store : stores) store->reserve(stream_count[static_cast<std::size_t>(store->stream())]);
    for (auto& q : queries) {
      q->batch.clear();
      q->delivered = false;
    }
    tick_now = t;
    sink_in_match_ns = 0;
    // Every arrival enters its stores in processing order, then the indexes are rebuilt, then each arrival
    // is matched against what arrived before it (its horizon; see the spatial index's comment).
    for (const Event& e : ordered) {
      for (std::size_t store : stores_by_stream[static_cast<std::size_t>(e.type)]) stores[store]->insert(e);
    }
    watch.lap(phases.insert_ns);
    // THE INDEXES ARE REBUILT WHILE THE ARRIVALS ARE MATCHED (WindowStore::begin_rebuild), slab by slab
    // (Slabs: a band's rows in one plane, and the next band's first `halo` rows): before an arrival in band
    // k and plane z is matched, every index is merged for the slabs [0, u) with u > k * bz + z +
    // reach_planes (clipped to the band's last plane), so the rows of its probes are the new index's: its
    // band's through the planes it reads, every earlier band's whole. Arrivals come in the processing
    // order (order(): band, plane, row, block), so u only grows. A step merges at least rebuild_chunk
    // blocks beyond the slab needed (whole slabs). A row's entries are then read a little after the merge
    // wrote them, while they are still in the core's cache. rebuild_chunk = 0: each index merged whole
    // before any arrival is matched. The cell filters (cover.update) read the rings, not the indexes.
    const Slabs slabs{&bands, halo};
    rebuilding.clear();
    for (auto& store : stores) {
      if (store->begin_rebuild(copy_kernel_for(kernel), slabs)) rebuilding.push_back(store.get());
    }
    if (config.rebuild_chunk == 0) {
      for (WindowStore* store : rebuilding) store->finish_rebuild();
      rebuilding.clear();
    }
    FinishRebuilds finish{rebuilding};  // whatever happens below, the indexes end the tick whole
    for (auto& q : queries) {
      if (q->plan.kind != PlanKind::spatial) continue;
      for (auto& list : q->by_stream) {
        for (Orientation& o : list) o.cover.update(*stores[o.other_store], grid, o.back);
      }
    }
    const std::uint64_t all_slabs = slabs.count();
    // Slabs beyond the one needed that a step also merges: rebuild_chunk blocks, in whole slabs.
    const std::uint64_t slab_blocks = static_cast<std::uint64_t>(bands.rows) * static_cast<std::uint64_t>(grid.bx);
    const std::uint64_t ahead = config.rebuild_chunk > slab_blocks ? (config.rebuild_chunk + slab_blocks - 1) / slab_blocks - 1 : 0;
    std::uint64_t upto = 0;  // every rebuilding index is merged for slabs [0, upto)
    auto rebuild_upto = [&](std::uint64_t u) {
      for (WindowStore* store : rebuilding) store->rebuild_upto(u);
      upto = u;
    };
    if (rebuilding.empty()) upto = all_slabs;
    watch.lap(phases.index_ns);
    begin_matching();
    const std::size_t arrivals = ordered.size();
    const std::int32_t last_plane = grid.bz - 1;
    std::size_t arrived[kStreamTypes] = {0, 0, 0};  // per stream: the arrival's place in its stream's order
    for (std::size_t i = 0; i < arrivals; ++i) {
      const Event& e = ordered[i];
      const BlockPos pos = grid.position(e);
      // The slabs this arrival's probes read: through its band's plane z + reach_planes.
      const std::uint64_t need = bands.slab(pos.b[1], std::min(last_plane, pos.b[2] + reach_planes)) + 1;
      if (need > upto) [[unlikely]] {
        watch.lap(phases.match_ns);
        rebuild_upto(std::min(all_slabs, need + ahead));
        watch.lap(phases.index_ns);
      }
      assert(std::all_of(rebuilding.begin(), rebuilding.end(), [&](const WindowStore* store) {
        return store->rebuilt_upto() >= need;  // begin_rebuild's INVARIANT
      }));
      arrive(e, pos, arrived[static_cast<std::size_t>(e.type)]++);
    }
    watch.lap(phases.match_ns);
    for (WindowStore* store : rebuilding) store->finish_rebuild();
    watch.lap(phases.index_ns);
    phases.match_ns -= sink_in_match_ns;
    phases.sink_ns += sink_in_match_ns;
    for (auto& q : queries) deliver(*q, true);
    watch.lap(phases.sink_ns);
  }

  // Hands q's buffered matches of this tick to its sink (last: the tick's final call) and empties the buffer.
  void deliver(CompiledQuery& q, bool last) {
    counters.matches += q.batch.size();
    if (q.sink) q.sink(MatchBatch(q.query, tick_now, q.batch.view(), !q.delivered, last));
    q.delivered = true;
    q.batch.clear();
  }

  // While matching: a query holding sink_batch matches or more hands them over (timed apart from matching).
  void deliver_if_full(CompiledQuery& q) {
    if (config.sink_batch == 0 || q.batch.size() < config.sink_batch) return;
    const auto begin = std::chrono::steady_clock::now();
    deliver(q, false);
    sink_in_match_ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - begin).count();
  }

  void admit(Tick t, std::span<const Event> incoming) {
    admitted.clear();
    for (std::size_t s = 0; s < kStreamTypes; ++s) stream_count[s] = 0;
    // Early events held from earlier ticks whose tick has come.
    std::vector<Event> still_pending;
    bool held_back_before = false;  // true while re-considering events held from an earlier tick
    auto consider = [&](const Event& e) __attribute__((always_inline)) {  // inlined in both loops: a call per event cost ~23 instructions
      if (e.tick < t) {
        ++counters.late;
        return;
      }
      if (e.tick > t) {
        if (still_pending.size() + 1 > config.queue_capacity) {
          ++counters.early_dropped;
        } else {
          if (!held_back_before) ++counters.early;
          still_pending.push_back(e);
        }
        return;
      }
      if (!config.zone.contains(e.x, e.y, e.z)) {
        ++counters.out_of_range;
        return;
      }
      auto& seen = last_seen[static_cast<std::size_t>(e.type)];
      if (e.name >= seen.size()) seen.resize(std::max<std::size_t>(e.name + 1, seen.size() * 2), 0);
      Tick& mark = seen[e.name];
      // A static obstacle is reported once, ever; the others once per tick.
      const bool duplicate = e.type == StreamType::SObsEvent ? mark != 0 : mark == t + 1;
      if (duplicate) {
        ++counters.duplicates;
        return;
      }
      mark = t + 1;
      ++counters.admitted;
      ++stream_count[static_cast<std::size_t>(e.type)];
      admitted.push_back(e);
    };
    std::vector<Event> held;
    held.swap(pending);
    held_back_before = true;
    for (const Event& e : held) consider(e);
    held_back_before = false;
    for (const Event& e : incoming) consider(e);
    pending.swap(still_pending);
    counters.held = pending.size();
  }

  // order()'s last pass: each (block, stream) group of `ordered`, already in block and stream order, by
  // cell, then name. order_keys[i] is ordered[i]'s group and cell (order_key_of), written by the pass that
  // put the event there, so that this pass does not work out an event's block again.
  void in_cell_and_name_order() {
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
  std::uint64_t order_key_of(const Event& e, std::uint64_t rank) const noexcept {
    return (rank * kStreamTypes + static_cast<std::uint64_t>(stream_order(e.type))) << 6 | grid.cell_of(e);
  }

  // An event's block's place in the processing order (Bands).
  std::uint64_t rank_of(const Event& e) const noexcept {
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
  void order() {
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

  // Where the event being matched (the k-th arrival of its stream this tick) stands in store s: the store's
  // events with seq below this arrived before it or are it.
  std::uint64_t horizon(const WindowStore& s, StreamType mine, std::size_t k) const noexcept {
    if (s.stream() == mine) return s.tick_first() + k + 1;
    return stream_order(s.stream()) < stream_order(mine) ? s.head() : s.tick_first();
  }

  // Each task's per-tick constants (Task::me_first ..), for the tick whose arrivals are now in the stores.
  void begin_matching() {
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      const auto mine = static_cast<StreamType>(s);
      for (auto* list : {&tasks[s], &partners[s]}) {
        for (Task& t : *list) {
          t.me_first = t.mine->tick_first();
          t.self_first = t.other->tick_first();
          t.horizon_first = horizon(*t.other, mine, 0);
        }
      }
    }
  }

  // e: read in order from `ordered`, not from its copy in a ring (written a whole tick's inserts ago, and
  // only its address is needed below); pos: its place in the grid.
  void arrive(const Event& e, const BlockPos& pos, std::size_t k) {
    const auto s = static_cast<std::size_t>(e.type);
    // A scan task's arguments for this arrival.
    // rows: the probe's rows are looked up (not for a paired scan's second probe, which reads the first's).
    auto args_of = [&](const Task& t, bool interior, bool rows = true) {
      const Orientation& o = *t.o;
      // My own copy in the other window, if that window is over my stream (a self-join): the candidate
      // that is this very event.
      const std::uint64_t my_seq = t.self ? t.self_first + k : kNotInStore;
      const RowProbe *first = nullptr, *last = nullptr;
      if (rows) {
        first = o.probes.data() + o.probe_start[pos.cell];
        last = o.probes.data() + o.probe_start[pos.cell + 1];
      }
      return ScanArgs{&t.c->batch, &o, &t.mine->event(t.me_first + k), e.name, my_seq, t.horizon_first + (t.self ? k : 0), t.other,
                      first, last, &pos, interior};
    };
    auto scan = [&](const Task& t) {
      if (t.o->cover.active() && !t.o->cover.may_find(pos)) return;  // nothing within reach
      t.scan(args_of(t, t.interior_at(pos)));
    };
    for (const Task& t : tasks[s]) {
      CompiledQuery& c = *t.c;
      const Orientation& o = *t.o;
      switch (t.kind) {
        case Task::Kind::scan: scan(t); break;
        case Task::Kind::pair: {
          const Task& u = partners[s][t.partner];
          if (t.interior_at(pos) && !o.cover.active() && !u.o->cover.active()) {
            t.pair_scan(args_of(t, true), args_of(u, true, false));
          } else {
            scan(t);
            scan(u);
          }
          if (u.last_of_query) deliver_if_full(*u.c);
          break;
        }
        case Task::Kind::residual: {
          if (o.cover.active() && !o.cover.may_find(pos)) break;
          const ScanArgs a = args_of(t, false);
          probe_spatial(c, o, *t.other, *a.me, pos, a.my_seq, a.horizon);
          break;
        }
        case Task::Kind::general: {
          const ScanArgs a = args_of(t, false);
          probe_general(c, o, *t.other, *a.me, a.my_seq, a.horizon);
          break;
        }
        case Task::Kind::one_stream: {
          const Event& me = t.mine->event(t.me_first + k);
          const Event* tuple[2] = {&me, nullptr};
          if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) {
            c.batch.open(1);
            c.batch.close(&me, nullptr, 0, MatchBuffer::Run::kFirst, 1, 1, 0);
          }
          break;
        }
      }
      if (t.last_of_query) deliver_if_full(c);
    }
  }

  // One candidate found by a probe (general residual conditions): keeps its seq in the probe's run
  // (found_seqs, found_matches) if the conditions hold.
  void consider(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other, std::uint64_t seq,
                NameId name, bool itself) {
    if (o.skip_self && itself) return;
    const Event* found = &other.event(seq);
    if (c.residual_is_distinct_names) {
      if (name == me.name) return;
    } else if (!c.residual.empty()) {
      const Event* tuple[2] = {o.arrive == 0 ? &me : found, o.arrive == 0 ? found : &me};
      for (std::int32_t r : c.residual) {
        if (evaluate(c.query, r, tuple) == 0) return;
      }
    }
    found_seqs.push_back(static_cast<std::uint32_t>(seq));
    found_matches += o.mirrored && !itself ? 2 : 1;
  }

  // Writes the probe's run from found_seqs (the general and the residual paths).
  void close_found(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other) {
    std::uint32_t* const out = c.batch.open(found_seqs.size());
    std::copy(found_seqs.begin(), found_seqs.end(), out);
    c.batch.close(&me, other.events_data(), other.mask(), o.run_flags(), found_seqs.size(), found_matches, other.tick_first());
    found_seqs.clear();
    found_matches = 0;
  }

  // A spatial probe with conditions beyond the scan's (a unique window, or residual conditions other than
  // distinct names): each candidate in the rows is considered one by one.
  void probe_spatial(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, const BlockPos& pos,
                     std::uint64_t my_seq, std::uint64_t horizon) {
    const RowProbe* first = o.probes.data() + o.probe_start[pos.cell];
    const RowProbe* last = o.probes.data() + o.probe_start[pos.cell + 1];
    const IndexColumns& all = other.entries();
    const std::uint32_t* const start = other.block_start();
    RowRun run;
    for (const RowProbe* probe = first; probe != last; ++probe) {
      if (!row_run(*probe, pos, grid, start, run)) continue;
      for (std::size_t i = run.first; i < run.end; ++i) {
        const BlockEntry cand = all.get(i);
        const unsigned in_row = static_cast<unsigned>(i >= run.split[0]) + static_cast<unsigned>(i >= run.split[1]) +
                                static_cast<unsigned>(i >= run.split[2]);
        // The cell's bits 6-7: the entry's window in a shared index (share_index).
        if ((cand.cell >> 6) != other.tag() || !((run.mask[in_row] >> (cand.cell & 63)) & 1u)) continue;
        const std::uint64_t seq = other.seq_of(cand.seq);
        if (seq >= horizon) continue;
        if (other.unique() && other.replaced_by(seq) < horizon) continue;  // replaced before I arrived
        consider(c, o, me, other, seq, cand.name, seq == my_seq);
      }
    }
    close_found(c, o, me, other);
  }

  void probe_general(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, std::uint64_t my_seq,
                     std::uint64_t horizon) {
    for (std::uint64_t s = other.tail(); s < horizon; ++s) {
      if (other.unique() && other.replaced_by(s) < horizon) continue;  // replaced before I arrived
      if (o.skip_self && s == my_seq) continue;
      const Event* tuple[2] = {o.arrive == 0 ? &me : &other.event(s), o.arrive == 0 ? &other.event(s) : &me};
      if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) {
        found_seqs.push_back(static_cast<std::uint32_t>(s));
        ++found_matches;
      }
    }
    close_found(c, o, me, other);
  }
};

CepStage::CepStage(const StageConfig& config) : impl_(std::make_unique<Impl>(config)) {}
CepStage::~CepStage() = default;
QueryId CepStage::add_query(Query q, Sink sink) { return impl_->add(std::move(q), std::move(sink)); }
const QueryPlan& CepStage::plan(QueryId id) const { return impl_->queries.at(id)->plan; }
const Query& CepStage::query(QueryId id) const { return impl_->queries.at(id)->query; }
EventQueue& CepStage::queue() noexcept { return impl_->queue; }

void CepStage::process_tick(Tick t) {
  Stopwatch watch;
  impl_->drained.clear();
  impl_->queue.drain(impl_->drained);
  watch.lap(impl_->phases.drain_ns);
  impl_->run_tick(t, impl_->drained);
}

void CepStage::process_tick(Tick t, std::span<const Event> events) { impl_->run_tick(t, events); }

const StageCounters& CepStage::counters() const noexcept { return impl_->counters; }
const StagePhaseTimes& CepStage::phase_times() const noexcept { return impl_->phases; }

ScanKernel CepStage::scan_kernel() const noexcept { return impl_->kernel; }

std::size_t CepStage::window_events() const noexcept {
  std::size_t n = 0;
  for (const auto& s : impl_->stores) n += s->live();
  return n;
}

}  // namespace swarmgrid::cep
