#include "core/matching/check_stage.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/io/options_file.h"
#include "core/matching/map_matcher.h"
#include "core/simulation/synthetic_maps.h"

namespace fleetmap {
namespace {

// User map: transmitter 0 seen in cells (0..9, 0), not seen in (0..9, 1).
// Prior map (same frame): transmitter 5 likewise. A candidate that shifts
// the prior by one row flips seen and not seen: every common cell mismatches.
class CheckStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int q = 0; q < 10; ++q) {
      user_.visibility.Add({q, 0}, 0, 2, 0);
      user_.visibility.Add({q, 1}, 0, 0, 2);
      prior_.visibility.Add({q, 0}, 5, 3, 0);
      prior_.visibility.Add({q, 1}, 5, 0, 3);
    }
  }
  static MatchCandidate Candidate(const Rigid2d& user_from_prior) {
    return MatchCandidate{user_from_prior, {{0, 5}}, 0.0, 0.0};
  }
  Rigid2d RowShift() const { return Rigid2d(0.0, user_.visibility.grid().CellCenter({0, 1})); }
  Rigid2d FarAway() const { return Rigid2d(0.0, Eigen::Vector2d(1000.0, 0.0)); }

  HybridMap user_;
  HybridMap prior_;
  MatchingOptions options_;
};

TEST_F(CheckStageTest, AcceptsTheFirstCandidateUnderTheThreshold) {
  const std::vector<MatchCandidate> list{Candidate(RowShift()), Candidate(Rigid2d::Identity())};
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 2u);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedMismatch);
  EXPECT_EQ(*r.checks[0].mismatch.v_ratio(), 1.0);
  EXPECT_EQ(r.checks[1].outcome, CheckOutcome::kAccepted);
  EXPECT_EQ(r.checks[1].mismatch.n_common, 20);
  EXPECT_EQ(*r.accepted, 1u);
}

TEST_F(CheckStageTest, StopsAfterMaxListSize) {
  options_.max_list_size = 1;
  const std::vector<MatchCandidate> list{Candidate(RowShift()), Candidate(Rigid2d::Identity())};
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks.size(), 1u);
  EXPECT_FALSE(r.accepted.has_value());
}

TEST_F(CheckStageTest, FirstCandidateWithoutOverlapIsKeptAsTheThesisSays) {
  const std::vector<MatchCandidate> list{Candidate(FarAway()), Candidate(Rigid2d::Identity())};
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 1u);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kAcceptedWithoutOverlap);
  EXPECT_EQ(*r.accepted, 0u);
}

TEST_F(CheckStageTest, LaterCandidateWithoutOverlapIsNeverAccepted) {
  const std::vector<MatchCandidate> list{Candidate(RowShift()), Candidate(FarAway())};
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 2u);
  EXPECT_EQ(r.checks[1].outcome, CheckOutcome::kRejectedNoOverlap);
  EXPECT_FALSE(r.accepted.has_value());
}

TEST_F(CheckStageTest, NoOverlapAcceptanceCanBeTurnedOff) {
  options_.accept_first_without_overlap = false;
  const std::vector<MatchCandidate> list{Candidate(FarAway())};
  EXPECT_FALSE(RunCheckStage(user_, prior_, list, options_).accepted.has_value());
}

TEST_F(CheckStageTest, MinimumOverlapTurnsSmallOverlapsIntoNoOverlap) {
  options_.min_common_cells = 21;  // the true candidate overlaps in 20
  options_.accept_first_without_overlap = false;
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity())};
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedNoOverlap);
}

TEST_F(CheckStageTest, MinimumOverlapGrowsWithTheSmallerMap) {
  // Both maps have 20 hexagons and the true candidate compares all 20; the
  // minimum is the fraction of 20, rounded up, and never below
  // min_common_cells.
  EXPECT_EQ(options_.MinCommonCells(20, 50), 1);
  options_.min_common_fraction = 0.1;
  EXPECT_EQ(options_.MinCommonCells(20, 50), 2);
  EXPECT_EQ(options_.MinCommonCells(30, 30), 3);
  EXPECT_EQ(options_.MinCommonCells(31, 300), 4);
  options_.min_common_cells = 5;
  EXPECT_EQ(options_.MinCommonCells(30, 30), 5);
  options_.min_common_cells = 1;
  options_.accept_first_without_overlap = false;
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity())};
  options_.min_common_fraction = 1.0;
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].outcome,
            CheckOutcome::kAccepted);
  // A larger prior map does not raise the minimum; a user map with one
  // hexagon more than the candidate compares does.
  for (int q = 20; q < 40; ++q) prior_.visibility.Add({q, 0}, 5, 3, 0);
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].outcome,
            CheckOutcome::kAccepted);
  user_.visibility.Add({30, 5}, 0, 1, 0);
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].outcome,
            CheckOutcome::kRejectedNoOverlap);
  options_.min_common_fraction = 20.0 / 21.0;
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].outcome,
            CheckOutcome::kAccepted);
}

TEST_F(CheckStageTest, BayesFactorTestMarksOnlyWellSupportedDisagreement) {
  // The row shift puts the user's seen row (2 visits) on the prior's not
  // seen row (3 visits) and back: BF 10 in every hexagon,
  // and eq. 3.14 marks them all too.
  const std::vector<MatchCandidate> list{Candidate(RowShift())};
  options_.mismatch_test = MatchingOptions::MismatchTest::kBayesFactor;
  options_.bayes_factor = 8.0;
  CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 1u);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedMismatch);
  EXPECT_EQ(r.checks[0].mismatch,
            ComputeVisibilityMismatchByTest(user_.visibility,
                                            TransformVisibilityMap(prior_.visibility, RowShift()),
                                            list[0].associations, options_.h_threshold, 8.0));
  EXPECT_EQ(*r.checks[0].mismatch.v_ratio(), 1.0);
  // Demanding more evidence than the counters hold, nothing is marked.
  options_.bayes_factor = 12.0;
  r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kAccepted);
  EXPECT_EQ(r.checks[0].mismatch.n_marked, 0);
  EXPECT_EQ(r.checks[0].mismatch.n_common, 10);  // the shifted rows that land on the user's
}

// With a shift tolerance of one ring the row shift is forgiven: every
// not-seen hexagon of the user's it lands the prior's seen row on has the
// user's seen row as a neighbour. The tolerance cannot tell a map placed a
// hexagon off from a candidate one hexagon wrong (docs/evaluation.md).
TEST_F(CheckStageTest, ToleranceForgivesAShiftOfOneRowOnTheDirectMetric) {
  const std::vector<MatchCandidate> list{Candidate(RowShift())};
  options_.mismatch_tolerance_rings = 1;
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 1u);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kAccepted);
  EXPECT_EQ(r.checks[0].mismatch,
            ComputeVisibilityMismatch(user_.visibility,
                                      TransformVisibilityMap(prior_.visibility, RowShift()),
                                      list[0].associations,
                                      MismatchRule{.h_threshold = options_.h_threshold,
                                                   .bayes_factor = std::nullopt,
                                                   .tolerance_rings = 1}));
  EXPECT_EQ(r.checks[0].mismatch.n_common, 10);
  EXPECT_EQ(r.checks[0].mismatch.n_marked, 0);
  options_.mismatch_tolerance_rings = 0;
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].mismatch.n_marked, 10);
}

// The identity passes with one association; a candidate that puts the prior
// 3 m away associates two. With outsupported_distance_m on, the identity is
// outsupported (rejected although its visibility agrees) unless the other
// candidate lies within the distance; the other is never outsupported.
TEST_F(CheckStageTest, OutsupportedCandidatesAreNotAccepted) {
  Transmitter t;
  t.position = Eigen::Vector2d(1.0, 1.0);
  prior_.transmitters = {t};
  MatchCandidate better = Candidate(Rigid2d(0.0, Eigen::Vector2d(3.0, 0.0)));
  better.associations = {{0, 5}, {1, 6}};
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity()), better};
  EXPECT_EQ(Outsupported(list, prior_.transmitters, 0.0), (std::vector<bool>{false, false}));
  EXPECT_EQ(Outsupported(list, prior_.transmitters, 2.9), (std::vector<bool>{true, false}));
  EXPECT_EQ(Outsupported(list, prior_.transmitters, 3.1), (std::vector<bool>{false, false}));
  EXPECT_EQ(*RunCheckStage(user_, prior_, list, options_).accepted, 0u);
  options_.outsupported_distance_m = 2.0;
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 2u);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedOutsupported);
  EXPECT_EQ(r.checks[0].mismatch.n_marked, 0);  // it agreed, and is still not taken
  EXPECT_NE(r.checks[1].outcome, CheckOutcome::kRejectedOutsupported);
  EXPECT_EQ(CheckOutcomeName(CheckOutcome::kRejectedOutsupported), "rejected_outsupported");
  // Only the candidates the check stage may try count.
  options_.max_list_size = 1;
  EXPECT_EQ(*RunCheckStage(user_, prior_, list, options_).accepted, 0u);
}

Transmitter At(TransmitterId id, double x, double y,
               TransmitterKind kind = TransmitterKind::kUnknown) {
  Transmitter t;
  t.id = id;
  t.kind = kind;
  t.position = Eigen::Vector2d(x, y);
  return t;
}

// User 0 and 1; prior 5 and 6 paired with them 0.5 m and 0.2 m off, and
// prior 7 placed near user 0. Margin 1.5: user 0's pair reaches 0.75 m.
TEST(UnclearAssociationTest, AClosePairOfTheOtherMapOrANearMissMakesItUnclear) {
  const std::vector<Transmitter> user{At(0, 0, 0), At(1, 10, 0)};
  const MatchCandidate c{Rigid2d::Identity(), {{0, 5}, {1, 6}}, 0.0, 0.0};
  std::vector<Transmitter> prior{At(5, 0.5, 0), At(6, 10, 0.2), At(7, 0, 2)};
  EXPECT_FALSE(UnclearAssociation(c, user, prior, 1.5, 0.0));
  prior[2] = At(7, 0, 0.6);  // closer to user 0 than 1.5 x 0.5 m: could be its partner
  EXPECT_TRUE(UnclearAssociation(c, user, prior, 1.5, 0.0));
  EXPECT_FALSE(UnclearAssociation(c, user, prior, 1.1, 0.0));
  EXPECT_FALSE(UnclearAssociation(c, user, prior, 0.0, 0.0));  // off
  // Of a kind that cannot be user 0's (physical against virtual): clear.
  std::vector<Transmitter> typed_user = user;
  typed_user[0].kind = TransmitterKind::kPhysical;
  prior[2].kind = TransmitterKind::kVirtual;
  EXPECT_FALSE(UnclearAssociation(c, typed_user, prior, 1.5, 0.0));
  // A user transmitter near prior 6 (the other side of the same test).
  prior[2] = At(7, 0, 2);
  std::vector<Transmitter> crowded = user;
  crowded.push_back(At(2, 10, 0.45));  // 0.25 m from prior 6, whose pair is 0.2 m
  EXPECT_TRUE(UnclearAssociation(c, crowded, prior, 1.5, 0.0));
  crowded[2] = At(2, 10, 0.6);
  EXPECT_FALSE(UnclearAssociation(c, crowded, prior, 1.5, 0.0));
  // Near misses: user 2 and prior 7 both unassociated, 2 m apart.
  crowded[2] = At(2, 0, 4);
  EXPECT_TRUE(UnclearAssociation(c, crowded, prior, 0.0, 3.0));
  EXPECT_FALSE(UnclearAssociation(c, crowded, prior, 0.0, 1.5));
  // An associated transmitter near an unassociated one is no near miss.
  EXPECT_FALSE(UnclearAssociation(c, user, prior, 0.0, 3.0));
  // The transform moves the prior first: shifted by 3 m the near miss is 5 m.
  const MatchCandidate shifted{Rigid2d(0.0, Eigen::Vector2d(0.0, -3.0)), c.associations, 0.0, 0.0};
  EXPECT_FALSE(UnclearAssociation(shifted, crowded, prior, 0.0, 3.0));
}

// The definition, every pair of transmitters compared (as UnclearAssociation
// did before its grid, 2026-12-18).
bool UnclearByAllPairs(const MatchCandidate& c, std::span<const Transmitter> user,
                       std::span<const Transmitter> prior, double margin, double duplicate) {
  const auto moved = [&](const Transmitter& p) { return c.user_from_prior * p.position; };
  const auto paired_user = [&](const Transmitter& u) {
    return std::ranges::any_of(c.associations,
                               [&](const Association& a) { return a.user_id == u.id; });
  };
  const auto paired_prior = [&](const Transmitter& p) {
    return std::ranges::any_of(c.associations,
                               [&](const Association& a) { return a.prior_id == p.id; });
  };
  for (const Association& a : c.associations) {
    const auto u = std::ranges::find(user, a.user_id, &Transmitter::id);
    const auto p = std::ranges::find(prior, a.prior_id, &Transmitter::id);
    if (u == user.end() || p == prior.end() || margin <= 0.0) continue;
    const double reach = margin * (u->position - moved(*p)).norm();
    for (const Transmitter& q : prior) {
      if (q.id != p->id && KindsCompatible(u->kind, q.kind) &&
          (u->position - moved(q)).norm() < reach) {
        return true;
      }
    }
    for (const Transmitter& v : user) {
      if (v.id != u->id && KindsCompatible(v.kind, p->kind) &&
          (v.position - moved(*p)).norm() < reach) {
        return true;
      }
    }
  }
  if (duplicate <= 0.0) return false;
  for (const Transmitter& u : user) {
    for (const Transmitter& p : prior) {
      if (!paired_user(u) && !paired_prior(p) && KindsCompatible(u.kind, p.kind) &&
          (u.position - moved(p)).norm() < duplicate) {
        return true;
      }
    }
  }
  return false;
}

// UnclearAssociation looks only at the grid cells a query disc touches; on
// random maps, small and large, dense and sparse, it answers as comparing
// every pair does.
TEST(UnclearAssociationTest, AnswersAsComparingEveryPairDoes) {
  std::mt19937 rng(11);
  int unclear = 0, cases = 0;
  for (const int n : {3, 12, 60, 400}) {
    for (const double extent : {5.0, 40.0, 400.0}) {
      std::uniform_real_distribution<double> coordinate(-extent, extent);
      std::uniform_real_distribution<double> jitter(-1.5, 1.5);
      std::vector<Transmitter> user, prior;
      MatchCandidate c{Rigid2d(0.3, Eigen::Vector2d(2.0, -1.0)), {}, 0.0, 0.0};
      for (int i = 0; i < n; ++i) {
        Transmitter u = At(i, coordinate(rng), coordinate(rng));
        u.kind = i % 3 == 0 ? TransmitterKind::kPhysical : TransmitterKind::kVirtual;
        user.push_back(u);
        // Every other prior transmitter is a user one seen from the prior's
        // frame, a little off, and associated with it.
        Transmitter p =
            i % 2 == 0 ? At(1000 + i, 0.0, 0.0) : At(1000 + i, coordinate(rng), coordinate(rng));
        if (i % 2 == 0) {
          p.position = c.user_from_prior.inverse() *
                       (u.position + Eigen::Vector2d(jitter(rng), jitter(rng)));
          c.associations.push_back({u.id, p.id});
        }
        p.kind = u.kind;
        prior.push_back(p);
      }
      for (const double margin : {0.0, 1.2, 2.0}) {
        for (const double duplicate : {0.0, 0.5, 3.0}) {
          const bool expected = UnclearByAllPairs(c, user, prior, margin, duplicate);
          EXPECT_EQ(UnclearAssociation(c, user, prior, margin, duplicate), expected)
              << n << " transmitters over " << extent << " m, margin " << margin << ", duplicate "
              << duplicate;
          unclear += expected;
          ++cases;
        }
      }
    }
  }
  // Both answers occur, so the comparison says something.
  EXPECT_GT(unclear, cases / 4);
  EXPECT_LT(unclear, cases * 3 / 4);
}

// The identity agrees in visibility, but user 0's partner (prior 5, 0.5 m
// off) could as well be prior 6 (0.6 m off): refused with a margin of 1.5.
TEST_F(CheckStageTest, UnclearAssociationsAreRefused) {
  user_.transmitters = {At(0, 0, 0)};
  prior_.transmitters = {At(5, 0.5, 0), At(6, 0, 0.6)};
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity())};
  EXPECT_EQ(*RunCheckStage(user_, prior_, list, options_).accepted, 0u);
  options_.association_margin = 1.5;
  CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 1u);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedUnclearAssociation);
  EXPECT_EQ(r.checks[0].mismatch.n_marked, 0);  // it agreed, and is still not taken
  EXPECT_FALSE(r.accepted.has_value());
  EXPECT_EQ(CheckOutcomeName(CheckOutcome::kRejectedUnclearAssociation),
            "rejected_unclear_association");
  // Prior 6 farther off: the candidate is clear again.
  prior_.transmitters[1] = At(6, 0, 1.0);
  r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kAccepted);
  EXPECT_EQ(*r.accepted, 0u);
  // A near miss refuses it too: prior 6 unassociated, 1 m from unassociated user 1.
  user_.transmitters.push_back(At(1, 0, 2.0));
  options_.duplicate_distance_m = 1.5;
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].outcome,
            CheckOutcome::kRejectedUnclearAssociation);
}

TEST_F(CheckStageTest, ThresholdDecidesBetweenAcceptAndReject) {
  // Half the common cells mismatch under a candidate that maps the prior's
  // seen row onto both rows: compare V_ratio 0.5 with thresholds around it.
  prior_.visibility = VisibilityMap(1.0);
  for (int q = 0; q < 10; ++q) {
    prior_.visibility.Add({q, 0}, 5, 3, 0);
    prior_.visibility.Add({q, 1}, 5, 3, 0);
  }
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity())};
  options_.v_threshold = 0.5;
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].outcome,
            CheckOutcome::kAccepted);
  options_.v_threshold = 0.49;
  EXPECT_EQ(RunCheckStage(user_, prior_, list, options_).checks[0].outcome,
            CheckOutcome::kRejectedMismatch);
}

// One prior hexagon disagrees: the identity has V_ratio 1/20; shifted one
// hexagon along q, the disagreeing one falls outside the user map (V_ratio 0
// over 18). The thesis' rule takes the first passing candidate, the
// best-visibility rule the better one.
TEST_F(CheckStageTest, BestVisibilityTakesTheLowestPassingRatio) {
  prior_.visibility = VisibilityMap(1.0);
  for (int q = 0; q < 10; ++q) {
    prior_.visibility.Add({q, 0}, 5, q == 0 ? 0 : 3, q == 0 ? 3 : 0);
    prior_.visibility.Add({q, 1}, 5, 0, 3);
  }
  const Rigid2d shift(0.0, -user_.visibility.grid().CellCenter({1, 0}));
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity()), Candidate(shift)};
  CheckStageResult first = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(*first.accepted, 0u);
  EXPECT_DOUBLE_EQ(*first.checks[0].mismatch.v_ratio(), 0.05);
  options_.selection = MatchingOptions::Selection::kBestVisibility;
  CheckStageResult best = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(best.checks.size(), 2u);
  EXPECT_EQ(*best.accepted, 1u);
  EXPECT_EQ(*best.checks[1].mismatch.v_ratio(), 0.0);
  EXPECT_EQ(best.checks[0].outcome, CheckOutcome::kPassedNotBest);
  EXPECT_EQ(best.checks[1].outcome, CheckOutcome::kAccepted);
  // Nothing passes: nothing is accepted.
  options_.v_threshold = 0.0;
  const std::vector<MatchCandidate> one{Candidate(Rigid2d::Identity())};
  EXPECT_FALSE(RunCheckStage(user_, prior_, one, options_).accepted.has_value());
}

// Separated selection. Scores with weight 3: the identity compares 20
// hexagons, 10 informative, none marked (10); the row shift 10 informative,
// all marked (-20); a candidate far away compares nothing (0).
class SeparatedSelectionTest : public CheckStageTest {
 protected:
  void SetUp() override {
    CheckStageTest::SetUp();
    Transmitter t;
    t.position = Eigen::Vector2d(1.0, 1.0);
    prior_.transmitters = {t};
    options_.selection = MatchingOptions::Selection::kSeparated;
    options_.v_threshold = 1.0;
    options_.accept_first_without_overlap = false;
    options_.separation_marked_weight = 3.0;
    options_.separation_min_score = 3.0;
    options_.separation_margin = 5.0;
    options_.separation_distance_m = 2.0;
  }
};

TEST_F(SeparatedSelectionTest, TheHighestScoreIsAcceptedWhenItLeadsEveryCandidateElsewhere) {
  const std::vector<MatchCandidate> list{Candidate(RowShift()), Candidate(Rigid2d::Identity()),
                                         Candidate(FarAway())};
  const CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_EQ(r.checks.size(), 3u);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(*r.accepted, 1u);
  EXPECT_EQ(r.checks[1].outcome, CheckOutcome::kAccepted);
  // The row shift passes V_threshold 1 but scores lower.
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kNotChosen);
  EXPECT_EQ(r.checks[2].outcome, CheckOutcome::kRejectedNoOverlap);
  EXPECT_EQ(CheckOutcomeName(CheckOutcome::kNotChosen), "not_chosen");
}

TEST_F(SeparatedSelectionTest, ACandidateElsewhereWithinTheMarginRejectsTheBest) {
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity()), Candidate(FarAway())};
  options_.separation_margin = 11.0;  // the far candidate's 0 is within 11 of 10
  CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedNotSeparated);
  EXPECT_EQ(CheckOutcomeName(CheckOutcome::kRejectedNotSeparated), "rejected_not_separated");
  // A competitor that associates fewer transmitters does not count...
  MatchCandidate fewer = Candidate(FarAway());
  fewer.associations.clear();
  r = RunCheckStage(user_, prior_, std::vector<MatchCandidate>{list[0], fewer}, options_);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(*r.accepted, 0u);
  // ...unless the slack lets one associating fewer count.
  options_.separation_association_slack = 1;
  EXPECT_FALSE(
      RunCheckStage(user_, prior_, std::vector<MatchCandidate>{list[0], fewer}, options_).accepted);
  options_.separation_association_slack = 0;
  // ...nor one that places the prior within separation_distance_m (one
  // hexagon along q, 1.73 m: the user's seen row, 9 of 10 informative
  // hexagons compared, nothing marked: score 9).
  const MatchCandidate near = Candidate(Rigid2d(0.0, user_.visibility.grid().CellCenter({1, 0})));
  r = RunCheckStage(user_, prior_, std::vector<MatchCandidate>{list[0], near}, options_);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(*r.accepted, 0u);
  EXPECT_EQ(r.checks[1].outcome, CheckOutcome::kNotChosen);
  options_.separation_distance_m = 1.0;
  EXPECT_FALSE(
      RunCheckStage(user_, prior_, std::vector<MatchCandidate>{list[0], near}, options_).accepted);
}

TEST_F(SeparatedSelectionTest, TheBestMustReachTheMinimumScoreAndPassTheRules) {
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity())};
  options_.separation_min_score = 10.0;
  EXPECT_TRUE(RunCheckStage(user_, prior_, list, options_).accepted);
  options_.separation_min_score = 10.5;
  CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedNotSeparated);
  options_.separation_min_score = 3.0;
  options_.min_informative_cells = 11;  // a rule it fails: nothing is accepted
  r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedNoOverlap);
}

// separation_among_passing: the best of the candidates that pass the rules.
// User transmitter 1 and prior transmitter 6 lie at one place: a candidate
// that leaves them apart unassociated within duplicate_distance_m of each
// other is unclear (UnclearAssociation).
class SeparatedAmongPassingTest : public SeparatedSelectionTest {
 protected:
  void SetUp() override {
    SeparatedSelectionTest::SetUp();
    user_.transmitters = {Tx(0, {1.0, 1.0}), Tx(1, {5.0, 3.0})};
    prior_.transmitters = {Tx(5, {1.0, 1.0}), Tx(6, {5.0, 3.0})};
  }
  static Transmitter Tx(TransmitterId id, const Eigen::Vector2d& position) {
    Transmitter t;
    t.id = id;
    t.position = position;
    return t;
  }
  // One hexagon along q (1.73 m, within separation_distance_m of the
  // identity): 9 of its 10 informative hexagons compared, none marked.
  MatchCandidate Near() const {
    return Candidate(Rigid2d(0.0, user_.visibility.grid().CellCenter({1, 0})));
  }
};

TEST_F(SeparatedAmongPassingTest, ACandidateThatFailsARuleNoLongerBlocksTheNextBest) {
  options_.duplicate_distance_m = 1.0;  // the identity leaves 1 and 6 together: unclear
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity()), Near()};
  CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedUnclearAssociation);
  EXPECT_FALSE(r.accepted) << "the highest score of the list (10) failed a rule";
  options_.separation_among_passing = true;
  r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(*r.accepted, 1u);  // the near candidate, 9, the best that passed
  EXPECT_EQ(r.checks[1].outcome, CheckOutcome::kAccepted);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedUnclearAssociation);
  // Still only if it reaches the least score.
  options_.separation_min_score = 9.5;
  EXPECT_FALSE(RunCheckStage(user_, prior_, list, options_).accepted);
}

TEST_F(SeparatedAmongPassingTest, TiesGoToTheCandidateThatAssociatesMore) {
  MatchCandidate both = Candidate(Rigid2d::Identity());
  both.associations.push_back({1, 6});  // no counters: the same score, 10
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity()), both};
  CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(*r.accepted, 0u);  // of the whole list: the earlier
  options_.separation_among_passing = true;
  r = RunCheckStage(user_, prior_, list, options_);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(*r.accepted, 1u);
  EXPECT_EQ(r.checks[1].mismatch.n_informative - 3 * r.checks[1].mismatch.n_marked,
            r.checks[0].mismatch.n_informative - 3 * r.checks[0].mismatch.n_marked);
}

TEST_F(CheckStageTest, InformativeHexagonsAreThoseWhereATransmitterIsNotSeen) {
  const std::vector<MatchCandidate> list{Candidate(Rigid2d::Identity())};
  // Rows 0 (seen) and 1 (not seen) are compared; only row 1 can refute a
  // candidate that permutes transmitters seen everywhere.
  CheckStageResult r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks[0].mismatch.n_common, 20);
  EXPECT_EQ(r.checks[0].mismatch.n_informative, 10);
  options_.min_informative_cells = 11;
  options_.accept_first_without_overlap = false;
  r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedNoOverlap);
  EXPECT_FALSE(r.accepted);
  options_.min_informative_cells = 10;
  r = RunCheckStage(user_, prior_, list, options_);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kAccepted);
  // Where every transmitter is seen everywhere nothing is informative.
  HybridMap seen_everywhere_user, seen_everywhere_prior;
  for (int q = 0; q < 10; ++q) {
    seen_everywhere_user.visibility.Add({q, 0}, 0, 2, 0);
    seen_everywhere_prior.visibility.Add({q, 0}, 5, 3, 0);
  }
  r = RunCheckStage(seen_everywhere_user, seen_everywhere_prior, list, options_);
  EXPECT_EQ(r.checks[0].mismatch.n_common, 10);
  EXPECT_EQ(r.checks[0].mismatch.n_informative, 0);
  EXPECT_EQ(r.checks[0].outcome, CheckOutcome::kRejectedNoOverlap);
}

// The world and its two views of the CheckStageAreaTest cases.
struct BoundedViews {
  HybridMap world, a, b;
  Rigid2d a_from_world, b_from_world;
};

BoundedViews MakeBoundedViews() {
  std::mt19937 rng(3);
  const double radius = std::sqrt(1000 * 2.598 / 3.14159);
  BoundedViews v;
  v.world = RandomWorldMap(rng, 16, radius, radius / 4, radius, 1.0);
  v.a_from_world = RandomRigid(rng, 100.0);
  v.b_from_world = RandomRigid(rng, 100.0);
  v.a = AgentView(v.world, v.a_from_world, "a", 1, 1.0);
  v.b = AgentView(v.world, v.b_from_world, "b", 1, 1.0);
  return v;
}

// Two views of one synthetic world in which all 16 transmitters have a
// visibility border across the disc (bench::WorldViews' world with every
// transmitter bounded), each in its own random frame, so each re-binned once
// from the world's grid. At the right transform, moving the prior by centre
// (3.3.2) marks the hexagons along the borders (125 of 894, above the
// merger's V_threshold of 0.1: docs/merger.md). Moving it by area marks a
// smaller share (112 of 961, measured 2026-12-18), still above 0.1: the
// views' own borders are jagged by the re-binning from the world, which the
// move of the prior cannot undo (docs/method.md). A candidate turned by a
// quarter disagrees almost everywhere either way.
TEST(CheckStageAreaTest, AreaWeightedMoveMarksASmallerShareOfTheRightAlignment) {
  const BoundedViews v = MakeBoundedViews();
  const HybridMap& world = v.world;
  const HybridMap& a = v.a;
  const HybridMap& b = v.b;
  const Rigid2d& a_from_world = v.a_from_world;
  const Rigid2d& b_from_world = v.b_from_world;
  MatchCandidate right{a_from_world * b_from_world.inverse(), {}, 0.0, 0.0};
  for (const Transmitter& t : world.transmitters) right.associations.push_back({t.id, t.id});
  const Eigen::Vector2d center = a_from_world * Eigen::Vector2d::Zero();
  MatchCandidate turned = right;
  turned.user_from_prior = Rigid2d(0.0, center) *
                           Rigid2d(std::numbers::pi / 2, Eigen::Vector2d::Zero()) *
                           Rigid2d(0.0, -center) * right.user_from_prior;
  MatchingOptions options;
  options.accept_first_without_overlap = false;
  options.v_threshold = 0.1;
  const std::vector<MatchCandidate> list{turned, right};
  const CheckStageResult by_centre = RunCheckStage(a, b, list, options);
  options.area_weighted_move = true;
  const CheckStageResult by_area = RunCheckStage(a, b, list, options);
  ASSERT_EQ(by_centre.checks.size(), 2u);
  ASSERT_EQ(by_area.checks.size(), 2u);
  const VisibilityMismatch& centre_right = by_centre.checks[1].mismatch;
  const VisibilityMismatch& area_right = by_area.checks[1].mismatch;
  EXPECT_GT(*centre_right.v_ratio(), 0.13);
  EXPECT_LT(*area_right.v_ratio(), 0.9 * *centre_right.v_ratio());
  EXPECT_GT(*area_right.v_ratio(), 0.1);
  // Area fills the hexagons no moved centre lands in: more are compared.
  EXPECT_GT(area_right.n_common, centre_right.n_common);
  for (const CheckStageResult* r : {&by_centre, &by_area}) {
    EXPECT_EQ(r->checks[1].outcome, CheckOutcome::kRejectedMismatch);
    EXPECT_GT(*r->checks[0].mismatch.v_ratio(), 0.9);
  }
}

// The same two views, every transmitter bounded, through the whole matcher
// with the merger's matchings since 2026-12-18
// (config/matching-separated-clear.txtpb; config/matching-regularized.txtpb
// since 2026-12-24): they judge by how many informative hexagons agree, not
// by the share that disagrees, so the 14 % that re-binning marks no longer
// refuse the right alignment (docs/merger.md, "Many transmitters").
TEST(CheckStageAreaTest, TheMergersMatchingMergesViewsWhereEveryTransmitterIsBounded) {
  const BoundedViews v = MakeBoundedViews();
  const HybridMap& a = v.a;
  const HybridMap& b = v.b;
  for (const char* config : {"matching-separated-clear", "matching-regularized"}) {
    SCOPED_TRACE(config);
    const auto options =
        ReadMatchingOptionsFile(std::string(FLEETMAP_SOURCE_DIR "/config/") + config + ".txtpb");
    ASSERT_TRUE(options) << options.error();
    const auto r = MatchMaps(a, b, *options);
    ASSERT_TRUE(r) << r.error();
    ASSERT_EQ(r->verdict, MatchVerdict::kMerged) << r->reason;
    EXPECT_GT(*r->mismatch.v_ratio(), 0.1);  // the old V_threshold would refuse it
    EXPECT_LT(FarthestDisplacement(r->user_from_prior, v.a_from_world * v.b_from_world.inverse(),
                                   b.transmitters),
              0.5);
  }
}

}  // namespace
}  // namespace fleetmap
