#include "merger/merger_messages.h"

#include <fmt/format.h>

#include "core/io/map_file.h"

namespace fleetmap {

IdlMergedMap::IdlMergedMap(const FleetMerger& merger, const std::string& merger_id)
    : merger_id_(merger_id),
      anchor_(merger.anchor()),
      map_(std::make_unique<dds::IdlHybridMap>(merger.merged())) {
  for (const auto& [id, revision] : merger.placement()) {
    agent_ids_.push_back(id);
    revisions_.push_back(revision);
  }
  for (std::string& id : agent_ids_) agent_id_ptrs_.push_back(id.data());
  sample_.merger_id = merger_id_.data();
  sample_.anchor_agent_id = anchor_.data();
  sample_.agent_ids._buffer = agent_id_ptrs_.empty() ? nullptr : agent_id_ptrs_.data();
  sample_.agent_ids._length = sample_.agent_ids._maximum =
      static_cast<std::uint32_t>(agent_id_ptrs_.size());
  sample_.agent_ids._release = false;
  sample_.agent_revisions._buffer = revisions_.empty() ? nullptr : revisions_.data();
  sample_.agent_revisions._length = sample_.agent_revisions._maximum =
      static_cast<std::uint32_t>(revisions_.size());
  sample_.agent_revisions._release = false;
  sample_.provisional = merger.provisional();
  sample_.hybrid_map = map_->sample();
}

IdlAlignmentReport::IdlAlignmentReport(const AlignmentReport& report) : report_(report) {
  for (const Association& a : report_.associations) {
    associations_.push_back({a.user_id, a.prior_id});
  }
  sample_.agent_id = report_.agent_id.data();
  sample_.revision = report_.revision;
  sample_.verdict = static_cast<std::uint32_t>(report_.verdict);
  sample_.reason = report_.reason.data();
  sample_.merged_revision = report_.merged_revision;
  sample_.rotation_rad = report_.global_from_agent.angle();
  sample_.translation_x = report_.global_from_agent.translation().x();
  sample_.translation_y = report_.global_from_agent.translation().y();
  sample_.reference_agent_id = report_.reference_agent_id.data();
  sample_.associations._buffer = associations_.empty() ? nullptr : associations_.data();
  sample_.associations._length = sample_.associations._maximum =
      static_cast<std::uint32_t>(associations_.size());
  sample_.associations._release = false;
  sample_.v_ratio = report_.v_ratio;
  sample_.n_common = static_cast<std::uint32_t>(report_.n_common);
  sample_.candidates_tried = static_cast<std::uint32_t>(report_.candidates_tried);
  sample_.provisional = report_.provisional;
  sample_.agent_finished = report_.agent_finished;
}

AlignmentReport ReportFromIdl(const fleetmap_dds_AlignmentReport& s) {
  AlignmentReport r;
  r.agent_id = dds::IdlString(s.agent_id);
  r.revision = s.revision;
  r.verdict = s.verdict <= static_cast<std::uint32_t>(AgentVerdict::kInvalid)
                  ? static_cast<AgentVerdict>(s.verdict)
                  : AgentVerdict::kInvalid;
  r.reason = dds::IdlString(s.reason);
  r.merged_revision = s.merged_revision;
  r.global_from_agent = Rigid2d(s.rotation_rad, Eigen::Vector2d(s.translation_x, s.translation_y));
  r.reference_agent_id = dds::IdlString(s.reference_agent_id);
  for (std::uint32_t i = 0; i < s.associations._length; ++i) {
    r.associations.push_back({s.associations._buffer[i].agent_transmitter_id,
                              s.associations._buffer[i].global_transmitter_id});
  }
  r.v_ratio = s.v_ratio;
  r.n_common = static_cast<int>(s.n_common);
  r.candidates_tried = static_cast<int>(s.candidates_tried);
  r.provisional = s.provisional;
  r.agent_finished = s.agent_finished;
  return r;
}

Result<MergedMapMessage> MergedMapFromIdl(const fleetmap_dds_MergedMap& s) {
  MergedMapMessage m;
  m.merger_id = dds::IdlString(s.merger_id);
  m.anchor_agent_id = dds::IdlString(s.anchor_agent_id);
  m.provisional = s.provisional;
  if (s.agent_ids._length != s.agent_revisions._length) {
    return std::unexpected(fmt::format("agent_ids/agent_revisions: lengths {} and {} differ",
                                       s.agent_ids._length, s.agent_revisions._length));
  }
  for (std::uint32_t i = 0; i < s.agent_ids._length; ++i) {
    m.agents.emplace_back(dds::IdlString(s.agent_ids._buffer[i]), s.agent_revisions._buffer[i]);
  }
  Result<HybridMap> map = dds::FromIdl(s.hybrid_map, m.merger_id);
  if (!map) return std::unexpected("hybrid_map." + map.error());
  m.map = std::move(*map);
  return m;
}

}  // namespace fleetmap
