#include "foos/config/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace foos::config {

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw FileWriteError(path + ": " + reason);
}

}  // namespace

uint32_t crc32(std::string_view data) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void write_file_atomically(const std::string& path, std::string_view bytes, Sync sync) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.filename().empty()) fail(path, "cannot write: the path names a folder");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // A hidden name in the same folder (rename is atomic only within one file system).
  std::string temp = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();

  const int fd = ::mkstemp(temp.data());
  if (fd < 0)
    fail(path, "cannot write: creating a temporary file in " + dir.string() + ": " + errno_text());
  auto abandon = [&](const std::string& step) {
    const std::string reason = errno_text();
    ::close(fd);
    ::unlink(temp.c_str());
    fail(path, "cannot write: " + step + " " + temp + ": " + reason);
  };
  // mkstemp makes the file 0600; these files are meant to be read by other users and services.
  if (::fchmod(fd, 0644) != 0) abandon("setting permissions of");
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) abandon("writing");
    done += static_cast<size_t>(n);
  }
  if (sync == Sync::Durable && ::fsync(fd) != 0) abandon("syncing");
  if (::close(fd) != 0) {
    const std::string reason = errno_text();
    ::unlink(temp.c_str());
    fail(path, "cannot write: closing " + temp + ": " + reason);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string reason = errno_text();
    ::unlink(temp.c_str());
    fail(path, "cannot write: renaming " + temp + " over it: " + reason);
  }
  if (sync != Sync::Durable) return;
  // The rename is durable only once the folder's entry is on disk.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dir_fd >= 0) {
    const bool synced = ::fsync(dir_fd) == 0 || errno == EINVAL;
    const std::string reason = errno_text();
    ::close(dir_fd);
    if (!synced) fail(path, "written, but syncing its folder failed: " + reason);
  }
}

}  // namespace foos::config
