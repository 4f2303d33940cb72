#include "core/matching/point_association.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include <Eigen/Geometry>

#include "core/common/result.h"

namespace fleetmap {

std::vector<MatchPoint> MatchPointsOf(const HybridMap& map, double reliable_max_std_m) {
  std::vector<MatchPoint> points;
  points.reserve(map.transmitters.size());
  for (const Transmitter& t : map.transmitters) {
    points.push_back({t.id, t.kind, t.position, IsReliable(t, reliable_max_std_m)});
  }
  return points;
}

std::vector<MatchPoint> ReliablePoints(std::span<const MatchPoint> points) {
  std::vector<MatchPoint> reliable;
  for (const MatchPoint& p : points) {
    if (p.reliable) reliable.push_back(p);
  }
  return reliable;
}

std::vector<std::pair<int, int>> GreedyNearestPairs(std::span<const MatchPoint> user,
                                                    std::span<const MatchPoint> prior,
                                                    const Rigid2d& user_from_prior,
                                                    double max_distance_m,
                                                    std::vector<bool>& user_taken,
                                                    std::vector<bool>& prior_taken) {
  struct Pair {
    double distance_sq;
    int user;
    int prior;
  };
  std::vector<Pair> close;
  const double max_sq = max_distance_m * max_distance_m;
  for (int j = 0; j < static_cast<int>(prior.size()); ++j) {
    if (prior_taken[j]) continue;
    const Eigen::Vector2d moved = user_from_prior * prior[j].position;
    for (int i = 0; i < static_cast<int>(user.size()); ++i) {
      if (user_taken[i] || !KindsCompatible(user[i].kind, prior[j].kind)) continue;
      const double d = (user[i].position - moved).squaredNorm();
      if (d <= max_sq) close.push_back({d, i, j});
    }
  }
  std::sort(close.begin(), close.end(), [](const Pair& a, const Pair& b) {
    return std::tie(a.distance_sq, a.user, a.prior) < std::tie(b.distance_sq, b.user, b.prior);
  });
  std::vector<std::pair<int, int>> pairs;
  for (const Pair& p : close) {
    if (user_taken[p.user] || prior_taken[p.prior]) continue;
    user_taken[p.user] = true;
    prior_taken[p.prior] = true;
    pairs.emplace_back(p.user, p.prior);
  }
  return pairs;
}

Rigid2d FitRigid2d(std::span<const Eigen::Vector2d> prior, std::span<const Eigen::Vector2d> user) {
  FLEETMAP_CHECK(prior.size() == user.size() && prior.size() >= 2,
                 "a rigid fit needs at least two pairs");
  Eigen::Matrix2Xd src(2, prior.size());
  Eigen::Matrix2Xd dst(2, user.size());
  for (std::size_t k = 0; k < prior.size(); ++k) {
    src.col(k) = prior[k];
    dst.col(k) = user[k];
  }
  const Eigen::Matrix3d t = Eigen::umeyama(src, dst, /*with_scaling=*/false);
  return Rigid2d(std::atan2(t(1, 0), t(0, 0)), t.block<2, 1>(0, 2));
}

namespace {

int IndexOfId(std::span<const MatchPoint> points, TransmitterId id) {
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (points[i].id == id) return i;
  }
  FLEETMAP_CHECK(false, "association names unknown transmitter " + std::to_string(id));
  return -1;
}

// Fits on the pairs whose transmitters are both reliable, or on all pairs
// when fewer than two are.
Rigid2d FitPairs(std::span<const MatchPoint> user, std::span<const MatchPoint> prior,
                 std::span<const std::pair<int, int>> pairs) {
  std::vector<Eigen::Vector2d> u, p;
  for (const auto& [i, j] : pairs) {
    if (user[i].reliable && prior[j].reliable) {
      u.push_back(user[i].position);
      p.push_back(prior[j].position);
    }
  }
  if (u.size() < 2) {
    u.clear();
    p.clear();
    for (const auto& [i, j] : pairs) {
      u.push_back(user[i].position);
      p.push_back(prior[j].position);
    }
  }
  return FitRigid2d(p, u);
}

double RmsDistance(std::span<const MatchPoint> user, std::span<const MatchPoint> prior,
                   std::span<const std::pair<int, int>> pairs, const Rigid2d& user_from_prior) {
  double sum_sq = 0.0;
  for (const auto& [i, j] : pairs) {
    sum_sq += (user[i].position - user_from_prior * prior[j].position).squaredNorm();
  }
  return pairs.empty() ? 0.0 : std::sqrt(sum_sq / static_cast<double>(pairs.size()));
}

}  // namespace

std::optional<MatchCandidate> CompleteCandidate(std::span<const MatchPoint> user_points,
                                                std::span<const MatchPoint> prior_points,
                                                std::span<const Association> seed, double criterion,
                                                double association_distance_m) {
  std::vector<bool> user_taken(user_points.size(), false);
  std::vector<bool> prior_taken(prior_points.size(), false);
  std::vector<std::pair<int, int>> pairs;
  for (const Association& a : seed) {
    const int i = IndexOfId(user_points, a.user_id);
    const int j = IndexOfId(prior_points, a.prior_id);
    user_taken[i] = prior_taken[j] = true;
    pairs.emplace_back(i, j);
  }
  Rigid2d user_from_prior = FitPairs(user_points, prior_points, pairs);
  if (RmsDistance(user_points, prior_points, pairs, user_from_prior) > association_distance_m) {
    return std::nullopt;
  }
  const auto added = GreedyNearestPairs(user_points, prior_points, user_from_prior,
                                        association_distance_m, user_taken, prior_taken);
  if (!added.empty()) {
    pairs.insert(pairs.end(), added.begin(), added.end());
    user_from_prior = FitPairs(user_points, prior_points, pairs);
  }

  MatchCandidate candidate;
  candidate.user_from_prior = user_from_prior;
  candidate.criterion = criterion;
  double sum_sq = 0.0;
  int n = 0;
  for (const auto& [i, j] : pairs) {
    candidate.associations.push_back({user_points[i].id, prior_points[j].id});
    if (user_points[i].reliable && prior_points[j].reliable) {
      sum_sq +=
          (user_points[i].position - user_from_prior * prior_points[j].position).squaredNorm();
      ++n;
    }
  }
  candidate.residual_rms_m = n > 0 ? std::sqrt(sum_sq / n) : 0.0;
  std::sort(candidate.associations.begin(), candidate.associations.end());
  return candidate;
}

std::vector<MatchCandidate> BuildCandidateList(std::span<const MatchPoint> user_points,
                                               std::span<const MatchPoint> prior_points,
                                               std::span<const CandidateSeed> seeds,
                                               CriterionOrder order, double association_distance_m,
                                               int max_list_size) {
  std::vector<MatchCandidate> candidates;
  for (const CandidateSeed& seed : seeds) {
    auto candidate = CompleteCandidate(user_points, prior_points, seed.associations, seed.criterion,
                                       association_distance_m);
    if (candidate) candidates.push_back(std::move(*candidate));
  }
  const double sign = order == CriterionOrder::kLowerIsBetter ? 1.0 : -1.0;
  std::stable_sort(candidates.begin(), candidates.end(),
                   [sign](const MatchCandidate& a, const MatchCandidate& b) {
                     return std::tuple(sign * a.criterion, b.associations.size(),
                                       a.residual_rms_m) <
                            std::tuple(sign * b.criterion, a.associations.size(), b.residual_rms_m);
                   });
  std::vector<MatchCandidate> unique;
  std::set<std::vector<Association>> seen;
  for (MatchCandidate& c : candidates) {
    if (static_cast<int>(unique.size()) >= max_list_size) break;
    if (seen.insert(c.associations).second) unique.push_back(std::move(c));
  }
  return unique;
}

}  // namespace fleetmap
