#include "tools/fleet_observer.h"

#include <algorithm>
#include <iostream>
#include <set>
#include <utility>

#include "transport/convert.h"

namespace fleetmap::tools {

Result<std::unique_ptr<FleetObserver>> FleetObserver::Open(std::uint32_t domain,
                                                           const std::string& partition,
                                                           std::string program) {
  auto o = std::make_unique<FleetObserver>();
  o->program = std::move(program);
  auto node = dds::Node::Open(domain, partition);
  if (!node) return std::unexpected(node.error());
  o->node = std::move(*node);
  for (Status s :
       {o->node->endpoints.Open(o->merged_reader), o->node->endpoints.Open(o->report_reader),
        o->node->endpoints.Open(o->status_reader), o->node->endpoints.Open(o->occupancy_reader)}) {
    if (!s) return std::unexpected(s.error());
  }
  auto deadlines = dds::DeadlineMisses::Create(o->status_reader.get());
  if (!deadlines) return std::unexpected(deadlines.error());
  o->status_deadlines = std::move(*deadlines);
  return o;
}

Status FleetObserver::Poll() {
  auto m = merged_reader.Take([this](const fleetmap_dds_MergedMap& s, const dds::SampleMeta& meta) {
    if (!meta.valid_data) return;
    Result<MergedMapMessage> message = MergedMapFromIdl(s);
    if (!message) {
      std::cerr << program << ": merged map rejected: " << message.error() << "\n";
      return;
    }
    merged = std::move(*message);
  });
  if (!m) return std::unexpected(m.error());
  auto r = report_reader.Take(
      [this](const fleetmap_dds_AlignmentReport& s, const dds::SampleMeta& meta) {
        if (!meta.valid_data) return;
        AlignmentReport report = ReportFromIdl(s);
        reports[report.agent_id] = std::move(report);
      });
  if (!r) return std::unexpected(r.error());
  const auto now = dds::HeartbeatMonitor::Clock::now();
  std::set<std::string> heard;
  auto st = status_reader.Take([&](const fleetmap_dds_AgentStatus& s, const dds::SampleMeta& meta) {
    if (!meta.valid_data) return;
    const std::string id = dds::IdlString(s.agent_id);
    heartbeats.Heard(id, now);
    heard.insert(id);
    agents[id] = {s.progress, s.state == fleetmap_dds_kAgentFinished, s.revision};
  });
  if (!st) return std::unexpected(st.error());
  heartbeats.Expire(now);
  // A deadline missed by an agent not heard in this poll: silent now (Cyclone
  // may see the lapse before the lease of `heartbeats`, which counts from
  // when the status was taken). One heard in this poll is back already; its
  // next miss, a lease on, tells if it fell silent again.
  fell_silent.clear();
  if (status_deadlines) {
    fell_silent = dds::StatusDeadlineMisses(*status_deadlines, status_reader.get());
    for (const std::string& id : fell_silent) {
      if (!heard.contains(id)) heartbeats.Unregistered(id);
    }
  }
  auto oc = occupancy_reader.Take(
      [this](const fleetmap_dds_MergedOccupancy& s, const dds::SampleMeta& meta) {
        if (!meta.valid_data) return;
        Result<occupancy::SparseOccupancyMap> map = dds::FromIdl(s.occupancy);
        if (!map || s.agent_ids._length != s.agent_revisions._length) {
          std::cerr << program << ": merged occupancy rejected: "
                    << (map ? std::string("agent ids and revisions differ in length") : map.error())
                    << "\n";
          return;
        }
        MergedOccupancyMessage message;
        message.map = std::move(*map);
        for (std::uint32_t i = 0; i < s.agent_ids._length; ++i) {
          message.agents.emplace_back(dds::IdlString(s.agent_ids._buffer[i]),
                                      s.agent_revisions._buffer[i]);
        }
        occupancy = std::move(message);
      });
  if (!oc) return std::unexpected(oc.error());
  return {};
}

bool FleetObserver::MergedMatchesReports() const {
  if (!merged || merged->provisional) return false;
  for (const auto& [id, r] : reports) {
    if (r.provisional) return false;
    const bool in = r.verdict == AgentVerdict::kMerged || r.verdict == AgentVerdict::kAnchor;
    const bool found =
        std::any_of(merged->agents.begin(), merged->agents.end(),
                    [&](const auto& a) { return a == std::pair(id, r.merged_revision); });
    if (in != found) return false;
  }
  return true;
}

bool FleetObserver::OccupancyHolds(const std::string& id, const AgentHeard& heard) const {
  return occupancy &&
         std::any_of(occupancy->agents.begin(), occupancy->agents.end(),
                     [&](const auto& a) { return a == std::pair(id, heard.revision); });
}

bool FleetObserver::Settled() const {
  const bool hybrid = merged.has_value() || !reports.empty();
  if (hybrid && !MergedMatchesReports()) return false;
  for (const auto& [id, heard] : agents) {
    if (!reports.contains(id) && !OccupancyHolds(id, heard)) return false;
  }
  return hybrid || occupancy.has_value();
}

bool FleetObserver::Finished(const std::string& id) const {
  const auto heard = agents.find(id);
  if (heard != agents.end() && heard->second.finished) return true;
  const auto report = reports.find(id);
  return report != reports.end() && report->second.agent_finished;
}

std::vector<std::string> FleetObserver::AgentIds() const {
  std::set<std::string> ids;
  for (const auto& [id, heard] : agents) ids.insert(id);
  for (const auto& [id, report] : reports) ids.insert(id);
  return {ids.begin(), ids.end()};
}

bool FleetObserver::AgentsFinished() const {
  const std::vector<std::string> ids = AgentIds();
  return !ids.empty() && std::all_of(ids.begin(), ids.end(),
                                     [this](const std::string& id) { return Finished(id); });
}

}  // namespace fleetmap::tools
