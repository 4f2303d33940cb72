#include "core/simulation/measurement_simulator.h"

#include <cmath>
#include <random>
#include <sstream>

#include "core/transform/rigid2d.h"

namespace fleetmap {
namespace {

std::string Violation(const char* field, double value, const char* rule) {
  std::ostringstream out;
  out << "SimulationOptions." << field << ": value " << value << " " << rule;
  return out.str();
}

}  // namespace

Status SimulationOptions::Validate() const {
  if (!std::isfinite(epoch_s) || epoch_s <= 0.0) {
    return Error(Violation("epoch_s", epoch_s, "must be finite and > 0"));
  }
  for (const auto& [name, value] : {std::pair{"toa_std_m", toa_std_m},
                                    {"aoa_std_rad", aoa_std_rad},
                                    {"speed_std_mps", speed_std_mps},
                                    {"heading_std_rad", heading_std_rad}}) {
    if (!std::isfinite(value) || value < 0.0) {
      return Error(Violation(name, value, "must be finite and >= 0"));
    }
  }
  return {};
}

SimulatedRun SimulateTrack(const ScenarioGeometry& geometry, const ScenarioTrack& track,
                           const SimulationOptions& options) {
  FLEETMAP_CHECK(options.Validate().has_value(), "invalid simulation options");
  FLEETMAP_CHECK(track.waypoints.size() >= 2, "a track needs two waypoints");
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> unit(0.0, 1.0);

  // Cumulative distance at each waypoint.
  std::vector<double> at{0.0};
  for (std::size_t i = 1; i < track.waypoints.size(); ++i) {
    at.push_back(at.back() + (track.waypoints[i] - track.waypoints[i - 1]).norm());
  }
  const double length = at.back();
  const double duration = length / track.speed_mps;
  const auto steps = static_cast<std::size_t>(std::floor(duration / options.epoch_s + 1e-9));

  SimulatedRun run;
  std::size_t leg = 0;
  for (std::size_t k = 0; k <= steps + 1; ++k) {
    double t = static_cast<double>(k) * options.epoch_s;
    if (k == steps + 1) {
      if (duration - static_cast<double>(steps) * options.epoch_s < 1e-9) break;
      t = duration;  // the end of the track
    }
    const double s = std::min(length, t * track.speed_mps);
    while (leg + 2 < track.waypoints.size() && s > at[leg + 1]) ++leg;
    const Eigen::Vector2d a = track.waypoints[leg];
    const Eigen::Vector2d b = track.waypoints[leg + 1];
    const double leg_length = at[leg + 1] - at[leg];
    const Eigen::Vector2d position =
        leg_length > 0.0 ? a + (b - a) * ((s - at[leg]) / leg_length) : a;
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());

    TruthEpoch truth{t, position, heading, {}};
    MeasurementEpoch measured;
    measured.time_s = t;
    measured.imu_speed_mps = track.speed_mps + options.speed_std_mps * unit(rng);
    measured.imu_heading_rad = NormalizeAngle(heading + options.heading_std_rad * unit(rng));
    for (const SceneTransmitter& tx : geometry.transmitters()) {
      if (!geometry.IsVisible(tx, position)) continue;
      truth.visible.push_back(tx.id);
      const Eigen::Vector2d d = tx.position - position;
      SignalComponent c;
      c.track_id = tx.id;
      c.toa_m = d.norm() + tx.clock_offset_m + options.toa_std_m * unit(rng);  // eq. 2.23
      c.aoa_rad = NormalizeAngle(std::atan2(d.y(), d.x()) - heading +          // eq. 2.24
                                 options.aoa_std_rad * unit(rng));
      measured.components.push_back(c);
    }
    run.truth.push_back(std::move(truth));
    run.measurements.push_back(std::move(measured));
  }
  return run;
}

}  // namespace fleetmap
