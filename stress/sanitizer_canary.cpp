// Sanitizer canaries: deliberate bugs that the sanitizer build must report. They prove that the sanitizer
// runs in CI are live (instrumented, not silenced by options or suppressions): CTest passes these only if
// the expected report appears in the output (stress/CMakeLists.txt).
//
//   sanitizer_canary race       two threads write a plain int with no synchronization (TSan)
//   sanitizer_canary overflow   a heap buffer read one past its end (ASan)
//   sanitizer_canary shift      a signed shift past the width (UBSan)

#include <cstdio>
#include <cstring>
#include <memory>
#include <thread>

namespace {

int unsynchronized = 0;  // the deliberate race: written by two threads with no happens-before between them

int race() {
  std::thread a([] { for (int i = 0; i < 1000; ++i) unsynchronized = unsynchronized + 1; });
  std::thread b([] { for (int i = 0; i < 1000; ++i) unsynchronized = unsynchronized + 1; });
  a.join();
  b.join();
  return unsynchronized > 0 ? 0 : 1;
}

int overflow(int n) {
  auto buffer = std::make_unique<int[]>(static_cast<std::size_t>(n));
  volatile int* p = buffer.get();
  return p[n];  // one past the end
}

int shift(int by) {
  volatile int one = 1;
  return one << by;  // by = 40: undefined
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: sanitizer_canary race|overflow|shift\n");
    return 2;
  }
  if (std::strcmp(argv[1], "race") == 0) return race();
  if (std::strcmp(argv[1], "overflow") == 0) return overflow(argc + 6);
  if (std::strcmp(argv[1], "shift") == 0) return shift(argc + 38);
  std::fprintf(stderr, "sanitizer_canary: unknown canary '%s'\n", argv[1]);
  return 2;
}
