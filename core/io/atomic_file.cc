#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace fleetmap {
namespace {

std::string Describe(const std::filesystem::path& path, std::string_view what) {
  return path.string() + ": " + std::string(what) + ": " + std::strerror(errno);
}

}  // namespace

Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::string tmp = (dir / ("." + path.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = mkstemp(tmp.data());
  if (fd < 0) return Error(Describe(path, "cannot create temporary file in " + dir.string()));
  const auto fail = [&](std::string_view what) -> Status {
    std::string message = Describe(path, what);
    ::close(fd);
    ::unlink(tmp.c_str());
    return Error(std::move(message));
  };
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("write failed");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, 0644) != 0) return fail("chmod failed");
  if (::fsync(fd) != 0) return fail("fsync failed");
  if (::close(fd) != 0) {
    std::string message = Describe(path, "close failed");
    ::unlink(tmp.c_str());
    return Error(std::move(message));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::string message = Describe(path, "rename failed");
    ::unlink(tmp.c_str());
    return Error(std::move(message));
  }
  return {};
}

Result<std::string> ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error(Describe(path, "cannot open"));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return Error(Describe(path, "read failed"));
  return contents.str();
}

}  // namespace fleetmap
