#include "agent/agent_options.h"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "core/io/install_paths.h"
#include "core/io/text_proto.h"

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
  if (gnss) {
    const bool simulated = !gnss->scene.empty() || !gnss->receiver.empty();
    if (simulated == !gnss->log.empty()) {
      return std::unexpected(
          std::string("gnss: give either scene and receiver (simulated) or log (a real NMEA log)"));
    }
    if (simulated && (gnss->scene.empty() || gnss->receiver.empty())) {
      return std::unexpected(std::string("gnss: scene and receiver go together"));
    }
    if (!(std::isfinite(gnss->cell_m) && gnss->cell_m > 0.0)) {
      return std::unexpected(fmt::format("gnss.cell_m: value {} must be > 0", gnss->cell_m));
    }
    if (!(std::isfinite(gnss->map_height_m) && gnss->map_height_m > 0.0)) {
      return std::unexpected(
          fmt::format("gnss.map_height_m: value {} must be > 0", gnss->map_height_m));
    }
    if (!(gnss->prior_occupied > 0.0 && gnss->prior_occupied < 1.0)) {
      return std::unexpected(
          fmt::format("gnss.prior_occupied: value {} must be in (0, 1)", gnss->prior_occupied));
    }
    if (gnss->origin &&
        !(std::abs((*gnss->origin)[0]) <= 90.0 && std::abs((*gnss->origin)[1]) <= 180.0 &&
          std::isfinite((*gnss->origin)[2]))) {
      return std::unexpected(fmt::format("gnss.origin: ({}, {}, {}) is not a geodetic position",
                                         (*gnss->origin)[0], (*gnss->origin)[1],
                                         (*gnss->origin)[2]));
    }
  } else if (scenario.empty()) {
    return std::unexpected(std::string("scenario: must be set"));
  }
  if (agent_id.empty()) return std::unexpected(std::string("agent_id: must not be empty"));
  if (Status s = NonNegativeFinite("rate", rate); !s) return s;
  if (Status s = NonNegativeFinite("publish_period_s", publish_period_s); !s) return s;
  if (publish_period_s == 0.0) {
    return std::unexpected(std::string("publish_period_s: value 0 must be > 0"));
  }
  if (Status s = NonNegativeFinite("hex_side_m", hex_side_m); !s) return s;
  if (hex_side_m == 0.0) return std::unexpected(std::string("hex_side_m: value 0 must be > 0"));
  if (Status s = NonNegativeFinite("wait_for_merge_s", wait_for_merge_s); !s) return s;
  // Named as the config names them: "slam.FIELD".
  if (Status s = slam.Validate("slam."); !s) return s;
  return dds.Validate();
}

Result<proto::AgentConfig> ReadAgentConfigFile(const std::string& path) {
  proto::AgentConfig config;
  if (Status s = ReadTextProtoFile(path, config); !s) return std::unexpected(s.error());
  if (config.has_scenario()) {
    config.set_scenario(ResolveAgainstConfigFile(config.scenario(), path));
  }
  if (config.has_gnss()) {
    proto::GnssAgentConfig& gnss = *config.mutable_gnss();
    if (gnss.has_scene()) gnss.set_scene(ResolveAgainstConfigFile(gnss.scene(), path));
    if (gnss.has_log()) gnss.set_log(ResolveAgainstConfigFile(gnss.log(), path));
  }
  return config;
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
  if (config.has_gnss()) {
    const proto::GnssAgentConfig& g = config.gnss();
    GnssAgentOptions gnss;
    gnss.scene = g.scene();
    gnss.receiver = g.receiver();
    gnss.log = g.log();
    if (g.has_origin()) {
      gnss.origin = {g.origin().latitude_deg(), g.origin().longitude_deg(), g.origin().height_m()};
    }
    if (g.has_cell_m()) gnss.cell_m = g.cell_m();
    if (g.has_map_height_m()) gnss.map_height_m = g.map_height_m();
    if (g.has_prior_occupied()) gnss.prior_occupied = g.prior_occupied();
    if (g.has_publish_readings()) gnss.publish_readings = g.publish_readings();
    o.gnss = gnss;
    if (!config.has_agent_id()) o.agent_id = gnss.receiver.empty() ? "gnss" : gnss.receiver;
  }
  if (config.has_slam()) {
    const proto::SlamAgentConfig& s = config.slam();
    if (s.has_user_particles()) o.slam.user_particles = s.user_particles();
    if (s.has_transmitter_particles()) o.slam.transmitter_particles = s.transmitter_particles();
    if (s.has_transmitter_particles_per_m()) {
      o.slam.transmitter_particles_per_m = s.transmitter_particles_per_m();
    }
    if (s.has_max_transmitter_particles()) {
      o.slam.max_transmitter_particles = s.max_transmitter_particles();
    }
    if (s.has_regularization()) o.slam.regularization = s.regularization();
    if (s.has_count_before_first_sighting()) {
      o.slam.count_before_first_sighting = s.count_before_first_sighting();
    }
    if (s.has_nonnegative_clock_offset()) {
      o.slam.nonnegative_clock_offset = s.nonnegative_clock_offset();
    }
  }
  Result<dds::DdsOptions> dds_options = dds::DdsOptionsFromProto(config.dds(), source);
  if (!dds_options) return std::unexpected(dds_options.error());
  o.dds = *dds_options;
  if (Status s = o.Validate(); !s) return std::unexpected(source + ": " + s.error());
  return o;
}

void AgentOverrides::ApplyTo(proto::AgentConfig& config) const {
  if (scenario) config.set_scenario(*scenario);
  if (track) {
    config.set_track(*track);
    config.clear_agent_id();  // follows the track unless --agent-id says otherwise
  }
  if (agent_id) config.set_agent_id(*agent_id);
  if (rate) config.set_rate(*rate);
  if (publish_period_s) config.set_publish_period_s(*publish_period_s);
  if (hex_side_m) config.set_hex_side_m(*hex_side_m);
  if (seed) config.set_seed(*seed);
  if (wait_for_merge_s) config.set_wait_for_merge_s(*wait_for_merge_s);
  if (gnss_scene) config.mutable_gnss()->set_scene(*gnss_scene);
  if (gnss_receiver) config.mutable_gnss()->set_receiver(*gnss_receiver);
  if (gnss_log) config.mutable_gnss()->set_log(*gnss_log);
  if (gnss_publish_readings) config.mutable_gnss()->set_publish_readings(true);
  if (domain) config.mutable_dds()->set_domain_id(*domain);
  if (partition) config.mutable_dds()->set_partition(*partition);
}

std::vector<std::string> AgentOverrides::Flags() const {
  std::vector<std::string> flags;
  const auto add = [&flags](const char* flag, const auto& value) {
    if (value) {
      flags.push_back(flag);
      flags.push_back(fmt::format("{}", *value));
    }
  };
  add("--scenario", scenario);
  add("--track", track);
  add("--agent-id", agent_id);
  add("--rate", rate);
  add("--publish-period", publish_period_s);
  add("--hex-side", hex_side_m);
  add("--seed", seed);
  add("--wait-for-merge", wait_for_merge_s);
  add("--gnss-scene", gnss_scene);
  add("--gnss-receiver", gnss_receiver);
  add("--gnss-log", gnss_log);
  if (gnss_publish_readings) flags.push_back("--gnss-publish-readings");
  add("--domain", domain);
  add("--partition", partition);
  return flags;
}

}  // namespace fleetmap
