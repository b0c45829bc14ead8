// The choice of a probe's scan function for an orientation and the stage's kernel (scan_dispatch.cpp, where
// every kernel's scans are instantiated), and of the kernel itself for this CPU (resolve).
#pragma once

#include "stage/isa.hpp"
#include "stage/probe_args.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep::internal {

// The scan of an orientation: mirrored or not, with the name test or not, of a shared index or not (the
// vector kernels only: the stage shares indexes only for them), on this kernel.
ScanFn scan_for(bool mirrored, bool distinct_names, bool tagged, ScanKernel kernel);

#if SWARMGRID_CEP_X86_SIMD
// The paired scan of two orientations on a vector kernel (avx512 or avx2).
PairScanFn pair_scan_for(bool mirrored1, bool distinct1, bool mirrored2, bool distinct2, ScanKernel kernel);
#endif

// StageConfig::scan for this CPU: best resolved to the fastest kernel it runs; throws std::invalid_argument
// for a kernel it cannot run.
ScanKernel resolve(ScanKernel k);

}  // namespace swarmgrid::cep::internal
