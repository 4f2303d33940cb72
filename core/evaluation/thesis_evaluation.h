#ifndef FLEETMAP_CORE_EVALUATION_THESIS_EVALUATION_H_
#define FLEETMAP_CORE_EVALUATION_THESIS_EVALUATION_H_

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/association.h"
#include "core/evaluation/match_evaluation.h"
#include "core/matching/matching_options.h"
#include "core/scenario/scenario_geometry.h"
#include "core/simulation/measurement_simulator.h"
#include "core/slam/channel_slam.h"
#include "core/transform/rigid2d.h"
#include "core/visibility/visibility_map.h"

namespace fleetmap {

// The evaluation protocol of thesis 4.1-4.2 on a scenario: one Channel-SLAM
// map per track (and hex size), each moved by a random rigid transform as if
// its start pose were unknown, plus the true map; every unordered pair
// matched by every configuration and judged by the success criterion.
struct ThesisEvaluationOptions {
  std::uint64_t seed = 1;  // simulation seeds, random transforms
  SimulationOptions simulation;
  ChannelSlamOptions slam;
  MatchingOptions matching;  // base options; method, NT and check stage set per row
  double particle_grid_m = 0.1;
  // TableRow::evidence_bound and ambiguous_right of the check-stage rows
  // (a second pass over every candidate of the plain method; the list-size
  // sweep of Fig. 4.7 leaves it out).
  bool evidence_bound = true;
  // With evidence_bound: keep every pair's candidates as the bound saw them
  // (TableRow::pair_evidence), for studying selection rules offline
  // (fleetmap eval --candidates).
  bool record_candidates = false;
};

// One map of the protocol: a track's SLAM map or the true map, per hex size
// (ChannelSlamOptions::hex_sides_m), with the truth kept beside it.
struct EvaluationMap {
  std::string name;                // "track 01 bottom line", "truth"
  std::vector<HybridMap> per_hex;  // in the map's own (randomly moved) frame
  Rigid2d world_from_map;          // for evaluation only
  bool is_truth = false;           // the scenario's true map, not a SLAM map
};

// The seeds and unknown start pose of one track's run, shared by fleetmap
// slam, fleetmap eval and fleetmap-agent so that they all build the same map:
// the simulator's and the filter's options with their seeds derived from
// options.seed and the track id, and the random rigid transform
// stored_from_filter that moves the filter frame (first true position at the
// origin, world heading) to the map's own frame.
struct TrackRun {
  SimulationOptions simulation;
  ChannelSlamOptions slam;
  Rigid2d stored_from_filter;
};
TrackRun MakeTrackRun(const ThesisEvaluationOptions& options, const ScenarioTrack& track);

// Simulates one track and runs Channel-SLAM on it: the maps per hex size,
// moved by a random rigid transform drawn from the seed and the track id (so
// that `fleetmap slam` and `fleetmap eval` build the same maps), and the
// truth. The simulator's and the filter's seeds derive from the same two.
EvaluationMap BuildTrackMap(const ScenarioGeometry& geometry, const ScenarioTrack& track,
                            const ThesisEvaluationOptions& options);

// The scene's true transmitter positions by id, as the success criterion
// and TransmitterErrors look them up.
EvaluationTruth SceneTruth(const ScenarioGeometry& geometry);

// Runs the simulator and Channel-SLAM for every track and builds the true
// maps. progress(done, total, name) is called after each map.
std::vector<EvaluationMap> BuildEvaluationMaps(
    const ScenarioGeometry& geometry, const ThesisEvaluationOptions& options,
    const std::function<void(int, int, const std::string&)>& progress);

// One candidate of a pair as the evidence bound sees it: whether it is right
// (EvaluateMerge), how many transmitters it associates and how many compared
// hexagons its visibility check marks (eq. 3.14).
struct CandidateEvidence {
  bool right = false;
  int associations = 0;
  int marked = 0;
  // UnassociatedSeenHexagons of the candidate: evidence the check stage does
  // not use (the bound is computed with and without it).
  int unassociated_seen = 0;
  int compared = 0;  // N_hex,common of its visibility check (eq. 3.11)
  int observed = 0;  // of them, observed in both maps (VisibilityMismatch::n_observed)
  int informative = 0;  // N_informative of its visibility check
  // How far it places the prior map from the truth: rotation error, and the
  // largest displacement of a prior transmitter (FarthestDisplacement).
  double rotation_error_deg = 0.0;
  double placement_error_m = 0.0;
  // UnclearAssociation under the options' association_margin and
  // duplicate_distance_m.
  bool unclear = false;
  // The candidate's transform itself, map frames only (no truth in it): what
  // a rule that compares placements across maps (a fleet's triangles of
  // transforms) needs.
  Rigid2d user_from_prior = Rigid2d::Identity();
};

// The first N_list candidates of one pair's plain method as the evidence
// bound saw them, and what the check stage did (ThesisEvaluationOptions::
// record_candidates).
struct PairEvidence {
  std::string user, prior;
  std::vector<CandidateEvidence> candidates;
  // apart_m[i * n + j]: FarthestDisplacement between candidates i and j
  // over the prior's transmitters (the outsupported rule's distance).
  std::vector<double> apart_m;
  // The prior's transmitter means in its own frame: the points apart_m
  // measures on, so that a transform from elsewhere (a composition through a
  // third map) can be compared with the candidates the same way.
  std::vector<Eigen::Vector2d> prior_positions;
  bool plain_right = false;             // the plain method's outcome (4.2)
  std::optional<std::size_t> accepted;  // the check stage's, if it merged
  bool wrong_merge = false;             // the check stage's
};

// Hexagons present in the user map and in the prior map moved into the user
// frame (prior_in_user) where a transmitter that the associations leave
// unassociated is seen in one of the two maps (H_ratio >= 1 - h_threshold,
// eq. 3.12): that map saw it there, and the other map was there and holds no
// transmitter the candidate pairs with it. A disagreement of visibility that
// eq. 3.14, which compares associated pairs only, cannot see. Ours, not the
// thesis' (docs/evaluation.md, "Evidence bound").
int UnassociatedSeenHexagons(const VisibilityMap& user, const VisibilityMap& prior_in_user,
                             std::span<const Association> associations, double h_threshold);

// Whether the maps' evidence tells some right candidate r from every wrong
// one: each wrong candidate that associates at least as many transmitters as
// r has more marked hexagons than r. Where it does not, a wrong candidate is
// at least as well supported as each right one, by the geometry (as many
// transmitters explained) and by visibility (no more disagreement): a rule
// that accepted the right one would accept the wrong one in the same
// situation (a symmetric layout's rotations, maps without overlap). Ours, not
// the thesis' (docs/evaluation.md, "Evidence bound").
// With count_unassociated, a candidate's disagreement is marked +
// unassociated_seen instead of marked (a hexagon can hold both kinds).
bool EvidenceSeparatesRight(std::span<const CandidateEvidence> candidates,
                            bool count_unassociated = false);

struct MethodConfig {
  MatchingMethod method = MatchingMethod::kStandard;
  int nt = 3;
  std::string Label() const;
};

struct TableRow {
  std::string label;  // "Standard, NT = 3 + Check stage"
  double hex_side_m = 1.0;
  bool check_stage = false;
  int successful = 0;
  int unsuccessful = 0;
  int excluded = 0;
  int wrong_merges = 0;              // merged and unsuccessful: accepted wrong merges
  int accepted_without_overlap = 0;  // merged on a first candidate nothing could check
  // Successes without a combined map: the check stage rejected every
  // candidate and so avoided the plain method's wrong merge (4.3.1).
  int rejected_successes = 0;
  int accepted_first = 0;  // merged on the method's first candidate
  // Check-stage rows: the most successes a method that never merges wrongly
  // could reach on the evidence the maps hold (EvidenceSeparatesRight): every
  // pair where the plain method is wrong, and those where it is right and the
  // evidence tells a right candidate from every wrong one. A pair where it
  // does not can only be rejected, which 4.2 counts as a failure.
  int evidence_bound = 0;
  int ambiguous_right = 0;  // plain method right, evidence ambiguous
  // The bound when the visibility of unassociated transmitters counts as
  // evidence too (UnassociatedSeenHexagons).
  int evidence_bound_unassociated = 0;
  // Per ambiguous pair (ambiguous_right), the most hexagons a right candidate
  // compared: how much visibility evidence the maps had to tell it apart.
  std::vector<int> ambiguous_right_compared;
  // Failure reasons by kind ("wrong association", "not associated: duplicated",
  // "combined transmitter off", "check stage lost a right merge"), counted
  // once per failed pair and kind.
  std::map<std::string, int> failure_reasons;
  // Every accepted wrong merge (wrong_merges of them), in pair order: which
  // maps, the candidate taken (1-based rank in the method's list), how far
  // its transform puts the prior map from the truth, and why it failed (the
  // reasons that are not exempt).
  struct WrongMerge {
    std::string user, prior;
    std::size_t rank = 0;
    double rotation_error_deg = 0.0;
    double placement_error_m = 0.0;  // largest over the prior's transmitters
    std::string reasons;
  };
  std::vector<WrongMerge> wrong_merge_pairs;
  // Check-stage rows with ThesisEvaluationOptions::record_candidates: every
  // pair the plain method did not exclude, in pair order.
  std::vector<PairEvidence> pair_evidence;
  int total() const { return successful + unsuccessful; }
  double success_rate() const { return total() == 0 ? 0.0 : double(successful) / total(); }
  // Successes with a combined map: the maps a fleet gains (a rejection that
  // avoided a wrong merge is a success by 4.2 but combines nothing).
  int merged_right() const { return successful - rejected_successes; }
};

// All pairs (i < j: map i is the user, j the prior) at hex size index h,
// for the configuration with and without the check stage: two rows.
std::vector<TableRow> EvaluatePairs(const std::vector<EvaluationMap>& maps, std::size_t h,
                                    const MethodConfig& config,
                                    const ThesisEvaluationOptions& options,
                                    const EvaluationTruth& truth);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_EVALUATION_THESIS_EVALUATION_H_
