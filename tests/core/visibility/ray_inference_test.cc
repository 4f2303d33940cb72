#include "core/visibility/ray_inference.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/map/hybrid_map.h"
#include "core/matching/check_stage.h"
#include "core/matching/matching_options.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

// The defaults of MatchingOptions: H_threshold 0.4, reliable up to 1 m.
RayInferenceOptions Reach(double reach_m, bool seen_only = false) {
  RayInferenceOptions options;
  options.reach_m = reach_m;
  options.seen_only = seen_only;
  return options;
}

Transmitter At(TransmitterId id, double x, double y, double std_m = 0.1) {
  Transmitter t;
  t.id = id;
  t.kind = TransmitterKind::kPhysical;
  t.position = {x, y};
  t.covariance = Eigen::Matrix2d::Identity() * std_m * std_m;
  return t;
}

class RayInferenceTest : public ::testing::Test {
 protected:
  HexCell Cell(double x, double y) const { return map_.grid().PointToCell(x, y); }
  // The one counter inferred for transmitter 1 in the hexagon of (x, y), if any.
  std::optional<TxCounters> Inferred(const VisibilityMap& inferred, double x, double y) const {
    return inferred.Counter(Cell(x, y), 1);
  }

  VisibilityMap map_{1.0};
  std::vector<Transmitter> transmitters_{At(1, 0.0, 0.0)};
};

TEST_F(RayInferenceTest, ASeenHexagonTellsOfTheHexagonsBetweenItAndTheTransmitter) {
  map_.Add(Cell(6.0, 0.0), 1, 1.0, 0.0);
  const VisibilityMap inferred = RayInference(map_, transmitters_, Reach(10.0));
  for (const double x : {0.0, 1.7, 3.4}) {  // hexagons 0, 1 and 2 of the x axis
    const std::optional<TxCounters> c = Inferred(inferred, x, 0.0);
    ASSERT_TRUE(c.has_value()) << "x = " << x;
    EXPECT_EQ(c->seen, 1.0);
    EXPECT_EQ(c->not_seen, 0.0);
  }
  // Not behind it, not beside the ray, and never its own hexagon.
  EXPECT_FALSE(Inferred(inferred, 8.0, 0.0).has_value());
  EXPECT_FALSE(Inferred(inferred, 3.0, 3.0).has_value());
  EXPECT_FALSE(Inferred(inferred, 6.0, 0.0).has_value());
}

TEST_F(RayInferenceTest, ANotSeenHexagonTellsOfTheHexagonsBehindItUpToTheReach) {
  // Hexagon centres on the x axis lie sqrt(3) apart (side 1 m, pointy top).
  const double w = std::sqrt(3.0);
  map_.Add(Cell(-w, 0.0), 1, 0.0, 1.0);
  const VisibilityMap inferred = RayInference(map_, transmitters_, Reach(3.0));
  for (const double x : {-2.0 * w, -3.0 * w}) {  // up to -w - 3 = -4.73, in the third hexagon
    const std::optional<TxCounters> c = Inferred(inferred, x, 0.0);
    ASSERT_TRUE(c.has_value()) << "x = " << x;
    EXPECT_EQ(c->seen, 0.0);
    EXPECT_EQ(c->not_seen, 1.0);
  }
  EXPECT_FALSE(Inferred(inferred, 0.0, 0.0).has_value());       // towards the transmitter: nothing
  EXPECT_FALSE(Inferred(inferred, -4.0 * w, 0.0).has_value());  // beyond the reach
  EXPECT_EQ(inferred.num_cells(), 2u);
}

TEST_F(RayInferenceTest, RaysThatDisagreeInferNothingAndOwnCountersStand) {
  map_.Add(Cell(6.0, 0.0), 1, 1.0, 0.0);  // seen: votes seen for x in [0, 6)
  map_.Add(Cell(1.7, 0.0), 1, 0.0, 1.0);  // not seen: votes not seen for x > 1.7
  const VisibilityMap inferred = RayInference(map_, transmitters_, Reach(10.0));
  EXPECT_FALSE(Inferred(inferred, 3.4, 0.0).has_value());  // both votes
  EXPECT_FALSE(Inferred(inferred, 1.7, 0.0).has_value());  // observed: not inferred over
  EXPECT_FALSE(Inferred(inferred, 6.0, 0.0).has_value());
  ASSERT_TRUE(Inferred(inferred, 0.0, 0.0).has_value());  // only the seen ray reaches it
  EXPECT_EQ(Inferred(inferred, 0.0, 0.0)->seen, 1.0);
  ASSERT_TRUE(Inferred(inferred, 8.0, 0.0).has_value());  // only the not-seen ray
  EXPECT_EQ(Inferred(inferred, 8.0, 0.0)->not_seen, 1.0);
}

TEST_F(RayInferenceTest, SeenOnlyInfersNothingBehindANotSeenHexagon) {
  map_.Add(Cell(6.0, 0.0), 1, 1.0, 0.0);
  map_.Add(Cell(0.0, 3.0), 1, 0.0, 1.0);
  const VisibilityMap both = RayInference(map_, transmitters_, Reach(3.0));
  const VisibilityMap seen = RayInference(map_, transmitters_, Reach(3.0, /*seen_only=*/true));
  ASSERT_TRUE(Inferred(both, 0.0, 4.5).has_value());
  EXPECT_FALSE(Inferred(seen, 0.0, 4.5).has_value());
  ASSERT_TRUE(Inferred(seen, 3.4, 0.0).has_value());
  EXPECT_EQ(*Inferred(seen, 3.4, 0.0), *Inferred(both, 3.4, 0.0));
  for (const VisibilityMap::Cell& cell : seen.cells()) {
    for (const TxCounters& c : cell.counters) EXPECT_EQ(c.not_seen, 0.0);
  }
}

TEST_F(RayInferenceTest, NotSeenOnlyInfersNothingTowardsTheTransmitter) {
  map_.Add(Cell(6.0, 0.0), 1, 1.0, 0.0);
  map_.Add(Cell(0.0, 3.0), 1, 0.0, 1.0);
  RayInferenceOptions not_seen = Reach(3.0);
  not_seen.not_seen_only = true;
  const VisibilityMap both = RayInference(map_, transmitters_, Reach(3.0));
  const VisibilityMap inferred = RayInference(map_, transmitters_, not_seen);
  ASSERT_TRUE(Inferred(both, 3.4, 0.0).has_value());
  EXPECT_FALSE(Inferred(inferred, 3.4, 0.0).has_value());
  ASSERT_TRUE(Inferred(inferred, 0.0, 4.5).has_value());
  EXPECT_EQ(*Inferred(inferred, 0.0, 4.5), *Inferred(both, 0.0, 4.5));
  for (const VisibilityMap::Cell& cell : inferred.cells()) {
    for (const TxCounters& c : cell.counters) EXPECT_EQ(c.seen, 0.0);
  }
}

TEST_F(RayInferenceTest, UnclearHexagonsUnreliableTransmittersAndNoReachInferNothing) {
  map_.Add(Cell(6.0, 0.0), 1, 1.0, 1.0);  // H = 1/2: neither seen nor not seen
  EXPECT_TRUE(RayInference(map_, transmitters_, Reach(10.0)).empty());
  VisibilityMap clear(1.0);
  clear.Add(Cell(6.0, 0.0), 1, 1.0, 0.0);
  const std::vector<Transmitter> unreliable{At(1, 0.0, 0.0, 2.0)};
  EXPECT_TRUE(RayInference(clear, unreliable, Reach(10.0)).empty());
  EXPECT_TRUE(RayInference(clear, transmitters_, Reach(0.0)).empty());
  EXPECT_FALSE(RayInference(clear, transmitters_, Reach(10.0)).empty());
}

TEST_F(RayInferenceTest, InferredCountersAreComparedOnlyWhereTheOtherMapObserved) {
  VisibilityMap inferred(1.0);
  inferred.Add(Cell(0.0, 0.0), 1, 1.0, 0.0);
  inferred.Add(Cell(2.0, 0.0), 1, 1.0, 0.0);
  inferred.Add(Cell(4.0, 0.0), 1, 0.0, 1.0);
  map_.Add(Cell(4.0, 0.0), 1, 3.0, 0.0);  // its own
  VisibilityMap other(1.0);
  other.Add(Cell(0.0, 0.0), 11, 0.0, 1.0);  // observed the associated transmitter
  other.Add(Cell(2.0, 0.0), 12, 1.0, 0.0);  // only another one
  other.Add(Cell(4.0, 0.0), 11, 1.0, 0.0);
  const std::vector<Association> pairs{{1, 11}};
  const VisibilityMap user_side =
      WithInferredWhereOtherObserved(map_, inferred, other, pairs, /*user_side=*/true);
  ASSERT_TRUE(user_side.Counter(Cell(0.0, 0.0), 1).has_value());
  EXPECT_EQ(user_side.Counter(Cell(0.0, 0.0), 1)->seen, 1.0);
  EXPECT_FALSE(user_side.Counter(Cell(2.0, 0.0), 1).has_value());
  EXPECT_EQ(user_side.Counter(Cell(4.0, 0.0), 1)->seen, 3.0);  // its own, unchanged
  EXPECT_EQ(user_side.Counter(Cell(4.0, 0.0), 1)->not_seen, 0.0);
  // The prior side reads the associations the other way round.
  const VisibilityMap prior_side =
      WithInferredWhereOtherObserved(other, map_, map_, pairs, /*user_side=*/false);
  EXPECT_EQ(prior_side, other);  // map_ holds no id 11: nothing inferred to add
}

// Two maps of one transmitter that never visited the same hexagon: eq. 3.14
// cannot compare them under any candidate; along the rays, the right
// candidate agrees and a half turn disagrees.
TEST(RayInferenceCheckStageTest, MapsWithoutCommonHexagonsAreComparedAlongTheRays) {
  HybridMap user, prior;
  user.transmitters = {At(1, 0.0, 0.0)};
  prior.transmitters = {At(11, 0.0, 0.0)};
  const HexGrid& grid = user.visibility.grid();
  user.visibility.Add(grid.PointToCell(3.0, 0.0), 1, 1.0, 0.0);    // seen east
  user.visibility.Add(grid.PointToCell(-3.0, 0.0), 1, 0.0, 1.0);   // not seen west
  prior.visibility.Add(grid.PointToCell(6.0, 0.0), 11, 1.0, 0.0);  // seen farther east
  const std::vector<Association> pairs{{1, 11}};
  const Rigid2d right = Rigid2d::Identity();
  const Rigid2d turned(std::numbers::pi, Eigen::Vector2d::Zero());

  MatchingOptions options;
  MismatchMeter plain(user, prior, options);
  EXPECT_EQ(plain.Evaluate(right, pairs).n_common, 0);
  EXPECT_EQ(plain.Evaluate(turned, pairs).n_common, 0);

  options.ray_reach_m = 5.0;
  MismatchMeter rays(user, prior, options);
  const VisibilityMismatch at_right = rays.Evaluate(right, pairs);
  EXPECT_GE(at_right.n_common, 1);
  EXPECT_EQ(at_right.n_marked, 0);
  const VisibilityMismatch at_turned = rays.Evaluate(turned, pairs);
  EXPECT_GE(at_turned.n_common, 1);
  EXPECT_EQ(at_turned.n_marked, at_turned.n_common);  // seen where the user saw it not
  EXPECT_EQ(at_right.n_observed, 0);                  // no hexagon both maps observed
  EXPECT_EQ(at_turned.n_observed, 0);
}

// min_observed_common_cells: the rays add evidence to an overlap, they do not
// make one. The right candidate of the maps above, judged along the rays
// alone, is accepted without the rule and refused for want of overlap with
// it; a hexagon both maps observed brings it back.
TEST(RayInferenceCheckStageTest, TheObservedOverlapRuleRefusesAnOverlapMadeByRaysAlone) {
  HybridMap user, prior;
  user.transmitters = {At(1, 0.0, 0.0)};
  prior.transmitters = {At(11, 0.0, 0.0)};
  const HexGrid& grid = user.visibility.grid();
  user.visibility.Add(grid.PointToCell(3.0, 0.0), 1, 1.0, 0.0);
  user.visibility.Add(grid.PointToCell(-3.0, 0.0), 1, 0.0, 1.0);
  prior.visibility.Add(grid.PointToCell(6.0, 0.0), 11, 1.0, 0.0);
  const std::vector<MatchCandidate> right{
      {.user_from_prior = Rigid2d::Identity(), .associations = {{1, 11}}}};
  MatchingOptions options;
  options.ray_reach_m = 5.0;
  options.accept_first_without_overlap = false;
  CheckStageResult result = RunCheckStage(user, prior, right, options);
  ASSERT_EQ(result.checks.size(), 1u);
  EXPECT_EQ(result.checks[0].outcome, CheckOutcome::kAccepted);

  options.min_observed_common_cells = 1;
  result = RunCheckStage(user, prior, right, options);
  EXPECT_EQ(result.checks[0].outcome, CheckOutcome::kRejectedNoOverlap);
  EXPECT_FALSE(result.accepted);

  prior.visibility.Add(grid.PointToCell(3.0, 0.0), 11, 1.0, 0.0);  // observed by both now
  result = RunCheckStage(user, prior, right, options);
  EXPECT_EQ(result.checks[0].mismatch.n_observed, 1);
  EXPECT_EQ(result.checks[0].outcome, CheckOutcome::kAccepted);
}

// The check stage's meter with rays (the fused evaluator's ray tables)
// measures what the direct metric measures on both sides completed along
// the rays (RayInference, WithInferredWhereOtherObserved), for both halves
// of the rays and for the not-seen half alone, judged against the base rate
// or not, on random maps with transmitters among their hexagons.
TEST(RayInferenceCheckStageTest, TheMeterWithRaysEqualsTheDirectMetricOnBothSidesCompleted) {
  std::mt19937 rng(57);
  std::uniform_real_distribution<double> coordinate(-6.0, 6.0);
  const auto random_map = [&](TransmitterId first) {
    HybridMap map;
    std::vector<TransmitterId> ids;
    for (TransmitterId id = first; id < first + 5; ++id) {
      ids.push_back(id);
      map.transmitters.push_back(At(id, coordinate(rng), coordinate(rng), id % 5 == 4 ? 2.0 : 0.2));
    }
    map.visibility = testing::RandomVisibilityMap(rng, 1.0, 250, ids, true);
    return map;
  };
  const std::vector<Association> pairs{{0, 10}, {1, 11}, {2, 12}, {3, 13}, {4, 14}};
  int inferred = 0, fewer_observed = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const HybridMap user = random_map(0), prior = random_map(10);
    MatchingOptions options;
    options.ray_reach_m = 2.0 + trial % 3;
    options.ray_not_seen_only = trial % 2 == 1;
    options.informative_by_base_rate = trial % 4 >= 2;
    RayInferenceOptions rays;
    rays.reach_m = options.ray_reach_m;
    rays.not_seen_only = options.ray_not_seen_only;
    const VisibilityMap user_inferred = RayInference(user.visibility, user.transmitters, rays);
    const VisibilityMap prior_inferred = RayInference(prior.visibility, prior.transmitters, rays);
    inferred += user_inferred.num_cells() > 0 && prior_inferred.num_cells() > 0;
    const std::vector<std::uint8_t> flips =
        options.informative_by_base_rate
            ? UsuallyUnseenPairs(user.visibility, prior.visibility, pairs)
            : std::vector<std::uint8_t>{};
    MismatchMeter meter(user, prior, options);
    MatchingOptions once = options;  // the direct path: its observed overlap too
    once.ray_once_per_visit = true;
    MismatchMeter direct(user, prior, once);
    for (int k = 0; k < 4; ++k) {
      const Rigid2d user_from_prior = testing::RandomRigid(rng, 2.0);
      const VisibilityMap moved = TransformVisibilityMap(prior.visibility, user_from_prior);
      VisibilityMismatch expected = ComputeVisibilityMismatch(
          WithInferredWhereOtherObserved(user.visibility, user_inferred, moved, pairs, true),
          WithInferredWhereOtherObserved(moved,
                                         TransformVisibilityMap(prior_inferred, user_from_prior),
                                         user.visibility, pairs, false),
          pairs, options.h_threshold, flips);
      expected.n_observed =
          ComputeVisibilityMismatch(user.visibility, moved, pairs, options.h_threshold, flips)
              .n_common;
      EXPECT_EQ(meter.Evaluate(user_from_prior, pairs), expected)
          << "trial " << trial << " k " << k;
      EXPECT_EQ(direct.Evaluate(user_from_prior, pairs).n_observed, expected.n_observed)
          << "trial " << trial << " k " << k;
      fewer_observed += expected.n_observed < expected.n_common;
    }
  }
  EXPECT_EQ(inferred, 8);  // every trial inferred counters on both sides
  EXPECT_GE(fewer_observed, 16);  // of 32: the rays compared hexagons only one side observed
}

// With ray_once_per_visit a visit is compared once, at the nearest hexagon
// along its ray that the other map observed, however many of them it reaches.
TEST(RayInferenceCheckStageTest, OncePerVisitComparesAVisitAtItsNearestObservedHexagon) {
  HybridMap user, prior;
  user.transmitters = {At(1, 0.0, 0.0)};
  prior.transmitters = {At(11, 0.0, 0.0)};
  const HexGrid& grid = user.visibility.grid();
  user.visibility.Add(grid.PointToCell(2.0, 0.0), 1, 1.0, 0.0);  // two seen hexagons east
  user.visibility.Add(grid.PointToCell(4.0, 0.0), 1, 1.0, 0.0);
  prior.visibility.Add(grid.PointToCell(6.0, 0.0), 11, 1.0, 0.0);  // one visit, farther east
  const std::vector<Association> pairs{{1, 11}};
  MatchingOptions options;
  options.ray_reach_m = 5.0;
  options.ray_seen_only = true;  // the user's rays (towards x = 0) reach nothing of the prior
  MismatchMeter every(user, prior, options);
  EXPECT_EQ(every.Evaluate(Rigid2d::Identity(), pairs).n_common, 2);  // both user hexagons
  EXPECT_EQ(every.Evaluate(Rigid2d::Identity(), pairs).n_observed, 0);  // none both observed

  options.ray_once_per_visit = true;
  MismatchMeter once(user, prior, options);
  EXPECT_EQ(once.Evaluate(Rigid2d::Identity(), pairs).n_common, 1);
  EXPECT_EQ(once.Evaluate(Rigid2d::Identity(), pairs).n_observed, 0);  // the direct path's count
  // The one compared is the nearest along the ray: the prior's own visit
  // moved onto x = 4 would be compared there directly and add nothing more.
  const VisibilityMap inferred_user_side = WithInferredOncePerVisit(
      prior.visibility, RayInference(prior.visibility, prior.transmitters, {5.0, true}),
      InferAlongRays(prior.visibility, prior.transmitters, {5.0, true}).visits, user.visibility,
      pairs, /*user_side=*/false);
  EXPECT_TRUE(inferred_user_side.Counter(grid.PointToCell(4.0, 0.0), 11).has_value());
  EXPECT_FALSE(inferred_user_side.Counter(grid.PointToCell(2.0, 0.0), 11).has_value());
}

}  // namespace
}  // namespace fleetmap
