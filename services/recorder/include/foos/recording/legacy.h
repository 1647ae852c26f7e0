// The protobuf recording format FOOSREC1 (legacy/recording.proto) that FOOSREC2
// (foos/recording/recording.h) replaced: its reader, the conversion between the topic types
// (idl/foos.idl) and their protobuf mirrors, and convert(), which `foos recording convert` runs.
// Its writer is kept only so that tests can make FOOSREC1 files to convert. Nothing else reads
// or writes this format.
#pragma once

#include <foos.h>
#include <recording.pb.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "foos/recording/recording.h"

namespace foos::recording::legacy {

// The first 8 bytes of every FOOSREC1 recording; the digit is the container format.
inline constexpr const char (&kMagic)[8] = kLegacyMagic;
inline constexpr uint32_t kSchemaVersion = 1;

// --- IDL <-> protobuf ----------------------------------------------------------------------
// Field by field. Reading back, a repeated field shorter than the IDL array leaves the rest
// zero and a longer one is cut to the array, so a file from a foreign writer cannot overflow.
pb::TableState to_proto(const msg::TableState& m);
pb::RodFeedback to_proto(const msg::RodFeedback& m);
pb::BallEstimate to_proto(const msg::BallEstimate& m);
pb::RodCommands to_proto(const msg::RodCommands& m);
pb::MotorCommand to_proto(const msg::MotorCommand& m);
pb::MatchState to_proto(const msg::MatchState& m);
pb::SimControl to_proto(const msg::SimControl& m);
pb::Diagnostics to_proto(const msg::Diagnostics& m);

msg::TableState from_proto(const pb::TableState& p);
msg::RodFeedback from_proto(const pb::RodFeedback& p);
msg::BallEstimate from_proto(const pb::BallEstimate& p);
msg::RodCommands from_proto(const pb::RodCommands& p);
msg::MotorCommand from_proto(const pb::MotorCommand& p);
msg::MatchState from_proto(const pb::MatchState& p);
msg::SimControl from_proto(const pb::SimControl& p);
msg::Diagnostics from_proto(const pb::Diagnostics& p);

void set_payload(pb::Sample& sample, const Payload& payload);
// Empty when the sample carries no payload this build knows (written by a newer schema).
std::optional<Payload> payload_of(const pb::Sample& sample);

// --- writing ---------------------------------------------------------------------------------
// Appends samples through a buffer that reaches the OS (write(2)) at least every
// `flush_interval`: a process killed with SIGKILL then loses only what it received in the last
// interval, since the kernel keeps what was written. Not thread-safe: one thread writes.
class RecordingWriter {
 public:
  // Creates (truncates) the file and writes the magic and header at once, so even a recorder
  // killed right away leaves a readable file. Throws std::runtime_error naming the path.
  RecordingWriter(const std::string& path, const pb::Header& header,
                  std::chrono::milliseconds flush_interval = std::chrono::milliseconds(250));
  ~RecordingWriter();  // closes; an error there is lost, so call close() to see it
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Buffers one sample; flushes when the interval has passed or the buffer is large. Throws
  // std::runtime_error (with the path) when the OS refuses a write.
  void write(const pb::Sample& sample);
  // For the writer's idle moments: without it the last samples before a quiet spell would sit
  // in the buffer until the next one arrives.
  void flush_if_due();
  void flush();
  void close();

  uint64_t samples() const { return samples_; }
  uint64_t bytes() const { return bytes_; }  // in the file, magic and header included
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::string buffer_;
  std::chrono::milliseconds flush_interval_;
  std::chrono::steady_clock::time_point last_flush_;
  uint64_t samples_ = 0;
  uint64_t bytes_ = 0;
};

// --- reading ---------------------------------------------------------------------------------
// Iterates a recording's samples. A file that ends inside a record (its writer was killed while
// writing) reads up to the last whole record: the cut record is ignored and reported, not an
// error. A record that is whole but does not parse ends the iteration too, reported as corrupt.
class RecordingReader {
 public:
  enum class End { kNotYet, kClean, kTruncated, kCorrupt };

  // Reads the magic and the header; throws std::runtime_error naming the path when the file
  // cannot be opened, is not a recording, has a cut header or a newer schema version.
  explicit RecordingReader(const std::string& path);
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  const pb::Header& header() const { return header_; }
  // The next sample; false at the end of the samples, whatever the end was (see end()).
  bool next(pb::Sample& sample);

  End end() const { return end_; }
  bool truncated() const { return end_ == End::kTruncated; }
  // Empty, or what ended the file early and where, for a message to the user.
  const std::string& problem() const { return problem_; }
  uint64_t samples_read() const { return samples_read_; }
  uint64_t offset() const { return offset_; }  // of the next record

 private:
  void stop(End end, const std::string& what);

  std::string path_;
  struct Stream;
  std::unique_ptr<Stream> stream_;
  pb::Header header_;
  End end_ = End::kNotYet;
  std::string problem_;
  std::string scratch_;
  uint64_t samples_read_ = 0;
  uint64_t offset_ = 0;
};

// --- conversion to FOOSREC2 -------------------------------------------------------------------
struct ConvertResult {
  uint64_t samples = 0;  // written to the new file
  uint64_t chunks = 0;
  uint64_t bytes = 0;  // of the new file
  // The old file's end, as the FOOSREC1 reader saw it: kTruncated (its recorder was killed)
  // still converts what it holds; kCorrupt converts what came before the damage.
  RecordingReader::End end = RecordingReader::End::kClean;
  std::string problem;  // the old reader's, empty when it ended cleanly
};

// Reads the FOOSREC1 file at `from` and writes its samples, each payload serialized with its
// IDL type's PubSubType, to a FOOSREC2 file at `to`: the header keeps the table id, table
// config, seed, start time and command line; the topics are those of the old header (in its
// order), with any other topic a sample names after them. Written to a temporary file next to
// `to` and renamed, so `to` is either the whole result or untouched. Throws std::runtime_error
// naming the file when `from` is not a FOOSREC1 recording (a FOOSREC2 one is named as such) or
// a file cannot be written.
ConvertResult convert(const std::string& from, const std::string& to);

}  // namespace foos::recording::legacy
