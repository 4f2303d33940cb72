#ifndef FLEETMAP_TOOLS_PROCESS_CHILD_PROCESS_H_
#define FLEETMAP_TOOLS_PROCESS_CHILD_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/common/result.h"

namespace fleetmap {

// A process this program started, stopped with it: the destructor stops a
// child still running (SIGTERM, then SIGKILL after a grace period) and reaps
// it, so that no path, failure included, leaves one behind. Move-only.
class ChildProcess {
 public:
  // Starts argv[0] (a path) with stdout and stderr appended to log.
  static Result<ChildProcess> Spawn(const std::vector<std::string>& argv,
                                    const std::filesystem::path& log);

  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  pid_t pid() const { return pid_; }
  const std::string& name() const { return name_; }
  bool running() const { return pid_ > 0 && !status_; }

  // The exit status once it ended: the exit code, or 128 + signal number.
  std::optional<int> Poll();
  // Sends a signal if it still runs.
  void Signal(int signal);
  // SIGTERM, up to grace for it to end, then SIGKILL; returns its status.
  int Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

 private:
  ChildProcess(pid_t pid, std::string name) : pid_(pid), name_(std::move(name)) {}

  pid_t pid_ = -1;
  std::string name_;
  std::optional<int> status_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_TOOLS_PROCESS_CHILD_PROCESS_H_
