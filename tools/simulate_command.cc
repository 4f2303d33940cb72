#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/io/atomic_file.h"
#include "core/scenario/scenario.h"
#include "core/simulation/measurement_simulator.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/sensor_flags.h"

namespace fleetmap::tools {

void RegisterSimulateCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scenario_path;
    std::uint32_t track = 0;
    bool truth = false;
    std::string output;
    SimulationOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate the sensors of one walk (thesis 4.1): TOA and AOA of every visible transmitter and "
      "IMU speed and heading, with AWGN, as JSON lines, one per epoch.");
  cmd->add_option("SCENARIO", args->scenario_path, "scenario file")->required();
  cmd->add_option("--track", args->track, "track id")->required();
  cmd->add_option("--seed", args->options.seed, "random seed")
      ->check(Seed())
      ->capture_default_str();
  cmd->add_option("--epoch", args->options.epoch_s, "measurement period, s")->capture_default_str();
  AddSensorNoiseFlags(*cmd, args->options);
  cmd->add_flag("--truth", args->truth,
                "add the true position, heading and visible transmitters (for evaluation only)");
  cmd->add_option("-o,--output", args->output, "write the JSON lines here instead of stdout");
  cmd->callback([args, &exit_code] {
    exit_code = 1;
    if (Status s = args->options.Validate(); !s) {
      std::cerr << "fleetmap simulate: " << s.error() << "\n";
      return;
    }
    Result<Scenario> scenario = ReadScenarioFile(args->scenario_path);
    if (!scenario) {
      std::cerr << "fleetmap simulate: " << scenario.error() << "\n";
      return;
    }
    const ScenarioTrack* track = scenario->FindTrack(args->track);
    if (track == nullptr) {
      std::cerr << "fleetmap simulate: " << args->scenario_path << ": --track: no track with id "
                << args->track << "\n";
      return;
    }
    const ScenarioGeometry geometry(*scenario);
    const SimulatedRun run = SimulateTrack(geometry, *track, args->options);
    std::string lines;
    for (std::size_t k = 0; k < run.measurements.size(); ++k) {
      const MeasurementEpoch& m = run.measurements[k];
      nlohmann::json j{{"t", m.time_s},
                       {"imu_speed_mps", m.imu_speed_mps},
                       {"imu_heading_rad", m.imu_heading_rad}};
      nlohmann::json components = nlohmann::json::array();
      for (const SignalComponent& c : m.components) {
        components.push_back(
            {{"track_id", c.track_id}, {"toa_m", c.toa_m}, {"aoa_rad", c.aoa_rad}});
      }
      j["components"] = components;
      if (args->truth) {
        const TruthEpoch& t = run.truth[k];
        j["truth"] = {{"position_m", {t.position.x(), t.position.y()}},
                      {"heading_rad", t.heading_rad},
                      {"visible", t.visible}};
      }
      lines += j.dump() + "\n";
    }
    if (args->output.empty()) {
      std::cout << lines;
    } else if (Status s = WriteFileAtomically(args->output, lines); !s) {
      std::cerr << "fleetmap simulate: " << s.error() << "\n";
      return;
    } else {
      std::cerr << "wrote " << run.measurements.size() << " epochs to " << args->output << "\n";
    }
    exit_code = 0;
  });
}

}  // namespace fleetmap::tools
