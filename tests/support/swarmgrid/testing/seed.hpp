#pragma once
// Seeds and workload scale for tests: every random test takes a seed and prints it on failure, and every
// stress test scales its workload through one knob.
//
//   SWARMGRID_SEED=<n>           replay a run with this seed (default: a fresh random seed per test)
//   SWARMGRID_STRESS_SCALE=<f>   multiply stress workloads by f (default: SWARMGRID_STRESS_SCALE_DEFAULT,
//                                which CTest sets to 1 in release builds and 0.1 in sanitizer builds)
//
// Use:  const auto seed = swarmgrid::testing::test_seed(); SCOPED_TRACE(swarmgrid::testing::seed_note(seed));

#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>

namespace swarmgrid::testing {

inline std::uint64_t test_seed() {
  if (const char* s = std::getenv("SWARMGRID_SEED"); s != nullptr && *s != '\0') {
    return std::strtoull(s, nullptr, 0);
  }
  std::random_device rd;
  return (std::uint64_t{rd()} << 32) ^ rd();
}

inline std::string seed_note(std::uint64_t seed) {
  return "seed " + std::to_string(seed) + " (replay with SWARMGRID_SEED=" + std::to_string(seed) + ")";
}

inline double stress_scale() {
  for (const char* name : {"SWARMGRID_STRESS_SCALE", "SWARMGRID_STRESS_SCALE_DEFAULT"}) {
    if (const char* s = std::getenv(name); s != nullptr && *s != '\0') {
      const double v = std::strtod(s, nullptr);
      if (v > 0) return v;
    }
  }
  return 1.0;
}

// n scaled by stress_scale(), never below `floor`.
inline std::uint64_t scaled(std::uint64_t n, std::uint64_t floor = 1) {
  const double v = static_cast<double>(n) * stress_scale();
  return v < static_cast<double>(floor) ? floor : static_cast<std::uint64_t>(v);
}

}  // namespace swarmgrid::testing
