#include "core/matching/rotation_matcher.h"

#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include "core/matching/point_association.h"

namespace fleetmap {

std::vector<MatchCandidate> RotationMethodCandidates(const HybridMap& user, const HybridMap& prior,
                                                     const MatchingOptions& options) {
  const std::vector<MatchPoint> user_points = MatchPointsOf(user, options.reliable_max_std_m);
  const std::vector<MatchPoint> prior_points = MatchPointsOf(prior, options.reliable_max_std_m);
  const std::vector<MatchPoint> user_reliable = ReliablePoints(user_points);
  const std::vector<MatchPoint> prior_reliable = ReliablePoints(prior_points);
  if (user_reliable.size() < 2 || prior_reliable.size() < 2) return {};

  // Best sweep result per distinct association set: (count, residual).
  std::map<std::vector<Association>, std::pair<int, double>> sweeps;
  const int steps = static_cast<int>(std::ceil(360.0 / options.rotation_step_deg - 1e-9));
  for (std::size_t u = 0; u < user_reliable.size(); ++u) {
    for (std::size_t p = 0; p < prior_reliable.size(); ++p) {
      if (!KindsCompatible(user_reliable[u].kind, prior_reliable[p].kind)) continue;
      for (int k = 0; k < steps; ++k) {
        const double angle = k * options.rotation_step_deg * std::numbers::pi / 180.0;
        const Rigid2d rotation(angle, Eigen::Vector2d::Zero());
        const Rigid2d user_from_prior = Rigid2d(0.0, user_reliable[u].position) * rotation *
                                        Rigid2d(0.0, -prior_reliable[p].position);
        std::vector<bool> user_taken(user_reliable.size(), false);
        std::vector<bool> prior_taken(prior_reliable.size(), false);
        user_taken[u] = prior_taken[p] = true;
        auto pairs = GreedyNearestPairs(user_reliable, prior_reliable, user_from_prior,
                                        options.association_distance_m, user_taken, prior_taken);
        pairs.emplace_back(static_cast<int>(u), static_cast<int>(p));
        if (pairs.size() < 2) continue;
        std::vector<Association> set;
        double residual = 0.0;
        for (const auto& [i, j] : pairs) {
          set.push_back({user_reliable[i].id, prior_reliable[j].id});
          residual +=
              (user_reliable[i].position - user_from_prior * prior_reliable[j].position).norm();
        }
        std::sort(set.begin(), set.end());
        const int count = static_cast<int>(pairs.size());
        auto [it, inserted] = sweeps.try_emplace(std::move(set), count, residual);
        if (!inserted && residual < it->second.second) it->second.second = residual;
      }
    }
  }

  std::vector<CandidateSeed> seeds;
  for (const auto& [set, result] : sweeps)
    seeds.push_back({set, static_cast<double>(result.first)});
  return BuildCandidateList(user_points, prior_points, seeds, CriterionOrder::kHigherIsBetter,
                            options.association_distance_m, options.max_list_size);
}

}  // namespace fleetmap
