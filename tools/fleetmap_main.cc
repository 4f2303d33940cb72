// The `fleetmap` command-line tool. Each subcommand lives in its own file.
#include <CLI/CLI.hpp>

#include "core/common/malloc_tuning.h"
#include "core/io/install_paths.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
  (void)fleetmap::KeepLargeBlocksInHeap();  // as the services do
  CLI::App app{
      "fleetmap: hybrid maps (transmitters + hexagon visibility), map matching with the "
      "visibility check stage, and map files.",
      "fleetmap"};
  app.require_subcommand(1);
  app.set_version_flag("--version", fleetmap::VersionText("fleetmap"));
  int exit_code = 0;
  fleetmap::tools::RegisterMatchCommand(app, exit_code);
  fleetmap::tools::RegisterInspectCommand(app, exit_code);
  fleetmap::tools::RegisterConvertCommand(app, exit_code);
  fleetmap::tools::RegisterScenarioCommand(app, exit_code);
  fleetmap::tools::RegisterRenderCommand(app, exit_code);
  fleetmap::tools::RegisterSimulateCommand(app, exit_code);
  fleetmap::tools::RegisterSlamCommand(app, exit_code);
  fleetmap::tools::RegisterEvalCommand(app, exit_code);
  fleetmap::tools::RegisterFleetCommand(app, exit_code);
  fleetmap::tools::RegisterWatchCommand(app, exit_code);
  fleetmap::tools::RegisterGnssCommand(app, exit_code);
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
