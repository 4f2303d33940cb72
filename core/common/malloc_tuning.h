#ifndef FLEETMAP_CORE_COMMON_MALLOC_TUNING_H_
#define FLEETMAP_CORE_COMMON_MALLOC_TUNING_H_

#include <cstddef>

namespace fleetmap {

// Bounds of KeepLargeBlocksInHeap (bytes).
inline constexpr std::size_t kHeapBlockLimit = std::size_t{32} << 20;  // glibc's maximum
inline constexpr std::size_t kHeapTrimThreshold = std::size_t{256} << 20;
inline constexpr std::size_t kKeptHugeBlocks = std::size_t{256} << 20;

// Makes glibc's malloc serve blocks up to kHeapBlockLimit from its heap and
// keep up to kHeapTrimThreshold of freed memory there, instead of mapping
// each large block afresh and unmapping it when freed. The services decode,
// move, encode and free maps of megabytes on every update (a 10^4-cell
// sample is 2 MB in a dozen arrays, Cyclone DDS's buffers as large); a
// freshly mapped block costs the kernel a zero-filled page per 4 KiB (or
// 2 MiB) on first touch, measured as 15 % of the merger's time at 200
// updates/s and 20x the encoding of a 10^4-cell map (docs/BENCHMARKS.md,
// issue 4). glibc adapts these thresholds by itself, but only after it
// unmaps a large block, and trims whenever the free top of its heap exceeds
// twice the threshold, so its steady state depends on the order of frees.
// It also lets HugePageAllocator keep up to kKeptHugeBlocks of freed blocks
// for requests of the same size (huge_page_allocator.h; not under ASan):
// the cells of the maps the merger's decoding thread makes were otherwise
// fresh pages on every update, 13 % of all CPU time at 200 updates/s.
// Process-wide; call once at the start of main, before threads start.
// Returns false where the C library refused a setting (non-glibc builds:
// nothing is done).
bool KeepLargeBlocksInHeap();

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_COMMON_MALLOC_TUNING_H_
