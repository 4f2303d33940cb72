#include "core/transform/rigid2d.h"

#include <cmath>
#include <numbers>

namespace fleetmap {

double NormalizeAngleSlow(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

Rigid2d::Rigid2d(double angle_rad, const Eigen::Vector2d& translation)
    : angle_(NormalizeAngle(angle_rad)), translation_(translation) {
  const double c = std::cos(angle_);
  const double s = std::sin(angle_);
  rotation_ << c, -s, s, c;
}

Rigid2d Rigid2d::operator*(const Rigid2d& rhs) const {
  return Rigid2d(angle_ + rhs.angle_, rotation_ * rhs.translation_ + translation_);
}

Rigid2d Rigid2d::inverse() const {
  return Rigid2d(-angle_, -(rotation_.transpose() * translation_));
}

}  // namespace fleetmap
