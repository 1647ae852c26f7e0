// FOOSREC1 files: the reader convert() uses, the writer tests use, and convert() itself.
#include <fcntl.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "foos/recording/legacy.h"

namespace foos::recording::legacy {

namespace gpio = google::protobuf::io;

namespace {

std::string os_error(const std::string& path, const std::string& what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

void append_delimited(std::string& buffer, const google::protobuf::MessageLite& m) {
  gpio::StringOutputStream out(&buffer);
  if (!google::protobuf::util::SerializeDelimitedToZeroCopyStream(m, &out))
    throw std::runtime_error("cannot serialize a recording record");
}

// The buffer is flushed before it grows past this, whatever the interval, to bound memory
// when samples arrive faster than the interval drains them.
constexpr size_t kMaxBuffer = 4u << 20;

}  // namespace

// --- RecordingWriter ------------------------------------------------------------------------

RecordingWriter::RecordingWriter(const std::string& path, const pb::Header& header,
                                 std::chrono::milliseconds flush_interval)
    : path_(path), flush_interval_(flush_interval) {
  // Its folder is made if missing (as `foos up` users expect of an OUT they name).
  if (const auto dir = std::filesystem::path(path).parent_path(); !dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(path + ": cannot make its folder: " + ec.message());
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(os_error(path, "cannot create the recording"));
  buffer_.assign(kMagic, sizeof kMagic);
  append_delimited(buffer_, header);
  flush();
}

RecordingWriter::~RecordingWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // Destructors must not throw; close() reports the same error to a caller who asks.
  }
}

void RecordingWriter::write(const pb::Sample& sample) {
  if (fd_ < 0) throw std::logic_error(path_ + ": write after close");
  append_delimited(buffer_, sample);
  ++samples_;
  if (buffer_.size() >= kMaxBuffer)
    flush();
  else
    flush_if_due();
}

void RecordingWriter::flush_if_due() {
  if (!buffer_.empty() && std::chrono::steady_clock::now() - last_flush_ >= flush_interval_)
    flush();
}

void RecordingWriter::flush() {
  last_flush_ = std::chrono::steady_clock::now();
  if (fd_ < 0) return;
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      buffer_.erase(0, done);
      throw std::runtime_error(os_error(path_, "cannot write the recording"));
    }
    done += static_cast<size_t>(n);
  }
  bytes_ += done;
  buffer_.clear();
}

void RecordingWriter::close() {
  if (fd_ < 0) return;
  flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw std::runtime_error(os_error(path_, "cannot close the recording"));
}

// --- RecordingReader ------------------------------------------------------------------------

struct RecordingReader::Stream {
  int fd;
  gpio::FileInputStream in;
  explicit Stream(int f) : fd(f), in(f) { in.SetCloseOnDelete(true); }
  // True when no byte is left, without consuming any.
  bool at_end() {
    const void* data = nullptr;
    int size = 0;
    while (in.Next(&data, &size)) {
      if (size > 0) {
        in.BackUp(size);
        return false;
      }
    }
    return true;
  }
  uint64_t file_size() const {
    struct stat st {};
    return ::fstat(fd, &st) == 0 ? static_cast<uint64_t>(st.st_size) : 0;
  }
};

RecordingReader::RecordingReader(const std::string& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(os_error(path, "cannot open the recording"));
  stream_ = std::make_unique<Stream>(fd);
  // One CodedInputStream per record, as protobuf advises for long streams: its byte limit
  // then applies to a record, not to the whole file.
  gpio::CodedInputStream in(&stream_->in);
  std::string magic;
  if (!in.ReadString(&magic, sizeof kMagic) || magic != std::string(kMagic, sizeof kMagic))
    throw std::runtime_error(path + ": not a FOOSREC1 recording (it does not start with " +
                             std::string(kMagic, sizeof kMagic) + ")");
  uint32_t size = 0;
  if (!in.ReadVarint32(&size) || size > kMaxRecordBytes || !in.ReadString(&scratch_, size) ||
      !header_.ParseFromString(scratch_))
    throw std::runtime_error(path + ": the recording's header is cut or corrupt");
  if (header_.schema_version() > kSchemaVersion)
    throw std::runtime_error(path + ": schema version " + std::to_string(header_.schema_version()) +
                             " is newer than this build reads (" + std::to_string(kSchemaVersion) +
                             ")");
  offset_ = static_cast<uint64_t>(in.CurrentPosition());
}

RecordingReader::~RecordingReader() = default;

void RecordingReader::stop(End end, const std::string& what) {
  end_ = end;
  problem_ = path_ + ": " + what;
}

bool RecordingReader::next(pb::Sample& sample) {
  if (end_ != End::kNotYet) return false;
  if (stream_->at_end()) {
    end_ = End::kClean;
    return false;
  }
  const std::string at = " at byte " + std::to_string(offset_);
  gpio::CodedInputStream in(&stream_->in);
  uint32_t size = 0;
  if (!in.ReadVarint32(&size)) {
    stop(End::kTruncated, "the last record is cut inside its length" + at + "; ignored");
    return false;
  }
  if (size > kMaxRecordBytes) {
    stop(End::kCorrupt, "record" + at + " claims " + std::to_string(size) +
                            " bytes, more than any sample; the rest of the file is unread");
    return false;
  }
  const uint64_t body_at = offset_ + static_cast<uint64_t>(in.CurrentPosition());
  if (!in.ReadString(&scratch_, static_cast<int>(size))) {
    const uint64_t file_size = stream_->file_size();
    const uint64_t have = file_size > body_at ? file_size - body_at : 0;
    stop(End::kTruncated, "the last record" + at + " is cut (" + std::to_string(have) + " of " +
                              std::to_string(size) +
                              " bytes; its writer was probably killed); ignored");
    return false;
  }
  if (!sample.ParseFromString(scratch_)) {
    stop(End::kCorrupt,
         "record" + at + " does not parse as a sample; the rest of the file is unread");
    return false;
  }
  offset_ += static_cast<uint64_t>(in.CurrentPosition());
  ++samples_read_;
  return true;
}

// --- convert ----------------------------------------------------------------------------------

namespace {

// The IDL type of each payload case, for the new header's topic list.
std::string type_of(const pb::Sample& s) {
  const std::optional<Payload> p = payload_of(s);
  return p ? type_name_of(*p) : std::string();
}

// The topics foos-recorder subscribed to, with their types (docs/spec.md section 4), for the
// old header's topics that no sample shows the type of.
std::string type_of_topic(const std::string& topic) {
  if (topic == "foos/table_state") return type_name<msg::TableState>();
  if (topic == "foos/rod_feedback") return type_name<msg::RodFeedback>();
  if (topic == "foos/ball") return type_name<msg::BallEstimate>();
  if (topic == "foos/home/rod_command" || topic == "foos/away/rod_command")
    return type_name<msg::RodCommands>();
  if (topic == "foos/motor_command") return type_name<msg::MotorCommand>();
  if (topic == "foos/match") return type_name<msg::MatchState>();
  if (topic == "foos/sim_control") return type_name<msg::SimControl>();
  if (topic == "foos/diagnostics") return type_name<msg::Diagnostics>();
  return "";
}

}  // namespace

ConvertResult convert(const std::string& from, const std::string& to) {
  {
    std::ifstream in(from, std::ios::binary);
    char magic[sizeof recording::kMagic] = {};
    if (in.read(magic, sizeof magic) && std::equal(magic, magic + sizeof magic, recording::kMagic))
      throw std::runtime_error(from +
                               " is already a FOOSREC2 recording; convert reads FOOSREC1 "
                               "(protobuf) ones");
  }
  // First pass: the topics and their types, which the new header names before any sample.
  recording::Header h;
  {
    RecordingReader old(from);
    const pb::Header& oh = old.header();
    h.table_id = oh.table_id();
    h.table_config_yaml = oh.table_config_yaml();
    h.seed = oh.seed();
    h.start_unix_s = oh.start_unix_s();
    h.command_line.assign(oh.command_line().begin(), oh.command_line().end());
    h.idl_sha256 = build_idl_sha256();
    h.idl_text = build_idl_text();
    for (const std::string& t : oh.topics()) h.topics.push_back({t, type_of_topic(t)});
    pb::Sample s;
    while (old.next(s)) {
      auto it = std::find_if(h.topics.begin(), h.topics.end(),
                             [&](const TopicInfo& t) { return t.topic == s.topic(); });
      if (it == h.topics.end()) {
        h.topics.push_back({s.topic(), type_of(s)});
      } else if (it->type.empty()) {
        it->type = type_of(s);
      }
    }
  }
  // Second pass: the samples, into a file that replaces `to` only once it is whole.
  const std::string tmp = to + ".tmp." + std::to_string(::getpid());
  ConvertResult result;
  try {
    RecordingReader old(from);
    recording::RecordingWriter w(tmp, h);
    pb::Sample s;
    Sample out;
    while (old.next(s)) {
      const std::optional<Payload> p = payload_of(s);
      if (!p) continue;  // a payload this build has no type for: nothing to serialize it with
      out.receive_unix_s = s.receive_unix_s();
      out.receive_monotonic_s = s.receive_monotonic_s();
      out.topic = s.topic();
      out.type = type_name_of(*p);
      encode(*p, out.cdr);
      w.write(out);
    }
    w.close();
    result.samples = w.samples();
    result.chunks = w.chunks();
    result.bytes = w.bytes();
    result.end = old.end();
    result.problem = old.problem();
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, to, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(to +
                             ": cannot replace it with the converted recording: " + ec.message());
  }
  return result;
}

}  // namespace foos::recording::legacy
