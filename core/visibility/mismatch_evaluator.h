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
// without building the transformed map, in one pass over the prior
// hexagons: each centre is moved and looked up among the user hexagons (a
// dense index over the user map's bounding box, or a hash for sparse maps);
// landing cells outside the user map cannot be common and are skipped. A
// hexagon landing alone in a user hexagon is compared at once, on
// fixed-point H ratios precomputed for both maps (FixedRatio, 2 bytes per
// cell and transmitter, so both tables stay in cache). When a second prior
// hexagon lands in the same user hexagon that comparison is taken back and
// the counters are accumulated instead (in source order, as the transform
// does), to be compared after the pass.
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
  FixedThreshold threshold_;

  // User side: fixed-point H ratio per (cell, transmitter column); each row
  // ends with one kNoEvidence column, for the padding pairs.
  absl::flat_hash_map<TransmitterId, int> user_column_;
  int num_user_columns_ = 0;  // with the padding column
  std::vector<FixedRatio> user_h_;
  // Dense index over the user map's axial bounding box, when compact.
  bool dense_ = false;
  std::int64_t q0_ = 0, r0_ = 0, width_q_ = 0, width_r_ = 0;
  std::vector<std::int32_t> dense_index_;

  // Prior side: cell centres, (W_Y, W_N) and fixed-point H ratio per (cell,
  // transmitter column), H rows also with a kNoEvidence column at the end.
  absl::flat_hash_map<TransmitterId, int> prior_column_;
  int num_prior_columns_ = 0;  // with the padding column
  std::vector<double> prior_x_, prior_y_;
  std::vector<double> prior_counts_;
  std::vector<FixedRatio> prior_h_;

  // Scratch reused across candidates, per user row: the candidate (epoch)
  // that last wrote the slot and either the single prior cell that landed
  // there (>= 0) or -1 - the offset of its accumulated counters.
  struct Slot {
    std::uint32_t epoch = 0;
    std::int32_t source = 0;
  };
  std::vector<Slot> slots_;
  std::uint32_t epoch_ = 0;
  std::vector<std::uint32_t> collided_;  // user rows with accumulated counters
  std::vector<double> accumulated_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_
