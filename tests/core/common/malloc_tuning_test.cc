#include "core/common/malloc_tuning.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/huge_page_allocator.h"

namespace fleetmap {
namespace {

TEST(MallocTuningTest, AFreedLargeBlockIsServedAgainFromTheHeap) {
#if defined(__SANITIZE_ADDRESS__) || !defined(__GLIBC__)
  GTEST_SKIP() << "glibc's malloc only (ASan has its own allocator)";
#else
  ASSERT_TRUE(KeepLargeBlocksInHeap());
  // 4 MiB: over glibc's default mmap threshold (128 KiB), under the limit.
  constexpr std::size_t kBytes = std::size_t{4} << 20;
  void* first = std::malloc(kBytes);
  ASSERT_NE(first, nullptr);
  std::memset(first, 1, kBytes);
  std::free(first);
  void* second = std::malloc(kBytes);
  ASSERT_NE(second, nullptr);
  // Mapped afresh it would lie elsewhere (the old mapping is gone); from
  // the heap it is the block just freed.
  EXPECT_EQ(second, first);
  std::free(second);
#endif
}

TEST(MallocTuningTest, AFreedHugePageBlockIsKeptForARequestOfItsSize) {
#if defined(__SANITIZE_ADDRESS__) || !defined(__GLIBC__)
  GTEST_SKIP() << "glibc's malloc only (under ASan no block is kept)";
#else
  HugePageAllocator<double> allocator;
  constexpr std::size_t kCount = (std::size_t{6} << 20) / sizeof(double);  // 6 MiB
  double* before = allocator.allocate(kCount);
  allocator.deallocate(before, kCount);  // not kept yet: freed
  EXPECT_EQ(huge_page_internal::KeptBlockBytes(), 0u);
  ASSERT_TRUE(KeepLargeBlocksInHeap());
  double* first = allocator.allocate(kCount);
  std::memset(first, 1, kCount * sizeof(double));
  allocator.deallocate(first, kCount);
  EXPECT_EQ(huge_page_internal::KeptBlockBytes(), kCount * sizeof(double));
  // Another rounded size does not get it; the same size does, paged in.
  double* larger = allocator.allocate(kCount + (std::size_t{2} << 20) / sizeof(double));
  EXPECT_NE(larger, first);
  double* second = allocator.allocate(kCount - 1);  // rounds to the same 6 MiB
  EXPECT_EQ(second, first);
  allocator.deallocate(second, kCount - 1);
  allocator.deallocate(larger, kCount + (std::size_t{2} << 20) / sizeof(double));
  // Over the limit in all, the oldest kept blocks are freed.
  std::vector<double*> many;
  const std::size_t blocks = kKeptHugeBlocks / (kCount * sizeof(double)) + 2;
  for (std::size_t i = 0; i < blocks; ++i) many.push_back(allocator.allocate(kCount));
  for (double* p : many) allocator.deallocate(p, kCount);
  const std::size_t block = kCount * sizeof(double);
  EXPECT_EQ(huge_page_internal::KeptBlockBytes(), kKeptHugeBlocks / block * block);
#endif
}

}  // namespace
}  // namespace fleetmap
