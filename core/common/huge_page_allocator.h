#ifndef FLEETMAP_CORE_COMMON_HUGE_PAGE_ALLOCATOR_H_
#define FLEETMAP_CORE_COMMON_HUGE_PAGE_ALLOCATOR_H_

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace fleetmap {

// An allocator for large arrays that are written once and read many times
// (the loopy BP's messages: hundreds of MB): blocks of 2 MiB and more are
// aligned to 2 MiB and marked for transparent huge pages (madvise), so that
// the kernel maps them in 2 MiB pages where it runs THP in "madvise" mode
// (Debian's and most distributions' default). Filling 100 MB of 4 KiB pages
// costs 25,000 page faults, measured at ~0.4 s on the project VM, and their
// TLB misses slow every pass over them. Where THP is off, madvise fails and
// the memory is used as it is. Smaller blocks go to operator new.
template <typename T>
class HugePageAllocator {
 public:
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;

  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: allocator rebind

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    if (bytes < kHugePage) return static_cast<T*>(::operator new(bytes));
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
    (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without THP, 4 KiB pages
    return static_cast<T*>(p);
  }

  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePage) {
      ::operator delete(p);
    } else {
      std::free(p);
    }
  }

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

template <typename T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_COMMON_HUGE_PAGE_ALLOCATOR_H_
