// Recording files of DDS traffic (format FOOSREC2, docs/spec.md section 6): the writer
// foos-recorder uses and the reader `foos replay`, `foos render` and the tests use. A sample is
// stored as it was on the wire, its CDR bytes as the topic type's generated PubSubType
// serializes them, in chunks that each carry a CRC32, with an index of the chunks at the end.
// No DDS here: a recording is read without a bus. The older protobuf format (FOOSREC1) is read
// only by foos/recording/legacy.h, to convert it.
#pragma once

#include <foos.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace foos::recording {

// The first 8 bytes of every recording, and its last 8 when the writer closed it. The digit
// is the container format.
inline constexpr char kMagic[8] = {'F', 'O', 'O', 'S', 'R', 'E', 'C', '2'};
// The protobuf format this one replaces (foos/recording/legacy.h converts it).
inline constexpr char kLegacyMagic[8] = {'F', 'O', 'O', 'S', 'R', 'E', 'C', '1'};
// Bumped only when a reader of the old version would misread the new file. 2: every record
// names its writer (docs/spec.md 6); version 1 files are read as before.
inline constexpr uint16_t kFormatVersion = 2;
// No sample comes near this (a table_state with 256 events is 10,708 bytes of CDR, as
// getCdrSerializedSize() + 4 says for table id "table-1"); a larger length is
// corruption, refused before allocating for it. A chunk is sealed once over its size (at most
// kMaxChunkBytes), so an op (below) holds less than one such sample more than that.
inline constexpr uint32_t kMaxRecordBytes = 64u << 20;
inline constexpr uint32_t kMaxChunkBytes = 32u << 20;
inline constexpr uint32_t kMaxOpBytes = 2 * kMaxRecordBytes;

// Every part of the file after the magic is an op: opcode (1 byte), body length (u32), body,
// CRC32 (zlib's) of opcode, length and body. Little-endian throughout.
// kSegment starts the samples of a restarted writer that appended to a file its killed
// predecessor left open (RecordingWriter's Open::kAppend); readers older than it skip it.
enum class Op : uint8_t {
  kHeader = 0x01,
  kChunk = 0x02,
  kIndex = 0x03,
  kFooter = 0x04,
  kSegment = 0x05
};
inline constexpr size_t kOpHeadBytes = 5;  // opcode and length
inline constexpr size_t kOpCrcBytes = 4;

// The schema this build's idl/foos.idl is: its SHA-256 (hex) and its text, both taken by CMake
// when the build is configured.
const std::string& build_idl_sha256();
const std::string& build_idl_text();

// --- the topic types -------------------------------------------------------------------------
// Any recorded topic type.
using Payload = std::variant<msg::TableState, msg::RodFeedback, msg::BallEstimate, msg::RodCommands,
                             msg::MotorCommand, msg::MatchState, msg::SimControl, msg::Diagnostics>;
// The name a type is registered under on the bus (its PubSubType's getName(), which is also
// what a recording's header gives per topic), e.g. "foos::msg::TableState".
template <class T>
const std::string& type_name();
const std::string& type_name_of(const Payload& payload);
// The serialized payload as DDS puts it on the wire (the 4-byte encapsulation, then CDR),
// made by the type's generated PubSubType. Replaces `cdr`.
template <class T>
void encode(const T& m, std::string& cdr);
void encode(const Payload& payload, std::string& cdr);
// False when the bytes do not deserialize as T.
template <class T>
bool decode(std::string_view cdr, T& m);
std::string& table_id_of(Payload& payload);
const std::string& table_id_of(const Payload& payload);

// --- the file's parts ------------------------------------------------------------------------
struct TopicInfo {
  std::string topic;  // "foos/table_state", "foos/home/rod_command", ...
  std::string type;   // type_name<T>(): "foos::msg::TableState", ...
};

struct Header {
  uint16_t format_version = kFormatVersion;
  std::string table_id;
  std::string table_config_yaml;          // the table file's text; empty: the default table
  uint64_t seed = 0;                      // mechanical-error seed the table model was built with
  double start_unix_s = 0;                // wall clock when recording started
  std::vector<std::string> command_line;  // the recorder's argv
  std::string idl_sha256;                 // of the writer's idl/foos.idl (build_idl_sha256())
  std::string idl_text;                   // and its text
  std::vector<TopicInfo> topics;          // a record names its topic by index in this list
};

// One DDS sample received.
struct Sample {
  double receive_unix_s = 0;       // wall clock at reception
  double receive_monotonic_s = 0;  // steady clock at reception, since the recording started
  std::string topic;
  std::string type;
  std::string cdr;  // as on the wire: see encode()
  // Who wrote it under DDS Security: the identity its writer authenticated as (certificate CN
  // and OU: foos/bus/identity.h); empty when unsecured, unknown or a version 1 file.
  std::string writer, writer_role;
};

// Empty when the sample's type is none this build knows; throws std::runtime_error naming the
// topic when its bytes do not deserialize as its type.
std::optional<Payload> decode(const Sample& sample);

// A chunk as the index (or a reader's scan) describes it.
struct ChunkInfo {
  uint64_t offset = 0;  // of its opcode byte in the file
  uint64_t bytes = 0;   // the whole op: opcode, length, body, CRC
  uint32_t records = 0;
  double first_monotonic_s = 0, last_monotonic_s = 0;  // of its first and last record
  std::vector<uint16_t> topics;                        // indices into Header::topics, ascending
  bool operator==(const ChunkInfo&) const = default;
};

// A writer's part of a file: the first is the header's writer's; each later one a restarted
// writer's, which appended after the last whole chunk of the one before.
struct SegmentInfo {
  uint64_t offset = 0;                    // of its segment op (0 for the first)
  double start_unix_s = 0;                // when its writer started
  double gap_s = 0;                       // wall time since the last sample before it
  uint64_t samples_before = 0;            // in the segments before it
  std::vector<std::string> command_line;  // its writer's argv
};

// --- writing ---------------------------------------------------------------------------------
// How a chunk's records are stored: as they are, or as one zlib stream (compress2, level 1).
enum class Compression : uint8_t { kNone = 0, kZlib = 1 };

struct WriterOptions {
  // Wall time between writes to the OS: a process killed with SIGKILL loses at most what it
  // received in the last interval (and its index: a reader then scans), since the kernel keeps
  // what was written. Each write ends with a whole chunk.
  std::chrono::milliseconds flush_interval{250};
  // A chunk is sealed when its records reach this many bytes (at most kMaxChunkBytes) or span
  // this much receive time, whichever first, or at a flush.
  size_t chunk_bytes = 256u << 10;
  double chunk_span_s = 0.25;
  Compression compression = Compression::kZlib;
};

// Appends samples to chunks and chunks to the file. Not thread-safe: one thread writes.
class RecordingWriter {
 public:
  // kCreate: a new file. kAppend: go on with a file whose writer was killed (no index): drop its
  // cut last op, keep every whole chunk, and start a new segment there (a restarted recorder);
  // a file that is missing or was closed is created anew.
  enum class Open { kCreate, kAppend };
  // Creates (truncates) the file and writes the magic and header at once, so even a recorder
  // killed right away leaves a readable file. Appending, the file's header must be of the same
  // table, seed and topics, and the file must read clean to its cut end. Throws
  // std::runtime_error naming the path.
  RecordingWriter(const std::string& path, const Header& header, WriterOptions options = {},
                  Open open = Open::kCreate);
  ~RecordingWriter();  // closes; an error there is lost, so call close() to see it
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Buffers one sample of header.topics[topic] (its cdr as encode() makes it); flushes when the
  // interval has passed or the buffer is large. Throws std::runtime_error (with the path) when
  // the OS refuses a write, std::invalid_argument for a topic index not in the header.
  // `writer`, `writer_role`: Sample's (kept only in a version 2 file).
  void write(size_t topic, double receive_monotonic_s, double receive_unix_s, std::string_view cdr,
             std::string_view writer = {}, std::string_view writer_role = {});
  // The same by the sample's topic name, which must be in the header with the same type.
  void write(const Sample& sample);
  // For the writer's idle moments: without it the last samples before a quiet spell would sit
  // in the buffer until the next one arrives.
  void flush_if_due();
  // Seals the open chunk and writes every sealed one.
  void flush();
  // Flushes, then writes the index and the footer, and closes.
  void close();

  uint64_t samples() const { return samples_; }
  uint64_t bytes() const { return bytes_; }  // in the file, magic, header and index included
  uint64_t chunks() const { return index_.size(); }
  const std::string& path() const { return path_; }
  // Appending to a killed writer's file: what it held, and where the new segment's receive
  // times go on from (the last sample's monotonic time plus the wall time since it), so that
  // the file's times stay in order and the gap shows. Nothing when the file was created.
  struct Appended {
    uint64_t samples = 0, chunks = 0;
    double last_unix_s = 0;
    double monotonic_offset_s = 0;  // add to this writer's own monotonic times
    double gap_s = 0;               // wall time since its last sample
  };
  const std::optional<Appended>& appended() const { return appended_; }

 private:
  void seal_chunk();
  void write_out();
  bool append_to_open_file(const Header& header);

  std::string path_;
  int fd_ = -1;
  WriterOptions options_;
  std::vector<TopicInfo> topics_;
  std::string out_;    // sealed ops not yet written
  std::string chunk_;  // the open chunk's records
  ChunkInfo open_;     // and what the index will say of it
  std::vector<bool> open_topics_;
  std::vector<std::pair<std::string, std::string>> open_writers_;  // the open chunk's, by index
  uint16_t version_ = kFormatVersion;  // the file's: an appended version 1 file stays one
  std::vector<ChunkInfo> index_;
  std::chrono::steady_clock::time_point last_flush_;
  uint64_t samples_ = 0;
  uint64_t bytes_ = 0;
  std::optional<Appended> appended_;
};

// --- reading ---------------------------------------------------------------------------------
// Iterates a recording's samples chunk by chunk, checking each chunk's CRC before using it. A
// file without its index and footer (its writer was killed) reads up to its last whole chunk:
// that is reported, not an error. A chunk that fails its CRC or does not parse ends the
// iteration as corrupt, with the chunk's offset.
class RecordingReader {
 public:
  enum class End { kNotYet, kClean, kTruncated, kCorrupt };

  // Strict: damage ends the read (corrupt). Salvage: damage is skipped: the reader looks for
  // the next whole op after it (its opcode, length and CRC-32 all fit) and goes on there, and
  // damage() lists what was skipped (`foos replay|render|recording info --salvage`).
  enum class Mode { kStrict, kSalvage };
  // Reads the magic and the header, and the index when the file has one; throws
  // std::runtime_error naming the path when the file cannot be opened, is a FOOSREC1
  // (protobuf) recording, is no recording at all (naming what it starts with), has a cut or
  // damaged header or a newer format version (a damaged header is not salvaged: without it no
  // record names its topic).
  explicit RecordingReader(const std::string& path, Mode mode = Mode::kStrict);
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  const Header& header() const { return header_; }
  // True when the recording was made from this build's idl/foos.idl.
  bool same_idl() const { return header_.idl_sha256 == build_idl_sha256(); }
  // The next sample; false at the end of the samples, whatever the end was (see end()).
  bool next(Sample& sample);

  End end() const { return end_; }
  bool truncated() const { return end_ == End::kTruncated; }
  bool corrupt() const { return end_ == End::kCorrupt; }
  // Empty, or what ended the file early and where, for a message to the user.
  const std::string& problem() const { return problem_; }
  uint64_t samples_read() const { return samples_read_; }
  // Where the last whole op that was read ends (a writer appending to a cut file goes on there).
  uint64_t read_until() const { return offset_; }
  // Salvage: each damage skipped, what it was and where the read went on (the file's size when
  // nothing whole came after it).
  struct Damage {
    std::string problem;
    uint64_t resumed_at = 0;
  };
  const std::vector<Damage>& damage() const { return damage_; }

  // The writer's index of chunks, read at open; empty when the file has none (not closed).
  bool has_index() const { return has_index_; }
  const std::vector<ChunkInfo>& index() const { return index_; }
  // The chunks next() went through so far (with has_index(), the same as the index).
  const std::vector<ChunkInfo>& chunks_read() const { return chunks_read_; }
  // The segments next() went through so far: one, and one more for every restarted writer.
  const std::vector<SegmentInfo>& segments() const { return segments_; }

 private:
  void stop(End end, const std::string& what);
  bool read_op(uint64_t at, Op& op, std::string& body, uint64_t& op_bytes, bool at_open);
  void read_index();
  bool enter_chunk(uint64_t at, uint64_t op_bytes);
  bool resync(uint64_t from);

  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
  Header header_;
  bool has_index_ = false;
  std::vector<ChunkInfo> index_;
  std::vector<ChunkInfo> chunks_read_;
  std::vector<SegmentInfo> segments_;
  Mode mode_ = Mode::kStrict;
  std::vector<Damage> damage_;
  uint64_t offset_ = 0;       // of the next op
  uint64_t data_end_ = 0;     // with has_index_: where the chunks end (the index's offset)
  std::string chunk_;         // the current chunk's body
  std::string inflated_;      // its records, when they are compressed
  std::string_view records_;  // its records, in chunk_ or inflated_
  std::vector<std::pair<std::string, std::string>> writers_;  // its writers (version 2)
  size_t cursor_ = 0;                                         // of the next record in records_
  uint32_t left_ = 0;                                         // records left in records_
  uint64_t chunk_at_ = 0;
  End end_ = End::kNotYet;
  std::string problem_;
  uint64_t samples_read_ = 0;
};

}  // namespace foos::recording
