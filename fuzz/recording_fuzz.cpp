// libFuzzer target: the recording validator (runtime/validate.hpp), the offline judge of --trajectories
// files. Whatever the lines, validate_recording reports its problems and returns, or throws
// std::runtime_error naming the file and line; any other exception, a crash, a leak or a sanitizer report
// is a defect.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "swarmgrid/runtime/validate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::ostringstream report;
  try {
    (void)swarmgrid::runtime::validate_recording(in, "fuzz.jsonl", report);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind("fuzz.jsonl:", 0) != 0) __builtin_trap();  // names the file and line
  }
  return 0;
}
