#include "core/common/malloc_tuning.h"

#include "core/common/huge_page_allocator.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fleetmap {

bool KeepLargeBlocksInHeap() {
#if defined(__GLIBC__)
  // Fixed values turn glibc's dynamic adjustment off (mallopt(3)).
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, static_cast<int>(kHeapBlockLimit)) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, static_cast<int>(kHeapTrimThreshold)) == 1;
#if !defined(__SANITIZE_ADDRESS__)  // ASan sees every reuse of a block through free
  huge_page_internal::SetKeptBlockLimit(kKeptHugeBlocks);
#endif
  return mmap_ok && trim_ok;
#else
  return false;
#endif
}

}  // namespace fleetmap
