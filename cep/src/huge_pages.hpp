#pragma once
// HugePageAllocator: a std::allocator for the stage's large arrays (window rings, index columns, block
// offsets, match buffers) that asks the kernel for transparent huge pages on them.
//
// Why: a probe reads rows of the index in four planes of the zone, and at 10^5 to 10^6 drones the index,
// the rings and the tick's matches span hundreds of megabytes; with 4 KiB pages most of those reads also
// miss the TLB. An allocation of at least 2 MiB is placed on a 2 MiB boundary, rounded up to whole 2 MiB
// pages, and marked MADV_HUGEPAGE, which Linux honours when transparent huge pages are "always" or
// "madvise" (Debian's default). Where it does not (THP "never", another OS), the memory is ordinary: only
// the speed differs, never the contents. Smaller allocations go to operator new.

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace swarmgrid::cep::detail {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

inline void* allocate_large(std::size_t bytes) {
  if (bytes < kHugePage) return ::operator new(bytes);
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: a refusal leaves ordinary pages
#endif
  return p;
}

inline void deallocate_large(void* p, std::size_t bytes) noexcept {
  if (bytes < kHugePage) {
    ::operator delete(p);
  } else {
    std::free(p);
  }
}

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: converting, as std::allocator
  T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocate_large(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { deallocate_large(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
};

}  // namespace swarmgrid::cep::detail
