// cep_avx512_emulated_test: the CEP stage's suites (stage, differential, prediction) linked against
// swarmgrid::cep_avx512_emulated, whose avx512 kernels run on emulated intrinsics (cep/src/avx512_emulation.hpp),
// so that they are checked on CPUs without AVX-512. The suites run every kernel scan_kernel_supported reports;
// the test below makes sure the avx512 one is among them here, so that the emulated build cannot quietly
// fall back to the others.
#include <gtest/gtest.h>

#include "swarmgrid/cep/stage.hpp"

namespace {

using namespace swarmgrid::cep;

TEST(CepAvx512Emulated, TheAvx512KernelIsSupportedAndIsWhatBestChooses) {
  ASSERT_TRUE(scan_kernel_supported(ScanKernel::avx512));
  const CepStage best(StageConfig{Zone{8, 8, 8}, 50, 64});
  EXPECT_EQ(best.scan_kernel(), ScanKernel::avx512);
  StageConfig config{Zone{8, 8, 8}, 50, 64};
  config.scan = ScanKernel::avx512;
  EXPECT_EQ(CepStage(config).scan_kernel(), ScanKernel::avx512);
}

}  // namespace
