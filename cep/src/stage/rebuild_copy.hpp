// The rebuild's copy kernels (WindowStore::merge_slabs): the survivors of a block copied 16 at a time
// (AVX-512 compress) or 8 (AVX2 permutes), and the untested copy of a block's live suffix.
#pragma once

#include "stage/lanes.hpp"
#include "stage/isa.hpp"
#include "stage/window_index.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>

SWARMGRID_CEP_SIMD_WARNINGS_OFF  // to the end of this file (isa.hpp)

namespace swarmgrid::cep::internal {

// The rebuild's copy of the survivors (WindowStore::merge_slabs): one at a time, or the AVX2 or AVX-512
// vector copy (keep_live_avx2, keep_live_avx512), as the stage's scan kernel (the CPU has it).
enum class CopyKernel : std::uint8_t { scalar, avx2, avx512 };
constexpr CopyKernel copy_kernel_for(ScanKernel k) noexcept {
  return k == ScanKernel::avx512 ? CopyKernel::avx512 : k == ScanKernel::avx2 ? CopyKernel::avx2 : CopyKernel::scalar;
}

#if SWARMGRID_CEP_X86_SIMD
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
    // block's size, a branch mispredicted about once in three blocks at the paper's density (docs/cep-speed.md).
    // Almost every block holds at most 48 survivors there; the others take the loop.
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
#endif

}  // namespace swarmgrid::cep::internal

SWARMGRID_CEP_SIMD_WARNINGS_ON
