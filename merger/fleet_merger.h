#ifndef FLEETMAP_MERGER_FLEET_MERGER_H_
#define FLEETMAP_MERGER_FLEET_MERGER_H_

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "core/common/result.h"
#include "core/map/hybrid_map.h"
#include "core/matching/map_matcher.h"
#include "core/matching/matching_options.h"
#include "core/occupancy/joint_occupancy.h"
#include "core/visibility/mismatch_evaluator.h"
#include "idl/fleet.pb.h"

// The merger's algorithm, free of DDS (docs/merger.md): it keeps every agent's
// latest map, aligns each into the global frame and fuses them.
namespace fleetmap {

struct MergerOptions {
  std::string merger_id = "merger";
  std::string anchor_agent_id;  // empty: the first agent with >= nt reliable transmitters
  double hex_side_m = 1.0;
  MatchingOptions matching;
  std::size_t max_cells = 2'000'000;
  std::size_t max_transmitters = 10'000;
  double snapshot_period_s = 1.0;  // used by the service, not here
  double particle_grid_m = 0.1;    // = matching.particle_grid_m
  // A match is rejected as ambiguous when another candidate that passed the
  // check stage moves some transmitter of the agent more than
  // ambiguity_distance_m from where the accepted candidate puts it.
  bool reject_ambiguous = true;
  double ambiguity_distance_m = 2.0;
  // Used by the service: fast updates while maps keep arriving, the canonical
  // map once none has arrived for this long; 0: canonical only.
  double settle_after_s = 0.5;
  // GNSS agents' occupancy: summed log-odds maps, or one joint loopy BP
  // over their readings (core/occupancy/joint_occupancy.h).
  enum class OccupancyMode { kSumLogOdds, kJointLoopyBp };
  OccupancyMode occupancy_mode = OccupancyMode::kSumLogOdds;
  occupancy::JointOccupancyOptions joint_occupancy;

  Status Validate() const;
};

// Reads config/merger.txtpb-style files (proto::MergerConfig) over the
// defaults; unknown keys and invalid values are errors naming file and field.
Result<MergerOptions> MergerOptionsFromProto(const proto::MergerConfig& config,
                                             const std::string& source);

enum class AgentVerdict {
  kMerged,                 // aligned and fused
  kAnchor,                 // defines the global frame
  kRejected,               // no candidate against any merged map passed the check stage
  kNotEnoughTransmitters,  // no merged map gave the method enough reliable transmitters
  kWaitingForAnchor,       // no anchor yet
  kInvalid,                // the sample broke a validation rule; nothing changed
};
std::string_view AgentVerdictName(AgentVerdict verdict);

// How Submit derives the merged map.
enum class SubmitMode {
  // As a pure function of the latest maps (the class comment): every pair
  // whose revisions changed is matched again with the full method.
  kCanonical,
  // While every submitted agent is already merged: each keeps its alignment
  // when VerifyMatch re-verifies its earlier associations against its
  // reference's latest map (one check-stage evaluation instead of a search
  // with every candidate checked), the global transforms follow, and the sum
  // is updated for the changed shares only (VisibilityMap::SubtractMap).
  // Anything else (a new or unmerged agent, a failed verification) falls
  // back to kCanonical. The result is provisional: Settle() recomputes the
  // canonical map, which the fast path can differ from (a better candidate
  // the search would find, an ambiguity, an agent that would now match, the
  // last bits of a sum).
  kFast,
};
// What Submit may assume of its maps.
enum class SubmitInput {
  kAny,      // validated and brought to canonical form (FromProto(ToProto(map)))
  kDecoded,  // made by FromProto (as dds::FromIdl makes them): not done again
};

struct AlignmentReport {
  std::string agent_id;
  std::uint64_t revision = 0;  // the revision this report is about
  AgentVerdict verdict = AgentVerdict::kWaitingForAnchor;
  std::string reason;
  // The revision merged now (0: none) and its transform.
  std::uint64_t merged_revision = 0;
  Rigid2d global_from_agent;
  std::string reference_agent_id;  // matched against; empty for the anchor
  // user_id: the agent's transmitter; prior_id: the merged map's.
  std::vector<Association> associations;
  double v_ratio = -1.0;  // of the accepted candidate; -1 when none
  int n_common = 0;
  int candidates_tried = 0;
  // Made on the fast path (SubmitMode::kFast): Settle() may change it.
  bool provisional = false;
  // The agent's status named `revision` as its last (it finished). Set by
  // the merger's service, which reads the status topic; FleetMerger itself
  // never sets it.
  bool agent_finished = false;

  friend bool operator==(const AlignmentReport&, const AlignmentReport&);
};

// Keeps the latest valid map of every agent and derives the merged map from
// them. The derivation is a pure function of (latest maps, the anchor, the
// options), computed anew after every change, so that duplicated, reordered
// or delayed samples, a late merger and a restart from a snapshot all give
// the same merged map. In particular an agent whose latest revision matches
// nothing is not merged, even if an older revision was: which older
// revisions a merger saw depends on when it ran (KEEP_LAST 1 delivers only
// the latest to a late reader), and the result must not (docs/merger.md):
//
//  1. The anchor (configured, or the first agent whose map has at least nt
//     reliable transmitters; sticky once chosen) is placed at the identity.
//  2. Repeatedly, the unplaced agent with the smallest id that matches a
//     placed agent (tried in placement order) with the configured method and
//     the check stage is placed: global_from_agent = global_from_reference *
//     reference_from_agent. Pairwise results are cached by (agent, revision,
//     reference, revision).
//  3. Transmitters joined by the accepted associations form one global
//     transmitter (two transmitters of one agent are never joined); then,
//     in placement order, an agent's transmitter that is still alone joins
//     the nearest earlier-placed agent's transmitter in the global frame
//     within the association distance, when no other global transmitter
//     has one that near (docs/merger.md, "Global transmitters"); its
//     estimate fuses the members' (MergeTransmitters) in placement order; its
//     id is derived from its first member's (agent id, transmitter id).
//  4. The visibility counters are the sum over placed agents of their maps
//     moved into the global frame (3.3.2, eqs. 3.15, 3.16), renamed to global
//     ids: never a history added up.
// The rules FleetMerger::Submit checks a map by before storing it (agent id,
// revision, hex size, max_cells, max_transmitters); nullopt when it passes,
// else the reason, naming the field and the value.
std::optional<std::string> CheckAgentMap(const HybridMap& map, const MergerOptions& options);

// An agent map with the check stage's table of it as the prior map
// (VisibilityMismatchEvaluator::CompilePrior, or with rays on the fused
// evaluator, UsesRayTables(matching), its ray side: CompileRayPriorSide),
// made where the map was decoded: the service's decoding thread makes it for
// every map it decodes, so that the merging thread re-verifies the map
// (SubmitMode::kFast) or matches it without making it (docs/merger.md, "Two
// threads").
struct PreparedAgentMap {
  HybridMap map;
  std::shared_ptr<const VisibilityMismatchEvaluator::PriorTable> prior_table;  // null: none
  std::shared_ptr<const VisibilityMismatchEvaluator::RayPriorSide> ray_prior;  // null: none
};
PreparedAgentMap PrepareAgentMap(HybridMap map, const MatchingOptions& matching);

class FleetMerger {
 public:
  explicit FleetMerger(MergerOptions options);

  // Takes a batch of decoded agent maps. A map is ignored when its revision
  // is not above the stored one (a duplicate or a late sample), rejected
  // with a kInvalid report when it breaks a rule (hex size, sizes, empty
  // agent id, revision 0), else stored. Then the merged map is rebuilt.
  // Returns one report per stored or rejected map, plus one for every other
  // agent whose alignment changed.
  std::vector<AlignmentReport> Submit(std::vector<HybridMap> maps,
                                      SubmitMode mode = SubmitMode::kCanonical,
                                      SubmitInput input = SubmitInput::kAny);
  // The same, with the prior tables of the maps made before (each of its
  // map exactly as given; with SubmitInput::kAny, which may bring a map to
  // another cell order, they are not used). The result is the same.
  std::vector<AlignmentReport> Submit(std::vector<PreparedAgentMap> maps,
                                      SubmitMode mode = SubmitMode::kCanonical,
                                      SubmitInput input = SubmitInput::kAny);

  // True after a kFast update until Settle().
  bool provisional() const { return provisional_; }
  // Recomputes the canonical merged map after kFast updates; returns the
  // reports that changed (none when not provisional).
  std::vector<AlignmentReport> Settle();

  // A sample that could not be decoded: a kInvalid report; nothing changes.
  AlignmentReport Invalid(const std::string& agent_id, std::uint64_t revision,
                          const std::string& reason) const;

  const HybridMap& merged() const { return merged_; }
  // Increases whenever the merged map's content changes.
  std::uint64_t merged_revision() const { return merged_revision_; }
  const std::string& anchor() const { return anchor_; }
  // The agents merged, in placement order, with the revision merged.
  const std::vector<std::pair<std::string, std::uint64_t>>& placement() const { return placement_; }
  // The current report of every known agent, by agent id.
  const std::map<std::string, AlignmentReport>& reports() const { return reports_; }
  std::uint64_t latest_revision(const std::string& agent_id) const;

  proto::MergerState ToState() const;
  // Restores a snapshot (validating every map in it) and rebuilds.
  static Result<FleetMerger> FromState(const proto::MergerState& state, MergerOptions options);

 private:
  using PairKey = std::tuple<std::string, std::uint64_t, std::string, std::uint64_t>;

  // A placed agent: how it is aligned.
  struct Placement {
    std::string id;
    const HybridMap* map = nullptr;  // into agents_
    std::string reference;           // empty for the anchor
    Rigid2d reference_from_agent;
    Rigid2d global_from_agent;
    MatchResult match;  // against the reference; empty for the anchor
  };

  std::optional<std::string> Check(const HybridMap& map) const;
  // The canonical derivation, steps 1 and 2, then Fuse.
  void Rebuild();
  // Rebuild() as the canonical map: no longer provisional, and from a
  // provisional map a new revision even when nothing moved.
  void RebuildCanonical();
  // The kFast update of the stored agents; false (nothing changed) when it
  // does not apply.
  bool FastUpdate(const std::set<std::string>& stored);
  // The check stage's table of a reference map (its side of the evaluator:
  // the user table, or with rays its ray side), made once per reference
  // revision: every fast update of the agents matched against it
  // re-verifies against the same map.
  CheckStageTables ReferenceTables(const HybridMap& reference);
  // Steps 3 and 4 and the reports, from the placements and the reports of
  // the unplaced agents. incremental: subtract and add the changed shares
  // instead of summing all of them.
  void Fuse(std::vector<Placement> placed, std::map<std::string, AlignmentReport> unplaced,
            bool incremental);
  std::vector<AlignmentReport> ChangedReports(const std::map<std::string, AlignmentReport>& before,
                                              const std::set<std::string>& stored) const;
  const MatchResult& PairMatch(const HybridMap& agent, const HybridMap& reference);
  // The check stage's tables for matching agent against reference: the
  // reference's user table (or ray side), and the agent's prior table (or
  // ray side) if this Submit brought one.
  CheckStageTables TablesFor(const HybridMap& agent, const HybridMap& reference);

  // What a placed agent's share of the merged counters is made of: its map
  // (the revision named) moved into the global frame (unless it is the
  // anchor's, whose cells stay) and renamed to global transmitter ids.
  struct Contribution {
    std::uint64_t revision = 0;
    Rigid2d global_from_agent;
    std::vector<std::pair<TransmitterId, TransmitterId>> renaming;  // local -> global
    bool moved = true;
    // Where its map's cells land (VisibilityMap::Landings): 8 bytes a cell,
    // kept while the revision and the transform stay.
    std::vector<HexCell> landed;
  };

  MergerOptions options_;
  std::map<std::string, HybridMap> agents_;
  std::map<std::string, Contribution> contributions_;  // latest valid map per agent
  // During a Submit: the maps it replaced that a share of the sum was made
  // of (Fuse takes the share out as it was made).
  std::map<std::string, HybridMap> retired_;
  // ReferenceTables': per reference agent, the revision its tables are of
  // (user and ray_user only).
  std::map<std::string, std::pair<std::uint64_t, CheckStageTables>> reference_tables_;
  // The prior tables of the maps stored by the Submit in progress (prior and
  // ray_prior only; empty between calls: a table is as large as its map).
  std::map<std::string, CheckStageTables> prior_tables_;
  std::string anchor_;
  std::map<PairKey, MatchResult> cache_;
  HybridMap merged_;
  std::uint64_t merged_revision_ = 0;
  std::vector<std::pair<std::string, std::uint64_t>> placement_;
  std::vector<Placement> placed_;
  bool provisional_ = false;
  std::map<std::string, AlignmentReport> reports_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_MERGER_FLEET_MERGER_H_
