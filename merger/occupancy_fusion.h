#ifndef FLEETMAP_MERGER_OCCUPANCY_FUSION_H_
#define FLEETMAP_MERGER_OCCUPANCY_FUSION_H_

// The merger's fusion of the agents' occupancy maps (issue 5): each agent's
// latest revision kept, the fused map recomputed from them
// (occupancy::FuseOccupancy: evidence summed, the prior counted once), so
// duplicated, reordered or late samples give the same map. A map that does
// not share the first agent's frame and resolution is refused and changes
// nothing.

#include <map>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/occupancy/sparse_occupancy.h"
#include "idl/fleet.pb.h"

namespace fleetmap {

class OccupancyFusion {
 public:
  explicit OccupancyFusion(std::string merger_id) : merger_id_(std::move(merger_id)) {}

  // true: the fused map changed. An older or equal revision of an agent is
  // ignored (false); an error leaves everything as it was.
  Result<bool> Submit(occupancy::SparseOccupancyMap map);

  // The fused map (revision counts its changes) and the agents' latest maps
  // in id order.
  const occupancy::SparseOccupancyMap& fused() const { return fused_; }
  std::vector<occupancy::SparseOccupancyMap> agents() const;

  // Persistence in the merger's state file (--state-dir): the agents' latest
  // maps and the fused revision. FromState checks every map as Submit does
  // and the revision against them; an error names the agent and the field.
  void AddToState(proto::MergerState& state) const;
  static Result<OccupancyFusion> FromState(const proto::MergerState& state, std::string merger_id);

 private:
  std::string merger_id_;
  std::map<std::string, occupancy::SparseOccupancyMap> latest_;
  occupancy::SparseOccupancyMap fused_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_MERGER_OCCUPANCY_FUSION_H_
