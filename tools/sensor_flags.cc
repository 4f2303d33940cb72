#include "tools/sensor_flags.h"

#include <string>

#include <fmt/format.h>

#include "tools/cli_checks.h"

namespace fleetmap::tools {
namespace {

struct NoiseFlag {
  const char* name;  // the sensor's; the filter's is "--filter-" + name without "--"
  const char* help;
  double SimulationOptions::*simulated;
  double ChannelSlamOptions::*assumed;
};

constexpr NoiseFlag kNoiseFlags[] = {
    {"--toa-std", "TOA noise (c * tau), m", &SimulationOptions::toa_std_m,
     &ChannelSlamOptions::toa_std_m},
    {"--aoa-std", "AOA noise, rad", &SimulationOptions::aoa_std_rad,
     &ChannelSlamOptions::aoa_std_rad},
    {"--speed-std", "IMU speed noise, m/s", &SimulationOptions::speed_std_mps,
     &ChannelSlamOptions::speed_std_mps},
    {"--heading-std", "IMU heading noise, rad", &SimulationOptions::heading_std_rad,
     &ChannelSlamOptions::heading_std_rad},
};

}  // namespace

void AddSensorNoiseFlags(CLI::App& cmd, SimulationOptions& options) {
  for (const NoiseFlag& flag : kNoiseFlags) {
    // SimulationOptions::Validate names a negative value's field.
    cmd.add_option(flag.name, options.*flag.simulated, flag.help)->capture_default_str();
  }
  // Added after the per-sensor flags: CLI11 runs option callbacks in the
  // order the options were added, so the factor scales what they stored,
  // wherever it stands on the command line.
  cmd.add_option_function<double>(
         "--noise-scale",
         [&options](const double& factor) {
           for (const NoiseFlag& flag : kNoiseFlags) options.*flag.simulated *= factor;
         },
         "multiplies every sensor noise above, given or default (not the filter's); 0: "
         "noiseless")
      ->check(AtLeast(0.0, true, "a noise cannot be negative"));
}

void AddTrackRunFlags(CLI::App& cmd, ThesisEvaluationOptions& options) {
  AddSensorNoiseFlags(cmd, options.simulation);
  for (const NoiseFlag& flag : kNoiseFlags) {
    cmd.add_option(fmt::format("--filter-{}", flag.name + 2), options.slam.*flag.assumed,
                   fmt::format("{} that Channel-SLAM assumes", flag.help))
        ->check(AtLeast(0.0, false, "the filter's model of the sensor needs some noise"))
        ->capture_default_str();
  }
  cmd.add_option("--user-particles", options.slam.user_particles,
                 "N_p,u, user particles of Channel-SLAM")
      ->check(AtLeast(1, true, "at least one particle"))
      ->capture_default_str();
  cmd.add_option("--transmitter-particles", options.slam.transmitter_particles,
                 "N_p,TX, particles of a transmitter when it is first seen")
      ->check(AtLeast(options.slam.min_transmitter_particles, true,
                      "grid resampling keeps at least that many"))
      ->capture_default_str();
  // ChannelSlamOptions::Validate names a maximum below --transmitter-particles.
  cmd.add_option("--transmitter-particles-per-m", options.slam.transmitter_particles_per_m,
                 "particles per metre of a new transmitter's ray (its TOA), when that gives more "
                 "than --transmitter-particles; 0: off")
      ->check(AtLeast(0.0, true, "0 turns it off"))
      ->capture_default_str();
  cmd.add_option("--max-transmitter-particles", options.slam.max_transmitter_particles,
                 "at most this many particles for a new transmitter")
      ->check(AtLeast(1, true, "at least one particle"))
      ->capture_default_str();
  cmd.add_flag("--count-before-first-sighting,!--no-count-before-first-sighting",
               options.slam.count_before_first_sighting,
               "count a transmitter as not seen in the hexagons entered before its first "
               "detection (docs/method.md; on by default since 2026-12-24)")
      ->capture_default_str();
  cmd.add_flag("--nonnegative-clock-offset,!--no-nonnegative-clock-offset",
               options.slam.nonnegative_clock_offset,
               "keep every transmitter particle's clock offset >= 0 (a move below 0 is "
               "reflected; docs/slam.md; off by default)")
      ->capture_default_str();
  cmd.add_option("--regularization", options.slam.regularization,
                 "regularized resampling of the transmitter particles: copies move by this "
                 "times the optimal kernel bandwidth, shaped by the cloud's covariance; 0: off "
                 "(the default until 2026-12-24)")
      ->check(AtLeast(0.0, true, "0 turns it off"))
      ->capture_default_str();
}

Status ValidateTrackRunOptions(const ThesisEvaluationOptions& options) {
  if (Status s = options.simulation.Validate(); !s) return s;
  return options.slam.Validate();
}

}  // namespace fleetmap::tools
