#ifndef FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_
#define FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_

#include <cstdint>
#include <memory>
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
// (with UsuallyUnseenPairs(user, prior, associations) as its last argument
// when JudgeInformativeByBaseRate is on)
// without building the transformed map, in two passes over the prior
// hexagons:
//  1. every centre is moved (CellMover, as TransformVisibilityMap moves it)
//     and looked up among the user hexagons: a dense index over the user
//     map's bounding box, vectorized, or a hash for sparse maps; landing
//     cells outside the user map cannot be common. A byte per user hexagon
//     counts the prior hexagons landing there.
//  2. a hexagon landing alone in a user hexagon is compared at once, on
//     fixed-point H ratios precomputed for both maps (FixedRatio, 2 bytes per
//     cell and transmitter, rows padded to whole vectors of kLanes so that
//     the associated columns of a row are fetched with one byte shuffle per
//     8 columns), without unpredictable branches. Where several land in one
//     user hexagon (about a tenth of them under a generic rotation) their
//     counters are accumulated, in source order as the transform adds them,
//     and compared after the pass.
// The hot loops are compiled for several instruction sets (x86-64-v4,
// AVX2, SSSE3, the baseline) and picked at run time on x86-64; with AVX2,
// single landings are compared two hexagons per 256-bit vector. All give
// the same result.
//
// Holds references to both maps, which must outlive it (not with rays,
// below). Not thread safe
// (Evaluate reuses scratch buffers).
class VisibilityMismatchEvaluator {
 public:
  static constexpr int kLanes = 8;

  // The user map's side of the evaluator (its transmitter columns, its
  // fixed-point H ratios, the dense index of its cells): a function of the
  // user map alone, about half of what the constructor builds for maps of
  // equal size. Made once, it serves every evaluator of that map against
  // other prior maps (the merger re-verifies every agent's new revision
  // against the same reference map).
  // What both sides' tables begin with: the map they are of (by its size),
  // its transmitters' columns, and the row length.
  struct Table {
    std::size_t num_cells = 0;
    double hex_side_m = 0.0;
    absl::flat_hash_map<TransmitterId, int> column;
    std::size_t stride = 0;  // columns per row, a multiple of kLanes
    std::vector<double> seen_share;  // per column: its base rate (SeenShare)
  };
  struct UserTable : Table {
    // Fixed-point H ratio per (cell, transmitter column), rows of stride
    // columns (unused ones kNoEvidence), after a row -1 of kNoEvidence.
    std::vector<FixedRatio> h;
    // Dense index over the map's axial bounding box, when compact.
    bool dense = false;
    std::int32_t q0 = 0, r0 = 0, width_q = 0, width_r = 0;
    std::vector<std::int32_t> dense_index;
  };
  static std::shared_ptr<const UserTable> CompileUser(const VisibilityMap& user);

  // The prior map's side (its cell centres, its counters and fixed-point H
  // ratios per transmitter column): a function of the prior map alone, the
  // other half of what the constructor builds. The merger makes it on its
  // decoding thread for every agent map it decodes, so that its merging
  // thread re-verifies the map without building it (docs/merger.md).
  struct PriorTable : Table {
    // Cell centres (as TransformVisibilityMap moves them), then W_Y, W_N and
    // the fixed-point H ratio per (cell, transmitter column), each in rows
    // of stride columns (unused ones 0, 0 and kNoEvidence).
    std::vector<double> x, y;
    std::vector<double> seen, not_seen;
    std::vector<FixedRatio> h;
  };
  static std::shared_ptr<const PriorTable> CompilePrior(const VisibilityMap& prior);

  VisibilityMismatchEvaluator(const VisibilityMap& user, const VisibilityMap& prior,
                              double h_threshold);
  // With tables made before: user's (CompileUser(user)) and, unless null,
  // prior's (CompilePrior(prior)), of the same maps unchanged since (checked
  // by their cell counts and hex sizes only).
  VisibilityMismatchEvaluator(std::shared_ptr<const UserTable> user_table,
                              const VisibilityMap& user, const VisibilityMap& prior,
                              double h_threshold,
                              std::shared_ptr<const PriorTable> prior_table = nullptr);

  // With visibility inferred along rays (RayInference of each map, in its
  // own frame; MatchingOptions::ray_reach_m without ray_once_per_visit):
  // Evaluate returns exactly
  //   ComputeVisibilityMismatch(
  //       WithInferredWhereOtherObserved(user, user_inferred, moved, associations, true),
  //       WithInferredWhereOtherObserved(moved, TransformVisibilityMap(prior_inferred,
  //           user_from_prior), user, associations, false),
  //       associations, h)
  // with moved = TransformVisibilityMap(prior, user_from_prior), for
  // inferred counters of whole visits, as RayInference makes them (whole
  // numbers sum alike in any order). Each side's table holds its map's
  // cells and its inferred ones, with an observed and an inferred column per
  // transmitter and a column without evidence; per pair and hexagon a side
  // shows its observed ratio, else its inferred one where the other side
  // observed the pair's transmitter (never an inferred one against an
  // inferred one). The portable loops only (no one-step or AVX2 loop).
  // Keeps no reference to the four maps.
  VisibilityMismatchEvaluator(const VisibilityMap& user, const VisibilityMap& user_inferred,
                              const VisibilityMap& prior, const VisibilityMap& prior_inferred,
                              double h_threshold);

  // The two sides of the ray constructor's tables, each a function of one
  // map and its inferred counters alone, so that they can be made once per
  // map and serve every pair it is in (the merger's reference map against
  // every agent's revision; an agent's map on the decoding thread). ids: the
  // index k of every transmitter id, whose observed counters the side's
  // table holds under id 2k and inferred ones under 2k + 1; of_cells and
  // of_hex_side_m: the map's own size, to check a side against its map.
  struct RaySide {
    std::size_t of_cells = 0;
    double of_hex_side_m = 0.0;
    absl::flat_hash_map<TransmitterId, TransmitterId> ids;
  };
  struct RayUserSide : RaySide {
    VisibilityMap map{1.0};  // the user map with its inferred counters
    std::shared_ptr<const UserTable> table;
  };
  struct RayPriorSide : RaySide {
    std::shared_ptr<const PriorTable> table;
  };
  static std::shared_ptr<const RayUserSide> CompileRayUser(const VisibilityMap& user,
                                                           const VisibilityMap& user_inferred);
  static std::shared_ptr<const RayPriorSide> CompileRayPrior(const VisibilityMap& prior,
                                                             const VisibilityMap& prior_inferred);
  // The ray constructor on sides made before, neither null.
  VisibilityMismatchEvaluator(std::shared_ptr<const RayUserSide> user,
                              std::shared_ptr<const RayPriorSide> prior, double h_threshold);

  VisibilityMismatch Evaluate(const Rigid2d& user_from_prior,
                              std::span<const Association> associations);

  // With on, Evaluate judges the informativeness of every usually unseen
  // pair (UsuallyUnseen of the two tables' base rates) on Flipped ratios,
  // as ComputeVisibilityMismatch with UsuallyUnseenPairs(user, prior, ...)
  // does (MatchingOptions::informative_by_base_rate). Off by default.
  void JudgeInformativeByBaseRate(bool on) { base_rate_ = on; }

  // Whether Evaluate may use its AVX2 loop where the CPU has AVX2 (the
  // default); tests turn it off to check the portable loops against it.
  // Process-wide; not to be changed while another thread evaluates.
  static void AllowAvx2(bool allowed);

  // How the associated columns of one table row are fetched into lanes:
  // for each group of kLanes pairs, one step per 8-column chunk of the row
  // that the group uses (byte shuffle of the chunk, lanes it fills).
  struct GatherStep {
    std::int32_t offset = 0;  // first column of the chunk
    std::uint8_t shuffle[16] = {};
    std::int16_t select[kLanes] = {};  // -1 where the lane comes from this chunk
  };
  // Scratch reused across candidates for user hexagons where several prior
  // hexagons land: per user row the candidate (epoch) that last wrote it
  // and the offset of its accumulated counter rows.
  struct Slot {
    std::uint32_t epoch = 0;
    std::uint32_t accumulated = 0;
  };
  struct Scratch {
    std::vector<Slot> slots;
    std::uint32_t epoch = 0;
    std::vector<std::uint32_t> collided;     // user rows with accumulated counters
    std::vector<std::uint32_t> targets;      // per shared prior hexagon: its accumulated row
    std::vector<double> seen, not_seen;      // accumulated W_Y, W_N rows per collided row
    std::vector<FixedRatio> ratios;          // their fixed-point H ratios
    std::vector<int> user_cols, prior_cols;  // columns of the candidate's pairs
    std::vector<int> user_inferred_cols, prior_inferred_cols;  // with rays: their inferred ones
    std::vector<std::int16_t> flipped;       // per pair, padded to kLanes: -1 if flipped
  };
  struct GatherPlan {
    std::vector<GatherStep> steps;
    std::vector<int> group_begin;  // steps of group g: [group_begin[g], group_begin[g + 1])
  };

 private:
  void AllocateScratch(std::size_t num_prior_cells);
  // Fills the columns of the candidate's pairs (Scratch) and returns how many.
  std::size_t PairColumns(std::span<const Association> associations);

  std::shared_ptr<const RayUserSide> ray_user_;  // with rays only
  std::shared_ptr<const RayPriorSide> ray_prior_;
  const VisibilityMap* user_;  // the user map, or ray_user_->map
  FixedThreshold threshold_;
  bool base_rate_ = false;

  std::shared_ptr<const UserTable> table_;   // the user side
  std::shared_ptr<const PriorTable> prior_;  // the prior side

  // The user row each prior hexagon lands in (-1: none), and per user row
  // + 1 how many land there.
  std::vector<std::int32_t> rows_;
  std::vector<std::uint8_t> landed_;
  std::vector<std::uint32_t> shared_;  // prior hexagons sharing their landing cell
  Scratch scratch_;
  GatherPlan user_plan_, prior_plan_;
  GatherPlan user_inferred_plan_, prior_inferred_plan_;  // with rays
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_MISMATCH_EVALUATOR_H_
