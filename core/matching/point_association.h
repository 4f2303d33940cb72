#ifndef FLEETMAP_CORE_MATCHING_POINT_ASSOCIATION_H_
#define FLEETMAP_CORE_MATCHING_POINT_ASSOCIATION_H_

#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/map/hybrid_map.h"
#include "core/matching/match_candidate.h"

namespace fleetmap {

// A transmitter as the classical methods see it: its mean position.
struct MatchPoint {
  TransmitterId id = 0;
  TransmitterKind kind = TransmitterKind::kUnknown;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  bool reliable = false;
};

// Every transmitter of the map, in map order, with its reliability.
std::vector<MatchPoint> MatchPointsOf(const HybridMap& map, double reliable_max_std_m);
// Only the reliable ones.
std::vector<MatchPoint> ReliablePoints(std::span<const MatchPoint> points);

// Pairs (user index, prior index) of points not yet taken whose positions lie
// within max_distance_m once the prior point is moved by user_from_prior,
// closest pairs first, each index used at most once. taken flags are updated.
std::vector<std::pair<int, int>> GreedyNearestPairs(std::span<const MatchPoint> user,
                                                    std::span<const MatchPoint> prior,
                                                    const Rigid2d& user_from_prior,
                                                    double max_distance_m,
                                                    std::vector<bool>& user_taken,
                                                    std::vector<bool>& prior_taken);

// Least-squares rigid transform (rotation and translation, no scale) moving
// the prior positions onto the user positions of the pairs (Umeyama, via
// Eigen::umeyama). Needs at least two pairs with distinct positions.
Rigid2d FitRigid2d(std::span<const Eigen::Vector2d> prior, std::span<const Eigen::Vector2d> user);

// Completes a candidate from seed associations: fits the transform to the
// seed and drops the candidate (nullopt) when the seed itself does not fit:
// RMS distance of the seed pairs after the fit above association_distance_m
// (e.g. a mirrored association of a symmetric triangle, whose distances agree
// but which no rotation can realize; docs/method.md). Then adds associations between untaken
// transmitters of both maps within association_distance_m (3.3.1.1 step 4; all transmitters,
// reliable or not, take part so that no duplicate is created), refits on the reliable pairs and
// computes the residual. Associations come out sorted by user id.
std::optional<MatchCandidate> CompleteCandidate(std::span<const MatchPoint> user_points,
                                                std::span<const MatchPoint> prior_points,
                                                std::span<const Association> seed, double criterion,
                                                double association_distance_m);

// A classical method's raw result: associations and its criterion value.
struct CandidateSeed {
  std::vector<Association> associations;
  double criterion = 0.0;
};

enum class CriterionOrder {
  // Standard method: lower cost first; ties (frequent: with NT = 2,
  // (a, b) -> (x, y) and (a, b) -> (y, x) always cost the same) go to the
  // candidate with more associations after extension, then lower residual.
  kLowerIsBetter,
  // Rotation method: more associations in the sweep first, ties by residual
  // (3.3.1.2).
  kHigherIsBetter,
};

// The method's ordered list: completes every seed (CompleteCandidate), orders
// it as above, then drops any candidate whose association set equals an
// earlier one's (trying the same match twice teaches nothing) and keeps at
// most max_list_size.
std::vector<MatchCandidate> BuildCandidateList(std::span<const MatchPoint> user_points,
                                               std::span<const MatchPoint> prior_points,
                                               std::span<const CandidateSeed> seeds,
                                               CriterionOrder order, double association_distance_m,
                                               int max_list_size);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_POINT_ASSOCIATION_H_
