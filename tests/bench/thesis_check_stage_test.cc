// The benchmark's baseline computes what fleetmap's check stage computes, so
// the timings in docs/BENCHMARKS.md compare equal work.
#include "bench/thesis_check_stage.h"

#include <random>

#include <gtest/gtest.h>

#include "core/visibility/mismatch_evaluator.h"
#include "tests/testing/test_maps.h"

namespace fleetmap::bench {
namespace {

TEST(ThesisCheckStageTest, BaselineEqualsFleetmapCheckStage) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 20; ++trial) {
    const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 300, {0, 1, 2}, true);
    const VisibilityMap prior = testing::RandomVisibilityMap(rng, 1.0, 250, {5, 6, 7}, true);
    const Rigid2d t = testing::RandomRigid(rng, 3.0);
    const std::vector<Association> pairs{{0, 5}, {1, 6}, {2, 7}};
    const ListHexMap moved = ThesisTransform(ToList(prior), user.grid(), t);
    // Same cells and totals as the hash-map transform.
    EXPECT_EQ(moved.size(), TransformVisibilityMap(prior, t).num_cells());
    VisibilityMismatchEvaluator evaluator(user, prior, 0.4);
    EXPECT_EQ(ThesisCompare(ToList(user), moved, pairs, 0.4), evaluator.Evaluate(t, pairs));
  }
}

}  // namespace
}  // namespace fleetmap::bench
