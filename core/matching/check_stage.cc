#include "core/matching/check_stage.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include <absl/container/flat_hash_map.h>

#include "core/common/point_grid.h"
#include "core/common/result.h"
#include "core/visibility/mismatch_evaluator.h"
#include "core/visibility/ray_inference.h"

namespace fleetmap {

std::string_view CheckOutcomeName(CheckOutcome outcome) {
  switch (outcome) {
    case CheckOutcome::kAccepted:
      return "accepted";
    case CheckOutcome::kAcceptedWithoutOverlap:
      return "accepted_without_overlap";
    case CheckOutcome::kRejectedMismatch:
      return "rejected_mismatch";
    case CheckOutcome::kRejectedNoOverlap:
      return "rejected_no_overlap";
    case CheckOutcome::kNotChecked:
      return "not_checked";
    case CheckOutcome::kPassedNotBest:
      return "passed_not_best";
    case CheckOutcome::kRejectedOutsupported:
      return "rejected_outsupported";
    case CheckOutcome::kNotChosen:
      return "not_chosen";
    case CheckOutcome::kRejectedNotSeparated:
      return "rejected_not_separated";
    case CheckOutcome::kRejectedUnclearAssociation:
      return "rejected_unclear_association";
  }
  return "unknown";
}

RayInferenceOptions RayOptions(const MatchingOptions& options) {
  RayInferenceOptions rays;
  rays.reach_m = options.ray_reach_m;
  rays.seen_only = options.ray_seen_only;
  rays.not_seen_only = options.ray_not_seen_only;
  rays.h_threshold = options.h_threshold;
  rays.reliable_max_std_m = options.reliable_max_std_m;
  return rays;
}

bool UsesRayTables(const MatchingOptions& options) {
  return options.ray_reach_m > 0.0 &&
         options.mismatch_test != MatchingOptions::MismatchTest::kBayesFactor &&
         options.mismatch_tolerance_rings == 0 && !options.area_weighted_move &&
         !options.ray_once_per_visit;
}

std::shared_ptr<const VisibilityMismatchEvaluator::RayUserSide> CompileRayUserSide(
    const HybridMap& user, const MatchingOptions& options) {
  return VisibilityMismatchEvaluator::CompileRayUser(
      user.visibility, RayInference(user.visibility, user.transmitters, RayOptions(options)));
}

std::shared_ptr<const VisibilityMismatchEvaluator::RayPriorSide> CompileRayPriorSide(
    const HybridMap& prior, const MatchingOptions& options) {
  return VisibilityMismatchEvaluator::CompileRayPrior(
      prior.visibility, RayInference(prior.visibility, prior.transmitters, RayOptions(options)));
}

MismatchMeter::MismatchMeter(const HybridMap& user, const HybridMap& prior,
                             const MatchingOptions& options, CheckStageTables tables)
    : user_(user.visibility), prior_(prior.visibility) {
  rule_.h_threshold = options.h_threshold;
  rule_.tolerance_rings = options.mismatch_tolerance_rings;
  if (options.mismatch_test == MatchingOptions::MismatchTest::kBayesFactor) {
    rule_.bayes_factor = options.bayes_factor;
  }
  area_weighted_ = options.area_weighted_move;
  base_rate_ = options.informative_by_base_rate;
  if (UsesRayTables(options)) {  // the sides made before, checked against their maps, or here
    const auto check = [](const VisibilityMismatchEvaluator::RaySide& side,
                          const VisibilityMap& map, const char* which) {
      FLEETMAP_CHECK(side.of_cells == map.num_cells() && side.of_hex_side_m == map.hex_side_m(),
                     std::string("the ") + which + " ray side is not the " + which + " map's");
    };
    if (tables.ray_user == nullptr) tables.ray_user = CompileRayUserSide(user, options);
    if (tables.ray_prior == nullptr) tables.ray_prior = CompileRayPriorSide(prior, options);
    check(*tables.ray_user, user_, "user");
    check(*tables.ray_prior, prior_, "prior");
    evaluator_.emplace(std::move(tables.ray_user), std::move(tables.ray_prior), rule_.h_threshold);
    evaluator_->JudgeInformativeByBaseRate(base_rate_);
    return;
  }
  if (options.ray_reach_m > 0.0) {
    const RayInferenceOptions rays = RayOptions(options);
    RayInferenceResult user_rays = InferAlongRays(user_, user.transmitters, rays);
    RayInferenceResult prior_rays = InferAlongRays(prior_, prior.transmitters, rays);
    user_inferred_ = std::move(user_rays.inferred);
    prior_inferred_ = std::move(prior_rays.inferred);
    if (options.ray_once_per_visit) {
      user_visits_ = std::move(user_rays.visits);
      prior_visits_ = std::move(prior_rays.visits);
      once_per_visit_ = true;
    }
  }
  if (rule_.bayes_factor || rule_.tolerance_rings > 0 || area_weighted_ || user_inferred_) {
    if (base_rate_) {  // the direct metric's base rates, once for every candidate
      user_shares_ = SeenShares(user_);
      prior_shares_ = SeenShares(prior_);
    }
    return;
  }
  if (tables.user == nullptr) tables.user = VisibilityMismatchEvaluator::CompileUser(user_);
  evaluator_.emplace(std::move(tables.user), user_, prior_, rule_.h_threshold,
                     std::move(tables.prior));
  evaluator_->JudgeInformativeByBaseRate(base_rate_);
}

VisibilityMismatch MismatchMeter::Evaluate(const Rigid2d& user_from_prior,
                                           std::span<const Association> associations) {
  if (evaluator_) return evaluator_->Evaluate(user_from_prior, associations);
  const std::vector<std::uint8_t> usually_unseen =
      base_rate_ ? UsuallyUnseenPairs(user_shares_, prior_shares_, associations)
                 : std::vector<std::uint8_t>{};
  const VisibilityMap moved = area_weighted_ ? AreaWeightedMove(prior_, user_from_prior)
                                             : TransformVisibilityMap(prior_, user_from_prior);
  if (!user_inferred_) {
    return ComputeVisibilityMismatch(user_, moved, associations, rule_, usually_unseen);
  }
  // Each side completed where the other observed (WithInferredWhereOtherObserved),
  // or with every visit compared once (WithInferredOncePerVisit); the
  // observed overlap (VisibilityMismatch::n_observed) is what the maps as
  // given compare. Which hexagons are compared does not depend on the rule
  // that marks them, so it is counted by eq. 3.14 alone (no Bayes factor,
  // no tolerance rings).
  const VisibilityMap prior_inferred = TransformVisibilityMap(*prior_inferred_, user_from_prior);
  VisibilityMismatch result;
  if (once_per_visit_) {
    const std::vector<RayVisit> prior_visits =
        TransformRayVisits(prior_visits_, prior_.grid(), user_from_prior);
    result = ComputeVisibilityMismatch(
        WithInferredOncePerVisit(user_, *user_inferred_, user_visits_, moved, associations,
                                 /*user_side=*/true),
        WithInferredOncePerVisit(moved, prior_inferred, prior_visits, user_, associations,
                                 /*user_side=*/false),
        associations, rule_, usually_unseen);
  } else {
    const VisibilityMap prior_side = WithInferredWhereOtherObserved(
        moved, prior_inferred, user_, associations, /*user_side=*/false);
    const VisibilityMap user_side = WithInferredWhereOtherObserved(
        user_, *user_inferred_, moved, associations, /*user_side=*/true);
    result = ComputeVisibilityMismatch(user_side, prior_side, associations, rule_, usually_unseen);
  }
  result.n_observed =
      ComputeVisibilityMismatch(user_, moved, associations, rule_.h_threshold, usually_unseen)
          .n_common;
  return result;
}

std::vector<bool> Outsupported(std::span<const MatchCandidate> candidates,
                               std::span<const Transmitter> prior_transmitters, double distance_m) {
  std::vector<bool> out(candidates.size(), false);
  if (distance_m <= 0.0) return out;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    for (std::size_t j = 0; j < candidates.size() && !out[i]; ++j) {
      out[i] = candidates[j].associations.size() > candidates[i].associations.size() &&
               FarthestDisplacement(candidates[i].user_from_prior, candidates[j].user_from_prior,
                                    prior_transmitters) > distance_m;
    }
  }
  return out;
}

bool UnclearAssociation(const MatchCandidate& candidate,
                        std::span<const Transmitter> user_transmitters,
                        std::span<const Transmitter> prior_transmitters, double margin,
                        double duplicate_distance_m) {
  if (margin <= 0.0 && duplicate_distance_m <= 0.0) return false;
  std::vector<Eigen::Vector2d> users, moved;  // moved: prior transmitters in the user frame
  users.reserve(user_transmitters.size());
  moved.reserve(prior_transmitters.size());
  absl::flat_hash_map<TransmitterId, std::size_t> user_index, prior_index;
  for (std::size_t i = 0; i < user_transmitters.size(); ++i) {
    users.push_back(user_transmitters[i].position);
    user_index.emplace(user_transmitters[i].id, i);
  }
  for (std::size_t j = 0; j < prior_transmitters.size(); ++j) {
    moved.push_back(candidate.user_from_prior * prior_transmitters[j].position);
    prior_index.emplace(prior_transmitters[j].id, j);
  }
  // The associations as (user index, prior index).
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::vector<bool> user_paired(user_transmitters.size(), false);
  std::vector<bool> prior_paired(prior_transmitters.size(), false);
  double longest = 0.0;  // the longest associated pair, for the grids' cells
  for (const Association& a : candidate.associations) {
    const auto u = user_index.find(a.user_id);
    const auto p = prior_index.find(a.prior_id);
    if (u == user_index.end() || p == prior_index.end()) continue;
    pairs.emplace_back(u->second, p->second);
    user_paired[u->second] = true;
    prior_paired[p->second] = true;
    longest = std::max(longest, (users[u->second] - moved[p->second]).norm());
  }
  const auto compatible = [&](std::size_t ui, std::size_t pi) {
    return KindsCompatible(user_transmitters[ui].kind, prior_transmitters[pi].kind);
  };
  // Cells as large as the largest radius asked: a query reads 2 x 2 cells
  // or 3 x 3, so the test is linear in the transmitters, not quadratic.
  const double cell_m = std::max({duplicate_distance_m, margin * longest, 1e-3});
  const PointGrid user_grid(users, cell_m), prior_grid(moved, cell_m);
  if (margin > 0.0) {
    for (const auto& [ui, pi] : pairs) {
      const double reach = margin * (users[ui] - moved[pi]).norm();
      const std::size_t u = ui, p = pi;  // not structured bindings: captured below
      if (prior_grid.AnyWithin(users[u], reach,
                               [&](std::size_t j) { return j != p && compatible(u, j); }) ||
          user_grid.AnyWithin(moved[p], reach,
                              [&](std::size_t i) { return i != u && compatible(i, p); })) {
        return true;
      }
    }
  }
  if (duplicate_distance_m > 0.0) {
    for (std::size_t i = 0; i < user_transmitters.size(); ++i) {
      if (user_paired[i]) continue;
      if (prior_grid.AnyWithin(users[i], duplicate_distance_m, [&](std::size_t j) {
            return !prior_paired[j] && compatible(i, j);
          })) {
        return true;
      }
    }
  }
  return false;
}

namespace {

// Selection::kSeparated over the checked candidates (all of the list): the
// highest score N_informative - w * N_marked (of the whole list, or with
// separation_among_passing of the candidates that passed the rules) is
// accepted if it passed the rules, reaches separation_min_score and leads
// every candidate elsewhere that associates as many transmitters (less
// separation_association_slack) by separation_margin.
void ChooseSeparated(std::span<const MatchCandidate> candidates,
                     std::span<const Transmitter> prior_transmitters,
                     const MatchingOptions& options, CheckStageResult& result) {
  const auto score = [&options](const CandidateCheck& c) {
    return c.mismatch.n_informative - options.separation_marked_weight * c.mismatch.n_marked;
  };
  const auto associations = [&candidates](const CandidateCheck& c) {
    return candidates[c.candidate_index].associations.size();
  };
  std::optional<std::size_t> chosen;
  for (std::size_t k = 0; k < result.checks.size(); ++k) {
    const CandidateCheck& c = result.checks[k];
    if (!options.separation_among_passing) {
      if (!chosen || score(c) > score(result.checks[*chosen])) chosen = k;
      continue;
    }
    if (c.outcome != CheckOutcome::kAccepted) continue;
    // Ties: more transmitters associated, then the earlier.
    if (!chosen ||
        std::pair(score(c), associations(c)) >
            std::pair(score(result.checks[*chosen]), associations(result.checks[*chosen]))) {
      chosen = k;
    }
  }
  if (!chosen) return;
  for (CandidateCheck& c : result.checks) {
    if (c.outcome == CheckOutcome::kAccepted) c.outcome = CheckOutcome::kNotChosen;
  }
  CandidateCheck& top = result.checks[*chosen];
  if (top.outcome != CheckOutcome::kNotChosen) return;  // it failed a rule: nothing accepted
  const MatchCandidate& mine = candidates[top.candidate_index];
  const auto slack = static_cast<std::size_t>(options.separation_association_slack);
  bool clear = score(top) >= options.separation_min_score;
  for (std::size_t k = 0; k < result.checks.size() && clear; ++k) {
    const MatchCandidate& other = candidates[result.checks[k].candidate_index];
    clear = k == *chosen || other.associations.size() + slack < mine.associations.size() ||
            FarthestDisplacement(mine.user_from_prior, other.user_from_prior, prior_transmitters) <=
                options.separation_distance_m ||
            score(result.checks[k]) <= score(top) - options.separation_margin;
  }
  top.outcome = clear ? CheckOutcome::kAccepted : CheckOutcome::kRejectedNotSeparated;
  if (clear) result.accepted = *chosen;
}

}  // namespace

CheckStageResult RunCheckStage(const HybridMap& user, const HybridMap& prior,
                               std::span<const MatchCandidate> candidates,
                               const MatchingOptions& options, CheckStageTables tables) {
  CheckStageResult result;
  if (candidates.empty()) return result;
  MismatchMeter meter(user, prior, options, std::move(tables));
  const std::size_t n = std::min<std::size_t>(candidates.size(), options.max_list_size);
  const bool best = options.selection == MatchingOptions::Selection::kBestVisibility;
  const bool separated = options.selection == MatchingOptions::Selection::kSeparated;
  const int min_common =
      options.MinCommonCells(user.visibility.num_cells(), prior.visibility.num_cells());
  const std::vector<bool> outsupported =
      Outsupported(candidates.first(n), prior.transmitters, options.outsupported_distance_m);
  for (std::size_t i = 0; i < n; ++i) {
    CandidateCheck check;
    check.candidate_index = i;
    check.mismatch = meter.Evaluate(candidates[i].user_from_prior, candidates[i].associations);
    if (outsupported[i]) {
      check.outcome = CheckOutcome::kRejectedOutsupported;
    } else if (UnclearAssociation(candidates[i], user.transmitters, prior.transmitters,
                                  options.association_margin, options.duplicate_distance_m)) {
      check.outcome = CheckOutcome::kRejectedUnclearAssociation;
    } else if (check.mismatch.n_common < min_common ||
               check.mismatch.n_observed < options.min_observed_common_cells ||
               check.mismatch.n_informative < options.min_informative_cells) {
      check.outcome = (i == 0 && options.accept_first_without_overlap)
                          ? CheckOutcome::kAcceptedWithoutOverlap
                          : CheckOutcome::kRejectedNoOverlap;
    } else {
      check.outcome = *check.mismatch.v_ratio() <= options.v_threshold
                          ? CheckOutcome::kAccepted
                          : CheckOutcome::kRejectedMismatch;
    }
    result.checks.push_back(check);
    if (check.outcome == CheckOutcome::kAcceptedWithoutOverlap ||
        (!best && !separated && check.outcome == CheckOutcome::kAccepted)) {
      result.accepted = result.checks.size() - 1;
      return result;
    }
  }
  if (separated) {
    ChooseSeparated(candidates, prior.transmitters, options, result);
    return result;
  }
  if (best) {
    // The passing candidate with the lowest V_ratio; ties to the earlier.
    for (std::size_t k = 0; k < result.checks.size(); ++k) {
      const CandidateCheck& c = result.checks[k];
      if (c.outcome != CheckOutcome::kAccepted) continue;
      if (!result.accepted ||
          *c.mismatch.v_ratio() < *result.checks[*result.accepted].mismatch.v_ratio()) {
        result.accepted = k;
      }
    }
    // Candidates that passed but were not chosen are reported as rejected.
    for (std::size_t k = 0; k < result.checks.size(); ++k) {
      if (result.checks[k].outcome == CheckOutcome::kAccepted && k != result.accepted) {
        result.checks[k].outcome = CheckOutcome::kPassedNotBest;
      }
    }
  }
  return result;
}

}  // namespace fleetmap
