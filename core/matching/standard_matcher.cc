#include "core/matching/standard_matcher.h"

#include <queue>
#include <tuple>

#include "core/matching/point_association.h"

namespace fleetmap {
namespace {

using RawCandidate = StandardAssociation;

class StandardSearch {
 public:
  StandardSearch(std::span<const MatchPoint> user, std::span<const MatchPoint> prior, int nt,
                 int pool_size, double min_span_m)
      : user_(user), prior_(prior), nt_(nt), pool_size_(pool_size), min_span_m_(min_span_m) {
    du_ = Distances(user);
    dp_ = Distances(prior);
    chosen_user_.reserve(nt);
    chosen_prior_.reserve(nt);
    prior_used_.assign(prior.size(), false);
  }

  std::vector<RawCandidate> Run() {
    Search(0, 0.0);
    std::vector<RawCandidate> best;
    while (!pool_.empty()) {
      best.push_back(pool_.top());
      pool_.pop();
    }
    std::sort(best.begin(), best.end());
    return best;
  }

 private:
  static std::vector<std::vector<double>> Distances(std::span<const MatchPoint> points) {
    std::vector<std::vector<double>> d(points.size(), std::vector<double>(points.size()));
    for (std::size_t a = 0; a < points.size(); ++a) {
      for (std::size_t b = 0; b < points.size(); ++b) {
        d[a][b] = (points[a].position - points[b].position).norm();
      }
    }
    return d;
  }

  bool Full() const { return static_cast<int>(pool_.size()) >= pool_size_; }

  void Search(int next_user, double cost) {
    const int depth = static_cast<int>(chosen_user_.size());
    if (depth == nt_) {
      Offer(cost);
      return;
    }
    // Leave room for the remaining depths.
    const int last_user = static_cast<int>(user_.size()) - (nt_ - depth);
    for (int i = next_user; i <= last_user; ++i) {
      for (int j = 0; j < static_cast<int>(prior_.size()); ++j) {
        if (prior_used_[j] || !KindsCompatible(user_[i].kind, prior_[j].kind)) continue;
        double added = 0.0;
        for (int k = 0; k < depth; ++k) {
          const double diff = du_[chosen_user_[k]][i] - dp_[chosen_prior_[k]][j];
          added += diff * diff;
        }
        const double total = cost + added;
        if (Full() && total >= pool_.top().cost) continue;  // bound
        chosen_user_.push_back(i);
        chosen_prior_.push_back(j);
        prior_used_[j] = true;
        Search(i + 1, total);
        prior_used_[j] = false;
        chosen_user_.pop_back();
        chosen_prior_.pop_back();
      }
    }
  }

  void Offer(double cost) {
    double span = 0.0;
    for (int a = 0; a < nt_; ++a) {
      for (int b = a + 1; b < nt_; ++b)
        span = std::max(span, du_[chosen_user_[a]][chosen_user_[b]]);
    }
    if (span <= min_span_m_) return;
    RawCandidate c{cost, chosen_user_, chosen_prior_};
    if (!Full()) {
      pool_.push(std::move(c));
    } else if (c < pool_.top()) {
      pool_.pop();
      pool_.push(std::move(c));
    }
  }

  std::span<const MatchPoint> user_;
  std::span<const MatchPoint> prior_;
  int nt_;
  int pool_size_;
  double min_span_m_;
  std::vector<std::vector<double>> du_, dp_;
  std::vector<int> chosen_user_, chosen_prior_;
  std::vector<bool> prior_used_;
  std::priority_queue<RawCandidate> pool_;  // max-heap: worst kept candidate on top
};

}  // namespace

std::vector<StandardAssociation> SearchStandardAssociations(std::span<const MatchPoint> user,
                                                            std::span<const MatchPoint> prior,
                                                            int nt, int pool_size,
                                                            double min_span_m) {
  if (static_cast<int>(user.size()) < nt || static_cast<int>(prior.size()) < nt) return {};
  return StandardSearch(user, prior, nt, pool_size, min_span_m).Run();
}

std::vector<MatchCandidate> StandardMethodCandidates(const HybridMap& user, const HybridMap& prior,
                                                     const MatchingOptions& options) {
  const std::vector<MatchPoint> user_points = MatchPointsOf(user, options.reliable_max_std_m);
  const std::vector<MatchPoint> prior_points = MatchPointsOf(prior, options.reliable_max_std_m);
  const std::vector<MatchPoint> user_reliable = ReliablePoints(user_points);
  const std::vector<MatchPoint> prior_reliable = ReliablePoints(prior_points);
  if (static_cast<int>(user_reliable.size()) < options.nt ||
      static_cast<int>(prior_reliable.size()) < options.nt) {
    return {};
  }

  std::vector<CandidateSeed> seeds;
  for (const StandardAssociation& raw :
       SearchStandardAssociations(user_reliable, prior_reliable, options.nt,
                                  options.candidate_pool_size, options.association_distance_m)) {
    CandidateSeed& seed = seeds.emplace_back();
    seed.criterion = raw.cost;
    for (int k = 0; k < options.nt; ++k) {
      seed.associations.push_back({user_reliable[raw.user[k]].id, prior_reliable[raw.prior[k]].id});
    }
  }
  return BuildCandidateList(user_points, prior_points, seeds, CriterionOrder::kLowerIsBetter,
                            options.association_distance_m, options.max_list_size);
}

}  // namespace fleetmap
