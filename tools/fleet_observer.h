#ifndef FLEETMAP_TOOLS_FLEET_OBSERVER_H_
#define FLEETMAP_TOOLS_FLEET_OBSERVER_H_

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/occupancy/sparse_occupancy.h"
#include "merger/fleet_merger.h"
#include "merger/merger_messages.h"
#include "transport/heartbeat_monitor.h"
#include "transport/topics.h"

namespace fleetmap::tools {

// The merger's fused occupancy map (GNSS agents, fleetmap/merged_occupancy)
// and the agent revisions it holds.
struct MergedOccupancyMessage {
  std::vector<std::pair<std::string, std::uint64_t>> agents;
  occupancy::SparseOccupancyMap map;
};

// An agent's last status (fleetmap/agent_status).
struct AgentHeard {
  double progress = 0.0;       // fraction of its track or log processed
  bool finished = false;       // its state is kAgentFinished
  std::uint64_t revision = 0;  // the last map revision it published
};

// What a tool hears of a fleet on one DDS domain and partition (fleetmap
// fleet, fleetmap watch): the latest merged map and merged occupancy, every
// agent's latest alignment report, progress and last published revision.
// Reads only; writes nothing on DDS.
struct FleetObserver {
  std::unique_ptr<dds::Node> node;
  // The status reader's deadline misses (dds::kStatusLease without a
  // status, by Cyclone's clock; declared before the readers, so destroyed
  // after them).
  std::unique_ptr<dds::DeadlineMisses> status_deadlines;
  dds::Reader<fleetmap_dds_MergedMap> merged_reader;
  dds::Reader<fleetmap_dds_AlignmentReport> report_reader;
  dds::Reader<fleetmap_dds_AgentStatus> status_reader;
  dds::Reader<fleetmap_dds_MergedOccupancy> occupancy_reader;
  std::string program;  // names the tool in the message of a refused sample
  std::optional<MergedMapMessage> merged;
  std::map<std::string, AlignmentReport> reports;
  std::map<std::string, AgentHeard> agents;  // every agent heard of, by id
  std::optional<MergedOccupancyMessage> occupancy;
  // Which agents heard of are still sending status; one that is not is
  // silent (no status for dds::kStatusLease).
  dds::HeartbeatMonitor heartbeats{dds::kStatusLease};
  // The agents that went a lease without a status between the previous Poll
  // and the last, by the status reader's deadline (DeadlineMisses), whether or not
  // `heartbeats` saw it: a tool whose loop was busy through an agent's
  // lapse, and took its next status before it ever expired the last, still
  // learns that the agent fell silent. In id order, each once.
  std::vector<std::string> fell_silent;

  static Result<std::unique_ptr<FleetObserver>> Open(std::uint32_t domain,
                                                     const std::string& partition,
                                                     std::string program);

  // Takes every sample that has arrived. A merged map that fails validation
  // is refused with a message on stderr, and the one before it stays. An
  // agent whose last status is older than the lease stops being alive in
  // `heartbeats`; `fell_silent` is replaced.
  Status Poll();

  // Whether the merged map is settled and holds every merged agent at its
  // reported revision, with no report provisional.
  bool MergedMatchesReports() const;

  // Whether the merged occupancy holds agent `id` at `heard.revision`.
  bool OccupancyHolds(const std::string& id, const AgentHeard& heard) const;

  // Whether what the fleet published is merged: the merged map matches the
  // reports (MergedMatchesReports) where the merger reported on an agent or
  // published a merged map, and the merged occupancy holds every agent heard
  // of that has no report (a GNSS agent) at the revision its status last
  // named. A fleet may mix both kinds; one of neither kind is not settled
  // until its report or its occupancy arrives.
  bool Settled() const;

  // Whether agent `id` finished: its status says so, or the merger's report
  // relays it (agent_finished; the report outlives the agent, whose status
  // a tool that joined late or was cut off may never get).
  bool Finished(const std::string& id) const;

  // Every agent heard of by its status or a report, in id order.
  std::vector<std::string> AgentIds() const;

  // Whether some agent was heard of and every one heard of has finished.
  bool AgentsFinished() const;
};

}  // namespace fleetmap::tools

#endif  // FLEETMAP_TOOLS_FLEET_OBSERVER_H_
