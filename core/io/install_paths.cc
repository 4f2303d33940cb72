#include "core/io/install_paths.h"

#include <system_error>

namespace fleetmap {

std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe.parent_path();
}

std::filesystem::path ConfigDirFor(const std::filesystem::path& exe_dir,
                                   const std::filesystem::path& build_config_dir) {
  if (!exe_dir.empty()) {
    // "../share/fleetmap/config" with the default install directories.
    const std::filesystem::path installed = (exe_dir / FLEETMAP_CONFIG_FROM_BIN).lexically_normal();
    std::error_code ec;
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  return build_config_dir;
}

std::filesystem::path ConfigDir() { return ConfigDirFor(ExecutableDir(), FLEETMAP_CONFIG_DIR); }

std::filesystem::path CompanionBinary(std::string_view name,
                                      const std::filesystem::path& build_path) {
  const std::filesystem::path dir = ExecutableDir();
  if (!dir.empty()) {
    const std::filesystem::path beside = dir / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(beside, ec)) return beside;
  }
  return build_path;
}

std::string VersionText(std::string_view program) {
  return std::string(program) + " " + FLEETMAP_VERSION + "\nconfiguration: " + ConfigDir().string();
}

std::string ResolveAgainstConfigFile(const std::string& path,
                                     const std::filesystem::path& config_file) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (config_file.parent_path() / path).lexically_normal().string();
}

}  // namespace fleetmap
