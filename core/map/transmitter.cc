#include "core/map/transmitter.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/common/result.h"

namespace fleetmap {

double PositionStdDev(const Transmitter& transmitter) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(transmitter.covariance,
                                                              Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}

bool IsReliable(const Transmitter& transmitter, double max_std_m) {
  return PositionStdDev(transmitter) <= max_std_m;
}

bool KindsCompatible(TransmitterKind a, TransmitterKind b) {
  return a == TransmitterKind::kUnknown || b == TransmitterKind::kUnknown || a == b;
}

Transmitter TransformTransmitter(const Transmitter& transmitter,
                                 const Rigid2d& target_from_source) {
  Transmitter moved = transmitter;
  moved.position = target_from_source * transmitter.position;
  const Eigen::Matrix2d& r = target_from_source.rotation();
  moved.covariance = r * transmitter.covariance * r.transpose();
  for (Particle& p : moved.particles) p.position = target_from_source * p.position;
  return moved;
}

void SummarizeCloud(Transmitter& transmitter) {
  double total = 0.0;
  for (const Particle& p : transmitter.particles) total += p.weight;
  FLEETMAP_CHECK(!transmitter.particles.empty() && total > 0.0,
                 "a cloud needs particles of positive total weight");
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (Particle& p : transmitter.particles) {
    p.weight /= total;
    mean += p.weight * p.position;
  }
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Particle& p : transmitter.particles) {
    const Eigen::Vector2d d = p.position - mean;
    covariance += p.weight * d * d.transpose();
  }
  transmitter.position = mean;
  transmitter.covariance = covariance;
}

}  // namespace fleetmap
