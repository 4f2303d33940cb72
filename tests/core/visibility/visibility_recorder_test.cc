#include "core/visibility/visibility_recorder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap {
namespace {

using ::testing::ElementsAre;
using ::testing::FieldsAre;

TEST(VisibilityRecorderTest, CountsOncePerHexagonEntered) {
  VisibilityRecorder recorder(1.0);
  const std::vector<TransmitterId> known{1, 2};
  const std::vector<TransmitterId> seen{1};
  // Walk 10 m along x in 0.1 m steps: every hexagon entered is counted once.
  for (int k = 0; k <= 100; ++k) recorder.Observe({0.1 * k, 0.0}, known, seen);
  const VisibilityMap& map = recorder.map();
  EXPECT_EQ(map.num_cells(), 7u);  // x from 0 to 10 m crosses 7 cells of width sqrt(3)
  for (const auto& cell : map.cells()) {
    EXPECT_THAT(cell.counters, ElementsAre(FieldsAre(1u, 1.0, 0.0), FieldsAre(2u, 0.0, 1.0)));
  }
}

TEST(VisibilityRecorderTest, StandingStillAddsNothing) {
  VisibilityRecorder recorder(1.0);
  const std::vector<TransmitterId> known{1};
  for (int k = 0; k < 50; ++k) recorder.Observe({0.2, 0.1}, known, known);
  EXPECT_EQ(recorder.map().Totals().at(1), std::make_pair(1.0, 0.0));
}

TEST(VisibilityRecorderTest, VisibilityChangesInsideAHexagonAreCounted) {
  VisibilityRecorder recorder(2.0);
  const std::vector<TransmitterId> known{1, 2};
  const std::vector<TransmitterId> one{1};
  const std::vector<TransmitterId> both{1, 2};
  recorder.Observe({0, 0}, known, one);     // enter: 1 seen, 2 not seen
  recorder.Observe({0.1, 0}, known, one);   // unchanged
  recorder.Observe({0.2, 0}, known, both);  // 2 becomes seen: only 2 counted
  recorder.Observe({0.3, 0}, known, one);   // 2 lost again
  EXPECT_THAT(recorder.map().Find({0, 0})->counters,
              ElementsAre(FieldsAre(1u, 1.0, 0.0), FieldsAre(2u, 1.0, 2.0)));
}

TEST(VisibilityRecorderTest, NewlyKnownTransmitterIsCountedInTheSameHexagon) {
  VisibilityRecorder recorder(2.0);
  const std::vector<TransmitterId> first{1};
  const std::vector<TransmitterId> later{1, 5};
  recorder.Observe({0, 0}, first, first);
  recorder.Observe({0.1, 0}, later, later);  // 5 detected: counted, 1 is not
  EXPECT_THAT(recorder.map().Find({0, 0})->counters,
              ElementsAre(FieldsAre(1u, 1.0, 0.0), FieldsAre(5u, 1.0, 0.0)));
}

TEST(VisibilityRecorderTest, ReturningToAHexagonCountsAgain) {
  VisibilityRecorder recorder(1.0);
  const std::vector<TransmitterId> known{1};
  recorder.Observe({0, 0}, known, known);
  recorder.Observe({5, 0}, known, known);
  recorder.Observe({0, 0}, known, {});
  EXPECT_THAT(recorder.map().Find({0, 0})->counters, ElementsAre(FieldsAre(1u, 1.0, 1.0)));
}

// With count_before_first_sighting a transmitter detected late is counted as
// if it had been known, and not seen, from the start: once per hexagon
// entered before, revisits included, and in the hexagon of its first
// detection as a change of state.
TEST(VisibilityRecorderTest, CountingBeforeFirstSightingEqualsKnowingFromTheStart) {
  for (const int first_seen_step : {0, 37, 40, 95}) {  // 40: the instant of an entry
    VisibilityRecorder late(1.0, /*count_before_first_sighting=*/true);
    VisibilityRecorder from_start(1.0);
    const std::vector<TransmitterId> one{1};
    const std::vector<TransmitterId> both{1, 5};
    // Out along x for 4 m and back, then out again: hexagons entered twice.
    for (int k = 0; k < 120; ++k) {
      const double x = k < 40 ? 0.1 * k : (k < 80 ? 0.1 * (80 - k) : 0.1 * (k - 80));
      const bool detected = k >= first_seen_step;
      late.Observe({x, 0.3}, detected ? both : one, detected ? both : one);
      from_start.Observe({x, 0.3}, both, detected ? both : one);
    }
    EXPECT_EQ(late.map(), from_start.map()) << "first seen at step " << first_seen_step;
    EXPECT_EQ(late.map().Totals().at(5).second > 0.0, first_seen_step > 0);
  }
}

TEST(VisibilityRecorderTest, WithoutCountingBeforeFirstSightingEarlierHexagonsKnowNothing) {
  VisibilityRecorder recorder(1.0);
  const std::vector<TransmitterId> one{1};
  const std::vector<TransmitterId> both{1, 5};
  recorder.Observe({0, 0}, one, one);
  recorder.Observe({5, 0}, both, both);
  EXPECT_THAT(recorder.map().Find({0, 0})->counters, ElementsAre(FieldsAre(1u, 1.0, 0.0)));
}

TEST(MergeParticleMapsTest, WeightsCountersByParticleWeight) {
  VisibilityMap a(1.0), b(1.0);
  a.Add({0, 0}, 1, 2.0, 0.0);
  b.Add({0, 0}, 1, 0.0, 4.0);
  b.Add({1, 0}, 1, 1.0, 0.0);
  const std::vector<std::pair<const VisibilityMap*, double>> maps{{&a, 0.75}, {&b, 0.25}};
  const VisibilityMap merged = MergeParticleMaps(maps);  // eqs. 3.9, 3.10
  EXPECT_THAT(merged.Find({0, 0})->counters, ElementsAre(FieldsAre(1u, 1.5, 1.0)));
  EXPECT_THAT(merged.Find({1, 0})->counters, ElementsAre(FieldsAre(1u, 0.25, 0.0)));
}

}  // namespace
}  // namespace fleetmap
