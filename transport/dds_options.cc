#include "transport/dds_options.h"

#include <fmt/format.h>

namespace fleetmap::dds {

Status DdsOptions::Validate() const {
  // DDSI maps domain ids to UDP ports; 230 is the largest that fits.
  if (domain_id > 230) {
    return std::unexpected(fmt::format("dds.domain_id: value {} is above 230", domain_id));
  }
  if (partition.empty()) return std::unexpected(std::string("dds.partition: must not be empty"));
  if (partition.find_first_of("*?[]\\") != std::string::npos) {
    return std::unexpected(fmt::format(
        "dds.partition: value \"{}\" holds a wildcard character (* ? [ ] \\)", partition));
  }
  return {};
}

Result<DdsOptions> DdsOptionsFromProto(const proto::DdsConfig& config, const std::string& source) {
  DdsOptions o;
  if (config.has_domain_id()) o.domain_id = config.domain_id();
  if (config.has_partition()) o.partition = config.partition();
  if (Status s = o.Validate(); !s) return std::unexpected(source + ": " + s.error());
  return o;
}

}  // namespace fleetmap::dds
