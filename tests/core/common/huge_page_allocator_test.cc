#include "core/common/huge_page_allocator.h"

#include <cstdint>
#include <numeric>

#include <gtest/gtest.h>

namespace fleetmap {
namespace {

TEST(HugePageAllocatorTest, LargeBlocksAreAlignedToHugePagesAndHoldTheirValues) {
  // 3 MiB: over the 2 MiB threshold; grown past it from a small block.
  HugePageVector<std::uint32_t> v(1000);
  std::iota(v.begin(), v.end(), 0u);
  v.resize(3u << 18);
  std::iota(v.begin() + 1000, v.end(), 1000u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % HugePageAllocator<int>::kHugePage, 0u);
  for (std::size_t i = 0; i < v.size(); i += 4099) ASSERT_EQ(v[i], i);
  EXPECT_EQ(v.back(), v.size() - 1);
  HugePageVector<std::uint32_t> copy = v;
  EXPECT_EQ(copy, v);
  v.clear();
  v.shrink_to_fit();  // the small and the large block both given back (ASan checks)
  EXPECT_EQ(copy[12345], 12345u);
}

}  // namespace
}  // namespace fleetmap
