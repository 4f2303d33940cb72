#include "core/visibility/mismatch_evaluator.h"

#include <algorithm>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/visibility/ray_inference.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

std::vector<TransmitterId> Ids(TransmitterId first, TransmitterId count) {
  std::vector<TransmitterId> ids;
  for (TransmitterId id = first; id < first + count; ++id) ids.push_back(id);
  return ids;
}

// The evaluator's result, with and without its AVX2 loop (where the CPU
// has one), expected to equal transform-then-compare's (returned, for
// further checks).
VisibilityMismatch ExpectEqualsReference(VisibilityMismatchEvaluator& evaluator,
                                         const VisibilityMap& user, const VisibilityMap& prior,
                                         const Rigid2d& user_from_prior,
                                         const std::vector<Association>& pairs, double h_threshold,
                                         const std::string& label) {
  const VisibilityMismatch reference = ComputeVisibilityMismatch(
      user, TransformVisibilityMap(prior, user_from_prior), pairs, h_threshold);
  EXPECT_EQ(evaluator.Evaluate(user_from_prior, pairs), reference) << label;
  VisibilityMismatchEvaluator::AllowAvx2(false);
  EXPECT_EQ(evaluator.Evaluate(user_from_prior, pairs), reference) << label << " (portable loops)";
  VisibilityMismatchEvaluator::AllowAvx2(true);
  return reference;
}

// The map with the counters of the ids in rare ordered so that W_N >= W_Y:
// transmitters the map usually does not see (H >= 1/2 only where W_Y = W_N).
VisibilityMap MostlyUnseen(const VisibilityMap& map, const std::vector<TransmitterId>& rare) {
  VisibilityMap out(map.hex_side_m());
  for (const VisibilityMap::Cell& cell : map.cells()) {
    for (const TxCounters& c : cell.counters) {
      const bool flip = std::ranges::find(rare, c.id) != rare.end();
      out.Add(cell.cell, c.id, flip ? std::min(c.seen, c.not_seen) : c.seen,
              flip ? std::max(c.seen, c.not_seen) : c.not_seen);
    }
  }
  return out;
}

// Judged against the base rate (MatchingOptions::informative_by_base_rate),
// the evaluator equals transform-then-compare with UsuallyUnseenPairs of the
// unmoved maps, with and without AVX2, for one group of lanes and for
// several; and the base rate changes what is informative (else this test
// could not tell whether it was applied), not what is marked.
TEST(VisibilityMismatchEvaluatorTest, EqualsReferenceWhenJudgedAgainstTheBaseRate) {
  std::mt19937 rng(51);
  const std::vector<TransmitterId> user_ids = Ids(0, 10), prior_ids = Ids(100, 10);
  int changed = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const VisibilityMap user =
        MostlyUnseen(testing::RandomVisibilityMap(rng, 1.0, 400, user_ids, true), {3, 4, 7, 8, 9});
    const VisibilityMap prior = MostlyUnseen(
        testing::RandomVisibilityMap(rng, 1.0, 400, prior_ids, true), {102, 103, 107, 108, 109});
    std::vector<Association> pairs{{0, 100}, {1, 101}, {3, 103}, {4, 104}, {2, 102}};
    if (trial % 2 == 1) {  // a second group of lanes
      for (TransmitterId id = 5; id < 10; ++id) pairs.push_back({id, 100 + id});
      pairs.push_back({8, 101});
      pairs.push_back({9, 100});
    }
    const std::vector<std::uint8_t> flips = UsuallyUnseenPairs(user, prior, pairs);
    ASSERT_EQ(flips.size(), pairs.size());
    EXPECT_EQ(flips[0], 0);  // both usually seen
    EXPECT_EQ(flips[2], 1);  // both usually unseen
    const Rigid2d user_from_prior = testing::RandomRigid(rng, 2.0);
    const VisibilityMap moved = TransformVisibilityMap(prior, user_from_prior);
    const VisibilityMismatch plain = ComputeVisibilityMismatch(user, moved, pairs, 0.3);
    const VisibilityMismatch reference = ComputeVisibilityMismatch(user, moved, pairs, 0.3, flips);
    VisibilityMismatchEvaluator evaluator(user, prior, 0.3);
    EXPECT_EQ(evaluator.Evaluate(user_from_prior, pairs), plain) << trial << " (off by default)";
    evaluator.JudgeInformativeByBaseRate(true);
    const std::string label = "trial " + std::to_string(trial);
    EXPECT_EQ(evaluator.Evaluate(user_from_prior, pairs), reference) << label;
    VisibilityMismatchEvaluator::AllowAvx2(false);
    EXPECT_EQ(evaluator.Evaluate(user_from_prior, pairs), reference) << label << " (portable)";
    VisibilityMismatchEvaluator::AllowAvx2(true);
    EXPECT_EQ(reference.n_common, plain.n_common);
    EXPECT_EQ(reference.n_marked, plain.n_marked);
    changed += reference.n_informative != plain.n_informative;
  }
  EXPECT_GE(changed, 3);  // 0 if the flips were ignored
}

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
      const std::string label = "trial " + std::to_string(trial) + " k " + std::to_string(k);
      EXPECT_GT(ExpectEqualsReference(evaluator, user, prior, user_from_prior, pairs, 0.3, label)
                    .n_common,
                0);
    }
  }
}

// One user table serves evaluators against several prior maps (the
// merger's reference map against each agent's new revision), with the
// results of evaluators that made their own, also with the prior map's
// table made before; a table of another map is refused.
TEST(VisibilityMismatchEvaluatorTest, AUserTableServesEveryPriorMapOfItsUser) {
  std::mt19937 rng(7);
  const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 500, {0, 1, 2, 3, 4}, true);
  const auto table = VisibilityMismatchEvaluator::CompileUser(user);
  for (int trial = 0; trial < 10; ++trial) {
    const VisibilityMap prior =
        testing::RandomVisibilityMap(rng, 1.0, 300 + 20 * trial, {10, 11, 12, 13}, trial % 2 == 0);
    VisibilityMismatchEvaluator shared(table, user, prior, 0.3);
    VisibilityMismatchEvaluator own(user, prior, 0.3);
    // Both sides made before, as the merger makes them on two threads.
    VisibilityMismatchEvaluator both(table, user, prior, 0.3,
                                     VisibilityMismatchEvaluator::CompilePrior(prior));
    for (int k = 0; k < 3; ++k) {
      const Rigid2d user_from_prior = testing::RandomRigid(rng, 3.0);
      const std::vector<Association> pairs{{0, 10}, {1, 11}, {4, 13}};
      const std::string label = "trial " + std::to_string(trial) + " k " + std::to_string(k);
      const VisibilityMismatch expected = own.Evaluate(user_from_prior, pairs);
      EXPECT_EQ(shared.Evaluate(user_from_prior, pairs), expected) << label;
      EXPECT_EQ(both.Evaluate(user_from_prior, pairs), expected) << label;
      ExpectEqualsReference(shared, user, prior, user_from_prior, pairs, 0.3, label);
    }
  }
  const VisibilityMap other = testing::RandomVisibilityMap(rng, 1.0, 499, {0, 1}, true);
  EXPECT_DEATH(VisibilityMismatchEvaluator(table, other, other, 0.3), "not the user map's");
  EXPECT_DEATH(VisibilityMismatchEvaluator(table, user, other, 0.3,
                                           VisibilityMismatchEvaluator::CompilePrior(user)),
               "not the prior map's");
}

// More pairs than one vector of lanes holds (8), a user transmitter in two
// pairs, and a pair whose user transmitter has no counters.
TEST(VisibilityMismatchEvaluatorTest, EqualsReferenceForManyAndRepeatedPairs) {
  std::mt19937 rng(45);
  const std::vector<TransmitterId> user_ids = Ids(0, 12), prior_ids = Ids(100, 12);
  for (int trial = 0; trial < 10; ++trial) {
    const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 400, user_ids, true);
    const VisibilityMap prior = testing::RandomVisibilityMap(rng, 1.0, 400, prior_ids, true);
    VisibilityMismatchEvaluator evaluator(user, prior, 0.35);
    std::vector<Association> pairs;
    for (TransmitterId id = 0; id < 11; ++id) pairs.push_back({id, 100 + (id + trial) % 12});
    pairs.push_back({3, 111});   // user 3 in a second pair
    pairs.push_back({50, 105});  // no user counters
    const VisibilityMismatch reference =
        ExpectEqualsReference(evaluator, user, prior, testing::RandomRigid(rng, 2.0), pairs, 0.35,
                              "trial " + std::to_string(trial));
    EXPECT_GT(reference.n_common, 0);
    EXPECT_GT(reference.n_marked, 0);
  }
}

// Many transmitters with few of them associated, in an order that reads
// several 8-column chunks of a row per lane group on both sides.
TEST(VisibilityMismatchEvaluatorTest, EqualsReferenceWithAssociationsAcrossColumnChunks) {
  std::mt19937 rng(46);
  const std::vector<TransmitterId> user_ids = Ids(0, 27), prior_ids = Ids(200, 27);
  std::vector<Association> pairs{{26, 201}, {3, 217}, {12, 226}, {19, 208}, {0, 200}};
  std::vector<Association> two_groups = pairs;  // and a second group of lanes
  for (TransmitterId id = 4; id < 12; ++id) two_groups.push_back({id, 200 + (id * 7) % 27});
  for (int trial = 0; trial < 8; ++trial) {
    const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 350, user_ids, true);
    const VisibilityMap prior = testing::RandomVisibilityMap(rng, 1.0, 350, prior_ids, true);
    VisibilityMismatchEvaluator evaluator(user, prior, 0.3);
    EXPECT_GT(ExpectEqualsReference(evaluator, user, prior, testing::RandomRigid(rng, 2.0),
                                    trial % 2 == 0 ? pairs : two_groups, 0.3,
                                    "trial " + std::to_string(trial))
                  .n_common,
              0);
  }
}

// Weighted (fractional) counters, whose sums depend on the order of the
// additions where several prior hexagons land in one: the evaluator adds in
// the transform's order, so the results match exactly.
TEST(VisibilityMismatchEvaluatorTest, EqualsReferenceForFractionalCounters) {
  std::mt19937 rng(49);
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  const auto fractional = [&](const VisibilityMap& integral) {
    VisibilityMap map(integral.hex_side_m());
    for (const VisibilityMap::Cell& cell : integral.cells()) {
      for (const TxCounters& t : cell.counters) {
        map.Add(cell.cell, t.id, t.seen * weight(rng) / 3.0, t.not_seen * weight(rng) / 7.0);
      }
    }
    return map;
  };
  for (int trial = 0; trial < 10; ++trial) {
    const VisibilityMap user =
        fractional(testing::RandomVisibilityMap(rng, 1.0, 400, {0, 1, 2, 3}, true));
    const VisibilityMap prior =
        fractional(testing::RandomVisibilityMap(rng, 1.0, 400, {0, 1, 2, 3}, true));
    VisibilityMismatchEvaluator evaluator(user, prior, 0.1);
    const std::vector<Association> pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}};
    for (int k = 0; k < 4; ++k) {
      ExpectEqualsReference(evaluator, user, prior, testing::RandomRigid(rng, 2.0), pairs, 0.1,
                            "trial " + std::to_string(trial) + " k " + std::to_string(k));
    }
  }
}

// The map's counters as whole visits, as RayInference infers them: W_Y = 1
// where the counters lean to seen, else W_N = 1.
VisibilityMap WholeVisits(const VisibilityMap& map) {
  VisibilityMap out(map.hex_side_m());
  for (const VisibilityMap::Cell& cell : map.cells()) {
    for (const TxCounters& t : cell.counters) {
      const bool seen = t.seen >= t.not_seen;
      out.Add(cell.cell, t.id, seen ? 1.0 : 0.0, seen ? 0.0 : 1.0);
    }
  }
  return out;
}

// With visibility inferred along rays the evaluator equals the direct
// metric on both sides completed where the other observed
// (WithInferredWhereOtherObserved), with and without the base rate and
// AVX2, for inferred counters anywhere: in hexagons the map holds no
// counters in, ones where it holds the transmitter's own (which win), and
// where it holds a counter without evidence; pairs whose user transmitter
// is only inferred, whose prior one is only observed, and in a second group
// of lanes. Each transmitter in one pair at most, as the matching associates
// them (with one in two pairs, the direct sides can hold an inferred counter
// for each pair's sake and compare the two, which the evaluator never does).
// Without the inferred counters it also equals the
// plain evaluator, and with them the result differs (else this test could
// not tell whether they were used).
TEST(VisibilityMismatchEvaluatorTest, WithRaysEqualsTheDirectMetricOnBothSidesCompleted) {
  std::mt19937 rng(53);
  const std::vector<TransmitterId> user_ids = Ids(0, 9), prior_ids = Ids(100, 15);
  std::vector<TransmitterId> user_inferred_ids = Ids(0, 9), prior_inferred_ids = Ids(100, 14);
  user_inferred_ids.push_back(20);  // only inferred
  int differs = 0, fewer_observed = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const double side = trial % 3 == 0 ? 0.5 : 1.0;
    VisibilityMap user = testing::RandomVisibilityMap(rng, side, 300, user_ids, true);
    user.Add(user.cells()[5].cell, 30, 0.0, 0.0);  // a counter without evidence
    const VisibilityMap prior = testing::RandomVisibilityMap(rng, side, 300, prior_ids, true);
    // Inferred over a wider disc than the maps: inside and outside them.
    VisibilityMap user_inferred =
        WholeVisits(testing::RandomVisibilityMap(rng, side, 500, user_inferred_ids, true));
    user_inferred.Add(user.cells()[5].cell, 30, 1.0, 0.0);
    const VisibilityMap prior_inferred =
        WholeVisits(testing::RandomVisibilityMap(rng, side, 500, prior_inferred_ids, true));
    std::vector<Association> pairs{{0, 100}, {1, 101}, {2, 102}, {20, 103}, {30, 104}, {5, 108}};
    if (trial % 2 == 1) {  // a second group of lanes, unknown ids
      pairs.insert(pairs.end(), {{3, 106}, {4, 107}, {6, 109}, {7, 110}, {8, 111}});
      pairs.push_back({40, 113});
      pairs.push_back({41, 999});
    }
    VisibilityMismatchEvaluator plain(user, prior, 0.3);
    VisibilityMismatchEvaluator empty_rays(user, VisibilityMap(side), prior, VisibilityMap(side),
                                           0.3);
    VisibilityMismatchEvaluator rays(user, user_inferred, prior, prior_inferred, 0.3);
    for (const bool base_rate : {false, true}) {
      plain.JudgeInformativeByBaseRate(base_rate);
      empty_rays.JudgeInformativeByBaseRate(base_rate);
      rays.JudgeInformativeByBaseRate(base_rate);
      const std::vector<std::uint8_t> flips =
          base_rate ? UsuallyUnseenPairs(user, prior, pairs) : std::vector<std::uint8_t>{};
      for (int k = 0; k < 3; ++k) {
        const Rigid2d user_from_prior = testing::RandomRigid(rng, 2.0);
        const VisibilityMap moved = TransformVisibilityMap(prior, user_from_prior);
        VisibilityMismatch reference = ComputeVisibilityMismatch(
            WithInferredWhereOtherObserved(user, user_inferred, moved, pairs, true),
            WithInferredWhereOtherObserved(
                moved, TransformVisibilityMap(prior_inferred, user_from_prior), user, pairs, false),
            pairs, 0.3, flips);
        // The observed overlap: what the maps as given compare.
        reference.n_observed = ComputeVisibilityMismatch(user, moved, pairs, 0.3, flips).n_common;
        fewer_observed += reference.n_observed < reference.n_common;
        const std::string label = "trial " + std::to_string(trial) + " base rate " +
                                  std::to_string(base_rate) + " k " + std::to_string(k);
        EXPECT_EQ(rays.Evaluate(user_from_prior, pairs), reference) << label;
        VisibilityMismatchEvaluator::AllowAvx2(false);
        EXPECT_EQ(rays.Evaluate(user_from_prior, pairs), reference) << label << " (portable)";
        VisibilityMismatchEvaluator::AllowAvx2(true);
        const VisibilityMismatch without = plain.Evaluate(user_from_prior, pairs);
        EXPECT_EQ(empty_rays.Evaluate(user_from_prior, pairs), without) << label;
        EXPECT_GT(without.n_common, 0) << label;
        EXPECT_EQ(without.n_observed, without.n_common) << label;  // no rays: all observed
        EXPECT_EQ(reference.n_observed, without.n_common) << label;
        differs += !(reference == without);
      }
    }
  }
  EXPECT_GE(differs, 80);  // of 96
  EXPECT_GE(fewer_observed, 80);
}

// A user map spread so thin that its bounding box is far larger than the map
// takes the hash look-up instead of the dense index; same results.
TEST(VisibilityMismatchEvaluatorTest, EqualsReferenceForASparseUserMap) {
  std::mt19937 rng(47);
  VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 300, {0, 1, 2}, true);
  user.Add({4000, -3000}, 1, 2.0, 1.0);  // a far outlier: bounding box ~10^7 cells
  const VisibilityMap prior = testing::RandomVisibilityMap(rng, 1.0, 300, {5, 6, 7}, true);
  VisibilityMismatchEvaluator evaluator(user, prior, 0.25);
  const std::vector<Association> pairs{{0, 5}, {1, 6}, {2, 7}};
  for (int k = 0; k < 10; ++k) {
    EXPECT_GT(ExpectEqualsReference(evaluator, user, prior, testing::RandomRigid(rng, 3.0), pairs,
                                    0.25, "k " + std::to_string(k))
                  .n_common,
              0);
  }
  // A candidate moving the prior map onto the outlier only.
  const Rigid2d onto_outlier(0.0, user.grid().CellCenter({4000, -3000}) + Eigen::Vector2d(500, 0));
  ExpectEqualsReference(evaluator, user, prior, onto_outlier, pairs, 0.25, "onto the outlier");
}

// Candidates far outside the user map compare nothing, also beyond the grid's
// coordinate bound.
TEST(VisibilityMismatchEvaluatorTest, FarAwayCandidatesCompareNothing) {
  std::mt19937 rng(48);
  const VisibilityMap user = testing::RandomVisibilityMap(rng, 1.0, 200, {0, 1}, false);
  VisibilityMismatchEvaluator evaluator(user, user, 0.3);
  const std::vector<Association> pairs{{0, 0}, {1, 1}};
  for (const double shift : {1e4, 1e9, 1e15, 1e300}) {
    EXPECT_EQ(evaluator.Evaluate(Rigid2d(0.3, Eigen::Vector2d(shift, -shift)), pairs).n_common, 0)
        << shift;
  }
  EXPECT_EQ(evaluator.Evaluate(Rigid2d::Identity(), pairs).n_common, 200);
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
