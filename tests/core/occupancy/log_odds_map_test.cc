#include "core/occupancy/log_odds_map.h"

#include <cmath>

#include <gtest/gtest.h>

namespace fleetmap::occupancy {
namespace {

class LogOddsMapTest : public ::testing::Test {
 protected:
  // A column of 10 cells of 1 m; readings straight up from the bottom cell.
  VoxelGrid grid_{Eigen::Vector3d::Zero(), 1.0, 1, 1, 10};
  const Eigen::Vector3d receiver_{0.5, 0.5, 0.5};
};

TEST_F(LogOddsMapTest, FollowsTheSingleReadingPosteriorOfACell) {
  LogOddsMap map(grid_, {0.2, 8.0});
  EXPECT_DOUBLE_EQ(map.Probability(3), 0.2);  // nothing read yet: the prior
  map.AddReading(receiver_, 90.0, 0.0, 1.0, 4.0);
  // 10 cells: clear with 0.8^10; P(NLOS | z) and P(m_i = 1 | z) as documented.
  const double clear = std::pow(0.8, 10.0);
  const double p_nlos = 4.0 * (1 - clear) / (1.0 * clear + 4.0 * (1 - clear));
  const double expected = p_nlos * 0.2 / (1 - clear);
  for (std::int64_t c = 0; c < 10; ++c) EXPECT_NEAR(map.Probability(c), expected, 1e-12);
  EXPECT_EQ(map.ObservedCells().size(), 10u);
  EXPECT_EQ(map.num_readings(), 1);
}

TEST_F(LogOddsMapTest, LineOfSightClearsAndBlockageAccumulatesIncrementally) {
  LogOddsMap clear(grid_, {0.2, 8.0});
  LogOddsMap blocked(grid_, {0.2, 8.0});
  double last = 0.2;
  for (int i = 0; i < 20; ++i) {
    clear.AddReading(receiver_, 90.0, 0.0, 10.0, 0.1);
    blocked.AddReading(receiver_, 90.0, 0.0, 0.01, 1.0);
    EXPECT_GT(blocked.Probability(5), last);  // every blocked reading raises it
    last = blocked.Probability(5);
  }
  EXPECT_LT(clear.Probability(5), 0.01);
  EXPECT_GT(blocked.Probability(5), 0.5);
  // Clamped: a run of clear readings can still be revised.
  EXPECT_GE(clear.Probability(5), 1.0 / (1.0 + std::exp(8.0 - std::log(0.25))) - 1e-12);
}

TEST_F(LogOddsMapTest, ARayOutsideTheGridChangesNothing) {
  LogOddsMap map(grid_, {0.2, 8.0});
  map.AddReading({50.0, 50.0, 0.5}, 90.0, 0.0, 0.01, 1.0);
  EXPECT_TRUE(map.ObservedCells().empty());
  EXPECT_EQ(map.num_readings(), 0);
}

}  // namespace
}  // namespace fleetmap::occupancy
