// The AVX-512 scan kernel (F, BW, VL, VBMI, VBMI2): a row's hits 64 entries a step, the short rows, the
// paired scan's step, and the filter 16 hits a step.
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

// A paired scan's hits of a short row's step (scan.hpp: the paired scan): the row's entries of the host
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

// The same, 16 hits a step: the tests as vector compares, the kept seqs compressed in a register and stored
// whole (to the write cursor, never past the step's own 16: safe in place). Reads and writes up to 15 seqs
// past n (the run's slack).
inline __attribute__((target(SWARMGRID_AVX512))) Kept filter_avx512(const FilterArgs& f, std::uint32_t* list, std::size_t n) noexcept {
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
#endif

}  // namespace swarmgrid::cep::internal

SWARMGRID_CEP_SIMD_WARNINGS_ON
