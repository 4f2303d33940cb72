#include "core/visibility/mismatch_evaluator.h"

#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

// The fused fast path equals transform-then-compare exactly, for random maps,
// transforms (including ones with many hexagon collisions) and associations.
TEST(VisibilityMismatchEvaluatorTest, EqualsReferenceTransformThenCompare) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 40; ++trial) {
    const double side = 0.5 + 0.25 * (trial % 4);
    const VisibilityMap user = testing::RandomVisibilityMap(rng, side, 500, {0, 1, 2, 3, 4}, true);
    const VisibilityMap prior =
        testing::RandomVisibilityMap(rng, side, 400, {10, 11, 12, 13}, true);
    VisibilityMismatchEvaluator evaluator(user, prior, 0.3);
    for (int k = 0; k < 5; ++k) {
      const Rigid2d user_from_prior = testing::RandomRigid(rng, 3.0 * side);
      std::vector<Association> pairs{{0, 10}, {1, 11}, {4, 13}};
      if (k % 2 == 0) pairs.push_back({3, 99});  // unknown prior id: never compared
      const VisibilityMismatch fast = evaluator.Evaluate(user_from_prior, pairs);
      const VisibilityMismatch reference = ComputeVisibilityMismatch(
          user, TransformVisibilityMap(prior, user_from_prior), pairs, 0.3);
      EXPECT_EQ(fast, reference) << "trial " << trial << " k " << k;
      EXPECT_GT(reference.n_common, 0);
    }
  }
}

// More pairs than one vector of lanes holds (8), a user transmitter in two
// pairs, and a pair whose user transmitter has no counters.
TEST(VisibilityMismatchEvaluatorTest, EqualsReferenceForManyAndRepeatedPairs) {
  std::mt19937 rng(45);
  std::vector<TransmitterId> user_ids, prior_ids;
  for (TransmitterId id = 0; id < 12; ++id) {
    user_ids.push_back(id);
    prior_ids.push_back(100 + id);
  }
  for (int trial = 0; trial < 10; ++trial) {
    const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 400, user_ids, true);
    const VisibilityMap prior = testing::RandomVisibilityMap(rng, 1.0, 400, prior_ids, true);
    VisibilityMismatchEvaluator evaluator(user, prior, 0.35);
    std::vector<Association> pairs;
    for (TransmitterId id = 0; id < 11; ++id) pairs.push_back({id, 100 + (id + trial) % 12});
    pairs.push_back({3, 111});   // user 3 in a second pair
    pairs.push_back({50, 105});  // no user counters
    const Rigid2d user_from_prior = testing::RandomRigid(rng, 2.0);
    const VisibilityMismatch fast = evaluator.Evaluate(user_from_prior, pairs);
    const VisibilityMismatch reference = ComputeVisibilityMismatch(
        user, TransformVisibilityMap(prior, user_from_prior), pairs, 0.35);
    EXPECT_EQ(fast, reference) << "trial " << trial;
    EXPECT_GT(reference.n_common, 0);
    EXPECT_GT(reference.n_marked, 0);
  }
}

TEST(VisibilityMismatchEvaluatorTest, RecoversZeroForTheTrueTransformOfAMovedMap) {
  std::mt19937 rng(43);
  const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 300, {0, 1}, false);
  // A prior that is the user map moved by a whole-cell shift and a 60-degree
  // rotation about the origin (exact grid symmetries), renamed.
  const Rigid2d prior_from_user(std::numbers::pi / 3, user.grid().CellCenter({4, -7}));
  const VisibilityMap prior =
      TransformVisibilityMap(user, prior_from_user).RenameTransmitters({{0, 5}, {1, 6}});
  VisibilityMismatchEvaluator evaluator(user, prior, 0.05);
  const std::vector<Association> right{{0, 5}, {1, 6}};
  const std::vector<Association> swapped{{0, 6}, {1, 5}};
  const VisibilityMismatch m = evaluator.Evaluate(prior_from_user.inverse(), right);
  EXPECT_EQ(m.n_common, 300);
  EXPECT_EQ(m.n_marked, 0);
  EXPECT_GT(evaluator.Evaluate(prior_from_user.inverse(), swapped).n_marked, 0);
}

TEST(VisibilityMismatchEvaluatorTest, NoAssociationsCompareNothing) {
  std::mt19937 rng(44);
  const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 50, {0}, false);
  VisibilityMismatchEvaluator evaluator(user, user, 0.4);
  EXPECT_EQ(evaluator.Evaluate(Rigid2d::Identity(), {}).n_common, 0);
}

}  // namespace
}  // namespace fleetmap
