#include "merger/occupancy_fusion.h"

#include <fmt/format.h>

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

void OccupancyFusion::AddToState(proto::MergerState& state) const {
  for (const auto& [id, m] : latest_) {
    proto::OccupancyMapState* out = state.add_occupancy_agents();
    out->set_agent_id(m.agent_id);
    out->set_frame_id(m.frame_id);
    out->set_revision(m.revision);
    out->set_resolution_m(m.resolution_m);
    out->set_prior_log_odds(m.prior_log_odds);
    for (const occupancy::VoxelKey& k : m.keys) {
      out->add_keys(k.ix);
      out->add_keys(k.iy);
      out->add_keys(k.iz);
    }
    out->mutable_log_odds()->Add(m.log_odds.begin(), m.log_odds.end());
  }
  state.set_occupancy_revision(fused_.revision);
}

Result<OccupancyFusion> OccupancyFusion::FromState(const proto::MergerState& state,
                                                   std::string merger_id) {
  OccupancyFusion fusion(std::move(merger_id));
  for (int i = 0; i < state.occupancy_agents_size(); ++i) {
    const proto::OccupancyMapState& in = state.occupancy_agents(i);
    const std::string where = fmt::format("occupancy_agents[{}] (agent {})", i, in.agent_id());
    if (in.keys_size() % 3 != 0) {
      return Error(fmt::format("{}: keys holds {} values, not whole (ix, iy, iz) triples", where,
                               in.keys_size()));
    }
    occupancy::SparseOccupancyMap m;
    m.agent_id = in.agent_id();
    m.frame_id = in.frame_id();
    m.revision = in.revision();
    m.resolution_m = in.resolution_m();
    m.prior_log_odds = in.prior_log_odds();
    for (int k = 0; k + 2 < in.keys_size(); k += 3) {
      m.keys.push_back({in.keys(k), in.keys(k + 1), in.keys(k + 2)});
    }
    m.log_odds.assign(in.log_odds().begin(), in.log_odds().end());
    if (fusion.latest_.contains(m.agent_id)) {
      return Error(fmt::format("{}: the agent is there twice", where));
    }
    Result<bool> added = fusion.Submit(std::move(m));
    if (!added) return Error(fmt::format("{}: {}", where, added.error()));
  }
  if (state.occupancy_revision() < fusion.fused_.revision) {
    return Error(fmt::format("occupancy_revision {} is below the {} maps it was built from",
                             state.occupancy_revision(), state.occupancy_agents_size()));
  }
  fusion.fused_.revision = state.occupancy_revision();
  return fusion;
}

}  // namespace fleetmap
