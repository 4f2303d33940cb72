#include "core/common/huge_page_allocator.h"

#include <cstdlib>
#include <deque>
#include <mutex>
#include <utility>

namespace fleetmap::huge_page_internal {
namespace {

struct KeptBlocks {
  std::mutex mutex;
  std::size_t limit = 0;
  std::size_t bytes = 0;
  std::deque<std::pair<void*, std::size_t>> blocks;  // oldest first
};

KeptBlocks& Kept() {
  static KeptBlocks* kept = new KeptBlocks;  // never destroyed: used until exit
  return *kept;
}

}  // namespace

void SetKeptBlockLimit(std::size_t limit) {
  KeptBlocks& k = Kept();
  const std::lock_guard lock(k.mutex);
  k.limit = limit;
  while (k.bytes > k.limit) {
    std::free(k.blocks.front().first);
    k.bytes -= k.blocks.front().second;
    k.blocks.pop_front();
  }
}

void* TakeKeptBlock(std::size_t bytes) {
  KeptBlocks& k = Kept();
  const std::lock_guard lock(k.mutex);
  for (auto it = k.blocks.rbegin(); it != k.blocks.rend(); ++it) {  // the newest: cache-warm
    if (it->second != bytes) continue;
    void* block = it->first;
    k.blocks.erase(std::next(it).base());
    k.bytes -= bytes;
    return block;
  }
  return nullptr;
}

bool KeepBlock(void* block, std::size_t bytes) {
  KeptBlocks& k = Kept();
  const std::lock_guard lock(k.mutex);
  if (bytes > k.limit) return false;
  // The oldest make room: sizes in use change (maps grow), old ones may
  // never be asked for again.
  while (k.bytes + bytes > k.limit) {
    std::free(k.blocks.front().first);
    k.bytes -= k.blocks.front().second;
    k.blocks.pop_front();
  }
  k.blocks.emplace_back(block, bytes);
  k.bytes += bytes;
  return true;
}

std::size_t KeptBlockBytes() {
  KeptBlocks& k = Kept();
  const std::lock_guard lock(k.mutex);
  return k.bytes;
}

}  // namespace fleetmap::huge_page_internal
