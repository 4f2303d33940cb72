#include "core/transform/rigid2d.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using testing::IsNearlyRigid;

TEST(Rigid2dTest, AppliesRotationThenTranslation) {
  const Rigid2d t(std::numbers::pi / 2, Eigen::Vector2d(1.0, 2.0));
  const Eigen::Vector2d p = t * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 3.0, 1e-12);
}

TEST(Rigid2dTest, ComposesRightToLeftAndInverts) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Rigid2d a_from_b = testing::RandomRigid(rng, 100.0);
    const Rigid2d b_from_c = testing::RandomRigid(rng, 100.0);
    const Eigen::Vector2d p(3.0, -4.0);
    const Eigen::Vector2d direct = (a_from_b * b_from_c) * p;
    const Eigen::Vector2d stepwise = a_from_b * (b_from_c * p);
    EXPECT_NEAR((direct - stepwise).norm(), 0.0, 1e-9);
    EXPECT_THAT(a_from_b * a_from_b.inverse(), IsNearlyRigid(Rigid2d::Identity(), 1e-12, 1e-9));
  }
}

TEST(Rigid2dTest, NormalizesAngles) {
  EXPECT_NEAR(NormalizeAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-0.5), -0.5, 1e-15);
  EXPECT_NEAR(Rigid2d(7.0, Eigen::Vector2d::Zero()).angle(), 7.0 - 2 * std::numbers::pi, 1e-12);
}

// The in-range shortcut gives what the general case gives, bit for bit, at
// and next to the ends of the range and across it.
TEST(Rigid2dTest, TheInRangeShortcutIsExact) {
  constexpr double pi = std::numbers::pi;
  std::vector<double> angles = {pi,
                                -pi,
                                std::nextafter(pi, 0.0),
                                std::nextafter(-pi, 0.0),
                                std::nextafter(pi, 4.0),
                                std::nextafter(-pi, -4.0),
                                0.0,
                                -0.0};
  for (int i = -2000; i <= 2000; ++i) angles.push_back(i * 0.0123);
  for (const double a : angles) {
    const double fast = NormalizeAngle(a), slow = NormalizeAngleSlow(a);
    EXPECT_EQ(std::memcmp(&fast, &slow, sizeof fast), 0) << a;
    EXPECT_GT(fast, -pi) << a;
    EXPECT_LE(fast, pi) << a;
  }
  EXPECT_TRUE(std::isnan(NormalizeAngle(std::nan(""))));
}

}  // namespace
}  // namespace fleetmap
