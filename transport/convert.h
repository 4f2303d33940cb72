#ifndef FLEETMAP_TRANSPORT_CONVERT_H_
#define FLEETMAP_TRANSPORT_CONVERT_H_

#include <memory>
#include <string>
#include <vector>

#include "core/common/huge_page_allocator.h"
#include "core/common/result.h"
#include "core/map/hybrid_map.h"
#include "core/occupancy/joint_occupancy.h"
#include "core/occupancy/sparse_occupancy.h"
#include "idl/fleetmap.h"
#include "idl/hybrid_map.pb.h"

// Conversions between core maps and their DDS samples. The protobuf message
// (idl/hybrid_map.proto) is the hub: core -> proto (canonical cell order) ->
// Header and transmitters go through their protobuf form both ways, the
// cells straight between the IDL arrays and the core map (a 10^4-cell map
// would otherwise make 10^4 protobuf messages each way); either way a DDS
// sample is validated by exactly the rules of a map file (FromProto,
// AddCellRecords, map_file.h) plus the structural rules of the IDL arrays.
namespace fleetmap::dds {

// An IDL HybridMap together with the storage its sequences and strings point
// into (_release = false). Neither copyable nor movable: the C struct holds
// pointers into the members.
class IdlHybridMap {
 public:
  explicit IdlHybridMap(const HybridMap& map);
  IdlHybridMap(const IdlHybridMap&) = delete;
  IdlHybridMap& operator=(const IdlHybridMap&) = delete;

  // Valid while this object lives.
  const fleetmap_dds_HybridMap& sample() const { return sample_; }

 private:
  struct TransmitterStorage {
    std::vector<double> x, y, w;
  };
  fleetmap_dds_HybridMap sample_{};
  std::string frame_id_;
  std::vector<fleetmap_dds_Transmitter> transmitters_;
  std::vector<TransmitterStorage> particles_;
  // In 2 MiB pages where the kernel gives them: 13 MB of counters per array
  // at 10^5 cells (core/common/huge_page_allocator.h).
  HugePageVector<std::int32_t> q_, r_;
  HugePageVector<std::uint32_t> num_counters_;
  HugePageVector<std::uint32_t> ids_;
  HugePageVector<float> seen_, not_seen_;
};

// An AgentMap sample of a core map (its agent_id is the key).
class IdlAgentMap {
 public:
  explicit IdlAgentMap(const HybridMap& map);
  const fleetmap_dds_AgentMap& sample() const { return sample_; }

 private:
  std::string agent_id_;
  std::unique_ptr<IdlHybridMap> map_;
  fleetmap_dds_AgentMap sample_{};
};

// Structural checks of the IDL arrays, then FromProto of the header and
// transmitters and AddCellRecords of the cells: a validated core map, with
// agent_id set. Errors name the field: "visibility.q/r/num_counters: lengths
// 4, 3 and 4 differ".
Result<HybridMap> FromIdl(const fleetmap_dds_HybridMap& sample, const std::string& agent_id);

// An OccupancyMap sample of a sparse occupancy map, with its storage.
class IdlOccupancyMap {
 public:
  explicit IdlOccupancyMap(const occupancy::SparseOccupancyMap& map);
  IdlOccupancyMap(const IdlOccupancyMap&) = delete;
  IdlOccupancyMap& operator=(const IdlOccupancyMap&) = delete;
  const fleetmap_dds_OccupancyMap& sample() const { return sample_; }

 private:
  fleetmap_dds_OccupancyMap sample_{};
  std::string agent_id_, frame_id_;
  std::vector<std::int32_t> ix_, iy_, iz_;
  std::vector<float> log_odds_;
};

// A MergedOccupancy sample: the fused map and which agent revisions it holds.
class IdlMergedOccupancy {
 public:
  IdlMergedOccupancy(const occupancy::SparseOccupancyMap& fused,
                     std::span<const occupancy::SparseOccupancyMap> agents);
  // The agents as (id, revision): the joint mode's readings.
  IdlMergedOccupancy(const occupancy::SparseOccupancyMap& fused,
                     std::span<const std::pair<std::string, std::uint64_t>> agents);
  IdlMergedOccupancy(const IdlMergedOccupancy&) = delete;
  IdlMergedOccupancy& operator=(const IdlMergedOccupancy&) = delete;
  const fleetmap_dds_MergedOccupancy& sample() const { return sample_; }

 private:
  fleetmap_dds_MergedOccupancy sample_{};
  std::unique_ptr<IdlOccupancyMap> map_;
  std::vector<std::string> agent_ids_;
  std::vector<char*> agent_id_ptrs_;
  std::vector<std::uint64_t> revisions_;
};

// The sample as a validated sparse map (SparseOccupancyMap::Validate, plus
// equal lengths of ix, iy, iz and log_odds); errors name the agent and field.
Result<occupancy::SparseOccupancyMap> FromIdl(const fleetmap_dds_OccupancyMap& sample);

// A GnssReadings sample of a batch, with its storage.
class IdlGnssReadings {
 public:
  explicit IdlGnssReadings(const occupancy::GnssReadingsBatch& batch);
  IdlGnssReadings(const IdlGnssReadings&) = delete;
  IdlGnssReadings& operator=(const IdlGnssReadings&) = delete;
  const fleetmap_dds_GnssReadings& sample() const { return sample_; }

 private:
  fleetmap_dds_GnssReadings sample_{};
  std::string agent_id_, frame_id_;
  std::vector<fleetmap_dds_GnssFix> fixes_;
  std::vector<fleetmap_dds_GnssReading> readings_;
};

// The sample as a validated batch (GnssReadingsBatch::Validate: errors name
// the agent, the field and the index).
Result<occupancy::GnssReadingsBatch> FromIdl(const fleetmap_dds_GnssReadings& sample);

// Null-safe view of an IDL string.
inline std::string IdlString(const char* s) { return s == nullptr ? std::string() : s; }

}  // namespace fleetmap::dds

#endif  // FLEETMAP_TRANSPORT_CONVERT_H_
