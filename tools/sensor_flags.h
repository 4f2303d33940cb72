#ifndef FLEETMAP_TOOLS_SENSOR_FLAGS_H_
#define FLEETMAP_TOOLS_SENSOR_FLAGS_H_

#include <CLI/CLI.hpp>

#include "core/evaluation/thesis_evaluation.h"
#include "core/simulation/measurement_simulator.h"

namespace fleetmap::tools {

// The simulated sensors' noise (thesis 4.1: AWGN on TOA, AOA, IMU speed and
// heading) as --toa-std, --aoa-std, --speed-std and --heading-std (fleetmap
// simulate, slam and eval). A standard deviation of 0 is allowed:
// noiseless measurements. --noise-scale F multiplies all four, as given or
// as defaulted, by F >= 0 (a study of the rows against the noise scales
// the defaults without repeating them).
void AddSensorNoiseFlags(CLI::App& cmd, SimulationOptions& options);

// For the commands that also run Channel-SLAM on the simulated walks
// (fleetmap slam, fleetmap eval): the sensor flags above, the noise the
// filter assumes (--filter-toa-std, --filter-aoa-std for the likelihood
// 2.22; --filter-speed-std, --filter-heading-std for the motion model
// 2.18-2.21; > 0), --user-particles (N_p,u) and --transmitter-particles
// (N_p,TX of a new transmitter), --transmitter-particles-per-m and
// --max-transmitter-particles (a new transmitter's cloud by the length of
// its ray). Every flag's default is the options' own.
//
// Decision (docs/slam.md): the filter's noise is its own setting, not the
// sensors'. With 100 user particles a filter told the sensors' true noise
// when that is small degrades (its likelihood grows too sharp for its
// particles), so tying the two would make better sensors give worse maps.
void AddTrackRunFlags(CLI::App& cmd, ThesisEvaluationOptions& options);

// The simulator's and the filter's options as the flags left them: the
// first violation, naming its field and value.
Status ValidateTrackRunOptions(const ThesisEvaluationOptions& options);

}  // namespace fleetmap::tools

#endif  // FLEETMAP_TOOLS_SENSOR_FLAGS_H_
