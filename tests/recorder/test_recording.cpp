// The FOOSREC2 recording file on its own: samples keep their wire bytes bit for bit, chunks and
// the index say where every sample is, a cut file reads up to its last whole chunk, a damaged
// byte is caught by its chunk's CRC with the chunk's offset, other files are refused naming
// what they are, and the write buffer reaches the OS in time.
#include <foosPubSubTypes.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <thread>

#include "foos/recording/recording.h"
#include "samples.h"

using namespace foos;
using namespace foos::recording::test;
namespace fs = std::filesystem;
using recording::RecordingReader;
using recording::RecordingWriter;

namespace {

// One directory per test process, removed when it ends.
struct TempDir {
  fs::path path = fs::temp_directory_path() / ("foos_test_recording_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

fs::path temp_file(const std::string& name) {
  static TempDir dir;
  return dir.path / name;
}

void write_all(const fs::path& path, const std::vector<Expected>& samples,
               recording::WriterOptions options = {}) {
  RecordingWriter w(path.string(), test_header(), options);
  for (const Expected& e : samples) w.write(to_sample(e));
  w.close();
  EXPECT_EQ(w.samples(), samples.size());
  EXPECT_EQ(w.bytes(), fs::file_size(path));
}

std::vector<recording::Sample> read_all(RecordingReader& r) {
  std::vector<recording::Sample> out;
  recording::Sample s;
  while (r.next(s)) out.push_back(s);
  return out;
}

// Small chunks, so that a few hundred samples make many.
recording::WriterOptions small_chunks() {
  recording::WriterOptions o;
  o.chunk_bytes = 4096;
  o.chunk_span_s = 0.05;
  return o;
}

std::vector<recording::ChunkInfo> index_of(const fs::path& path) {
  RecordingReader r(path.string());
  EXPECT_TRUE(r.has_index());
  return r.index();
}

void flip_byte(const fs::path& path, uint64_t at) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(at));
  const char c = static_cast<char>(f.get());
  f.seekp(static_cast<std::streamoff>(at));
  f.put(static_cast<char>(c ^ 0x10));
}

std::string first_bytes(const fs::path& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(in.gcount()));
  return s;
}

std::string last_bytes(const fs::path& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(-static_cast<std::streamoff>(n), std::ios::end);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  return s;
}

uint64_t records_before(const std::vector<recording::ChunkInfo>& index, size_t chunk) {
  uint64_t n = 0;
  for (size_t k = 0; k < chunk; ++k) n += index[k].records;
  return n;
}

}  // namespace

// Every topic type, every field: the stored bytes are the bytes written (bit for bit), they
// decode to what went in (tolerance: none; doubles are stored as their 64 bits), and encoding
// the decoded sample gives the same bytes again.
// Both ways of storing a chunk: as it is and compressed.
class RecordingCompression : public ::testing::TestWithParam<recording::Compression> {};
INSTANTIATE_TEST_SUITE_P(Recording, RecordingCompression,
                         ::testing::Values(recording::Compression::kNone,
                                           recording::Compression::kZlib),
                         [](const auto& p) {
                           return p.param == recording::Compression::kNone ? "none" : "zlib";
                         });

TEST_P(RecordingCompression, EverySampleTypeRoundTripsBitForBit) {
  const fs::path path = temp_file("round_trip.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(40);
  recording::WriterOptions o;
  o.compression = GetParam();
  write_all(path, expected, o);

  RecordingReader r(path.string());
  const std::vector<recording::Sample> got = read_all(r);
  EXPECT_EQ(r.end(), RecordingReader::End::kClean);
  EXPECT_TRUE(r.problem().empty()) << r.problem();
  ASSERT_EQ(got.size(), expected.size());
  std::set<size_t> kinds;
  for (size_t k = 0; k < got.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k) + " on " + expected[k].topic);
    const recording::Sample written = to_sample(expected[k]);
    EXPECT_EQ(got[k].topic, expected[k].topic);
    EXPECT_EQ(got[k].type, recording::type_name_of(expected[k].payload));
    EXPECT_EQ(got[k].receive_unix_s, expected[k].unix_s);
    EXPECT_EQ(got[k].receive_monotonic_s, expected[k].monotonic_s);
    EXPECT_EQ(got[k].cdr, written.cdr);
    const std::optional<recording::Payload> p = recording::decode(got[k]);
    ASSERT_TRUE(p.has_value());
    ASSERT_EQ(p->index(), expected[k].payload.index());
    EXPECT_TRUE(*p == expected[k].payload);
    std::string again;
    recording::encode(*p, again);
    EXPECT_EQ(again, got[k].cdr);
    kinds.insert(p->index());
  }
  EXPECT_EQ(kinds.size(), std::variant_size_v<recording::Payload>);
}

// The stored bytes are what a DataWriter sends: the type's PubSubType's serialized payload, a
// little-endian CDR encapsulation (00 01 00 00) then the CDR body.
TEST(Recording, BytesAreThePubSubTypesSerializedPayload) {
  msg::TableState m = table_state(3);
  std::string cdr;
  recording::encode(m, cdr);
  msg::TableStatePubSubType support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(support.getSerializedSizeProvider(&m)());
  std::memset(payload.data, 0, payload.max_size);
  ASSERT_TRUE(support.serialize(&m, &payload));
  EXPECT_EQ(cdr, std::string(reinterpret_cast<const char*>(payload.data), payload.length));
  ASSERT_GE(cdr.size(), 4u);
  EXPECT_EQ(cdr.substr(0, 4), std::string("\x00\x01\x00\x00", 4));
  EXPECT_EQ(recording::type_name<msg::TableState>(), "foos::msg::TableState");
  // Bytes of another type, or cut, do not decode as this one.
  msg::TableState out;
  EXPECT_FALSE(recording::decode(std::string_view(cdr).substr(0, cdr.size() / 2), out));
  EXPECT_FALSE(recording::decode(std::string_view(cdr).substr(0, 2), out));
}

// What the wire carries is what is recorded: fastcdr writes a string up to its first NUL (it
// serializes c_str()), so a reader on the bus gets a string cut there, and so does a recording.
TEST(Recording, StringsEndAtTheirFirstNulAsOnTheWire) {
  msg::MatchState m = match(1);
  m.state_blob(std::string("before\0after", 12));
  std::string cdr;
  recording::encode(m, cdr);
  msg::MatchState out;
  ASSERT_TRUE(recording::decode(cdr, out));
  EXPECT_EQ(out.state_blob(), "before");
}

// Non-finite values and signed zero survive: a recording is evidence of what was sent.
TEST(Recording, SpecialDoublesKeepTheirBits) {
  msg::BallEstimate in = ball(0);
  in.x_m(std::numeric_limits<double>::quiet_NaN());
  in.y_m(-0.0);
  in.vx_mps(std::numeric_limits<double>::infinity());
  in.vy_mps(-std::numeric_limits<double>::infinity());
  in.covariance()[0] = std::numeric_limits<double>::denorm_min();
  std::string cdr;
  recording::encode(in, cdr);
  msg::BallEstimate out;
  ASSERT_TRUE(recording::decode(cdr, out));
  EXPECT_EQ(std::bit_cast<uint64_t>(out.x_m()), std::bit_cast<uint64_t>(in.x_m()));
  EXPECT_EQ(std::bit_cast<uint64_t>(out.y_m()), std::bit_cast<uint64_t>(-0.0));
  EXPECT_EQ(out.vx_mps(), in.vx_mps());
  EXPECT_EQ(out.vy_mps(), in.vy_mps());
  EXPECT_EQ(out.covariance()[0], std::numeric_limits<double>::denorm_min());
}

TEST(Recording, HeaderRoundTrips) {
  const fs::path path = temp_file("header.foosrec");
  { RecordingWriter w(path.string(), test_header()); }
  RecordingReader r(path.string());
  const recording::Header& h = r.header();
  const recording::Header want = test_header();
  EXPECT_EQ(h.format_version, recording::kFormatVersion);
  EXPECT_EQ(h.table_id, "table-7");
  EXPECT_EQ(h.table_config_yaml, "table:\n  field:\n    length_m: 1.1\n");
  EXPECT_EQ(h.start_unix_s, 1.7e9 + 0.125);
  EXPECT_EQ(h.command_line, want.command_line);
  EXPECT_EQ(h.seed, 42u);
  EXPECT_EQ(h.idl_sha256.size(), 64u);
  EXPECT_TRUE(r.same_idl());
  EXPECT_NE(h.idl_text.find("struct TableState"), std::string::npos);
  ASSERT_EQ(h.topics.size(), 9u);
  EXPECT_EQ(h.topics[1].topic, "foos/rod_feedback");
  EXPECT_EQ(h.topics[1].type, "foos::msg::RodFeedback");
  EXPECT_EQ(h.topics[4].topic, "foos/away/rod_command");
  EXPECT_EQ(h.topics[4].type, "foos::msg::RodCommands");
  recording::Sample s;
  EXPECT_FALSE(r.next(s));  // a header alone is a whole, empty recording
  EXPECT_EQ(r.end(), RecordingReader::End::kClean);
  EXPECT_TRUE(r.has_index());
  EXPECT_TRUE(r.index().empty());
  // The magic starts the file, and ends it once the writer closed it.
  EXPECT_EQ(first_bytes(path, 8), "FOOSREC2");
  EXPECT_EQ(last_bytes(path, 8), "FOOSREC2");
}

// Chunks are sealed by size and by receive time, follow each other from the header on, and the
// index at the end says what each one holds; a reader going through them finds the same.
TEST_P(RecordingCompression, ChunksAndTheIndexDescribeEverySample) {
  const fs::path path = temp_file("chunks.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(200);  // 1 s of 5 ms steps
  recording::WriterOptions o = small_chunks();
  o.compression = GetParam();
  write_all(path, expected, o);

  RecordingReader r(path.string());
  ASSERT_TRUE(r.has_index());
  const std::vector<recording::ChunkInfo> index = r.index();
  const std::vector<recording::Sample> got = read_all(r);
  ASSERT_EQ(r.end(), RecordingReader::End::kClean) << r.problem();
  ASSERT_EQ(got.size(), expected.size());
  EXPECT_EQ(r.chunks_read(), index);
  // 1 s of samples in chunks of at most 0.05 s: at least 20.
  ASSERT_GE(index.size(), 20u);

  // The first chunk right after the magic and the header op, each next one right after it.
  const std::string header_op = first_bytes(path, 8 + 5);
  uint32_t header_length = 0;
  std::memcpy(&header_length, header_op.data() + 9, 4);
  EXPECT_EQ(header_op[8], static_cast<char>(recording::Op::kHeader));
  EXPECT_EQ(index[0].offset, 8u + 5u + header_length + 4u);
  size_t k = 0;
  for (size_t c = 0; c < index.size(); ++c) {
    SCOPED_TRACE("chunk " + std::to_string(c));
    if (c > 0) {
      EXPECT_EQ(index[c].offset, index[c - 1].offset + index[c - 1].bytes);
    }
    ASSERT_GT(index[c].records, 0u);
    std::set<uint16_t> topics;
    const size_t first = k;
    for (uint32_t n = 0; n < index[c].records; ++n, ++k) {
      for (uint16_t t = 0; t < r.header().topics.size(); ++t)
        if (r.header().topics[t].topic == got[k].topic) topics.insert(t);
    }
    EXPECT_EQ(index[c].first_monotonic_s, got[first].receive_monotonic_s);
    EXPECT_EQ(index[c].last_monotonic_s, got[k - 1].receive_monotonic_s);
    EXPECT_EQ(std::vector<uint16_t>(topics.begin(), topics.end()), index[c].topics);
    EXPECT_LT(index[c].last_monotonic_s - index[c].first_monotonic_s, o.chunk_span_s);
    // Sealed once over chunk_bytes: by at most one record (a table_state here is under 1 kB).
    EXPECT_LT(index[c].bytes, o.chunk_bytes + 1024u);
  }
  EXPECT_EQ(k, got.size());
  // After the last chunk: the index op, the footer op and the closing magic.
  EXPECT_EQ(first_bytes(path, index.back().offset + index.back().bytes + 1).back(),
            static_cast<char>(recording::Op::kIndex));
}

// Compressed chunks hold the same samples in fewer bytes. These samples are less alike than a
// match's (every field differs per sample); the test asks only for less.
TEST(Recording, CompressedChunksAreSmaller) {
  const fs::path none = temp_file("none.foosrec"), zlib = temp_file("zlib.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(200);
  recording::WriterOptions o;
  o.compression = recording::Compression::kNone;
  write_all(none, expected, o);
  o.compression = recording::Compression::kZlib;
  write_all(zlib, expected, o);
  EXPECT_LT(fs::file_size(zlib), fs::file_size(none));
}

// A writer killed inside a chunk: the file has no index, and reads by scanning up to the last
// whole chunk, saying where the cut one starts.
TEST(Recording, FileCutInsideAChunkReadsUpToTheLastWholeChunk) {
  const fs::path path = temp_file("cut_chunk.foosrec");
  write_all(path, samples_of_every_type(200), small_chunks());
  const std::vector<recording::ChunkInfo> index = index_of(path);
  ASSERT_GE(index.size(), 10u);
  const size_t cut_chunk = 7;
  fs::resize_file(path, index[cut_chunk].offset + index[cut_chunk].bytes / 2);

  RecordingReader r(path.string());
  EXPECT_FALSE(r.has_index());
  const std::vector<recording::Sample> got = read_all(r);
  EXPECT_EQ(got.size(), records_before(index, cut_chunk));
  EXPECT_TRUE(r.truncated());
  EXPECT_EQ(r.chunks_read().size(), cut_chunk);
  for (size_t c = 0; c < cut_chunk; ++c) EXPECT_EQ(r.chunks_read()[c], index[c]);
  EXPECT_NE(r.problem().find("cut"), std::string::npos) << r.problem();
  EXPECT_NE(r.problem().find("byte " + std::to_string(index[cut_chunk].offset)), std::string::npos)
      << r.problem();

  // Cut inside the op's 5-byte head, and right between two chunks: the same samples.
  fs::resize_file(path, index[cut_chunk].offset + 3);
  RecordingReader r2(path.string());
  EXPECT_EQ(read_all(r2).size(), records_before(index, cut_chunk));
  EXPECT_TRUE(r2.truncated()) << r2.problem();
  fs::resize_file(path, index[cut_chunk].offset);
  RecordingReader r3(path.string());
  EXPECT_EQ(read_all(r3).size(), records_before(index, cut_chunk));
  EXPECT_TRUE(r3.truncated());
  EXPECT_NE(r3.problem().find("without its index"), std::string::npos) << r3.problem();
}

// The real thing: a process writing samples is killed with SIGKILL after a flush, with more
// samples in its open chunk. The file holds exactly what was flushed.
TEST(Recording, WriterKilledWithSigkillLeavesTheFlushedChunks) {
  const fs::path path = temp_file("sigkill.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(100);
  const size_t flushed = 500;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    recording::WriterOptions o = small_chunks();
    o.flush_interval = std::chrono::hours(1);  // only the explicit flush below
    RecordingWriter w(path.string(), test_header(), o);
    for (size_t k = 0; k < flushed; ++k) w.write(to_sample(expected[k]));
    w.flush();
    for (size_t k = flushed; k < expected.size(); ++k) w.write(to_sample(expected[k]));
    ::kill(::getpid(), SIGKILL);
    ::_exit(3);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);

  RecordingReader r(path.string());
  EXPECT_FALSE(r.has_index());
  const std::vector<recording::Sample> got = read_all(r);
  EXPECT_TRUE(r.truncated()) << r.problem();
  // The chunks sealed by size after the flush were not written either: kMaxBuffer is 4 MiB.
  ASSERT_EQ(got.size(), flushed);
  for (size_t k = 0; k < flushed; ++k) ASSERT_EQ(got[k].cdr, to_sample(expected[k]).cdr);
}

// A flipped byte inside a chunk fails its CRC: the reader stops there as corrupt, names the
// chunk's offset, and has given every sample of the chunks before it.
TEST(Recording, FlippedByteIsCaughtByTheChunksCrcWithItsOffset) {
  const fs::path path = temp_file("flipped.foosrec");
  write_all(path, samples_of_every_type(200), small_chunks());
  const std::vector<recording::ChunkInfo> index = index_of(path);
  const size_t bad = 5;
  flip_byte(path, index[bad].offset + index[bad].bytes / 2);

  RecordingReader r(path.string());
  EXPECT_TRUE(r.has_index());  // the index itself is intact
  const std::vector<recording::Sample> got = read_all(r);
  EXPECT_EQ(got.size(), records_before(index, bad));
  EXPECT_TRUE(r.corrupt());
  EXPECT_NE(r.problem().find("CRC32"), std::string::npos) << r.problem();
  EXPECT_NE(r.problem().find("chunk at byte " + std::to_string(index[bad].offset)),
            std::string::npos)
      << r.problem();
  EXPECT_NE(r.problem().find(path.string()), std::string::npos) << r.problem();
}

// A flipped length in a closed file cannot pass for a cut: the index says the file was whole.
TEST(Recording, DamagedLengthInAClosedFileIsCorruptNotCut) {
  const fs::path path = temp_file("flipped_length.foosrec");
  write_all(path, samples_of_every_type(200), small_chunks());
  const std::vector<recording::ChunkInfo> index = index_of(path);
  flip_byte(path, index[3].offset + 3);  // the length's third byte: +1 MiB
  RecordingReader r(path.string());
  EXPECT_EQ(read_all(r).size(), records_before(index, 3));
  EXPECT_TRUE(r.corrupt()) << r.problem();
  EXPECT_NE(r.problem().find("chunk at byte " + std::to_string(index[3].offset) + " claims"),
            std::string::npos)
      << r.problem();
  EXPECT_NE(r.problem().find("its length is damaged"), std::string::npos) << r.problem();
}

// Damage in the header is refused at open; in the index, the chunks still read by scanning and
// the damage is reported where the scan meets it.
TEST(Recording, DamagedHeaderIsRefusedAndDamagedIndexIsReported) {
  const fs::path path = temp_file("flipped_header.foosrec");
  write_all(path, samples_of_every_type(20), small_chunks());
  const std::vector<recording::ChunkInfo> index = index_of(path);
  flip_byte(path, 20);
  try {
    RecordingReader r(path.string());
    FAIL() << "a damaged header was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("header"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CRC32"), std::string::npos) << e.what();
  }
  flip_byte(path, 20);  // back
  const uint64_t index_at = index.back().offset + index.back().bytes;
  flip_byte(path, index_at + 7);
  RecordingReader r(path.string());
  EXPECT_FALSE(r.has_index());
  EXPECT_EQ(read_all(r).size(), 160u);
  EXPECT_TRUE(r.corrupt());
  EXPECT_NE(r.problem().find("index at byte " + std::to_string(index_at)), std::string::npos)
      << r.problem();
}

TEST(Recording, NotARecordingIsRefusedNamingWhatItStartsWith) {
  const fs::path path = temp_file("not_a_recording.txt");
  std::ofstream(path) << "table:\n  field: {}\n";
  try {
    RecordingReader r(path.string());
    FAIL() << "a YAML file was read as a recording";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("not a Foos recording"), std::string::npos) << what;
    EXPECT_NE(what.find("\"table:\\x0a "), std::string::npos) << what;
    EXPECT_NE(what.find("FOOSREC2"), std::string::npos) << what;
  }
  std::ofstream(path, std::ios::trunc).close();
  try {
    RecordingReader r(path.string());
    FAIL() << "an empty file was read as a recording";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::trunc) << "FOOSREC2";
  EXPECT_THROW(RecordingReader{path.string()}, std::runtime_error);  // no header
  EXPECT_THROW(RecordingReader{temp_file("missing.foosrec").string()}, std::runtime_error);
}

// The protobuf format is refused with what it is and what to do.
TEST(Recording, OldFormatIsRefusedNamingTheConverter) {
  const fs::path path = temp_file("old.rec");
  std::ofstream(path, std::ios::binary) << "FOOSREC1" << std::string("\x10\x08\x01", 3);
  try {
    RecordingReader r(path.string());
    FAIL() << "a FOOSREC1 file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path.string() +
                                         " is a FOOSREC1 (protobuf) recording; convert it with "
                                         "foos recording convert " +
                                         path.string() + " NEW");
  }
}

TEST(Recording, NewerFormatVersionIsRefused) {
  const fs::path path = temp_file("newer.foosrec");
  recording::Header h = test_header();
  h.format_version = recording::kFormatVersion + 1;
  { RecordingWriter w(path.string(), h); }
  try {
    RecordingReader r(path.string());
    FAIL() << "a newer format was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format version " +
                                         std::to_string(recording::kFormatVersion + 1)),
              std::string::npos)
        << e.what();
  }
}

// Version 2: every record names the identity its writer authenticated as (or none), kept per
// chunk, across chunks; a version 1 file (no writers) reads as before.
TEST(Recording, EachRecordKeepsItsWritersIdentity) {
  const std::vector<Expected> expected = samples_of_every_type(30);
  for (uint16_t version : {uint16_t{1}, recording::kFormatVersion}) {
    const fs::path path = temp_file("writers-" + std::to_string(version) + ".foosrec");
    recording::Header h = test_header();
    h.format_version = version;
    {
      RecordingWriter w(path.string(), h, small_chunks());
      for (size_t i = 0; i < expected.size(); ++i) {
        recording::Sample s = to_sample(expected[i]);
        if (i % 3 == 1) s.writer = "foos-sim", s.writer_role = "table";
        if (i % 3 == 2) s.writer = "foos-control.home", s.writer_role = "control";
        w.write(s);
      }
    }
    RecordingReader r(path.string());
    EXPECT_EQ(r.header().format_version, version);
    const std::vector<recording::Sample> got = read_all(r);
    ASSERT_EQ(got.size(), expected.size());
    EXPECT_GT(r.chunks_read().size(), 2u);
    for (size_t i = 0; i < got.size(); ++i) {
      const bool kept = version >= 2 && i % 3 != 0;
      EXPECT_EQ(got[i].writer, kept ? (i % 3 == 1 ? "foos-sim" : "foos-control.home") : "") << i;
      EXPECT_EQ(got[i].writer_role, kept ? (i % 3 == 1 ? "table" : "control") : "") << i;
      EXPECT_EQ(got[i].cdr, to_sample(expected[i]).cdr) << i;
    }
  }
}

TEST(Recording, WriterRefusesTopicsNotInItsHeader) {
  const fs::path path = temp_file("refused.foosrec");
  RecordingWriter w(path.string(), test_header());
  recording::Sample s = to_sample(samples_of_every_type(1)[0]);
  s.topic = "foos/camera_frame";
  EXPECT_THROW(w.write(s), std::invalid_argument);
  s.topic = "foos/rod_feedback";  // a table_state's bytes on the rod_feedback topic
  EXPECT_THROW(w.write(s), std::invalid_argument);
  EXPECT_THROW(w.write(9, 0, 0, s.cdr), std::invalid_argument);
}

// What makes SIGKILL lose at most the flush interval: buffered samples are in the file (seen
// by another reader, as after the writer's death) once the interval has passed, even if no
// further sample arrives. Tolerance: the interval is 50 ms here; the check waits 150 ms.
TEST(Recording, BufferedSamplesReachTheFileWithinTheFlushInterval) {
  const fs::path path = temp_file("flush.foosrec");
  recording::WriterOptions o;
  o.flush_interval = std::chrono::milliseconds(50);
  RecordingWriter w(path.string(), test_header(), o);
  const std::vector<Expected> expected = samples_of_every_type(2);
  auto count_in_file = [&] {
    RecordingReader r(path.string());
    return read_all(r).size();
  };
  w.write(to_sample(expected[0]));
  EXPECT_EQ(count_in_file(), 0u);  // buffered: writes are batched
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  w.flush_if_due();
  EXPECT_EQ(count_in_file(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  w.write(to_sample(expected[1]));  // due: this write flushes by itself
  EXPECT_EQ(count_in_file(), 2u);
  EXPECT_EQ(w.chunks(), 2u);  // a flush seals the open chunk
}

// A restarted recorder (Open::kAppend) on the file its killed predecessor left: the whole
// chunks are kept, the torn end is cut, a second segment follows with its gap and the samples
// before it, the receive times go on in order, and the closed file reads clean with every
// sample of both writers. A file that was closed is replaced; one of another table refused.
TEST(Recording, ARestartedWriterAppendsASegmentAfterTheLastWholeChunk) {
  const fs::path path = temp_file("append.foosrec");
  const std::vector<Expected> first = samples_of_every_type(200);
  write_all(path, first, small_chunks());
  const std::vector<recording::ChunkInfo> index = index_of(path);
  const size_t cut_chunk = 7;
  fs::resize_file(path, index[cut_chunk].offset + index[cut_chunk].bytes / 2);  // torn chunk
  const uint64_t kept = records_before(index, cut_chunk);

  const std::vector<Expected> second = samples_of_every_type(30);
  {
    recording::Header h = test_header();
    h.command_line = {"foos-recorder", "restarted"};
    RecordingWriter w(path.string(), h, small_chunks(), RecordingWriter::Open::kAppend);
    ASSERT_TRUE(w.appended());
    EXPECT_EQ(w.appended()->samples, kept);
    EXPECT_EQ(w.appended()->chunks, cut_chunk);
    EXPECT_GE(w.appended()->gap_s, 0.0);
    for (const Expected& e : second) {
      recording::Sample s = to_sample(e);
      s.receive_monotonic_s += w.appended()->monotonic_offset_s;
      w.write(s);
    }
    w.close();
    EXPECT_EQ(w.samples(), kept + second.size());
  }
  RecordingReader r(path.string());
  EXPECT_TRUE(r.has_index());
  const std::vector<recording::Sample> got = read_all(r);
  EXPECT_EQ(r.end(), RecordingReader::End::kClean) << r.problem();
  ASSERT_EQ(got.size(), kept + second.size());
  for (size_t k = 0; k < kept; ++k) ASSERT_EQ(got[k].cdr, to_sample(first[k]).cdr) << k;
  for (size_t k = 0; k < second.size(); ++k)
    ASSERT_EQ(got[kept + k].cdr, to_sample(second[k]).cdr) << k;
  for (size_t k = 1; k < got.size(); ++k)
    ASSERT_GE(got[k].receive_monotonic_s, got[k - 1].receive_monotonic_s) << k;
  ASSERT_EQ(r.segments().size(), 2u);
  EXPECT_EQ(r.segments()[1].samples_before, kept);
  EXPECT_EQ(r.segments()[1].command_line.back(), "restarted");
  EXPECT_EQ(r.segments()[1].offset, index[cut_chunk].offset);  // right after the last whole chunk

  // Closed now: the next writer replaces it.
  {
    RecordingWriter w(path.string(), test_header(), small_chunks(), RecordingWriter::Open::kAppend);
    EXPECT_FALSE(w.appended());
    w.close();
  }
  RecordingReader fresh(path.string());
  EXPECT_TRUE(read_all(fresh).empty());
  EXPECT_EQ(fresh.segments().size(), 1u);
  // Another table's killed recording is not appended to.
  fs::resize_file(path, fs::file_size(path) - 1);
  recording::Header other = test_header();
  other.table_id = "another-table";
  EXPECT_THROW(
      RecordingWriter(path.string(), other, small_chunks(), RecordingWriter::Open::kAppend),
      std::runtime_error);
}

// Salvage: a damaged chunk (a flipped byte, a flipped length, in a closed file and in one its
// writer left open) is skipped and the read goes on at the next whole chunk: every sample of
// the intact chunks, in order, and the damage listed with its offset. A cut end is no damage.
TEST(Recording, SalvageSkipsDamagedChunksAndReadsEveryIntactOne) {
  const std::vector<Expected> expected = samples_of_every_type(200);
  for (const bool closed : {true, false}) {
    for (const uint64_t where : {uint64_t{3}, uint64_t{0}}) {  // a length byte; the opcode
      SCOPED_TRACE(std::string(closed ? "closed" : "open") + ", byte " + std::to_string(where));
      const fs::path path = temp_file("salvage.foosrec");
      write_all(path, expected, small_chunks());
      const std::vector<recording::ChunkInfo> index = index_of(path);
      ASSERT_GE(index.size(), 12u);
      if (!closed) fs::resize_file(path, index[11].offset + index[11].bytes / 2);  // killed
      const std::vector<size_t> bad = {3, 6, 9};  // apart: damage next to damage is one skip
      flip_byte(path, index[3].offset + index[3].bytes / 2);  // its body: CRC
      flip_byte(path, index[6].offset + where);
      flip_byte(path, index[9].offset + index[9].bytes - 2);  // its CRC
      RecordingReader strict(path.string());
      read_all(strict);
      EXPECT_TRUE(strict.corrupt());

      RecordingReader r(path.string(), RecordingReader::Mode::kSalvage);
      const std::vector<recording::Sample> got = read_all(r);
      EXPECT_EQ(r.end(), closed ? RecordingReader::End::kClean : RecordingReader::End::kTruncated)
          << r.problem();
      ASSERT_EQ(r.damage().size(), bad.size());
      for (size_t d = 0; d < bad.size(); ++d) {
        EXPECT_NE(r.damage()[d].problem.find("byte " + std::to_string(index[bad[d]].offset)),
                  std::string::npos)
            << r.damage()[d].problem;
        EXPECT_EQ(r.damage()[d].resumed_at, index[bad[d] + 1].offset);
      }
      // Every sample of the chunks kept, in their order.
      std::vector<size_t> kept;
      for (size_t c = 0; c < (closed ? index.size() : 11); ++c)
        if (std::find(bad.begin(), bad.end(), c) == bad.end()) kept.push_back(c);
      size_t k = 0;
      for (size_t c : kept)
        for (uint64_t i = records_before(index, c); i < records_before(index, c + 1); ++i, ++k) {
          ASSERT_LT(k, got.size());
          ASSERT_EQ(got[k].cdr, to_sample(expected[i]).cdr) << "chunk " << c;
        }
      EXPECT_EQ(k, got.size());
    }
  }
}
