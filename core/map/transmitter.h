#ifndef FLEETMAP_CORE_MAP_TRANSMITTER_H_
#define FLEETMAP_CORE_MAP_TRANSMITTER_H_

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/common/association.h"
#include "core/transform/rigid2d.h"

namespace fleetmap {

enum class TransmitterKind {
  kUnknown,   // Channel-SLAM cannot tell physical from virtual (thesis 2.2.3)
  kPhysical,  // a real transmitter
  kVirtual,   // a mirror image of a physical transmitter at a reflector
};

// One particle of a transmitter's position cloud.
struct Particle {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // metres, map frame
  double weight = 0.0;                                 // >= 0
};

// A landmark of the Channel-SLAM feature map: a physical or virtual
// transmitter with its estimated 2-D position.
struct Transmitter {
  TransmitterId id = 0;
  TransmitterKind kind = TransmitterKind::kUnknown;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();    // mean, metres, map frame
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // of the mean, m^2
  std::optional<double> clock_offset_m;                  // c * tau_0 (eq. 2.12)
  std::vector<Particle> particles;                       // optional cloud
};

// Square root of the largest eigenvalue of the position covariance: the
// standard deviation along the least certain direction, metres.
double PositionStdDev(const Transmitter& transmitter);

// Whether matching may use the transmitter: "transmitters with high variance
// in their location estimates are not used in the map matching process"
// (3.3.1). Reliable means PositionStdDev <= max_std_m.
bool IsReliable(const Transmitter& transmitter, double max_std_m);

// Whether two transmitters may be the same one: kinds agree unless either is
// unknown.
bool KindsCompatible(TransmitterKind a, TransmitterKind b);

// The transmitter expressed in another frame: mean, cloud and covariance
// (R C R^T) moved by target_from_source.
Transmitter TransformTransmitter(const Transmitter& transmitter, const Rigid2d& target_from_source);

// Sets position and covariance to the weighted mean and covariance of the
// particle cloud, whose weights are normalized to sum to 1. Requires a
// non-empty cloud with positive total weight.
void SummarizeCloud(Transmitter& transmitter);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MAP_TRANSMITTER_H_
