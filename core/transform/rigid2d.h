#ifndef FLEETMAP_CORE_TRANSFORM_RIGID2D_H_
#define FLEETMAP_CORE_TRANSFORM_RIGID2D_H_

#include <numbers>

#include <Eigen/Core>

namespace fleetmap {

// A proper rigid transform of the plane (SE(2)): rotation by angle() radians
// counter-clockwise, then translation. Name instances after the frames they
// relate, `user_from_prior`; composition reads right to left:
// `a_from_c = a_from_b * b_from_c`.
class Rigid2d {
 public:
  Rigid2d() = default;
  Rigid2d(double angle_rad, const Eigen::Vector2d& translation);

  static Rigid2d Identity() { return Rigid2d(); }

  double angle() const { return angle_; }  // normalized to (-pi, pi]
  const Eigen::Vector2d& translation() const { return translation_; }
  const Eigen::Matrix2d& rotation() const { return rotation_; }

  Eigen::Vector2d operator*(const Eigen::Vector2d& point) const {
    return rotation_ * point + translation_;
  }
  Rigid2d operator*(const Rigid2d& rhs) const;
  Rigid2d inverse() const;

 private:
  double angle_ = 0.0;
  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d rotation_ = Eigen::Matrix2d::Identity();
};

// NormalizeAngle's general case: std::remainder and the fold of -pi.
double NormalizeAngleSlow(double angle_rad);

// Normalizes an angle to (-pi, pi]. Inline, with the common case of an angle
// already in range first: Channel-SLAM normalizes every AOA residual (2.29),
// and the library call was a tenth of its time. The result is the same bit
// for bit: std::remainder(a, 2 pi) is a itself for a in (-pi, pi].
inline double NormalizeAngle(double angle_rad) {
  if (angle_rad > -std::numbers::pi && angle_rad <= std::numbers::pi) return angle_rad;
  return NormalizeAngleSlow(angle_rad);
}

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_TRANSFORM_RIGID2D_H_
