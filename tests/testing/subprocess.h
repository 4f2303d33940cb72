#ifndef FLEETMAP_TESTS_TESTING_SUBPROCESS_H_
#define FLEETMAP_TESTS_TESTING_SUBPROCESS_H_

#include <string>
#include <vector>

namespace fleetmap::testing {

struct CommandResult {
  int exit_code = -1;  // -1 when it did not exit normally
  std::string out;
  std::string err;
};

// Runs argv[0] with the arguments, waits for it, and returns its exit code and
// output. The child is killed if it runs longer than timeout_s.
CommandResult RunCommand(const std::vector<std::string>& argv, int timeout_s = 60);

}  // namespace fleetmap::testing

#endif  // FLEETMAP_TESTS_TESTING_SUBPROCESS_H_
