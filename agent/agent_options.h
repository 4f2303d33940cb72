#ifndef FLEETMAP_AGENT_AGENT_OPTIONS_H_
#define FLEETMAP_AGENT_AGENT_OPTIONS_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/slam/channel_slam.h"
#include "idl/fleet.pb.h"
#include "transport/dds_options.h"

namespace fleetmap {

// GNSS mode: a simulated receiver of a scene, or a real NMEA log.
struct GnssAgentOptions {
  std::string scene, receiver;
  std::string log;
  std::optional<std::array<double, 3>> origin;  // latitude, longitude, height
  double cell_m = 5.0;
  double map_height_m = 30.0;
  double prior_occupied = 0.2;
  bool publish_readings = false;  // fleetmap/gnss_readings beside every map
};

// Options of fleetmap-agent (proto AgentConfig, config/agent.txtpb).
struct AgentOptions {
  std::string scenario;
  std::uint32_t track = 0;
  std::string agent_id;           // default: "agentNN" after the track id
  double rate = 1.0;              // simulated seconds per wall-clock second; 0: unthrottled
  double publish_period_s = 5.0;  // simulated seconds between publications
  double hex_side_m = 1.0;
  std::uint64_t seed = 1;
  double wait_for_merge_s = 10.0;
  dds::DdsOptions dds;
  std::optional<GnssAgentOptions> gnss;  // set: GNSS mode
  // Channel-SLAM's options (config slam { ... }); the agent sets the hexagon
  // side (hex_side_m) and the seed (from seed and the track, as MakeTrackRun).
  ChannelSlamOptions slam;

  Status Validate() const;
};

// An agent config file (text format), its paths (scenario, gnss.scene,
// gnss.log) resolved: a relative one is relative to the file's own
// directory, so that a config means the same from any working directory
// (docs/agent.md). Paths given on the command line stay relative to the
// working directory.
Result<proto::AgentConfig> ReadAgentConfigFile(const std::string& path);

// The fields set in config over the defaults, validated; errors start with
// source and name the field.
Result<AgentOptions> AgentOptionsFromProto(const proto::AgentConfig& config,
                                           const std::string& source);

// What fleetmap-agent's command line sets over its config file, each flag
// named after its field (docs/agent.md); fleetmap fleet gives every agent
// its track's the same way. Unset: the config file's value.
struct AgentOverrides {
  std::optional<std::string> scenario;
  std::optional<std::uint32_t> track;  // also clears agent_id unless agent_id is set
  std::optional<std::string> agent_id;
  std::optional<double> rate, publish_period_s, hex_side_m;
  std::optional<std::uint64_t> seed;
  std::optional<double> wait_for_merge_s;
  std::optional<std::string> gnss_scene, gnss_receiver, gnss_log;
  bool gnss_publish_readings = false;
  std::optional<std::uint32_t> domain;
  std::optional<std::string> partition;

  void ApplyTo(proto::AgentConfig& config) const;
  // The fleetmap-agent flags that set these (without the program's name).
  std::vector<std::string> Flags() const;
};

}  // namespace fleetmap

#endif  // FLEETMAP_AGENT_AGENT_OPTIONS_H_
