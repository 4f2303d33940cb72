#include "agent/agent_options.h"

#include <cmath>

#include <fmt/format.h>

namespace fleetmap {
namespace {

Status NonNegativeFinite(const char* field, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    return std::unexpected(fmt::format("{}: value {} must be finite and >= 0", field, value));
  }
  return {};
}

}  // namespace

Status AgentOptions::Validate() const {
  if (scenario.empty()) return std::unexpected(std::string("scenario: must be set"));
  if (agent_id.empty()) return std::unexpected(std::string("agent_id: must not be empty"));
  if (Status s = NonNegativeFinite("rate", rate); !s) return s;
  if (Status s = NonNegativeFinite("publish_period_s", publish_period_s); !s) return s;
  if (publish_period_s == 0.0) {
    return std::unexpected(std::string("publish_period_s: value 0 must be > 0"));
  }
  if (Status s = NonNegativeFinite("hex_side_m", hex_side_m); !s) return s;
  if (hex_side_m == 0.0) return std::unexpected(std::string("hex_side_m: value 0 must be > 0"));
  if (Status s = NonNegativeFinite("wait_for_merge_s", wait_for_merge_s); !s) return s;
  return dds.Validate();
}

Result<AgentOptions> AgentOptionsFromProto(const proto::AgentConfig& config,
                                           const std::string& source) {
  AgentOptions o;
  if (config.has_scenario()) o.scenario = config.scenario();
  if (config.has_track()) o.track = config.track();
  o.agent_id = config.has_agent_id() ? config.agent_id() : fmt::format("agent{:02d}", o.track);
  if (config.has_rate()) o.rate = config.rate();
  if (config.has_publish_period_s()) o.publish_period_s = config.publish_period_s();
  if (config.has_hex_side_m()) o.hex_side_m = config.hex_side_m();
  if (config.has_seed()) o.seed = config.seed();
  if (config.has_wait_for_merge_s()) o.wait_for_merge_s = config.wait_for_merge_s();
  Result<dds::DdsOptions> dds_options = dds::DdsOptionsFromProto(config.dds(), source);
  if (!dds_options) return std::unexpected(dds_options.error());
  o.dds = *dds_options;
  if (Status s = o.Validate(); !s) return std::unexpected(source + ": " + s.error());
  return o;
}

}  // namespace fleetmap
