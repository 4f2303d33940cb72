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
// the memory is used as it is. Smaller blocks go to operator new. Freed
// blocks may be kept for reuse (huge_page_internal below).
namespace huge_page_internal {

// Freed blocks of HugePageAllocator kept for reuse, up to `limit` bytes in
// all (0, the default, keeps none); set by KeepLargeBlocksInHeap
// (core/common/malloc_tuning.h). A block comes back only for a request of
// its own rounded size, already paged in: the merger decodes a map of the
// same size on every update, and aligned_alloc gave each a fresh,
// zero-filled block instead (its requests are the size plus the alignment,
// which the freed blocks of that size do not hold). Thread safe.
void SetKeptBlockLimit(std::size_t limit);
// A kept block of exactly `bytes`, or nullptr.
void* TakeKeptBlock(std::size_t bytes);
// Keeps the block; false (the caller frees it) when that would exceed the
// limit.
bool KeepBlock(void* block, std::size_t bytes);
// Bytes kept now (tests, diagnostics).
std::size_t KeptBlockBytes();

}  // namespace huge_page_internal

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
    const std::size_t rounded = Rounded(bytes);
    if (void* kept = huge_page_internal::TakeKeptBlock(rounded)) return static_cast<T*>(kept);
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
    (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without THP, 4 KiB pages
    return static_cast<T*>(p);
  }

  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePage) {
      ::operator delete(p);
    } else if (!huge_page_internal::KeepBlock(p, Rounded(n * sizeof(T)))) {
      std::free(p);
    }
  }

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }

 private:
  static std::size_t Rounded(std::size_t bytes) {
    return (bytes + kHugePage - 1) / kHugePage * kHugePage;
  }
};

template <typename T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_COMMON_HUGE_PAGE_ALLOCATOR_H_
