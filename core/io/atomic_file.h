#ifndef FLEETMAP_CORE_IO_ATOMIC_FILE_H_
#define FLEETMAP_CORE_IO_ATOMIC_FILE_H_

#include <filesystem>
#include <string>
#include <string_view>

#include "core/common/result.h"

namespace fleetmap {

// Writes contents to path atomically: into a temporary file in the same
// directory, flushed to disk, then renamed over path. An existing file is
// replaced only when the whole write succeeded; on failure it is untouched
// and the temporary file removed.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// The whole file, or an error naming it.
Result<std::string> ReadWholeFile(const std::filesystem::path& path);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_IO_ATOMIC_FILE_H_
