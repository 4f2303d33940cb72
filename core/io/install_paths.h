#ifndef FLEETMAP_CORE_IO_INSTALL_PATHS_H_
#define FLEETMAP_CORE_IO_INSTALL_PATHS_H_

#include <filesystem>
#include <string>
#include <string_view>

namespace fleetmap {

// Where a fleetmap binary finds what ships with it: installed
// (`cmake --install build --prefix PREFIX`: PREFIX/bin/fleetmap,
// fleetmap-agent and fleetmap-merger side by side, the shipped configuration
// in PREFIX/share/fleetmap/config) or run from the build tree (the source
// tree's config/). Decision (docs/install.md): the installed layout is found
// from the running executable's own path, so an installed tree can be moved
// (no prefix is compiled in), and a build tree keeps using the sources it was
// built from.

// The directory of the running executable (/proc/self/exe), or empty when it
// cannot be read.
std::filesystem::path ExecutableDir();

// The installed configuration beside exe_dir (exe_dir/../share/fleetmap/config
// with the default install directories) when that is a directory, else
// build_config_dir.
std::filesystem::path ConfigDirFor(const std::filesystem::path& exe_dir,
                                   const std::filesystem::path& build_config_dir);

// The shipped configuration of this binary: ConfigDirFor(ExecutableDir(),
// the source tree's config/).
std::filesystem::path ConfigDir();

// The binary `name` beside the running executable when it is there (an
// installed bin/), else build_path (where the build tree has it).
std::filesystem::path CompanionBinary(std::string_view name,
                                      const std::filesystem::path& build_path);

// What --version prints: "PROGRAM VERSION" and, on a second line, the
// configuration directory in use ("configuration: DIR").
std::string VersionText(std::string_view program);

// A path read from a config file, resolved as the file's author meant it:
// empty or absolute as it is, relative against the directory of config_file.
std::string ResolveAgainstConfigFile(const std::string& path,
                                     const std::filesystem::path& config_file);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_IO_INSTALL_PATHS_H_
