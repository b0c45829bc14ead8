// The AVX2 scan kernel: a row's hits 8 entries a step, the short rows 32 a vector, the paired scan's step,
// and the filter 8 hits a step.
#pragma once

#include "stage/lanes.hpp"
#include "stage/isa.hpp"
#include "stage/probe_args.hpp"
#include "stage/row_run.hpp"
#include "stage/short_rows.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

SWARMGRID_CEP_SIMD_WARNINGS_OFF  // to the end of this file (isa.hpp)

namespace swarmgrid::cep::internal {

#if SWARMGRID_CEP_X86_SIMD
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
// run is dense enough (docs/cep-speed.md).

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
// clusters of 5), so the fixed steps were mostly wasted and slower than this loop, and the others no
// faster (docs/cep-speed.md).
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
    // Listing 1's drone window, ~3.6 hits a row; the second the birds', ~1.9) that is faster than both
    // loops, and both without a branch slower than both loops (docs/cep-speed.md).
    n[0] = compress_hits_avx2<kGroups>(m1, seq + at, hits[0], n[0]);
    n[1] = append_hits_avx2(m2, seq + at, hits[1], n[1]);
  }
};

// The same with AVX2, 8 hits a step: the seq - tail < visible test unsigned (both sides biased by 2^31 for
// the signed compare AVX2 has; an entry expired at this tick's start is below the tail and must fail it),
// the kept seqs moved to the low lanes by a permute whose indices come from the step's keep mask
// (kLanePositions) and stored whole at the write cursor (never past the step's own 8: safe in place).
// Reads and writes up to 7 seqs past n (the run's slack).
inline __attribute__((target(SWARMGRID_AVX2))) Kept filter_avx2(const FilterArgs& f, std::uint32_t* list, std::size_t n) noexcept {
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

}  // namespace swarmgrid::cep::internal

SWARMGRID_CEP_SIMD_WARNINGS_ON
