#include "core/common/malloc_tuning.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fleetmap {

bool KeepLargeBlocksInHeap() {
#if defined(__GLIBC__)
  // Fixed values turn glibc's dynamic adjustment off (mallopt(3)).
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, static_cast<int>(kHeapBlockLimit)) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, static_cast<int>(kHeapTrimThreshold)) == 1;
  return mmap_ok && trim_ok;
#else
  return false;
#endif
}

}  // namespace fleetmap
