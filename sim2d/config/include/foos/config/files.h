// Files that a kill never leaves half written: every state file, checkpoint, policy and
// calibration of Foos is replaced by write_file_atomically.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace foos::config {

// Thrown when a file cannot be written; what() starts with its path.
class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Durable: the data and the folder entry are synced to disk before the call returns (a power
// cut keeps the new file). Not durable: only the rename is atomic, which is enough against a
// killed process (the kernel keeps what was written) and costs no disk flush; for state that
// is written many times a second.
enum class Sync { Durable, ProcessKillOnly };

// Replaces `path` by `bytes` all at once: a temporary file in the same folder (mode 0644), then
// rename over `path`. On failure the temporary file is removed, `path` is untouched, and
// FileWriteError names the path, the step and the system's reason.
void write_file_atomically(const std::string& path, std::string_view bytes,
                           Sync sync = Sync::Durable);

// The CRC-32 of zlib and PNG (polynomial 0xEDB88320): the check sum of Foos' file formats.
uint32_t crc32(std::string_view data);

}  // namespace foos::config
