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
// without building the transformed map: each prior hexagon centre is moved
// and looked up among the user hexagons (a dense index over the user map's
// bounding box, or a hash for sparse maps); landing cells outside the user
// map cannot be common and are skipped. A user hexagon hit by one prior
// hexagon is compared with that hexagon's precomputed H ratios; only the rare
// hexagons hit by several have their counters accumulated (in source order,
// as the transform does) and their ratios computed. Both maps are compiled
// once, in the constructor, into dense per-cell arrays of H ratios and
// counters by transmitter column.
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
  // Row of the user cell, or -1.
  std::int64_t UserRow(HexCell cell) const {
    if (dense_) {
      const std::int64_t q = static_cast<std::int64_t>(cell.q) - q0_;
      const std::int64_t r = static_cast<std::int64_t>(cell.r) - r0_;
      if (q < 0 || q >= width_q_ || r < 0 || r >= width_r_) return -1;
      return dense_index_[q * width_r_ + r];
    }
    return user_.IndexOf(CellKey(cell));
  }

  const VisibilityMap& user_;
  const VisibilityMap& prior_;
  double h_threshold_;

  // User side: H ratio per (cell, transmitter column); NaN = no evidence.
  absl::flat_hash_map<TransmitterId, int> user_column_;
  int num_user_columns_ = 0;
  std::vector<double> user_h_;
  // Dense index over the user map's axial bounding box, when compact.
  bool dense_ = false;
  std::int64_t q0_ = 0, r0_ = 0, width_q_ = 0, width_r_ = 0;
  std::vector<std::int32_t> dense_index_;

  // Prior side: cells, (W_Y, W_N) and H ratio (NaN = no evidence) per
  // (cell, transmitter column).
  absl::flat_hash_map<TransmitterId, int> prior_column_;
  int num_prior_columns_ = 0;
  std::vector<HexCell> prior_cells_;
  std::vector<double> prior_counts_;
  std::vector<double> prior_h_;

  // Scratch reused across candidates, indexed by user row.
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
  std::vector<std::uint32_t> source_;    // the single prior cell that landed
  std::vector<std::int32_t> collision_;  // offset into accumulated_, or -1
  std::vector<std::uint32_t> touched_;
  std::vector<double> accumulated_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_
