#include "merger/pending_maps.h"

#include <utility>

namespace fleetmap {

void PendingMaps::Put(PreparedAgentMap map) {
  const std::lock_guard lock(mutex_);
  auto [it, inserted] = maps_.try_emplace(map.map.agent_id);
  if (!inserted) {
    ++overtaken_;
    if (it->second.map.revision >= map.map.revision) return;  // the pending one is newer
  }
  it->second = std::move(map);
}

void PendingMaps::Refuse(Refused refused) {
  const std::lock_guard lock(mutex_);
  refused_.push_back(std::move(refused));
}

PendingMaps::Batch PendingMaps::Take() {
  Batch batch;
  std::map<std::string, PreparedAgentMap> maps;
  {
    const std::lock_guard lock(mutex_);
    batch.refused = std::exchange(refused_, {});
    batch.overtaken = std::exchange(overtaken_, 0);
    maps = std::exchange(maps_, {});
  }
  taken_.notify_all();
  batch.maps.reserve(maps.size());
  for (auto& [id, map] : maps) batch.maps.push_back(std::move(map));
  return batch;
}

bool PendingMaps::WaitUntilEmpty(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return taken_.wait_for(lock, timeout, [this] { return maps_.empty() && refused_.empty(); });
}

bool PendingMaps::empty() const {
  const std::lock_guard lock(mutex_);
  return maps_.empty() && refused_.empty();
}

}  // namespace fleetmap
