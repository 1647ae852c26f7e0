// FOOSREC2 files (docs/spec.md section 6): ops framed with a length and a CRC32; the header,
// then chunks of records, then the chunk index and a fixed-size footer that the magic ends.
#include "foos/recording/recording.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace foos::recording {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the file is little-endian and written with memcpy");

std::string os_error(const std::string& path, const std::string& what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

std::string hex32(uint32_t v) {
  char s[11];
  std::snprintf(s, sizeof s, "0x%08x", v);
  return s;
}

// Sealed ops are written once this much is waiting, whatever the interval, to bound memory
// when samples arrive faster than the interval drains them.
constexpr size_t kMaxBuffer = 4u << 20;
// The footer's body: index offset, chunk count, record count (3 x u64).
constexpr uint32_t kFooterBody = 24;
constexpr uint64_t kFooterOp = kOpHeadBytes + kFooterBody + kOpCrcBytes;

// --- little-endian encoding ---------------------------------------------------------------

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void put_string(std::string& out, std::string_view s) {
  put<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out.append(s);
}

// Reads from a body; any read past its end throws Short, which the reader reports as a
// damaged op (its CRC matched, so the writer wrote it that way: a bug, or a foreign writer).
struct Short {};
struct In {
  std::string_view s;
  size_t at = 0;
  template <class T>
  T get() {
    if (s.size() - at < sizeof(T)) throw Short{};
    T v;
    std::memcpy(&v, s.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  std::string_view bytes(size_t n) {
    if (s.size() - at < n) throw Short{};
    const std::string_view v = s.substr(at, n);
    at += n;
    return v;
  }
  std::string string() { return std::string(bytes(get<uint32_t>())); }
  bool done() const { return at == s.size(); }
};

uint32_t crc_of(std::string_view op_without_crc) {
  return static_cast<uint32_t>(::crc32(0L, reinterpret_cast<const Bytef*>(op_without_crc.data()),
                                       static_cast<uInt>(op_without_crc.size())));
}

// Appends one whole op to `out`.
void put_op(std::string& out, Op op, std::string_view body) {
  const size_t start = out.size();
  put<uint8_t>(out, static_cast<uint8_t>(op));
  put<uint32_t>(out, static_cast<uint32_t>(body.size()));
  out.append(body);
  put<uint32_t>(out, crc_of(std::string_view(out).substr(start)));
}

std::string header_body(const Header& h) {
  std::string b;
  put<uint16_t>(b, h.format_version);
  put_string(b, h.table_id);
  put_string(b, h.table_config_yaml);
  put<uint64_t>(b, h.seed);
  put<double>(b, h.start_unix_s);
  put<uint32_t>(b, static_cast<uint32_t>(h.command_line.size()));
  for (const std::string& a : h.command_line) put_string(b, a);
  put_string(b, h.idl_sha256);
  put_string(b, h.idl_text);
  put<uint32_t>(b, static_cast<uint32_t>(h.topics.size()));
  for (const TopicInfo& t : h.topics) {
    put_string(b, t.topic);
    put_string(b, t.type);
  }
  return b;
}

Header parse_header(std::string_view body) {
  In in{body};
  Header h;
  h.format_version = in.get<uint16_t>();
  if (h.format_version > kFormatVersion) return h;  // the caller refuses it, naming the version
  h.table_id = in.string();
  h.table_config_yaml = in.string();
  h.seed = in.get<uint64_t>();
  h.start_unix_s = in.get<double>();
  for (uint32_t n = in.get<uint32_t>(), i = 0; i < n; ++i) h.command_line.push_back(in.string());
  h.idl_sha256 = in.string();
  h.idl_text = in.string();
  for (uint32_t n = in.get<uint32_t>(), i = 0; i < n; ++i) {
    TopicInfo t;
    t.topic = in.string();
    t.type = in.string();
    h.topics.push_back(std::move(t));
  }
  return h;
}

// A chunk's body: compression, record count, first and last receive times, its topics, (from
// version 2) its writers (count u16, then name and role strings each), the records' size as
// written; then the records, as they are or compressed.
void put_chunk_head(std::string& b, const ChunkInfo& c, Compression compression,
                    size_t records_bytes, uint16_t version,
                    const std::vector<std::pair<std::string, std::string>>& writers) {
  put<uint8_t>(b, static_cast<uint8_t>(compression));
  put<uint32_t>(b, c.records);
  put<double>(b, c.first_monotonic_s);
  put<double>(b, c.last_monotonic_s);
  put<uint16_t>(b, static_cast<uint16_t>(c.topics.size()));
  for (uint16_t t : c.topics) put<uint16_t>(b, t);
  if (version >= 2) {
    put<uint16_t>(b, static_cast<uint16_t>(writers.size()));
    for (const auto& [name, role] : writers) put_string(b, name), put_string(b, role);
  }
  put<uint32_t>(b, static_cast<uint32_t>(records_bytes));
}

// The index's entry for a chunk: offset and size, then what the chunk's head says.
void put_index_entry(std::string& b, const ChunkInfo& c) {
  put<uint64_t>(b, c.offset);
  put<uint64_t>(b, c.bytes);
  put<uint32_t>(b, c.records);
  put<double>(b, c.first_monotonic_s);
  put<double>(b, c.last_monotonic_s);
  put<uint16_t>(b, static_cast<uint16_t>(c.topics.size()));
  for (uint16_t t : c.topics) put<uint16_t>(b, t);
}

// A record: topic index (u16), (from version 2) its writer's index in the chunk's writers (u16,
// kNoWriter: unknown), receive monotonic and unix seconds (f64), CDR length (u32) and bytes.
constexpr uint16_t kNoWriter = 0xFFFF;
// At most this many writers a chunk (a chunk is sealed before a record of one more).
constexpr size_t kMaxChunkWriters = 1024;

}  // namespace

// --- RecordingWriter ------------------------------------------------------------------------

RecordingWriter::RecordingWriter(const std::string& path, const Header& header,
                                 WriterOptions options, Open open)
    : path_(path), options_(options), topics_(header.topics) {
  if (topics_.size() > 0xFFFF) throw std::invalid_argument(path + ": more topics than 65535");
  // A chunk's op then stays under kMaxOpBytes: under chunk_bytes, plus one record, plus its head.
  if (options_.chunk_bytes > kMaxChunkBytes)
    throw std::invalid_argument(path + ": chunks of " + std::to_string(options_.chunk_bytes) +
                                " bytes; at most " + std::to_string(kMaxChunkBytes));
  // Its folder is made if missing (as `foos up` users expect of an OUT they name).
  if (const auto dir = std::filesystem::path(path).parent_path(); !dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(path + ": cannot make its folder: " + ec.message());
  }
  open_topics_.assign(topics_.size(), false);
  last_flush_ = std::chrono::steady_clock::now();
  if (open == Open::kAppend && append_to_open_file(header)) return;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(os_error(path, "cannot create the recording"));
  version_ = header.format_version;
  out_.assign(kMagic, sizeof kMagic);
  put_op(out_, Op::kHeader, header_body(header));
  write_out();
}

// A killed writer's file: read it to its last whole chunk, cut what follows, and open a new
// segment there. False when there is no such file (missing, or closed by its writer).
bool RecordingWriter::append_to_open_file(const Header& header) {
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) return false;
  Appended a;
  uint64_t end = 0;
  {
    RecordingReader r(path_);  // throws for what is no recording, naming what it is
    if (r.has_index()) return false;
    const Header& h = r.header();
    bool same_topics = h.topics.size() == header.topics.size();
    for (size_t i = 0; same_topics && i < h.topics.size(); ++i)
      same_topics =
          h.topics[i].topic == header.topics[i].topic && h.topics[i].type == header.topics[i].type;
    version_ = h.format_version;  // an appended version 1 file stays one
    if (h.table_id != header.table_id || h.seed != header.seed || !same_topics)
      throw std::runtime_error(path_ + ": cannot append: it records table " + h.table_id +
                               ", seed " + std::to_string(h.seed) + ", " +
                               std::to_string(h.topics.size()) + " topics; this recorder table " +
                               header.table_id + ", seed " + std::to_string(header.seed) + ", " +
                               std::to_string(header.topics.size()) + " topics");
    Sample s;
    double last_monotonic_s = 0;
    while (r.next(s)) last_monotonic_s = s.receive_monotonic_s, a.last_unix_s = s.receive_unix_s;
    if (r.corrupt()) throw std::runtime_error("cannot append: " + r.problem());
    end = r.read_until();
    index_ = r.chunks_read();
    samples_ = r.samples_read();
    if (samples_ == 0) a.last_unix_s = h.start_unix_s;
    a.samples = samples_;
    a.chunks = index_.size();
    const double now_unix =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    a.gap_s = std::max(0.0, now_unix - a.last_unix_s);
    a.monotonic_offset_s = last_monotonic_s + a.gap_s;
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(os_error(path_, "cannot open the recording to append"));
  if (::ftruncate(fd_, static_cast<off_t>(end)) != 0 ||
      ::lseek(fd_, static_cast<off_t>(end), SEEK_SET) < 0)
    throw std::runtime_error(os_error(path_, "cannot cut the recording's torn end"));
  bytes_ = end;
  std::string body;
  put<double>(body, header.start_unix_s);
  put<double>(body, a.gap_s);
  put<uint64_t>(body, samples_);
  put<uint32_t>(body, static_cast<uint32_t>(header.command_line.size()));
  for (const std::string& arg : header.command_line) put_string(body, arg);
  put_op(out_, Op::kSegment, body);
  write_out();
  appended_ = a;
  return true;
}

RecordingWriter::~RecordingWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // Destructors must not throw; close() reports the same error to a caller who asks.
  }
}

void RecordingWriter::write(size_t topic, double receive_monotonic_s, double receive_unix_s,
                            std::string_view cdr, std::string_view writer,
                            std::string_view writer_role) {
  if (fd_ < 0) throw std::logic_error(path_ + ": write after close");
  if (topic >= topics_.size())
    throw std::invalid_argument(path_ + ": topic index " + std::to_string(topic) +
                                " is not in the header's " + std::to_string(topics_.size()));
  if (cdr.size() > kMaxRecordBytes)
    throw std::invalid_argument(path_ + ": a sample of " + topics_[topic].topic + " of " +
                                std::to_string(cdr.size()) + " bytes is over the limit");
  // A chunk spans at most chunk_span_s of receive time: sealed before a record beyond it.
  if (open_.records > 0 && receive_monotonic_s - open_.first_monotonic_s >= options_.chunk_span_s)
    seal_chunk();
  uint16_t writer_index = kNoWriter;
  if (version_ >= 2 && !writer.empty()) {
    const auto known = std::find_if(open_writers_.begin(), open_writers_.end(), [&](const auto& w) {
      return w.first == writer && w.second == writer_role;
    });
    if (known == open_writers_.end() && open_writers_.size() >= kMaxChunkWriters) seal_chunk();
    const auto it = std::find_if(open_writers_.begin(), open_writers_.end(), [&](const auto& w) {
      return w.first == writer && w.second == writer_role;
    });
    writer_index = static_cast<uint16_t>(it - open_writers_.begin());
    if (it == open_writers_.end()) open_writers_.emplace_back(writer, writer_role);
  }
  if (open_.records == 0) open_.first_monotonic_s = receive_monotonic_s;
  open_.last_monotonic_s = receive_monotonic_s;
  ++open_.records;
  open_topics_[topic] = true;
  put<uint16_t>(chunk_, static_cast<uint16_t>(topic));
  if (version_ >= 2) put<uint16_t>(chunk_, writer_index);
  put<double>(chunk_, receive_monotonic_s);
  put<double>(chunk_, receive_unix_s);
  put<uint32_t>(chunk_, static_cast<uint32_t>(cdr.size()));
  chunk_.append(cdr);
  ++samples_;
  if (chunk_.size() >= options_.chunk_bytes) seal_chunk();
  if (out_.size() >= kMaxBuffer)
    flush();
  else
    flush_if_due();
}

void RecordingWriter::write(const Sample& s) {
  for (size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].topic != s.topic) continue;
    if (topics_[i].type != s.type)
      throw std::invalid_argument(path_ + ": a sample of type " + s.type + " on " + s.topic +
                                  ", which the header gives type " + topics_[i].type);
    write(i, s.receive_monotonic_s, s.receive_unix_s, s.cdr, s.writer, s.writer_role);
    return;
  }
  throw std::invalid_argument(path_ + ": topic " + s.topic + " is not in the header");
}

void RecordingWriter::seal_chunk() {
  if (open_.records == 0) return;
  open_.topics.clear();
  for (size_t i = 0; i < open_topics_.size(); ++i)
    if (open_topics_[i]) open_.topics.push_back(static_cast<uint16_t>(i));
  std::string body;
  put_chunk_head(body, open_, options_.compression, chunk_.size(), version_, open_writers_);
  if (options_.compression == Compression::kZlib) {
    const size_t head = body.size();
    uLongf n = ::compressBound(static_cast<uLong>(chunk_.size()));
    body.resize(head + n);
    if (::compress2(reinterpret_cast<Bytef*>(body.data() + head), &n,
                    reinterpret_cast<const Bytef*>(chunk_.data()),
                    static_cast<uLong>(chunk_.size()), Z_BEST_SPEED) != Z_OK)
      throw std::runtime_error(path_ + ": zlib could not compress a chunk");
    body.resize(head + n);
  } else {
    body += chunk_;
  }
  open_.offset = bytes_ + out_.size();
  const size_t before = out_.size();
  put_op(out_, Op::kChunk, body);
  open_.bytes = out_.size() - before;
  index_.push_back(open_);
  open_ = ChunkInfo{};
  open_topics_.assign(topics_.size(), false);
  open_writers_.clear();
  chunk_.clear();
}

void RecordingWriter::flush_if_due() {
  if ((open_.records > 0 || !out_.empty()) &&
      std::chrono::steady_clock::now() - last_flush_ >= options_.flush_interval)
    flush();
}

void RecordingWriter::flush() {
  last_flush_ = std::chrono::steady_clock::now();
  if (fd_ < 0) return;
  seal_chunk();
  write_out();
}

void RecordingWriter::write_out() {
  size_t done = 0;
  while (done < out_.size()) {
    const ssize_t n = ::write(fd_, out_.data() + done, out_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      out_.erase(0, done);
      bytes_ += done;
      throw std::runtime_error(os_error(path_, "cannot write the recording"));
    }
    done += static_cast<size_t>(n);
  }
  bytes_ += done;
  out_.clear();
}

void RecordingWriter::close() {
  if (fd_ < 0) return;
  flush();
  // The index, then the footer that points at it, then the magic again: a reader finds the
  // footer at a fixed distance from the end.
  const uint64_t index_at = bytes_;
  std::string body;
  put<uint32_t>(body, static_cast<uint32_t>(index_.size()));
  for (const ChunkInfo& c : index_) put_index_entry(body, c);
  put_op(out_, Op::kIndex, body);
  body.clear();
  put<uint64_t>(body, index_at);
  put<uint64_t>(body, index_.size());
  put<uint64_t>(body, samples_);
  put_op(out_, Op::kFooter, body);
  out_.append(kMagic, sizeof kMagic);
  write_out();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw std::runtime_error(os_error(path_, "cannot close the recording"));
}

// --- RecordingReader ------------------------------------------------------------------------

namespace {

// What the first bytes are, for a refusal: quoted, with bytes that are not printable ASCII as
// \xNN.
std::string describe_start(const std::string& b) {
  if (b.empty()) return "it is empty";
  std::string s = "it starts with \"";
  for (unsigned char c : b) {
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      s += static_cast<char>(c);
    } else {
      char h[5];
      std::snprintf(h, sizeof h, "\\x%02x", c);
      s += h;
    }
  }
  return s + "\"";
}

bool read_at(int fd, uint64_t at, size_t n, std::string& out) {
  out.resize(n);
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd, out.data() + done, n - done, static_cast<off_t>(at + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    done += static_cast<size_t>(r);
  }
  return true;
}

const char* op_name(uint8_t op) {
  switch (static_cast<Op>(op)) {
    case Op::kHeader:
      return "header";
    case Op::kChunk:
      return "chunk";
    case Op::kIndex:
      return "index";
    case Op::kFooter:
      return "footer";
    case Op::kSegment:
      return "segment";
  }
  return "op";
}

}  // namespace

RecordingReader::RecordingReader(const std::string& path, Mode mode) : path_(path), mode_(mode) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(os_error(path, "cannot open the recording"));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw std::runtime_error(os_error(path, "cannot stat the recording"));
  size_ = static_cast<uint64_t>(st.st_size);
  std::string magic;
  read_at(fd_, 0, std::min<uint64_t>(size_, sizeof kMagic), magic);
  if (magic == std::string(kLegacyMagic, sizeof kLegacyMagic))
    throw std::runtime_error(path +
                             " is a FOOSREC1 (protobuf) recording; convert it with foos "
                             "recording convert " +
                             path + " NEW");
  if (magic != std::string(kMagic, sizeof kMagic))
    throw std::runtime_error(path + ": not a Foos recording: " + describe_start(magic) +
                             ", and a recording starts with FOOSREC2");
  Op op{};
  std::string body;
  uint64_t op_bytes = 0;
  if (!read_op(sizeof kMagic, op, body, op_bytes, true))
    throw std::runtime_error(path + ": the header is unreadable: " + problem_);
  if (op != Op::kHeader) throw std::runtime_error(path + ": the op at byte 8 is not the header");
  try {
    header_ = parse_header(body);
  } catch (const Short&) {
    throw std::runtime_error(path + ": the header at byte 8 is shorter than its fields");
  }
  if (header_.format_version > kFormatVersion)
    throw std::runtime_error(path + ": format version " + std::to_string(header_.format_version) +
                             " is newer than this build reads (" + std::to_string(kFormatVersion) +
                             ")");
  offset_ = sizeof kMagic + op_bytes;
  segments_.push_back({0, header_.start_unix_s, 0, 0, header_.command_line});
  read_index();
}

RecordingReader::~RecordingReader() {
  if (fd_ >= 0) ::close(fd_);
}

void RecordingReader::stop(End end, const std::string& what) {
  end_ = end;
  problem_ = path_ + ": " + what;
}

// One op at `at`, its CRC checked. False (with problem_ set, and at_open: without ending the
// iteration) when it is cut by the end of the file or damaged.
bool RecordingReader::read_op(uint64_t at, Op& op, std::string& body, uint64_t& op_bytes,
                              bool at_open) {
  const std::string where = " at byte " + std::to_string(at);
  auto fail = [&](End end, const std::string& what) {
    if (at_open)  // the caller reports it; nothing is "ignored" there
      problem_ = what.substr(
          0, what.rfind("; ignored") == std::string::npos ? what.size() : what.rfind("; ignored"));
    else
      stop(end, what);
    return false;
  };
  // A closed file (it has its index) cannot be cut: what looks cut there is damage.
  const End cut = has_index_ ? End::kCorrupt : End::kTruncated;
  std::string head;
  if (size_ - at < kOpHeadBytes || !read_at(fd_, at, kOpHeadBytes, head))
    return fail(cut, "the op" + where + " is cut inside its head (its writer was probably " +
                         "killed); ignored");
  const auto code = static_cast<uint8_t>(head[0]);
  uint32_t length = 0;
  std::memcpy(&length, head.data() + 1, 4);
  const std::string what = op_name(code) + where;
  if (length > kMaxOpBytes)
    return fail(End::kCorrupt, what + " claims " + std::to_string(length) +
                                   " bytes, more than any op; the rest of the file is unread");
  op_bytes = kOpHeadBytes + length + kOpCrcBytes;
  if (has_index_ && data_end_ - at < op_bytes)
    return fail(End::kCorrupt, what + " claims " + std::to_string(length) +
                                   " bytes, past the chunks' end at byte " +
                                   std::to_string(data_end_) +
                                   " (its length is damaged); the rest of the file is unread");
  if (size_ - at < op_bytes)
    return fail(cut, "the last " + what + " is cut (" + std::to_string(size_ - at) + " of " +
                         std::to_string(op_bytes) +
                         " bytes; its writer was probably killed); ignored");
  std::string whole;
  if (!read_at(fd_, at, op_bytes, whole))
    return fail(End::kCorrupt, what + ": " + std::strerror(errno));
  uint32_t stored = 0;
  std::memcpy(&stored, whole.data() + kOpHeadBytes + length, 4);
  const uint32_t computed = crc_of(std::string_view(whole).substr(0, kOpHeadBytes + length));
  if (stored != computed)
    return fail(End::kCorrupt, what + " is damaged: CRC32 " + hex32(computed) + ", stored " +
                                   hex32(stored) + "; the rest of the file is unread");
  op = static_cast<Op>(code);
  body.assign(whole, kOpHeadBytes, length);
  return true;
}

// The footer sits right before the closing magic and points at the index; either missing or
// damaged leaves has_index_ false, and next() scans (and reports damage where it meets it).
void RecordingReader::read_index() {
  if (size_ < offset_ + kFooterOp + sizeof kMagic) return;
  std::string tail;
  if (!read_at(fd_, size_ - sizeof kMagic, sizeof kMagic, tail) ||
      tail != std::string(kMagic, sizeof kMagic))
    return;
  const std::string saved = problem_;
  Op op{};
  std::string body;
  uint64_t op_bytes = 0;
  const uint64_t footer_at = size_ - sizeof kMagic - kFooterOp;
  if (!read_op(footer_at, op, body, op_bytes, true) || op != Op::kFooter ||
      body.size() != kFooterBody) {
    problem_ = saved;
    return;
  }
  In f{body};
  const auto index_at = f.get<uint64_t>();
  if (index_at < offset_ || index_at >= footer_at || !read_op(index_at, op, body, op_bytes, true) ||
      op != Op::kIndex || index_at + op_bytes != footer_at) {
    problem_ = saved;
    return;
  }
  try {
    In in{body};
    std::vector<ChunkInfo> index(in.get<uint32_t>());
    for (ChunkInfo& c : index) {
      c.offset = in.get<uint64_t>();
      c.bytes = in.get<uint64_t>();
      c.records = in.get<uint32_t>();
      c.first_monotonic_s = in.get<double>();
      c.last_monotonic_s = in.get<double>();
      c.topics.resize(in.get<uint16_t>());
      for (uint16_t& t : c.topics) t = in.get<uint16_t>();
    }
    if (!in.done()) throw Short{};
    index_ = std::move(index);
    has_index_ = true;
    data_end_ = index_at;
  } catch (const Short&) {
    problem_ = saved;
  }
}

bool RecordingReader::enter_chunk(uint64_t at, uint64_t op_bytes) {
  try {
    In in{chunk_};
    const auto compression = in.get<uint8_t>();
    if (compression != static_cast<uint8_t>(Compression::kNone) &&
        compression != static_cast<uint8_t>(Compression::kZlib)) {
      stop(End::kCorrupt, "chunk at byte " + std::to_string(at) + " has compression " +
                              std::to_string(compression) +
                              ", which this build does not know; the rest of the file is unread");
      return false;
    }
    ChunkInfo c;
    c.offset = at;
    c.bytes = op_bytes;
    c.records = in.get<uint32_t>();
    c.first_monotonic_s = in.get<double>();
    c.last_monotonic_s = in.get<double>();
    c.topics.resize(in.get<uint16_t>());
    for (uint16_t& t : c.topics) t = in.get<uint16_t>();
    writers_.clear();
    if (header_.format_version >= 2) {
      writers_.resize(in.get<uint16_t>());
      for (auto& [name, role] : writers_) name = in.string(), role = in.string();
    }
    const auto records_bytes = in.get<uint32_t>();
    const std::string_view stored = std::string_view(chunk_).substr(in.at);
    if (compression == static_cast<uint8_t>(Compression::kNone)) {
      records_ = stored;
    } else {
      // Its CRC matched, so a failure here is the writer's (or a foreign one's) doing. The
      // records of a chunk are under kMaxOpBytes, and nothing larger is allocated for them.
      uLongf n = records_bytes;
      if (records_bytes <= kMaxOpBytes) inflated_.resize(records_bytes);
      if (records_bytes > kMaxOpBytes ||
          ::uncompress(reinterpret_cast<Bytef*>(inflated_.data()), &n,
                       reinterpret_cast<const Bytef*>(stored.data()),
                       static_cast<uLong>(stored.size())) != Z_OK ||
          n != records_bytes) {
        stop(End::kCorrupt, "chunk at byte " + std::to_string(at) +
                                ": its records do not inflate to the " +
                                std::to_string(records_bytes) +
                                " bytes it claims; the rest of the file is unread");
        return false;
      }
      records_ = inflated_;
    }
    if (records_.size() != records_bytes) throw Short{};
    cursor_ = 0;
    left_ = c.records;
    chunk_at_ = at;
    chunks_read_.push_back(std::move(c));
    return true;
  } catch (const Short&) {
    stop(End::kCorrupt, "chunk at byte " + std::to_string(at) +
                            " is shorter than its head; the rest of the file is unread");
    return false;
  }
}

// Salvage, after a damage that ended the read: the first whole op at or after `from` (opcode
// known, length within the limit and the file, CRC-32 matching); the read goes on there. The
// CRC makes a false find about a 1 in 4 billion chance per place tried. False in strict mode, or
// when a cut at the file's end is all there is (the end stays as it was).
bool RecordingReader::resync(uint64_t from) {
  if (mode_ != Mode::kSalvage || end_ == End::kNotYet) return false;
  const End was = end_;
  const uint64_t limit = has_index_ ? data_end_ : size_;
  std::string rest;
  if (from < limit && !read_at(fd_, from, limit - from, rest)) rest.clear();
  const std::string problem = problem_;
  for (size_t p = 0; p + kOpHeadBytes + kOpCrcBytes <= rest.size(); ++p) {
    const auto code = static_cast<uint8_t>(rest[p]);
    if (code < static_cast<uint8_t>(Op::kChunk) || code > static_cast<uint8_t>(Op::kSegment))
      continue;
    uint32_t length = 0;
    std::memcpy(&length, rest.data() + p + 1, 4);
    if (length > kMaxOpBytes || rest.size() - p < kOpHeadBytes + length + kOpCrcBytes) continue;
    uint32_t stored = 0;
    std::memcpy(&stored, rest.data() + p + kOpHeadBytes + length, 4);
    if (crc_of(std::string_view(rest).substr(p, kOpHeadBytes + length)) != stored) continue;
    damage_.push_back({problem, from + p});
    offset_ = from + p;
    end_ = End::kNotYet;
    problem_.clear();
    left_ = 0;
    cursor_ = 0;
    records_ = {};
    return true;
  }
  // A cut end (a killed writer's last op) with nothing whole after it is no damage: the end
  // stays as it was. Else the read ends there, the damage listed.
  if (was == End::kTruncated) return false;
  damage_.push_back({problem, limit});
  if (has_index_) {
    end_ = End::kClean;
    problem_.clear();
  } else {
    stop(End::kTruncated, "nothing whole after the damage at byte " + std::to_string(from));
  }
  return false;
}

bool RecordingReader::next(Sample& s) {
  while (end_ == End::kNotYet) {
    if (left_ > 0) {
      In in{records_, cursor_};
      try {
        const auto topic = in.get<uint16_t>();
        if (topic >= header_.topics.size()) throw Short{};
        const uint16_t writer = header_.format_version >= 2 ? in.get<uint16_t>() : kNoWriter;
        if (writer != kNoWriter && writer >= writers_.size()) throw Short{};
        if (writer == kNoWriter) {
          s.writer.clear(), s.writer_role.clear();
        } else {
          s.writer = writers_[writer].first, s.writer_role = writers_[writer].second;
        }
        s.receive_monotonic_s = in.get<double>();
        s.receive_unix_s = in.get<double>();
        const std::string_view cdr = in.bytes(in.get<uint32_t>());
        s.topic = header_.topics[topic].topic;
        s.type = header_.topics[topic].type;
        s.cdr.assign(cdr);
      } catch (const Short&) {
        stop(End::kCorrupt, "chunk at byte " + std::to_string(chunk_at_) + ": record " +
                                std::to_string(chunks_read_.back().records - left_) +
                                " runs past the chunk or names no topic of the header or no "
                                "writer of the chunk; the rest of the file is unread");
        if (resync(offset_)) continue;  // salvage: the next op after this chunk
        return false;
      }
      cursor_ = in.at;
      --left_;
      ++samples_read_;
      return true;
    }
    if (cursor_ != records_.size()) {
      stop(End::kCorrupt, "chunk at byte " + std::to_string(chunk_at_) +
                              " has bytes after its last record; the rest of the file is unread");
      if (resync(offset_)) continue;
      return false;
    }
    cursor_ = 0;
    records_ = {};
    if (offset_ == size_ || (has_index_ && offset_ == data_end_)) {
      if (has_index_) {
        end_ = End::kClean;
      } else {
        stop(End::kTruncated, "ends after " + std::to_string(chunks_read_.size()) +
                                  " chunks without its index (its writer did not close it, "
                                  "probably killed); every whole chunk was read");
      }
      return false;
    }
    Op op{};
    uint64_t op_bytes = 0;
    const uint64_t at = offset_;
    if (!read_op(at, op, chunk_, op_bytes, false)) {
      // Salvage: a damaged op (or a length that makes it look cut) is searched past.
      if (resync(at + 1)) continue;
      return false;
    }
    offset_ += op_bytes;
    if (op == Op::kChunk) {
      if (!enter_chunk(at, op_bytes)) {
        if (resync(offset_)) continue;
        return false;
      }
    } else if (op == Op::kIndex || op == Op::kFooter) {
      // Without has_index_ the footer was unreadable; the index and footer themselves passed
      // their CRC, so a damaged end of the file shows only as a missing index.
      if (op == Op::kFooter) {
        stop(End::kTruncated, "its index or footer does not read; every chunk before byte " +
                                  std::to_string(at) + " was read");
        return false;
      }
    } else if (op == Op::kSegment) {
      try {
        In in{chunk_};
        SegmentInfo seg;
        seg.offset = at;
        seg.start_unix_s = in.get<double>();
        seg.gap_s = in.get<double>();
        seg.samples_before = in.get<uint64_t>();
        for (uint32_t n = in.get<uint32_t>(), i = 0; i < n; ++i)
          seg.command_line.push_back(in.string());
        segments_.push_back(std::move(seg));
      } catch (const Short&) {
        stop(End::kCorrupt, "segment at byte " + std::to_string(at) +
                                " is shorter than its fields; the rest of the file is unread");
        if (resync(offset_)) continue;
        return false;
      }
    } else if (op == Op::kHeader) {
      stop(End::kCorrupt,
           "a second header at byte " + std::to_string(at) + "; the rest of the file is unread");
      if (resync(offset_)) continue;
      return false;
    }
    // Another opcode: a later format's addition that this build skips.
  }
  return false;
}

}  // namespace foos::recording
