#include "core/evaluation/thesis_evaluation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include <absl/container/flat_hash_set.h>
#include <fmt/format.h>

#include "core/matching/check_stage.h"
#include "core/matching/match_candidate.h"
#include "core/visibility/visibility_map.h"
#include "core/visibility/visibility_metric.h"

namespace fleetmap {

std::string MethodConfig::Label() const {
  return method == MatchingMethod::kRotation ? "Rotation" : fmt::format("Standard, NT = {}", nt);
}

TrackRun MakeTrackRun(const ThesisEvaluationOptions& options, const ScenarioTrack& track) {
  TrackRun run;
  run.simulation = options.simulation;
  run.simulation.seed = options.seed * 1000003u + track.id;  // every track its own noise
  run.slam = options.slam;
  run.slam.seed = options.seed * 7919u + track.id;
  // The stored map is moved at random (4.1, Fig. 4.5).
  std::mt19937_64 rng(options.seed * 15485863u + track.id);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> shift(-100.0, 100.0);
  const double a = angle(rng);
  const double sx = shift(rng);
  const double sy = shift(rng);
  run.stored_from_filter = Rigid2d(a, Eigen::Vector2d(sx, sy));
  return run;
}

EvaluationMap BuildTrackMap(const ScenarioGeometry& geometry, const ScenarioTrack& track,
                            const ThesisEvaluationOptions& options) {
  const TrackRun track_run = MakeTrackRun(options, track);
  const SimulatedRun run = SimulateTrack(geometry, track, track_run.simulation);
  ChannelSlam slam(track_run.slam);
  for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
  // The filter frame starts at the first true position, heading as the world.
  const Rigid2d world_from_filter(0.0, run.truth.front().position);
  EvaluationMap map;
  // "track 01 bottom line"; a name that already starts with the number (the
  // shipped scenarios' "01 bottom line") is not numbered twice.
  const std::string number = fmt::format("{:02d}", track.id);
  map.name = track.name.starts_with(number + " ") ? "track " + track.name
             : track.name.empty()                 ? "track " + number
                                                  : "track " + number + " " + track.name;
  for (const HybridMap& m :
       slam.Maps(fmt::format("track{:02d}", track.id), options.particle_grid_m)) {
    map.per_hex.push_back(TransformHybridMap(m, track_run.stored_from_filter));
  }
  map.world_from_map = world_from_filter * track_run.stored_from_filter.inverse();
  return map;
}

EvaluationTruth SceneTruth(const ScenarioGeometry& geometry) {
  EvaluationTruth truth;
  for (const SceneTransmitter& t : geometry.transmitters()) {
    truth.world_position[t.id] = t.position;
  }
  return truth;
}

std::vector<EvaluationMap> BuildEvaluationMaps(
    const ScenarioGeometry& geometry, const ThesisEvaluationOptions& options,
    const std::function<void(int, int, const std::string&)>& progress) {
  const Scenario& scenario = geometry.scenario();
  const int total = static_cast<int>(scenario.tracks.size()) + 1;
  std::vector<EvaluationMap> maps;
  for (const ScenarioTrack& track : scenario.tracks) {
    maps.push_back(BuildTrackMap(geometry, track, options));
    progress(static_cast<int>(maps.size()), total, maps.back().name);
  }
  EvaluationMap truth;
  truth.name = "truth";
  truth.is_truth = true;
  for (const double side : options.slam.hex_sides_m)
    truth.per_hex.push_back(geometry.TrueMap(side));
  maps.push_back(std::move(truth));
  progress(total, total, "truth");
  return maps;
}

bool EvidenceSeparatesRight(std::span<const CandidateEvidence> candidates,
                            bool count_unassociated) {
  const auto disagreement = [count_unassociated](const CandidateEvidence& c) {
    return c.marked + (count_unassociated ? c.unassociated_seen : 0);
  };
  for (const CandidateEvidence& r : candidates) {
    if (!r.right) continue;
    const bool separated = std::all_of(candidates.begin(), candidates.end(), [&](const auto& w) {
      return w.right || w.associations < r.associations || disagreement(w) > disagreement(r);
    });
    if (separated) return true;
  }
  return false;
}

int UnassociatedSeenHexagons(const VisibilityMap& user, const VisibilityMap& prior_in_user,
                             std::span<const Association> associations, double h_threshold) {
  absl::flat_hash_set<TransmitterId> user_paired, prior_paired;
  for (const Association& a : associations) {
    user_paired.insert(a.user_id);
    prior_paired.insert(a.prior_id);
  }
  // Seen: H_ratio in fixed point at or above 1 - H_threshold, the
  // complement of the check stage's "informative" (FixedThreshold).
  const FixedThreshold threshold(h_threshold);
  const auto sees_unpaired = [&threshold](const VisibilityMap::Cell& cell,
                                          const absl::flat_hash_set<TransmitterId>& paired) {
    return std::any_of(cell.counters.begin(), cell.counters.end(), [&](const TxCounters& t) {
      const FixedRatio h = FixedHexRatio(t.seen, t.not_seen);
      return !paired.contains(t.id) && h != kNoEvidence && h >= threshold.informative_below;
    });
  };
  int hexagons = 0;
  for (const VisibilityMap::Cell& cell : user.cells()) {
    const VisibilityMap::Cell* other = prior_in_user.Find(cell.cell);
    if (other == nullptr) continue;
    hexagons += sees_unpaired(cell, user_paired) || sees_unpaired(*other, prior_paired);
  }
  return hexagons;
}

namespace {

// The evidence of the first max_list_size candidates of a plain result, each
// judged by the success criterion and by the visibility check.
std::vector<CandidateEvidence> CandidatesEvidence(const EvaluationMap& user_map,
                                                  const EvaluationMap& prior_map, std::size_t h,
                                                  const MatchResult& plain,
                                                  const ThesisEvaluationOptions& options,
                                                  const EvaluationTruth& truth) {
  const HybridMap& user = user_map.per_hex[h];
  const HybridMap& prior = prior_map.per_hex[h];
  MismatchMeter meter(user, prior, options.matching);
  const Rigid2d true_user_from_prior = user_map.world_from_map.inverse() * prior_map.world_from_map;
  const std::size_t n = std::min<std::size_t>(
      plain.candidates.size(), static_cast<std::size_t>(options.matching.max_list_size));
  std::vector<CandidateEvidence> out;
  for (std::size_t k = 0; k < n; ++k) {
    const MatchCandidate& c = plain.candidates[k];
    const MatchEvaluation e =
        EvaluateMerge(user, user_map.world_from_map, prior, prior_map.world_from_map,
                      c.user_from_prior, c.associations, truth, options.particle_grid_m);
    const VisibilityMismatch mismatch = meter.Evaluate(c.user_from_prior, c.associations);
    CandidateEvidence evidence;
    evidence.right = e.outcome == MatchOutcome::kSuccess;
    evidence.associations = static_cast<int>(c.associations.size());
    evidence.marked = mismatch.n_marked;
    evidence.unassociated_seen = UnassociatedSeenHexagons(
        user.visibility, TransformVisibilityMap(prior.visibility, c.user_from_prior),
        c.associations, options.matching.h_threshold);
    evidence.compared = mismatch.n_common;
    evidence.observed = mismatch.n_observed;
    evidence.informative = mismatch.n_informative;
    evidence.rotation_error_deg =
        std::abs(NormalizeAngle(c.user_from_prior.angle() - true_user_from_prior.angle())) * 180.0 /
        std::numbers::pi;
    evidence.placement_error_m =
        FarthestDisplacement(c.user_from_prior, true_user_from_prior, prior.transmitters);
    evidence.unclear = UnclearAssociation(c, user.transmitters, prior.transmitters,
                                          options.matching.association_margin,
                                          options.matching.duplicate_distance_m);
    evidence.user_from_prior = c.user_from_prior;
    out.push_back(evidence);
  }
  return out;
}

}  // namespace

std::vector<TableRow> EvaluatePairs(const std::vector<EvaluationMap>& maps, std::size_t h,
                                    const MethodConfig& config,
                                    const ThesisEvaluationOptions& options,
                                    const EvaluationTruth& truth) {
  MatchingOptions base = options.matching;
  base.method = config.method;
  base.nt = config.nt;
  const double side = maps.front().per_hex[h].visibility.hex_side_m();
  TableRow plain_row;
  plain_row.label = config.Label();
  plain_row.hex_side_m = side;
  TableRow check_row = plain_row;
  check_row.label += " + Check stage";
  check_row.check_stage = true;
  const auto kind_of = [](const std::string& reason) -> std::string {
    if (reason.starts_with("wrong association")) return "wrong association";
    if (reason.find("not associated") != std::string::npos) return "not associated: duplicated";
    if (reason.find("from the truth") != std::string::npos) return "combined transmitter off";
    if (reason.find("lost a right merge") != std::string::npos)
      return "check stage lost a right merge";
    return "";
  };
  const auto count = [&kind_of, &maps, h](TableRow& row, const MatchEvaluation& e,
                                          const MatchResult& r, std::size_t i, std::size_t j) {
    if (r.verdict == MatchVerdict::kMerged) {
      row.accepted_first += *r.accepted_candidate == 0;
      row.accepted_without_overlap +=
          r.tried[*r.accepted_candidate].outcome == CheckOutcome::kAcceptedWithoutOverlap;
    }
    row.rejected_successes += e.outcome == MatchOutcome::kSuccess && !e.merged;
    if (e.outcome == MatchOutcome::kFailure) {
      std::set<std::string> kinds;
      for (const std::string& reason : e.reasons) {
        if (const std::string k = kind_of(reason); !k.empty()) kinds.insert(k);
      }
      for (const std::string& k : kinds) ++row.failure_reasons[k];
    }
    switch (e.outcome) {
      case MatchOutcome::kSuccess:
        ++row.successful;
        break;
      case MatchOutcome::kFailure:
        ++row.unsuccessful;
        break;
      case MatchOutcome::kExcluded:
        ++row.excluded;
        break;
    }
    row.wrong_merges += e.wrong_merge;
    if (e.wrong_merge) {
      // The true user_from_prior: user_from_world * world_from_prior.
      const Rigid2d truth_transform = maps[i].world_from_map.inverse() * maps[j].world_from_map;
      std::string reasons;
      for (const std::string& reason : e.reasons) {
        if (reason.find("exempt") != std::string::npos) continue;  // input errors
        reasons += (reasons.empty() ? "" : "; ") + reason;
      }
      const double turn = NormalizeAngle(r.user_from_prior.angle() - truth_transform.angle());
      row.wrong_merge_pairs.push_back({maps[i].name, maps[j].name, *r.accepted_candidate + 1,
                                       std::abs(turn) * 180.0 / std::numbers::pi,
                                       FarthestDisplacement(r.user_from_prior, truth_transform,
                                                            maps[j].per_hex[h].transmitters),
                                       reasons});
    }
  };
  for (std::size_t i = 0; i < maps.size(); ++i) {
    for (std::size_t j = i + 1; j < maps.size(); ++j) {
      const HybridMap& user = maps[i].per_hex[h];
      const HybridMap& prior = maps[j].per_hex[h];
      MatchingOptions plain = base;
      plain.check_stage = false;
      MatchingOptions checked = base;
      checked.check_stage = true;
      const Result<MatchResult> r_plain = MatchMaps(user, prior, plain);
      const Result<MatchResult> r_check = MatchMaps(user, prior, checked);
      FLEETMAP_CHECK(r_plain && r_check, "matching failed: options were validated");
      const MatchEvaluation e_plain =
          EvaluateMatch(user, maps[i].world_from_map, prior, maps[j].world_from_map, *r_plain,
                        nullptr, truth, options.particle_grid_m);
      const MatchEvaluation e_check =
          EvaluateMatch(user, maps[i].world_from_map, prior, maps[j].world_from_map, *r_check,
                        &e_plain, truth, options.particle_grid_m);
      count(plain_row, e_plain, *r_plain, i, j);
      count(check_row, e_check, *r_check, i, j);
      if (!options.evidence_bound || e_plain.outcome == MatchOutcome::kExcluded) continue;
      if (options.record_candidates) {
        PairEvidence& pair = check_row.pair_evidence.emplace_back();
        pair.user = maps[i].name;
        pair.prior = maps[j].name;
        pair.candidates = CandidatesEvidence(maps[i], maps[j], h, *r_plain, options, truth);
        const std::size_t n = pair.candidates.size();
        pair.apart_m.resize(n * n, 0.0);
        for (std::size_t a = 0; a < n; ++a) {
          for (std::size_t b = a + 1; b < n; ++b) {  // symmetric, 0 on the diagonal
            pair.apart_m[a * n + b] = pair.apart_m[b * n + a] =
                FarthestDisplacement(r_plain->candidates[a].user_from_prior,
                                     r_plain->candidates[b].user_from_prior, prior.transmitters);
          }
        }
        for (const Transmitter& t : prior.transmitters) pair.prior_positions.push_back(t.position);
        pair.plain_right = e_plain.outcome == MatchOutcome::kSuccess;
        pair.accepted =
            r_check->verdict == MatchVerdict::kMerged ? r_check->accepted_candidate : std::nullopt;
        pair.wrong_merge = e_check.wrong_merge;
      }
      if (e_plain.outcome == MatchOutcome::kFailure) {
        ++check_row.evidence_bound;
        ++check_row.evidence_bound_unassociated;
        continue;
      }
      std::vector<CandidateEvidence> computed;  // unless recorded above
      const std::vector<CandidateEvidence>& evidence =
          options.record_candidates
              ? check_row.pair_evidence.back().candidates
              : (computed = CandidatesEvidence(maps[i], maps[j], h, *r_plain, options, truth));
      if (EvidenceSeparatesRight(evidence)) {
        ++check_row.evidence_bound;
      } else {
        ++check_row.ambiguous_right;
        int compared = 0;
        for (const CandidateEvidence& c : evidence) {
          if (c.right) compared = std::max(compared, c.compared);
        }
        check_row.ambiguous_right_compared.push_back(compared);
      }
      check_row.evidence_bound_unassociated +=
          EvidenceSeparatesRight(evidence, /*count_unassociated=*/true);
    }
  }
  return {plain_row, check_row};
}

}  // namespace fleetmap
