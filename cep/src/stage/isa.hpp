// The instruction sets the stage's kernels are compiled for: SWARMGRID_CEP_X86_SIMD (1 when the AVX2 and
// AVX-512 kernels are built: x86-64 with GCC or Clang, unless SWARMGRID_CEP_NO_SIMD), and the target strings
// of the functions that use them (SWARMGRID_AVX2, SWARMGRID_AVX512). Which kernel runs is chosen at run time
// (scan_dispatch.cpp: scan_kernel_supported, resolve).
#pragma once

// SWARMGRID_CEP_NO_SIMD: the portable kernel only, as on a CPU other than x86-64 (cep/CMakeLists.txt compiles the
// stage so too, so that the build without the vector kernels is checked on every build).
#if !defined(SWARMGRID_CEP_NO_SIMD) && defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SWARMGRID_CEP_X86_SIMD 1
#include <immintrin.h>
#if defined(SWARMGRID_CEP_EMULATE_AVX512)
// A test build whose avx512 kernels run on AVX2 through emulated intrinsics (avx512_emulation.hpp): the
// kernels' code is compiled for what the whole file is compiled for.
#include "avx512_emulation.hpp"  // cep/src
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

// GCC 12's AVX-512 headers build their "undefined" registers as `__m512i __Y = __Y;`, which -Wuninitialized
// reports wherever they are inlined (a false positive of GCC 12): the files of vector kernels silence it
// from SWARMGRID_CEP_SIMD_WARNINGS_OFF to SWARMGRID_CEP_SIMD_WARNINGS_ON (nothing without the kernels).
#if SWARMGRID_CEP_X86_SIMD && defined(__clang__)
#define SWARMGRID_CEP_SIMD_WARNINGS_OFF  // clang's headers need nothing silenced
#define SWARMGRID_CEP_SIMD_WARNINGS_ON
#elif SWARMGRID_CEP_X86_SIMD
#define SWARMGRID_CEP_SIMD_WARNINGS_OFF                                 \
  _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wuninitialized\"") \
      _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#define SWARMGRID_CEP_SIMD_WARNINGS_ON _Pragma("GCC diagnostic pop")
#else
#define SWARMGRID_CEP_SIMD_WARNINGS_OFF
#define SWARMGRID_CEP_SIMD_WARNINGS_ON
#endif
