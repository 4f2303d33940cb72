#include "merger/occupancy_fusion.h"

namespace fleetmap {

Result<bool> OccupancyFusion::Submit(occupancy::SparseOccupancyMap map) {
  if (Status s = map.Validate(); !s) return Error(s.error());
  const auto it = latest_.find(map.agent_id);
  if (it != latest_.end() && it->second.revision >= map.revision) return false;
  std::map<std::string, occupancy::SparseOccupancyMap> next = latest_;
  next[map.agent_id] = std::move(map);
  std::vector<occupancy::SparseOccupancyMap> maps;
  for (const auto& [id, m] : next) maps.push_back(m);
  Result<occupancy::SparseOccupancyMap> fused = occupancy::FuseOccupancy(maps, merger_id_);
  if (!fused) return Error(fused.error());
  fused->revision = fused_.revision + 1;
  latest_ = std::move(next);
  fused_ = std::move(*fused);
  return true;
}

std::vector<occupancy::SparseOccupancyMap> OccupancyFusion::agents() const {
  std::vector<occupancy::SparseOccupancyMap> out;
  for (const auto& [id, m] : latest_) out.push_back(m);
  return out;
}

}  // namespace fleetmap
