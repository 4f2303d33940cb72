#ifndef FLEETMAP_TRANSPORT_DDS_OPTIONS_H_
#define FLEETMAP_TRANSPORT_DDS_OPTIONS_H_

#include <cstdint>
#include <string>

#include "core/common/result.h"
#include "idl/fleet.pb.h"

namespace fleetmap::dds {

// Where a fleet meets: every process of one fleet uses the same domain id and
// partition (tests give every run its own).
struct DdsOptions {
  std::uint32_t domain_id = 0;
  std::string partition = "fleetmap";

  Status Validate() const;
};

// The fields set in config over the defaults, validated; errors start with
// source and name the field ("dds.domain_id: value 300 is above 230").
Result<DdsOptions> DdsOptionsFromProto(const proto::DdsConfig& config, const std::string& source);

}  // namespace fleetmap::dds

#endif  // FLEETMAP_TRANSPORT_DDS_OPTIONS_H_
