// The scan kernels' dispatch (scan_dispatch.hpp): every kernel's scans instantiated (scan.hpp), the one an
// orientation runs chosen by its shape, and the kernels this CPU and build can run.
#include "stage/scan_dispatch.hpp"

#include <stdexcept>
#include <string>

#include "stage/scan.hpp"

namespace swarmgrid::cep {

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

namespace internal {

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

}  // namespace internal
}  // namespace swarmgrid::cep
