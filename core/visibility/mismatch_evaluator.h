#ifndef FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_
#define FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_

#include <cstdint>
#include <span>
#include <vector>

#include <absl/container/flat_hash_map.h>

#include "core/transform/rigid2d.h"
#include "core/visibility/visibility_map.h"
#include "core/visibility/visibility_metric.h"

namespace fleetmap {

// The check stage's inner step (3.3.2 steps 2-3) for many candidate
// transforms of the same pair of maps, in expected O(N_hex,p) per candidate.
//
// Evaluate(user_from_prior, associations) returns exactly
//   ComputeVisibilityMismatch(user,
//       TransformVisibilityMap(prior, user_from_prior), associations, h)
// without building the transformed map: each prior hexagon centre is moved,
// the counters of associated prior transmitters are accumulated straight into
// the user hexagon it lands in (other landing cells cannot be common), and
// only the touched user hexagons are compared. Both maps are compiled once
// into dense arrays (user H ratios, prior counters by transmitter column).
//
// Holds references to both maps, which must outlive it. Not thread safe
// (Evaluate reuses scratch buffers).
class VisibilityMismatchEvaluator {
 public:
  VisibilityMismatchEvaluator(const VisibilityMap& user, const VisibilityMap& prior,
                              double h_threshold);

  VisibilityMismatch Evaluate(const Rigid2d& user_from_prior,
                              std::span<const Association> associations);

 private:
  const VisibilityMap& user_;
  const VisibilityMap& prior_;
  double h_threshold_;

  // User side: H ratio per (cell, transmitter column); NaN = no evidence.
  absl::flat_hash_map<TransmitterId, int> user_column_;
  int num_user_columns_ = 0;
  std::vector<double> user_h_;

  // Prior side: hexagon centres and (W_Y, W_N) per (cell, transmitter column).
  absl::flat_hash_map<TransmitterId, int> prior_column_;
  int num_prior_columns_ = 0;
  std::vector<double> prior_x_;
  std::vector<double> prior_y_;
  std::vector<double> prior_counts_;

  // Scratch reused across candidates.
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
  std::vector<std::uint32_t> touched_;
  std::vector<double> accumulated_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_
