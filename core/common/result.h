#ifndef FLEETMAP_CORE_COMMON_RESULT_H_
#define FLEETMAP_CORE_COMMON_RESULT_H_

#include <cstdio>
#include <cstdlib>
#include <expected>
#include <string>

namespace fleetmap {

// A recoverable failure (bad input, I/O, degenerate geometry) is returned as a
// value. The message names what failed: the file, the field and its value,
// and the rule it broke.
template <typename T>
using Result = std::expected<T, std::string>;

using Status = std::expected<void, std::string>;

inline std::unexpected<std::string> Error(std::string message) {
  return std::unexpected<std::string>(std::move(message));
}

// A broken invariant is a bug: abort loudly with the place and the reason.
#define FLEETMAP_CHECK(condition, message)                                                  \
  do {                                                                                      \
    if (!(condition)) {                                                                     \
      std::fprintf(stderr, "%s:%d: check failed: %s: %s\n", __FILE__, __LINE__, #condition, \
                   std::string(message).c_str());                                           \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_COMMON_RESULT_H_
