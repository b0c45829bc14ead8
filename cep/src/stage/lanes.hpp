// The lane tables and AVX2 lane helpers that the rebuild's copy and the scan kernels share: a cell's bit and
// byte in a block's mask (kBitOf, kByteOf), the lanes themselves (kLaneBytes), a mask's lanes moved to the
// front (kLanePositions), the first k lanes, and the unsigned compare AVX2 lacks.
#pragma once

#include "stage/isa.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace swarmgrid::cep::internal {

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

#if SWARMGRID_CEP_X86_SIMD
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
#endif

}  // namespace swarmgrid::cep::internal
