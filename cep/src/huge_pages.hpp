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
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace swarmgrid::cep::detail {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

inline std::size_t huge_rounded(std::size_t bytes) noexcept { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

// An allocation of at least 2 MiB is a fresh anonymous mapping of its own, on a 2 MiB boundary (over-mapped
// by 2 MiB, the ends beyond the boundary unmapped): from the heap it was often a reused chunk whose pages
// had been touched as ordinary pages (at 10^5 drones, 9 of the 48 MB of the heap region holding two index
// columns were not on huge pages; the mapping of its own: 2% end to end,
// docs/cep-speed.md). Under AddressSanitizer the heap is kept, so that its redzones guard these arrays too.
#if defined(__linux__) && defined(MADV_HUGEPAGE) && !defined(__SANITIZE_ADDRESS__)
#define SWARMGRID_CEP_MMAP_LARGE 1
#else
#define SWARMGRID_CEP_MMAP_LARGE 0
#endif
inline void* allocate_large(std::size_t bytes) {
  if (bytes < kHugePage) return ::operator new(bytes);
  const std::size_t rounded = huge_rounded(bytes);
#if SWARMGRID_CEP_MMAP_LARGE
  void* raw = mmap(nullptr, rounded + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto base = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (base + kHugePage - 1) & ~(std::uintptr_t{kHugePage} - 1);
  if (aligned > base) munmap(raw, aligned - base);
  const std::uintptr_t end = base + rounded + kHugePage;
  if (end > aligned + rounded) munmap(reinterpret_cast<void*>(aligned + rounded), end - (aligned + rounded));
  void* p = reinterpret_cast<void*>(aligned);
  (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: a refusal leaves ordinary pages
  return p;
#else
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  (void)madvise(p, rounded, MADV_HUGEPAGE);
#endif
  return p;
#endif
}

inline void deallocate_large(void* p, std::size_t bytes) noexcept {
  if (bytes < kHugePage) {
    ::operator delete(p);
    return;
  }
#if SWARMGRID_CEP_MMAP_LARGE
  munmap(p, huge_rounded(bytes));
#else
  std::free(p);
#endif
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
