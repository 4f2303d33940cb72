#ifndef FLEETMAP_TOOLS_COMMAND_LINE_H_
#define FLEETMAP_TOOLS_COMMAND_LINE_H_

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace fleetmap::tools {

// The command line that reproduces a parsed subcommand, for the result files
// it writes ("Made by `...`"): the subcommand's path from the root app
// ("fleetmap gnss eval"), then every option the user gave, in the order the
// subcommand declares them, with the values as typed (positionals bare,
// flags by name). Options named in `leave_out` by a long name (e.g.
// "--out", where the files go) are left out, and so is every option not
// given: the line names what the user chose, and nothing that would only
// repeat a default. Values with characters a shell would read are
// single-quoted.
std::string GivenCommandLine(const CLI::App& cmd, const std::vector<std::string>& leave_out = {});

// The scenario of `fleetmap eval` and `fleetmap fleet` when none is given:
// the shipped symmetric room of thesis Fig. 4.1 (ConfigDir(),
// core/io/install_paths.h), wherever the command runs from.
std::string DefaultScenarioPath();

}  // namespace fleetmap::tools

#endif  // FLEETMAP_TOOLS_COMMAND_LINE_H_
