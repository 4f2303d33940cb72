#include "core/common/malloc_tuning.h"

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace fleetmap
