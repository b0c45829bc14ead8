// The AVX-512 intrinsics the stage's avx512 kernels use, emulated, for a test build that runs those kernels on
// a CPU without AVX-512 (SWARMGRID_CEP_EMULATE_AVX512: cep/CMakeLists.txt's swarmgrid_cep_avx512_emulated and
// the cep_avx512_emulated_test that links it). CI may run on a machine with AVX2 only, where the avx512
// kernels (the fastest, docs/cep-speed.md) would otherwise not run: this build lets the differential and
// golden suites check them on every run, whatever the machine. It is compiled with -mavx2 -mbmi -mbmi2 -mpopcnt for the whole file and has nothing to do with
// the library users link, which keeps the real kernels.
//
// SIMDe (Debian's libsimde-dev, header-only) supplies the 512-bit type and most of the intrinsics; the ones
// its version 0.7.4 lacks are written below, each from the pseudo-code of Intel's Intrinsics Guide, one lane
// at a time (what matters here is that they are obviously right, not fast). The stage's code keeps its
// intrinsics' names: the macros at the end map them onto these. Include this after <immintrin.h>.
#pragma once

#if !defined(__AVX2__) || !defined(__BMI2__)
#error "the AVX-512 emulation is compiled with -mavx2 -mbmi -mbmi2 -mpopcnt (cep/CMakeLists.txt)"
#endif

#include <simde/x86/avx512.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace swarmgrid::cep::emulated {

using m512i = simde__m512i;

// A vector's lanes as an array (memcpy to and from the vector's bytes: no aliasing question, and no vector
// type as a template argument, whose alignment attributes a template would drop).
template <class Lane, std::size_t kLanes>
struct Lanes {
  Lane v[kLanes];
  static Lanes of(const void* vector) noexcept {
    Lanes l;
    std::memcpy(l.v, vector, sizeof(l.v));
    return l;
  }
  void to(void* vector) const noexcept { std::memcpy(vector, v, sizeof(v)); }
};

inline bool bit(std::uint64_t k, std::size_t i) noexcept { return ((k >> i) & 1u) != 0; }

// dst: the lanes of `a` whose bit of k is set, packed to the low end in order; the rest zero (maskz_compress).
template <class Lane, std::size_t kLanes>
inline void maskz_compress(std::uint64_t k, const void* a, void* dst) noexcept {
  const auto in = Lanes<Lane, kLanes>::of(a);
  Lanes<Lane, kLanes> out{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < kLanes; ++i) {
    if (bit(k, i)) out.v[n++] = in.v[i];
  }
  out.to(dst);
}

// The lanes of `a` whose bit of k is set stored at p (lane i at p + i lanes); the memory under the others
// is not touched.
template <class Lane, std::size_t kLanes>
inline void mask_storeu(void* p, std::uint64_t k, const void* a) noexcept {
  const auto in = Lanes<Lane, kLanes>::of(a);
  auto* out = static_cast<unsigned char*>(p);
  for (std::size_t i = 0; i < kLanes; ++i) {
    if (bit(k, i)) std::memcpy(out + i * sizeof(Lane), &in.v[i], sizeof(Lane));
  }
}

// Bit i: pred(lane i of a, lane i of b), for the lanes whose bit of k is set.
template <class Lane, std::size_t kLanes, class Pred>
inline std::uint64_t mask_compare(std::uint64_t k, const void* a, const void* b, Pred pred) noexcept {
  const auto x = Lanes<Lane, kLanes>::of(a);
  const auto y = Lanes<Lane, kLanes>::of(b);
  std::uint64_t r = 0;
  for (std::size_t i = 0; i < kLanes; ++i) {
    if (bit(k, i) && pred(x.v[i], y.v[i])) r |= std::uint64_t{1} << i;
  }
  return r;
}

inline constexpr std::uint64_t kAll = ~std::uint64_t{0};

inline m512i mm512_maskz_compress_epi8(std::uint64_t k, m512i a) noexcept {
  m512i r;
  maskz_compress<std::uint8_t, 64>(k, &a, &r);
  return r;
}
inline __m128i mm_maskz_compress_epi8(std::uint16_t k, __m128i a) noexcept {
  __m128i r;
  maskz_compress<std::uint8_t, 16>(k, &a, &r);
  return r;
}
inline __m256i mm256_maskz_compress_epi16(std::uint16_t k, __m256i a) noexcept {
  __m256i r;
  maskz_compress<std::uint16_t, 16>(k, &a, &r);
  return r;
}

inline void mm512_mask_storeu_epi32(void* p, std::uint16_t k, m512i a) noexcept { mask_storeu<std::uint32_t, 16>(p, k, &a); }
inline void mm_mask_storeu_epi8(void* p, std::uint16_t k, __m128i a) noexcept { mask_storeu<std::uint8_t, 16>(p, k, &a); }
inline void mm256_mask_storeu_epi16(void* p, std::uint16_t k, __m256i a) noexcept { mask_storeu<std::uint16_t, 16>(p, k, &a); }

inline std::uint16_t mm512_cmpneq_epi32_mask(m512i a, m512i b) noexcept {
  return static_cast<std::uint16_t>(mask_compare<std::int32_t, 16>(kAll, &a, &b, [](std::int32_t x, std::int32_t y) { return x != y; }));
}
inline std::uint32_t mm512_cmpneq_epi16_mask(m512i a, m512i b) noexcept {
  return static_cast<std::uint32_t>(mask_compare<std::int16_t, 32>(kAll, &a, &b, [](std::int16_t x, std::int16_t y) { return x != y; }));
}
inline std::uint16_t mm512_mask_cmplt_epu32_mask(std::uint16_t k, m512i a, m512i b) noexcept {
  return static_cast<std::uint16_t>(mask_compare<std::uint32_t, 16>(k, &a, &b, [](std::uint32_t x, std::uint32_t y) { return x < y; }));
}
// test: the lanes whose a AND b is not zero; testn: those whose a AND b is zero.
inline std::uint64_t mm512_mask_testn_epi8_mask(std::uint64_t k, m512i a, m512i b) noexcept {
  return mask_compare<std::uint8_t, 64>(k, &a, &b, [](std::uint8_t x, std::uint8_t y) { return (x & y) == 0; });
}
inline std::uint16_t mm_test_epi8_mask(__m128i a, __m128i b) noexcept {
  return static_cast<std::uint16_t>(mask_compare<std::uint8_t, 16>(kAll, &a, &b, [](std::uint8_t x, std::uint8_t y) { return (x & y) != 0; }));
}

// 16 bytes zero-extended to 16 dwords.
inline m512i mm512_cvtepu8_epi32(__m128i a) noexcept {
  const auto in = Lanes<std::uint8_t, 16>::of(&a);
  Lanes<std::uint32_t, 16> out{};
  for (std::size_t i = 0; i < 16; ++i) out.v[i] = in.v[i];
  m512i r;
  out.to(&r);
  return r;
}
// The low 256 bits a, the high 256 zero.
inline m512i mm512_zextsi256_si512(__m256i a) noexcept {
  Lanes<std::uint8_t, 64> out{};
  std::memcpy(out.v, &a, sizeof(a));
  m512i r;
  out.to(&r);
  return r;
}

// kunpackw: dst[15:0] = b[15:0], dst[31:16] = a[15:0]; kunpackd: dst[31:0] = b[31:0], dst[63:32] = a[31:0].
inline std::uint32_t mm512_kunpackw(std::uint32_t a, std::uint32_t b) noexcept { return (a & 0xFFFFu) << 16 | (b & 0xFFFFu); }
inline std::uint64_t mm512_kunpackd(std::uint64_t a, std::uint64_t b) noexcept { return (a & 0xFFFFFFFFu) << 32 | (b & 0xFFFFFFFFu); }
inline std::uint64_t kand_mask64(std::uint64_t a, std::uint64_t b) noexcept { return a & b; }
inline std::uint64_t kor_mask64(std::uint64_t a, std::uint64_t b) noexcept { return a | b; }
inline std::uint64_t knot_mask64(std::uint64_t a) noexcept { return ~a; }
inline std::uint64_t kandn_mask64(std::uint64_t a, std::uint64_t b) noexcept { return ~a & b; }

}  // namespace swarmgrid::cep::emulated

// The stage's intrinsics' names, onto SIMDe's and the ones above.
#define __m512i simde__m512i
#define _mm512_loadu_si512 simde_mm512_loadu_si512
#define _mm512_load_si512 simde_mm512_load_si512
#define _mm512_storeu_si512 simde_mm512_storeu_si512
#define _mm512_set1_epi8 simde_mm512_set1_epi8
#define _mm512_set1_epi16 simde_mm512_set1_epi16
#define _mm512_set1_epi32 simde_mm512_set1_epi32
#define _mm512_xor_si512 simde_mm512_xor_si512
#define _mm512_sub_epi32 simde_mm512_sub_epi32
#define _mm512_mask_add_epi8 simde_mm512_mask_add_epi8
#define _mm512_permutexvar_epi8 simde_mm512_permutexvar_epi8
#define _mm512_permutex2var_epi32 simde_mm512_permutex2var_epi32
#define _mm512_maskz_compress_epi32 simde_mm512_maskz_compress_epi32
#define _mm512_mask_blend_epi32 simde_mm512_mask_blend_epi32
#define _mm512_extracti32x4_epi32 simde_mm512_extracti32x4_epi32
#define _mm512_castsi512_si128 simde_mm512_castsi512_si128
#define _mm512_castsi128_si512 simde_mm512_castsi128_si512
#define _mm512_test_epi8_mask simde_mm512_test_epi8_mask
#define _mm512_mask_test_epi8_mask simde_mm512_mask_test_epi8_mask
#define _mm512_test_epi32_mask simde_mm512_test_epi32_mask
#define _mm512_mask_cmpeq_epi32_mask simde_mm512_mask_cmpeq_epi32_mask
#define _mm512_maskz_compress_epi8 swarmgrid::cep::emulated::mm512_maskz_compress_epi8
#define _mm_maskz_compress_epi8 swarmgrid::cep::emulated::mm_maskz_compress_epi8
#define _mm256_maskz_compress_epi16 swarmgrid::cep::emulated::mm256_maskz_compress_epi16
#define _mm512_mask_storeu_epi32 swarmgrid::cep::emulated::mm512_mask_storeu_epi32
#define _mm_mask_storeu_epi8 swarmgrid::cep::emulated::mm_mask_storeu_epi8
#define _mm256_mask_storeu_epi16 swarmgrid::cep::emulated::mm256_mask_storeu_epi16
#define _mm512_cmpneq_epi32_mask swarmgrid::cep::emulated::mm512_cmpneq_epi32_mask
#define _mm512_cmpneq_epi16_mask swarmgrid::cep::emulated::mm512_cmpneq_epi16_mask
#define _mm512_mask_cmplt_epu32_mask swarmgrid::cep::emulated::mm512_mask_cmplt_epu32_mask
#define _mm512_mask_testn_epi8_mask swarmgrid::cep::emulated::mm512_mask_testn_epi8_mask
#define _mm_test_epi8_mask swarmgrid::cep::emulated::mm_test_epi8_mask
#define _mm512_cvtepu8_epi32 swarmgrid::cep::emulated::mm512_cvtepu8_epi32
#define _mm512_zextsi256_si512 swarmgrid::cep::emulated::mm512_zextsi256_si512
#define _mm512_kunpackw swarmgrid::cep::emulated::mm512_kunpackw
#define _mm512_kunpackd swarmgrid::cep::emulated::mm512_kunpackd
#define _kand_mask64 swarmgrid::cep::emulated::kand_mask64
#define _kor_mask64 swarmgrid::cep::emulated::kor_mask64
#define _knot_mask64 swarmgrid::cep::emulated::knot_mask64
#define _kandn_mask64 swarmgrid::cep::emulated::kandn_mask64
