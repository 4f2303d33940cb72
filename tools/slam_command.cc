#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "core/evaluation/thesis_evaluation.h"
#include "core/io/atomic_file.h"
#include "core/io/map_file.h"
#include "core/io/text_proto.h"
#include "idl/map_truth.pb.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/sensor_flags.h"

namespace fleetmap::tools {

void RegisterSlamCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scenario_path;
    std::uint32_t track = 0;
    std::string out_dir;
    ThesisEvaluationOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "slam",
      "Simulate one track and run Channel-SLAM on it; write its hybrid map for every hexagon "
      "size, moved at random as if the start pose were unknown, and the truth beside it.");
  cmd->add_option("SCENARIO", args->scenario_path, "scenario file")->required();
  cmd->add_option("--track", args->track, "track id")->required();
  cmd->add_option("--seed", args->options.seed, "seed (the same as fleetmap eval's)")
      ->check(Seed())
      ->capture_default_str();
  cmd->add_option("-o,--out", args->out_dir,
                  "directory for trackNN_hexS.fmap and trackNN.truth.txtpb (evaluation only)")
      ->required();
  AddTrackRunFlags(*cmd, args->options);
  cmd->callback([args, &exit_code] {
    exit_code = 1;
    if (Status s = ValidateTrackRunOptions(args->options); !s) {
      std::cerr << "fleetmap slam: " << s.error() << "\n";
      return;
    }
    Result<Scenario> scenario = ReadScenarioFile(args->scenario_path);
    if (!scenario) {
      std::cerr << "fleetmap slam: " << scenario.error() << "\n";
      return;
    }
    const ScenarioTrack* track = scenario->FindTrack(args->track);
    if (track == nullptr) {
      std::cerr << "fleetmap slam: " << args->scenario_path << ": --track: no track with id "
                << args->track << "\n";
      return;
    }
    const ScenarioGeometry geometry(*scenario);
    std::cerr << fmt::format("running Channel-SLAM on {} ({:.1f} m) ...\n", track->name,
                             track->LengthM());
    const EvaluationMap map = BuildTrackMap(geometry, *track, args->options);
    std::error_code ec;
    std::filesystem::create_directories(args->out_dir, ec);
    const std::filesystem::path dir = args->out_dir;
    const std::string stem = fmt::format("track{:02d}", track->id);
    for (const HybridMap& m : map.per_hex) {
      const auto path = dir / fmt::format("{}_hex{:g}.fmap", stem, m.visibility.hex_side_m());
      if (Status s = WriteMapFile(m, path); !s) {
        std::cerr << "fleetmap slam: " << s.error() << "\n";
        return;
      }
      std::cout << fmt::format("wrote {} ({} transmitters, {} hexagons)\n", path.string(),
                               m.transmitters.size(), m.visibility.num_cells());
    }
    // How far the filter's transmitters are from the truth (evaluation
    // only: the ids are the scene's, and the truth is not in the map).
    const EvaluationTruth scene_truth = SceneTruth(geometry);
    std::map<TransmitterId, std::string> names;
    for (const SceneTransmitter& t : geometry.transmitters()) names[t.id] = t.name;
    double sum = 0.0, worst = 0.0;
    const std::vector<TransmitterError> errors =
        TransmitterErrors(map.per_hex.front(), map.world_from_map, scene_truth);
    for (const TransmitterError& e : errors) {
      sum += e.error_m;
      worst = std::max(worst, e.error_m);
      std::cout << fmt::format("transmitter {} ({}): {:.2f} m from the truth, std {:.2f} m\n", e.id,
                               names[e.id], e.error_m, e.std_m);
    }
    if (!errors.empty()) {
      std::cout << fmt::format("mean transmitter error {:.2f} m, worst {:.2f} m over {}\n",
                               sum / static_cast<double>(errors.size()), worst, errors.size());
    }
    proto::MapTruth truth;
    truth.set_scenario(scenario->name);
    truth.set_track_id(track->id);
    truth.set_seed(args->options.seed);
    truth.set_world_from_map_rotation_rad(map.world_from_map.angle());
    truth.mutable_world_from_map_translation_m()->set_x(map.world_from_map.translation().x());
    truth.mutable_world_from_map_translation_m()->set_y(map.world_from_map.translation().y());
    const auto truth_path = dir / (stem + ".truth.txtpb");
    if (Status s = WriteFileAtomically(truth_path, PrintTextProto(truth)); !s) {
      std::cerr << "fleetmap slam: " << s.error() << "\n";
      return;
    }
    std::cout << "wrote " << truth_path.string() << " (evaluation only)\n";
    exit_code = 0;
  });
}

}  // namespace fleetmap::tools
