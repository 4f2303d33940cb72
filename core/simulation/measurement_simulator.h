#ifndef FLEETMAP_CORE_SIMULATION_MEASUREMENT_SIMULATOR_H_
#define FLEETMAP_CORE_SIMULATION_MEASUREMENT_SIMULATOR_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/common/result.h"
#include "core/scenario/scenario_geometry.h"

namespace fleetmap {

// Noise and timing of the simulated sensors (thesis 4.1: TOA and AOA of every
// visible transmitter every 100 ms with AWGN; IMU speed and heading with
// AWGN). The thesis gives no noise levels; these defaults are ours
// (docs/simulation.md) and every one is an option.
struct SimulationOptions {
  double epoch_s = 0.1;             // measurement period (4.1)
  double toa_std_m = 0.1;           // TOA noise as c * tau, metres
  double aoa_std_rad = 0.035;       // AOA noise, ~2 degrees
  double speed_std_mps = 0.05;      // IMU speed noise
  double heading_std_rad = 0.0175;  // IMU heading noise, ~1 degree
  std::uint64_t seed = 1;           // same seed, same measurements

  Status Validate() const;
};

// One signal component as the parameter-estimation stage (KEST, thesis
// 2.2.1) delivers it: a track id that stays with the component while it is
// tracked, its TOA (eq. 2.23, as c * tau: distance plus clock offset,
// metres) and its AOA relative to the direction of movement (eq. 2.24).
struct SignalComponent {
  std::uint32_t track_id = 0;
  double toa_m = 0.0;
  double aoa_rad = 0.0;
};

// What a Channel-SLAM filter may see at one time instant: measurements only.
struct MeasurementEpoch {
  double time_s = 0.0;
  double imu_speed_mps = 0.0;
  double imu_heading_rad = 0.0;  // direction of movement, world frame
  std::vector<SignalComponent> components;
};

// What happened, for evaluation only: never given to a filter.
struct TruthEpoch {
  double time_s = 0.0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  std::vector<TransmitterId> visible;  // scene transmitter ids, = track ids
};

struct SimulatedRun {
  std::vector<MeasurementEpoch> measurements;
  std::vector<TruthEpoch> truth;
};

// Walks the track at its speed from its first waypoint, one epoch every
// epoch_s (and one at the end), and measures every transmitter visible from
// the true position (ScenarioGeometry::IsVisible). Component track ids are
// the scene transmitter ids: the tracking stage is assumed to re-identify a
// component that reappears (docs/simulation.md). Heading is the direction of
// the current leg; at a waypoint the walker turns on the spot.
SimulatedRun SimulateTrack(const ScenarioGeometry& geometry, const ScenarioTrack& track,
                           const SimulationOptions& options);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_SIMULATION_MEASUREMENT_SIMULATOR_H_
