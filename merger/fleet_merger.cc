#include "merger/fleet_merger.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include <fmt/format.h>

#include "core/common/point_grid.h"
#include "core/io/map_file.h"
#include "core/io/options_file.h"
#include "core/matching/map_combiner.h"

namespace fleetmap {
namespace {

// FNV-1a, 32 bits: the global id of a transmitter derives from its first
// member's agent id and local id (stable while that member stays first).
std::uint32_t GlobalIdSeed(const std::string& agent_id, TransmitterId id) {
  std::uint32_t h = 2166136261u;
  const auto mix = [&h](unsigned char c) {
    h ^= c;
    h *= 16777619u;
  };
  for (const char c : agent_id) mix(static_cast<unsigned char>(c));
  mix(0);
  for (int shift = 0; shift < 32; shift += 8) mix(static_cast<unsigned char>(id >> shift));
  return h;
}

int CountReliable(const HybridMap& map, double max_std_m) {
  return static_cast<int>(
      std::count_if(map.transmitters.begin(), map.transmitters.end(),
                    [max_std_m](const Transmitter& t) { return IsReliable(t, max_std_m); }));
}

bool SameTransform(const Rigid2d& a, const Rigid2d& b) {
  return a.angle() == b.angle() && a.translation() == b.translation();
}

// Union-find over (placed agent, transmitter) nodes that never joins two
// transmitters of the same agent.
class TransmitterUnion {
 public:
  explicit TransmitterUnion(std::vector<int> agent_of_node)
      : parent_(agent_of_node.size()), agents_(agent_of_node.size()) {
    std::iota(parent_.begin(), parent_.end(), 0);
    for (std::size_t i = 0; i < agent_of_node.size(); ++i) agents_[i] = {agent_of_node[i]};
  }
  int Find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // False (and nothing joined) when both sides hold a transmitter of one agent.
  bool Join(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return true;
    for (const int agent : agents_[b]) {
      if (agents_[a].contains(agent)) return false;
    }
    if (agents_[a].size() < agents_[b].size()) std::swap(a, b);
    parent_[b] = a;
    agents_[a].insert(agents_[b].begin(), agents_[b].end());
    agents_[b].clear();
    return true;
  }

 private:
  std::vector<int> parent_;
  std::vector<std::set<int>> agents_;
};

}  // namespace

std::string_view AgentVerdictName(AgentVerdict verdict) {
  switch (verdict) {
    case AgentVerdict::kMerged:
      return "merged";
    case AgentVerdict::kAnchor:
      return "anchor";
    case AgentVerdict::kRejected:
      return "rejected";
    case AgentVerdict::kNotEnoughTransmitters:
      return "not enough reliable transmitters";
    case AgentVerdict::kWaitingForAnchor:
      return "waiting for an anchor";
    case AgentVerdict::kInvalid:
      return "invalid";
  }
  return "?";
}

bool operator==(const AlignmentReport& a, const AlignmentReport& b) {
  return a.agent_id == b.agent_id && a.revision == b.revision && a.verdict == b.verdict &&
         a.reason == b.reason && a.merged_revision == b.merged_revision &&
         SameTransform(a.global_from_agent, b.global_from_agent) &&
         a.reference_agent_id == b.reference_agent_id && a.associations == b.associations &&
         a.v_ratio == b.v_ratio && a.n_common == b.n_common &&
         a.candidates_tried == b.candidates_tried && a.provisional == b.provisional &&
         a.agent_finished == b.agent_finished;
}

Status MergerOptions::Validate() const {
  if (merger_id.empty()) return std::unexpected(std::string("merger_id: must not be empty"));
  if (!std::isfinite(hex_side_m) || hex_side_m <= 0.0) {
    return std::unexpected(fmt::format("hex_side_m: value {} must be finite and > 0", hex_side_m));
  }
  if (max_cells == 0) return std::unexpected(std::string("max_cells: value 0 must be >= 1"));
  if (max_transmitters == 0) {
    return std::unexpected(std::string("max_transmitters: value 0 must be >= 1"));
  }
  if (!std::isfinite(snapshot_period_s) || snapshot_period_s <= 0.0) {
    return std::unexpected(
        fmt::format("snapshot_period_s: value {} must be finite and > 0", snapshot_period_s));
  }
  if (!std::isfinite(ambiguity_distance_m) || ambiguity_distance_m <= 0.0) {
    return std::unexpected(
        fmt::format("ambiguity_distance_m: value {} must be finite and > 0", ambiguity_distance_m));
  }
  if (!std::isfinite(settle_after_s) || settle_after_s < 0.0) {
    return std::unexpected(
        fmt::format("settle_after_s: value {} must be finite and >= 0", settle_after_s));
  }
  if (reject_ambiguous && matching.selection == MatchingOptions::Selection::kFirstPassing) {
    return std::unexpected(std::string(
        "reject_ambiguous: needs every candidate checked (matching.selection best visibility "
        "or separated)"));
  }
  if (Status s = matching.Validate(); !s) return std::unexpected("matching." + s.error());
  const occupancy::JointOccupancyOptions& j = joint_occupancy;
  if (j.particles_per_fix < 1 || j.particles_per_fix > 1000) {
    return std::unexpected(fmt::format(
        "joint_occupancy.particles_per_fix: value {} must be in [1, 1000]", j.particles_per_fix));
  }
  for (const auto& [name, value] :
       {std::pair{"cell_m", j.cell_m}, {"map_height_m", j.map_height_m}}) {
    if (!std::isfinite(value) || value <= 0.0) {
      return std::unexpected(
          fmt::format("joint_occupancy.{}: value {} must be finite and > 0", name, value));
    }
  }
  if (!std::isfinite(j.bp.residual_threshold) || j.bp.residual_threshold < 0.0) {
    return std::unexpected(
        fmt::format("joint_occupancy.residual_threshold: value {} must be finite and >= 0",
                    j.bp.residual_threshold));
  }
  if (j.bp.max_iterations < 1) {
    return std::unexpected(
        fmt::format("joint_occupancy.max_iterations: value {} must be >= 1", j.bp.max_iterations));
  }
  if (!(j.bp.damping >= 0.0 && j.bp.damping < 1.0)) {
    return std::unexpected(
        fmt::format("joint_occupancy.damping: value {} must be in [0, 1)", j.bp.damping));
  }
  if (j.prior_top && !(*j.prior_top > 0.0 && *j.prior_top < 1.0)) {
    return std::unexpected(
        fmt::format("joint_occupancy.prior_top: value {} must be in (0, 1)", *j.prior_top));
  }
  if (!std::isfinite(j.bp.neighbour_coupling) || j.bp.neighbour_coupling < 0.0) {
    return std::unexpected(
        fmt::format("joint_occupancy.neighbour_coupling: value {} must be finite and >= 0",
                    j.bp.neighbour_coupling));
  }
  return {};
}

Result<MergerOptions> MergerOptionsFromProto(const proto::MergerConfig& config,
                                             const std::string& source) {
  MergerOptions o;
  if (config.has_merger_id()) o.merger_id = config.merger_id();
  if (config.has_anchor_agent_id()) o.anchor_agent_id = config.anchor_agent_id();
  if (config.has_hex_side_m()) o.hex_side_m = config.hex_side_m();
  if (Status s = CheckEnums(config.matching()); !s) {
    return std::unexpected(source + ": matching." + s.error());
  }
  o.matching = ApplyProto(config.matching(), MatchingOptions{});
  o.particle_grid_m = o.matching.particle_grid_m;
  if (config.has_max_cells()) o.max_cells = config.max_cells();
  if (config.has_max_transmitters()) o.max_transmitters = config.max_transmitters();
  if (config.has_snapshot_period_s()) o.snapshot_period_s = config.snapshot_period_s();
  if (config.has_reject_ambiguous()) o.reject_ambiguous = config.reject_ambiguous();
  if (config.has_ambiguity_distance_m()) o.ambiguity_distance_m = config.ambiguity_distance_m();
  if (config.has_settle_after_s()) o.settle_after_s = config.settle_after_s();
  if (config.has_occupancy_mode()) {
    if (config.occupancy_mode() == "sum_log_odds") {
      o.occupancy_mode = MergerOptions::OccupancyMode::kSumLogOdds;
    } else if (config.occupancy_mode() == "joint_loopy_bp") {
      o.occupancy_mode = MergerOptions::OccupancyMode::kJointLoopyBp;
    } else {
      return std::unexpected(fmt::format(
          "{}: occupancy_mode: value \"{}\" is not \"sum_log_odds\" or \"joint_loopy_bp\"", source,
          config.occupancy_mode()));
    }
  }
  if (config.has_joint_occupancy()) {
    const proto::JointOccupancyConfig& j = config.joint_occupancy();
    occupancy::JointOccupancyOptions& to = o.joint_occupancy;
    if (j.has_particles_per_fix()) to.particles_per_fix = j.particles_per_fix();
    if (j.has_cell_m()) to.cell_m = j.cell_m();
    if (j.has_map_height_m()) to.map_height_m = j.map_height_m();
    if (j.has_residual_threshold()) to.bp.residual_threshold = j.residual_threshold();
    if (j.has_max_iterations()) to.bp.max_iterations = j.max_iterations();
    if (j.has_warm_start()) to.warm_start = j.warm_start();
    if (j.has_damping()) to.bp.damping = j.damping();
    if (j.has_prior_top()) to.prior_top = j.prior_top();
    if (j.has_neighbour_coupling()) to.bp.neighbour_coupling = j.neighbour_coupling();
  }
  // Separated selection is itself a test of ambiguity (no candidate
  // elsewhere scores close); any other selection is made best visibility.
  if (o.reject_ambiguous && o.matching.selection != MatchingOptions::Selection::kSeparated) {
    o.matching.selection = MatchingOptions::Selection::kBestVisibility;
  }
  if (Status s = o.Validate(); !s) return std::unexpected(source + ": " + s.error());
  return o;
}

FleetMerger::FleetMerger(MergerOptions options)
    : options_(std::move(options)), merged_(HybridMap{}) {
  merged_.visibility = VisibilityMap(options_.hex_side_m);
  merged_.agent_id = options_.merger_id;
  merged_.frame_id = options_.merger_id + "/global";
  anchor_ = options_.anchor_agent_id;
}

std::uint64_t FleetMerger::latest_revision(const std::string& agent_id) const {
  const auto it = agents_.find(agent_id);
  return it == agents_.end() ? 0 : it->second.revision;
}

std::optional<std::string> FleetMerger::Check(const HybridMap& map) const {
  return CheckAgentMap(map, options_);
}

std::optional<std::string> CheckAgentMap(const HybridMap& map, const MergerOptions& options) {
  if (map.agent_id.empty()) return "agent_id: must not be empty";
  if (map.revision == 0) return "revision: value 0; revisions start at 1";
  if (map.visibility.hex_side_m() != options.hex_side_m) {
    return fmt::format("visibility.hex_side_m: value {} differs from the merger's {}",
                       map.visibility.hex_side_m(), options.hex_side_m);
  }
  if (map.visibility.num_cells() > options.max_cells) {
    return fmt::format("visibility: {} cells, more than max_cells = {}", map.visibility.num_cells(),
                       options.max_cells);
  }
  if (map.transmitters.size() > options.max_transmitters) {
    return fmt::format("transmitters: {} transmitters, more than max_transmitters = {}",
                       map.transmitters.size(), options.max_transmitters);
  }
  return std::nullopt;
}

AlignmentReport FleetMerger::Invalid(const std::string& agent_id, std::uint64_t revision,
                                     const std::string& reason) const {
  AlignmentReport report;
  if (const auto it = reports_.find(agent_id); it != reports_.end()) report = it->second;
  report.agent_id = agent_id;
  report.revision = revision;
  report.verdict = AgentVerdict::kInvalid;
  report.reason =
      fmt::format("revision {} rejected: {}; {}", revision, reason,
                  report.merged_revision == 0
                      ? std::string("nothing of this agent is merged")
                      : fmt::format("revision {} stays merged", report.merged_revision));
  return report;
}

PreparedAgentMap PrepareAgentMap(HybridMap map, const MatchingOptions& matching) {
  PreparedAgentMap prepared;
  if (UsesRayTables(matching)) {
    prepared.ray_prior = CompileRayPriorSide(map, matching);
  } else {
    prepared.prior_table = VisibilityMismatchEvaluator::CompilePrior(map.visibility);
  }
  prepared.map = std::move(map);
  return prepared;
}

std::vector<AlignmentReport> FleetMerger::Submit(std::vector<HybridMap> maps, SubmitMode mode,
                                                 SubmitInput input) {
  std::vector<PreparedAgentMap> prepared;
  prepared.reserve(maps.size());
  for (HybridMap& map : maps) prepared.push_back({std::move(map), nullptr, nullptr});
  return Submit(std::move(prepared), mode, input);
}

std::vector<AlignmentReport> FleetMerger::Submit(std::vector<PreparedAgentMap> maps,
                                                 SubmitMode mode, SubmitInput input) {
  std::vector<AlignmentReport> out;
  std::set<std::string> stored;
  prior_tables_.clear();
  for (auto& [map, prior_table, ray_prior] : maps) {
    const bool identified = !map.agent_id.empty() && map.revision != 0;
    if (identified && map.revision <= latest_revision(map.agent_id)) continue;  // duplicate, late
    std::optional<std::string> error = Check(map);
    if (!error && input == SubmitInput::kAny) {
      // The canonical form, as a map file or DDS sample holds it (cells in
      // (q, r) order, symmetric covariances), validated by the same rules:
      // equal content then accumulates and rounds alike, restored or not.
      Result<HybridMap> canonical = FromProto(ToProto(map));
      prior_table = nullptr;  // of the map before
      ray_prior = nullptr;
      if (canonical) {
        map = std::move(*canonical);
      } else {
        error = canonical.error();
      }
    }
    if (error) {
      out.push_back(Invalid(map.agent_id, map.revision, *error));
      continue;
    }
    const std::string id = map.agent_id;
    // The map a kept share of the sum was made of, kept until the sum no
    // longer holds that share (Fuse takes it out as it was made).
    if (const auto it = agents_.find(id); it != agents_.end() && !retired_.contains(id)) {
      const auto share = contributions_.find(id);
      if (share != contributions_.end() && share->second.revision == it->second.revision) {
        retired_.emplace(id, std::move(it->second));
      }
    }
    agents_[id] = std::move(map);
    if (prior_table != nullptr || ray_prior != nullptr) {
      CheckStageTables& tables = prior_tables_[id];
      tables.prior = std::move(prior_table);
      tables.ray_prior = std::move(ray_prior);
    } else {
      prior_tables_.erase(id);  // an earlier map's in this batch
    }
    stored.insert(id);
  }
  if (stored.empty()) return out;
  const std::map<std::string, AlignmentReport> before = reports_;
  if (mode == SubmitMode::kFast && FastUpdate(stored)) {
    provisional_ = true;
  } else {
    RebuildCanonical();
  }
  prior_tables_.clear();
  retired_.clear();
  std::vector<AlignmentReport> changed = ChangedReports(before, stored);
  out.insert(out.end(), changed.begin(), changed.end());
  return out;
}

std::vector<AlignmentReport> FleetMerger::Settle() {
  if (!provisional_) return {};
  const std::map<std::string, AlignmentReport> before = reports_;
  RebuildCanonical();
  return ChangedReports(before, {});
}

void FleetMerger::RebuildCanonical() {
  const bool was_provisional = provisional_;
  const std::uint64_t revision = merged_revision_;
  Rebuild();
  provisional_ = false;
  // From a provisional map, a new revision even when nothing moved: the sums
  // are made afresh and the map is no longer provisional, and subscribers
  // (who get the merged map when its revision changes) must learn that.
  if (was_provisional && merged_revision_ == revision) merged_.revision = ++merged_revision_;
}

std::vector<AlignmentReport> FleetMerger::ChangedReports(
    const std::map<std::string, AlignmentReport>& before,
    const std::set<std::string>& stored) const {
  std::vector<AlignmentReport> out;
  for (const auto& [id, report] : reports_) {
    const auto old = before.find(id);
    if (stored.contains(id) || old == before.end() || !(old->second == report)) {
      out.push_back(report);
    }
  }
  return out;
}

const MatchResult& FleetMerger::PairMatch(const HybridMap& agent, const HybridMap& reference) {
  const PairKey key{agent.agent_id, agent.revision, reference.agent_id, reference.revision};
  if (const auto it = cache_.find(key); it != cache_.end()) return it->second;
  // The reference is the thesis' user map, the agent's the prior moved onto it.
  Result<MatchResult> r =
      MatchMaps(reference, agent, options_.matching, TablesFor(agent, reference));
  MatchResult result;
  if (r) {
    result = std::move(*r);
  } else {
    result.verdict = MatchVerdict::kRejected;
    result.reason = r.error();
  }
  if (options_.reject_ambiguous && result.verdict == MatchVerdict::kMerged) {
    // Another passing candidate that puts the agent elsewhere: ambiguous.
    const Rigid2d& accepted = result.user_from_prior;
    for (const CandidateCheck& c : result.tried) {
      if (c.outcome != CheckOutcome::kPassedNotBest) continue;
      const Rigid2d& other = result.candidates[c.candidate_index].user_from_prior;
      const double farthest = FarthestDisplacement(accepted, other, agent.transmitters);
      if (farthest > options_.ambiguity_distance_m) {
        result.verdict = MatchVerdict::kRejected;
        result.reason = fmt::format(
            "ambiguous: candidates {} and {} both pass the check stage (V_ratio {:.3f} and "
            "{:.3f}) but place transmitters up to {:.1f} m apart",
            *result.accepted_candidate, c.candidate_index, result.mismatch.v_ratio().value_or(0.0),
            c.mismatch.v_ratio().value_or(0.0), farthest);
        break;
      }
    }
  }
  return cache_.emplace(key, std::move(result)).first->second;
}

void FleetMerger::Rebuild() {
  // 1. The anchor.
  if (anchor_.empty()) {
    for (const auto& [id, entry] : agents_) {
      if (CountReliable(entry, options_.matching.reliable_max_std_m) >= options_.matching.nt) {
        anchor_ = id;
        break;
      }
    }
  }
  std::vector<Placement> placed;
  std::set<PairKey> used;
  const auto anchor_it = agents_.find(anchor_);
  if (anchor_it != agents_.end()) {
    placed.push_back(
        {anchor_, &anchor_it->second, "", Rigid2d::Identity(), Rigid2d::Identity(), {}});
  }
  // 2. Place agents one at a time, smallest id first, until none matches.
  std::set<std::string> unplaced;
  for (const auto& [id, entry] : agents_) {
    if (id != anchor_) unplaced.insert(id);
  }
  std::map<std::string, std::vector<const MatchResult*>> failures;
  for (bool progress = !placed.empty(); progress;) {
    progress = false;
    failures.clear();
    for (const std::string& id : unplaced) {
      const HybridMap& map = agents_.at(id);
      for (const Placement& ref : placed) {
        const MatchResult& r = PairMatch(map, *ref.map);
        used.insert({map.agent_id, map.revision, ref.map->agent_id, ref.map->revision});
        if (r.verdict == MatchVerdict::kMerged) {
          // r.user_from_prior is reference_from_agent.
          placed.push_back(
              {id, &map, ref.id, r.user_from_prior, ref.global_from_agent * r.user_from_prior, r});
          progress = true;
          break;
        }
        failures[id].push_back(&r);
      }
      if (progress) {
        const std::string placed_id = id;  // id refers into unplaced
        unplaced.erase(placed_id);
        break;
      }
    }
  }

  std::map<std::string, AlignmentReport> reports;
  for (const std::string& id : unplaced) {
    AlignmentReport report;
    report.agent_id = id;
    report.revision = agents_.at(id).revision;
    if (placed.empty()) {
      report.verdict = AgentVerdict::kWaitingForAnchor;
      report.reason =
          anchor_.empty()
              ? fmt::format("no agent has {} reliable transmitters yet", options_.matching.nt)
              : fmt::format("the anchor agent {} has not published yet", anchor_);
    } else {
      const auto& tried = failures[id];
      const bool any_candidates = std::any_of(tried.begin(), tried.end(), [](const MatchResult* r) {
        return r->verdict != MatchVerdict::kNotEnoughReliableTransmitters;
      });
      report.verdict =
          any_candidates ? AgentVerdict::kRejected : AgentVerdict::kNotEnoughTransmitters;
      for (const MatchResult* r : tried)
        report.candidates_tried += static_cast<int>(r->tried.size());
      report.reason =
          fmt::format("matched none of the {} merged maps; against {}: {}", placed.size(),
                      placed.front().id, tried.empty() ? "" : tried.front()->reason);
    }
    reports[id] = std::move(report);
  }
  std::erase_if(cache_, [&used](const auto& kv) { return !used.contains(kv.first); });
  Fuse(std::move(placed), std::move(reports), /*incremental=*/false);
}

CheckStageTables FleetMerger::ReferenceTables(const HybridMap& reference) {
  auto& [revision, tables] = reference_tables_[reference.agent_id];
  if ((tables.user == nullptr && tables.ray_user == nullptr) || revision != reference.revision) {
    tables = {};
    if (UsesRayTables(options_.matching)) {
      tables.ray_user = CompileRayUserSide(reference, options_.matching);
    } else {
      tables.user = VisibilityMismatchEvaluator::CompileUser(reference.visibility);
    }
    revision = reference.revision;
  }
  return tables;
}

CheckStageTables FleetMerger::TablesFor(const HybridMap& agent, const HybridMap& reference) {
  CheckStageTables tables = ReferenceTables(reference);
  if (const auto it = prior_tables_.find(agent.agent_id); it != prior_tables_.end()) {
    tables.prior = it->second.prior;
    tables.ray_prior = it->second.ray_prior;
  }
  return tables;
}

bool FleetMerger::FastUpdate(const std::set<std::string>& stored) {
  if (placed_.empty()) return false;
  std::vector<Placement> placed = placed_;
  std::map<std::string, std::size_t> index_of;
  std::size_t found = 0;
  for (std::size_t p = 0; p < placed.size(); ++p) {
    Placement& entry = placed[p];
    index_of[entry.id] = p;
    if (!stored.contains(entry.id)) continue;
    ++found;
    if (p == 0) continue;  // the anchor stays at the identity
    const HybridMap& reference = *placed[index_of.at(entry.reference)].map;
    // The earlier match's rivals are judged beside it, so that the fast path
    // asks what the full match asked: the lead of the separated selection,
    // the outsupported rule.
    const MatchingOptions& m = options_.matching;
    const std::vector<std::vector<Association>> rivals =
        RivalAssociations(entry.match, entry.map->transmitters,
                          m.outsupported_distance_m > 0.0
                              ? std::min(m.separation_distance_m, m.outsupported_distance_m)
                              : m.separation_distance_m);
    Result<MatchResult> verified =
        VerifyMatch(reference, *entry.map, entry.match.associations, options_.matching,
                    TablesFor(*entry.map, reference), rivals);
    if (!verified || verified->verdict != MatchVerdict::kMerged) return false;
    entry.match = std::move(*verified);
    entry.reference_from_agent = entry.match.user_from_prior;
  }
  if (found != stored.size()) return false;  // an agent not merged yet
  for (std::size_t p = 1; p < placed.size(); ++p) {
    placed[p].global_from_agent =
        placed[index_of.at(placed[p].reference)].global_from_agent * placed[p].reference_from_agent;
  }
  std::map<std::string, AlignmentReport> unplaced;
  for (const auto& [id, report] : reports_) {
    if (!index_of.contains(id)) unplaced.emplace(id, report);
  }
  Fuse(std::move(placed), std::move(unplaced), /*incremental=*/true);
  return true;
}

void FleetMerger::Fuse(std::vector<Placement> placed,
                       std::map<std::string, AlignmentReport> reports, bool incremental) {
  // 3. Global transmitters.
  std::vector<int> agent_of_node;
  std::vector<std::size_t> first_node(placed.size());
  for (std::size_t p = 0; p < placed.size(); ++p) {
    first_node[p] = agent_of_node.size();
    agent_of_node.insert(agent_of_node.end(), placed[p].map->transmitters.size(),
                         static_cast<int>(p));
  }
  std::vector<absl::flat_hash_map<TransmitterId, int>> node_of(placed.size());
  for (std::size_t p = 0; p < placed.size(); ++p) {
    const auto& txs = placed[p].map->transmitters;
    for (std::size_t i = 0; i < txs.size(); ++i) {
      node_of[p][txs[i].id] = static_cast<int>(first_node[p] + i);
    }
  }
  std::map<std::string, std::size_t> index_of;
  for (std::size_t p = 0; p < placed.size(); ++p) index_of[placed[p].id] = p;
  TransmitterUnion components(agent_of_node);
  for (std::size_t p = 1; p < placed.size(); ++p) {
    const std::size_t ref = index_of.at(placed[p].reference);
    for (const Association& a : placed[p].match.associations) {
      // On the fast path a reference's newer revision may lack a transmitter
      // an agent was associated with: that association is gone.
      const auto user = node_of[ref].find(a.user_id);
      if (user == node_of[ref].end()) continue;
      (void)components.Join(user->second, node_of[p].at(a.prior_id));
    }
  }
  // 3b. A transmitter its reference does not hold (or did not associate)
  // would stay apart although another placed agent's estimate of it lies
  // right there, and so would two chains of references that each brought it
  // in: in placement order, each transmitter of an agent joins the global
  // transmitter of the nearest earlier-placed agent's transmitter in the
  // global frame, within the association distance, when no third global
  // transmitter has one that near (the extension step of 3.3.1.1 against the
  // whole fleet rather than the reference only; nearest pairs first; never
  // two transmitters of one agent, which TransmitterUnion refuses).
  std::vector<Eigen::Vector2d> global_position(agent_of_node.size());
  for (std::size_t p = 0; p < placed.size(); ++p) {
    const auto& txs = placed[p].map->transmitters;
    for (std::size_t i = 0; i < txs.size(); ++i) {
      global_position[first_node[p] + i] = placed[p].global_from_agent * txs[i].position;
    }
  }
  // Every transmitter in a grid of cells as large as the join distance, so
  // that each looks at its 3 x 3 neighbouring cells only; nodes are numbered
  // in placement order, so an earlier-placed agent's are those below
  // first_node[p].
  const double join_distance = options_.matching.association_distance_m;
  const PointGrid grid(global_position, join_distance);
  for (std::size_t p = 1; p < placed.size(); ++p) {
    struct Candidate {
      double distance;
      int node;   // agent p's
      int other;  // an earlier-placed agent's
    };
    std::vector<Candidate> candidates;
    const int begin = static_cast<int>(first_node[p]);
    const int end = begin + static_cast<int>(placed[p].map->transmitters.size());
    for (int n = begin; n < end; ++n) {
      const int own = components.Find(n);
      int nearest = -1, nearest_root = -1;
      double best = join_distance;
      bool clear = true;
      grid.ForEachNear(global_position[n], join_distance, [&](std::size_t i) {
        const int m = static_cast<int>(i);
        if (m >= begin) return false;  // agent p's own, or placed later
        const double d = (global_position[m] - global_position[n]).norm();
        if (d > join_distance) return false;
        const int root = components.Find(m);
        if (root == own) return false;
        if (nearest_root >= 0 && root != nearest_root) clear = false;
        nearest_root = root;
        // Ties go to the earlier node, so the order of the cells does not
        // matter.
        if (d < best || (d == best && (nearest < 0 || m < nearest))) {
          best = d;
          nearest = m;
        }
        return false;
      });
      if (nearest >= 0 && clear) candidates.push_back({best, n, nearest});
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
      return x.distance < y.distance || (x.distance == y.distance && x.node < y.node);
    });
    for (const Candidate& c : candidates) (void)components.Join(c.node, c.other);
  }
  // Members per component, in node order (placement order, then map order).
  std::map<int, std::vector<int>> members;
  for (int n = 0; n < static_cast<int>(agent_of_node.size()); ++n) {
    members[components.Find(n)].push_back(n);
  }
  std::vector<std::vector<int>> ordered;
  for (auto& [root, nodes] : members) ordered.push_back(std::move(nodes));
  std::sort(ordered.begin(), ordered.end(),
            [](const auto& a, const auto& b) { return a.front() < b.front(); });
  const auto transmitter_of = [&](int node, std::size_t& p) -> const Transmitter& {
    p = static_cast<std::size_t>(agent_of_node[node]);
    return placed[p].map->transmitters[node - first_node[p]];
  };
  std::vector<TransmitterId> global_of_node(agent_of_node.size());
  std::set<TransmitterId> taken;
  HybridMap merged;
  merged.agent_id = options_.merger_id;
  merged.frame_id = options_.merger_id + "/global";
  merged.visibility = VisibilityMap(options_.hex_side_m);
  for (const std::vector<int>& nodes : ordered) {
    std::size_t p = 0;
    const Transmitter& first = transmitter_of(nodes.front(), p);
    TransmitterId gid = GlobalIdSeed(placed[p].id, first.id);
    while (!taken.insert(gid).second) ++gid;
    Transmitter fused = TransformTransmitter(first, placed[p].global_from_agent);
    for (std::size_t k = 1; k < nodes.size(); ++k) {
      const Transmitter& t = transmitter_of(nodes[k], p);
      fused = MergeTransmitters(fused, TransformTransmitter(t, placed[p].global_from_agent),
                                options_.particle_grid_m);
    }
    fused.id = gid;
    merged.transmitters.push_back(std::move(fused));
    for (const int n : nodes) global_of_node[n] = gid;
  }
  std::sort(merged.transmitters.begin(), merged.transmitters.end(),
            [](const Transmitter& a, const Transmitter& b) { return a.id < b.id; });

  // 4. Visibility: the sum of the placed maps in the global frame.
  // Each agent's share is its map moved and renamed (VisibilityMap::Moved),
  // added into the sum without being built; what it was made of (revision,
  // transform, renaming) is kept between rebuilds. Incrementally (same
  // agents placed as before), a share whose revision, transform or renaming
  // changed is taken out of the previous sum as it was made (from the map
  // its revision names: the stored one, or the one this Submit replaced,
  // retired_) and the new one put in; otherwise every share is added in
  // placement order, which makes the sum reproducible.
  std::vector<std::pair<std::string, std::uint64_t>> placement;
  for (const Placement& p : placed) placement.emplace_back(p.id, p.map->revision);
  bool same_agents = placement.size() == placement_.size();
  for (std::size_t p = 0; same_agents && p < placement.size(); ++p) {
    same_agents = placement[p].first == placement_[p].first;
  }
  const bool provisional = incremental;
  // The map a kept share was made of, or null when it is not at hand.
  const auto source_of = [&](const std::string& id, const Contribution& c) -> const HybridMap* {
    if (const auto it = agents_.find(id); it != agents_.end() && it->second.revision == c.revision)
      return &it->second;
    if (const auto it = retired_.find(id);
        it != retired_.end() && it->second.revision == c.revision)
      return &it->second;
    return nullptr;
  };
  incremental = incremental && same_agents;
  for (std::size_t p = 0; incremental && p < placed.size(); ++p) {
    const auto cached = contributions_.find(placed[p].id);
    incremental = cached != contributions_.end() && source_of(placed[p].id, cached->second);
  }
  if (incremental) merged.visibility = std::move(merged_.visibility);
  std::map<std::string, Contribution> contributions;
  for (std::size_t p = 0; p < placed.size(); ++p) {
    std::vector<std::pair<TransmitterId, TransmitterId>> renaming;
    for (const auto& [local, node] : node_of[p]) renaming.emplace_back(local, global_of_node[node]);
    std::sort(renaming.begin(), renaming.end());
    Contribution share{placed[p].map->revision,
                       placed[p].global_from_agent,
                       std::move(renaming),
                       /*moved=*/p != 0,
                       {}};
    const auto cached = contributions_.find(placed[p].id);
    // The same map moved alike lands where it landed: its landings are kept.
    const bool lands_alike =
        cached != contributions_.end() && cached->second.revision == share.revision &&
        SameTransform(cached->second.global_from_agent, share.global_from_agent) &&
        cached->second.moved == share.moved &&
        cached->second.landed.size() == placed[p].map->visibility.num_cells();
    const bool same = lands_alike && cached->second.renaming == share.renaming;
    // The anchor's cells stay where they are (its transform is the identity).
    const absl::flat_hash_map<TransmitterId, TransmitterId> rename(share.renaming.begin(),
                                                                   share.renaming.end());
    VisibilityMap::Moved part{&placed[p].map->visibility,
                              share.moved ? &share.global_from_agent : nullptr, &rename};
    if (lands_alike) {
      share.landed = std::move(cached->second.landed);
    } else {
      share.landed = merged.visibility.Landings(part);
    }
    part.landed = &share.landed;
    if (!incremental) {
      merged.visibility.AddMoved(part);  // a sum made afresh
    } else if (!same) {
      const Contribution& old = cached->second;
      const absl::flat_hash_map<TransmitterId, TransmitterId> old_rename(old.renaming.begin(),
                                                                         old.renaming.end());
      const VisibilityMap::Moved old_part{&source_of(placed[p].id, old)->visibility,
                                          old.moved ? &old.global_from_agent : nullptr, &old_rename,
                                          lands_alike ? &share.landed : &old.landed};
      merged.visibility.ReplaceMoved(old_part, part);
    }
    contributions.emplace(placed[p].id, std::move(share));
    merged.creation_time_unix_ns =
        std::max(merged.creation_time_unix_ns, placed[p].map->creation_time_unix_ns);
  }

  if (incremental) {
    // Taking a share out of a sum can leave a rounding residue ((a + b) - a
    // - b need not be 0) in a counter whose global transmitter id is gone
    // (every share holding it was renamed): drop such counters, so that the
    // merged map never names a transmitter it does not have. Only ids of
    // the previous merged map can be left over.
    std::set<TransmitterId> current;
    for (const Transmitter& t : merged.transmitters) current.insert(t.id);
    std::set<TransmitterId> gone;
    for (const Transmitter& t : merged_.transmitters) {
      if (!current.contains(t.id)) gone.insert(t.id);
    }
    if (!gone.empty()) {
      VisibilityMap residue(merged.visibility.hex_side_m());
      for (const VisibilityMap::Cell& cell : merged.visibility.cells()) {
        for (const TxCounters& t : cell.counters) {
          if (gone.contains(t.id)) residue.Add(cell.cell, t.id, t.seen, t.not_seen);
        }
      }
      merged.visibility.SubtractMap(residue);  // x - x: exactly 0, dropped
    }
  }

  // Reports.
  for (std::size_t p = 0; p < placed.size(); ++p) {
    AlignmentReport report;
    report.agent_id = placed[p].id;
    report.revision = placed[p].map->revision;
    report.merged_revision = placed[p].map->revision;
    report.global_from_agent = placed[p].global_from_agent;
    for (const auto& [local, node] : node_of[p]) {
      report.associations.push_back({local, global_of_node[node]});
    }
    std::sort(report.associations.begin(), report.associations.end());
    if (p == 0) {
      report.verdict = AgentVerdict::kAnchor;
      report.reason = "defines the global frame";
    } else {
      const MatchResult& r = placed[p].match;
      report.verdict = AgentVerdict::kMerged;
      report.reference_agent_id = placed[p].reference;
      report.v_ratio = r.mismatch.v_ratio().value_or(-1.0);
      report.n_common = r.mismatch.n_common;
      report.candidates_tried = static_cast<int>(r.tried.size());
      report.reason = fmt::format("matched against {}: {}", placed[p].reference, r.reason);
    }
    reports[report.agent_id] = std::move(report);
  }
  for (auto& [id, report] : reports) report.provisional = provisional;

  bool changed = placement != placement_;
  for (const auto& [id, report] : reports) {
    const auto old = reports_.find(id);
    const bool was_merged = old != reports_.end() && old->second.merged_revision != 0;
    if (report.merged_revision != 0 &&
        (!was_merged || !SameTransform(old->second.global_from_agent, report.global_from_agent) ||
         old->second.associations != report.associations)) {
      changed = true;
    }
  }
  if (changed) ++merged_revision_;
  merged.revision = merged_revision_;
  merged_ = std::move(merged);
  contributions_ = std::move(contributions);
  placement_ = std::move(placement);
  placed_ = std::move(placed);
  reports_ = std::move(reports);
}

proto::MergerState FleetMerger::ToState() const {
  proto::MergerState state;
  state.set_merger_id(options_.merger_id);
  state.set_anchor_agent_id(anchor_);
  state.set_merged_revision(merged_revision_);
  for (const auto& [id, entry] : agents_) {
    proto::MergerAgentState& a = *state.add_agents();
    a.set_agent_id(id);
    *a.mutable_latest() = ToProto(entry);
  }
  *state.mutable_merged() = ToProto(merged_);
  return state;
}

Result<FleetMerger> FleetMerger::FromState(const proto::MergerState& state, MergerOptions options) {
  if (state.merger_id() != options.merger_id) {
    return std::unexpected(fmt::format("merger_id: the state is of merger \"{}\", not \"{}\"",
                                       state.merger_id(), options.merger_id));
  }
  if (!options.anchor_agent_id.empty() && !state.anchor_agent_id().empty() &&
      state.anchor_agent_id() != options.anchor_agent_id) {
    return std::unexpected(
        fmt::format("anchor_agent_id: the state's anchor \"{}\" is not the configured \"{}\"",
                    state.anchor_agent_id(), options.anchor_agent_id));
  }
  FleetMerger merger(std::move(options));
  if (merger.anchor_.empty()) merger.anchor_ = state.anchor_agent_id();
  for (int i = 0; i < state.agents_size(); ++i) {
    const proto::MergerAgentState& a = state.agents(i);
    const auto load = [&](const proto::HybridMap& m, std::string_view field) -> Result<HybridMap> {
      Result<HybridMap> map = FromProto(m);
      if (!map) return std::unexpected(fmt::format("agents[{}].{}.{}", i, field, map.error()));
      if (map->agent_id != a.agent_id()) {
        return std::unexpected(fmt::format("agents[{}].{}.agent_id: \"{}\" is not \"{}\"", i, field,
                                           map->agent_id, a.agent_id()));
      }
      if (const auto error = merger.Check(*map)) {
        return std::unexpected(fmt::format("agents[{}].{}.{}", i, field, *error));
      }
      return map;
    };
    Result<HybridMap> latest = load(a.latest(), "latest");
    if (!latest) return std::unexpected(latest.error());
    if (!merger.agents_.emplace(a.agent_id(), std::move(*latest)).second) {
      return std::unexpected(
          fmt::format("agents[{}].agent_id: \"{}\" appears twice", i, a.agent_id()));
    }
  }
  merger.Rebuild();
  merger.merged_revision_ = state.merged_revision();
  merger.merged_.revision = state.merged_revision();
  return merger;
}

}  // namespace fleetmap
