#ifndef FLEETMAP_TOOLS_COMMANDS_H_
#define FLEETMAP_TOOLS_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace fleetmap::tools {

// Each Register* adds one subcommand to the `fleetmap` app; its callback runs
// the command and sets the process exit code through the returned int.
void RegisterMatchCommand(CLI::App& app, int& exit_code);
void RegisterInspectCommand(CLI::App& app, int& exit_code);
void RegisterConvertCommand(CLI::App& app, int& exit_code);
void RegisterScenarioCommand(CLI::App& app, int& exit_code);
void RegisterRenderCommand(CLI::App& app, int& exit_code);
void RegisterSimulateCommand(CLI::App& app, int& exit_code);
void RegisterEvalCommand(CLI::App& app, int& exit_code);
void RegisterSlamCommand(CLI::App& app, int& exit_code);
void RegisterFleetCommand(CLI::App& app, int& exit_code);
void RegisterWatchCommand(CLI::App& app, int& exit_code);
void RegisterGnssCommand(CLI::App& app, int& exit_code);

}  // namespace fleetmap::tools

#endif  // FLEETMAP_TOOLS_COMMANDS_H_
