#ifndef FLEETMAP_MERGER_MERGER_MESSAGES_H_
#define FLEETMAP_MERGER_MERGER_MESSAGES_H_

#include <memory>
#include <string>
#include <vector>

#include "idl/fleetmap.h"
#include "merger/fleet_merger.h"
#include "transport/convert.h"

// DDS samples of the merger's outputs: the merged map and alignment reports.
namespace fleetmap {

// A MergedMap sample and the storage it points into.
class IdlMergedMap {
 public:
  IdlMergedMap(const FleetMerger& merger, const std::string& merger_id);
  const fleetmap_dds_MergedMap& sample() const { return sample_; }

 private:
  std::string merger_id_, anchor_;
  std::vector<std::string> agent_ids_;
  std::vector<char*> agent_id_ptrs_;
  std::vector<std::uint64_t> revisions_;
  std::unique_ptr<dds::IdlHybridMap> map_;
  fleetmap_dds_MergedMap sample_{};
};

// An AlignmentReport sample and the storage it points into.
class IdlAlignmentReport {
 public:
  explicit IdlAlignmentReport(const AlignmentReport& report);
  const fleetmap_dds_AlignmentReport& sample() const { return sample_; }

 private:
  AlignmentReport report_;
  std::vector<fleetmap_dds_Association> associations_;
  fleetmap_dds_AlignmentReport sample_{};
};

AlignmentReport ReportFromIdl(const fleetmap_dds_AlignmentReport& sample);

// The merged map of a sample, validated; agents and revisions beside it.
struct MergedMapMessage {
  std::string merger_id;
  std::string anchor_agent_id;
  std::vector<std::pair<std::string, std::uint64_t>> agents;
  bool provisional = false;  // see the IDL: a settled map follows
  HybridMap map;
};
Result<MergedMapMessage> MergedMapFromIdl(const fleetmap_dds_MergedMap& sample);

}  // namespace fleetmap

#endif  // FLEETMAP_MERGER_MERGER_MESSAGES_H_
