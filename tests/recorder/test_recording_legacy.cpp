// FOOSREC1, the protobuf recordings that FOOSREC2 replaced: the IDL <-> protobuf conversion
// field by field, and `foos recording convert`'s conversion, which must give a file that holds
// the same samples (topic, receive times, every field) and leaves the target untouched when it
// fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <filesystem>
#include <fstream>
#include <limits>

#include "foos/recording/legacy.h"
#include "foos/recording/recording.h"
#include "samples.h"

using namespace foos;
using namespace foos::recording::test;
namespace fs = std::filesystem;
namespace legacy = recording::legacy;
namespace pb = recording::pb;

namespace {

// One directory per test process, removed when it ends.
struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("foos_test_recording_legacy_" + std::to_string(::getpid()));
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

pb::Header old_header() {
  pb::Header h;
  h.set_schema_version(legacy::kSchemaVersion);
  h.set_table_id("table-7");
  h.set_table_config_yaml("table:\n  field:\n    length_m: 1.1\n");
  h.set_start_unix_s(1.7e9 + 0.125);
  for (const char* a : {"foos-recorder", "--table-id", "table-7", "--out", "x.rec"})
    h.add_command_line(a);
  // foos-recorder's topics, in its order.
  for (const recording::TopicInfo& t : test_header().topics) h.add_topics(t.topic);
  h.set_seed(42);
  return h;
}

// A FOOSREC1 file as foos-recorder wrote it before FOOSREC2.
void write_old(const fs::path& path, const std::vector<Expected>& samples) {
  legacy::RecordingWriter w(path.string(), old_header());
  for (const Expected& e : samples) {
    pb::Sample s;
    s.set_receive_unix_s(e.unix_s);
    s.set_receive_monotonic_s(e.monotonic_s);
    s.set_topic(e.topic);
    legacy::set_payload(s, e.payload);
    w.write(s);
  }
  w.close();
}

std::vector<recording::Sample> read_new(const fs::path& path, recording::RecordingReader::End end) {
  recording::RecordingReader r(path.string());
  std::vector<recording::Sample> out;
  for (recording::Sample s; r.next(s);) out.push_back(s);
  EXPECT_EQ(r.end(), end) << r.problem();
  return out;
}

void expect_same_samples(const std::vector<recording::Sample>& got,
                         const std::vector<Expected>& expected, size_t n) {
  ASSERT_EQ(got.size(), n);
  for (size_t k = 0; k < n; ++k) {
    SCOPED_TRACE("sample " + std::to_string(k) + " on " + expected[k].topic);
    EXPECT_EQ(got[k].topic, expected[k].topic);
    EXPECT_EQ(got[k].type, recording::type_name_of(expected[k].payload));
    EXPECT_EQ(got[k].receive_unix_s, expected[k].unix_s);
    EXPECT_EQ(got[k].receive_monotonic_s, expected[k].monotonic_s);
    const std::optional<recording::Payload> p = recording::decode(got[k]);
    ASSERT_TRUE(p.has_value());
    EXPECT_TRUE(*p == expected[k].payload);
    EXPECT_EQ(got[k].cdr, to_sample(expected[k]).cdr);  // as this build's writer would store it
  }
}

}  // namespace

// The converted file holds the old file's samples, in order, with every field, and a header
// with the old one's table, config, seed, start time and command line.
TEST(LegacyRecording, ConvertedFileHoldsTheSameSamples) {
  const fs::path from = temp_file("old.rec"), to = temp_file("new.rec");
  const std::vector<Expected> expected = samples_of_every_type(60);
  write_old(from, expected);

  const legacy::ConvertResult r = legacy::convert(from.string(), to.string());
  EXPECT_EQ(r.samples, expected.size());
  EXPECT_EQ(r.end, legacy::RecordingReader::End::kClean);
  EXPECT_TRUE(r.problem.empty()) << r.problem;
  EXPECT_EQ(r.bytes, fs::file_size(to));
  EXPECT_FALSE(fs::exists(to.string() + ".tmp." + std::to_string(::getpid())));

  recording::RecordingReader reader(to.string());
  const recording::Header& h = reader.header();
  const pb::Header oh = old_header();
  EXPECT_EQ(h.table_id, oh.table_id());
  EXPECT_EQ(h.table_config_yaml, oh.table_config_yaml());
  EXPECT_EQ(h.seed, oh.seed());
  EXPECT_EQ(h.start_unix_s, oh.start_unix_s());
  EXPECT_EQ(h.command_line,
            std::vector<std::string>(oh.command_line().begin(), oh.command_line().end()));
  EXPECT_TRUE(reader.same_idl());
  ASSERT_EQ(h.topics.size(), test_header().topics.size());
  for (size_t t = 0; t < h.topics.size(); ++t) {
    EXPECT_EQ(h.topics[t].topic, test_header().topics[t].topic);
    EXPECT_EQ(h.topics[t].type, test_header().topics[t].type);
  }
  EXPECT_TRUE(reader.has_index());
  EXPECT_EQ(reader.index().size(), r.chunks);
  expect_same_samples(read_new(to, recording::RecordingReader::End::kClean), expected,
                      expected.size());
}

// An old file whose recorder was killed (a record cut in the middle) converts what it holds and
// says so; the new file is whole.
TEST(LegacyRecording, CutOldFileConvertsItsWholeRecords) {
  const fs::path from = temp_file("old_cut.rec"), to = temp_file("new_cut.rec");
  const std::vector<Expected> expected = samples_of_every_type(10);
  write_old(from, expected);
  fs::resize_file(from, fs::file_size(from) - 10);  // into the last record (a diagnostics)
  const legacy::ConvertResult r = legacy::convert(from.string(), to.string());
  EXPECT_EQ(r.end, legacy::RecordingReader::End::kTruncated);
  EXPECT_NE(r.problem.find("cut"), std::string::npos) << r.problem;
  expect_same_samples(read_new(to, recording::RecordingReader::End::kClean), expected,
                      expected.size() - 1);
}

// The new reader refuses the old file, naming its format and the converter.
TEST(LegacyRecording, OldFileIsRefusedByTheReaderNamingTheConverter) {
  const fs::path from = temp_file("old_refused.rec");
  write_old(from, samples_of_every_type(2));
  try {
    recording::RecordingReader r(from.string());
    FAIL() << "a FOOSREC1 recording was read as FOOSREC2";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is a FOOSREC1 (protobuf) recording; convert it with "
                                         "foos recording convert"),
              std::string::npos)
        << e.what();
  }
}

// Converting what is not a FOOSREC1 file (a FOOSREC2 one, a text file) fails naming the file and
// leaves the target as it was.
TEST(LegacyRecording, ConvertingAnotherFileFailsAndLeavesTheTarget) {
  const fs::path from = temp_file("already_new.rec"), to = temp_file("target.rec");
  { recording::RecordingWriter w(from.string(), test_header()); }
  std::ofstream(to) << "keep me";
  try {
    legacy::convert(from.string(), to.string());
    FAIL() << "a FOOSREC2 file was converted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(from.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FOOSREC1"), std::string::npos) << e.what();
  }
  std::ifstream in(to);
  std::string kept;
  std::getline(in, kept);
  EXPECT_EQ(kept, "keep me");
}

TEST(LegacyRecording, TableStateAndRodCommandsFieldByField) {
  const msg::TableState in = table_state(3);
  const pb::TableState p = legacy::to_proto(in);
  ASSERT_EQ(p.rods_size(), 8);
  EXPECT_EQ(p.score_size(), 2);
  EXPECT_EQ(p.events_size(), 3);
  const msg::TableState out = legacy::from_proto(p);
  EXPECT_EQ(out.table_id(), "table-7");
  EXPECT_EQ(out.tick(), 1003u);
  EXPECT_EQ(out.time_s(), v(3, 0));
  EXPECT_EQ(out.ball().x_m(), v(3, 1));
  EXPECT_EQ(out.ball().y_m(), v(3, 2));
  EXPECT_EQ(out.ball().vx_mps(), v(3, 3));
  EXPECT_EQ(out.ball().vy_mps(), v(3, 4));
  EXPECT_FALSE(out.ball().in_play());
  EXPECT_EQ(out.ball().pinned_by(), 2);
  for (int r = 0; r < 8; ++r) {
    EXPECT_EQ(out.rods()[r].lateral().position(), v(3, 10 + r));
    EXPECT_EQ(out.rods()[r].lateral().velocity(), v(3, 20 + r));
    EXPECT_EQ(out.rods()[r].lateral().holding(), r % 2 == 0);
    EXPECT_EQ(out.rods()[r].rotary().position(), v(3, 30 + r) * 100);
    EXPECT_EQ(out.rods()[r].rotary().velocity(), v(3, 40 + r));
    EXPECT_EQ(out.rods()[r].rotary().holding(), r % 3 == 0);
  }
  EXPECT_EQ(out.score()[0], 3);
  EXPECT_EQ(out.score()[1], 3);
  ASSERT_EQ(out.events().size(), 3u);
  EXPECT_EQ(out.events()[2].type(), 3);
  EXPECT_EQ(out.events()[2].time_s(), v(3, 52));
  EXPECT_EQ(out.events()[2].rod(), 2);
  EXPECT_EQ(out.events()[2].figure(), 1);
  EXPECT_EQ(out.events()[2].side(), 0);
  EXPECT_EQ(out.events()[2].value(), v(3, 62));

  const msg::RodCommands cin = rod_commands(5);
  const msg::RodCommands cout = legacy::from_proto(legacy::to_proto(cin));
  EXPECT_EQ(cout.agent_id(), std::string("player.\xff\xfe") + "5");
  EXPECT_EQ(cout.tick(), 3005u);
  ASSERT_EQ(cout.rods().size(), 2u);
  const msg::RodCommand& c = cout.rods()[1];
  EXPECT_EQ(c.role(), 1);
  EXPECT_EQ(c.mode(), 0);
  EXPECT_EQ(c.lateral(), v(5, 1));
  EXPECT_EQ(c.rotary(), v(5, 11));
  ASSERT_EQ(c.lateral_primitives().steps().size(), 2u);
  EXPECT_EQ(c.lateral_primitives().steps()[1].start_s(), v(5, 21));
  EXPECT_EQ(c.lateral_primitives().steps()[1].u(), v(5, 31) / 10);
  EXPECT_EQ(c.rotary_primitives().steps()[0].u(), -v(5, 50) / 10);
  EXPECT_EQ(c.lateral_primitives().end_s(), v(5, 60));
  EXPECT_EQ(c.rotary_primitives().end_s(), v(5, 61));

  const msg::MotorCommand mout = legacy::from_proto(legacy::to_proto(motor_command(6)));
  EXPECT_EQ(mout.side(), 0);
  EXPECT_EQ(mout.rods()[2].lateral().hold(), true);
  EXPECT_EQ(mout.rods()[2].lateral().u(), static_cast<float>(v(6, 2) / 10));
  EXPECT_EQ(mout.rods()[3].rotary().u(), static_cast<float>(-v(6, 13) / 10));
}

// A foreign writer's arrays of the wrong length neither overflow nor shift the IDL arrays.
TEST(LegacyRecording, WrongLengthArraysAreCutOrZeroFilled) {
  pb::RodFeedback p;
  for (int k = 0; k < 12; ++k) p.add_lateral_m(k + 1);
  p.add_angle_rad(0.5);
  const msg::RodFeedback m = legacy::from_proto(p);
  EXPECT_EQ(m.lateral_m()[7], 8);
  EXPECT_EQ(m.angle_rad()[0], 0.5);
  EXPECT_EQ(m.angle_rad()[1], 0);
}

// Non-finite values and signed zero survive the protobuf mirror too, so a converted file has
// them as they were sent.
TEST(LegacyRecording, SpecialDoublesKeepTheirBits) {
  msg::BallEstimate in = ball(0);
  in.x_m(std::numeric_limits<double>::quiet_NaN());
  in.y_m(-0.0);
  in.vx_mps(std::numeric_limits<double>::infinity());
  in.covariance()[0] = std::numeric_limits<double>::denorm_min();
  const msg::BallEstimate out = legacy::from_proto(legacy::to_proto(in));
  EXPECT_EQ(std::bit_cast<uint64_t>(out.x_m()), std::bit_cast<uint64_t>(in.x_m()));
  EXPECT_EQ(std::bit_cast<uint64_t>(out.y_m()), std::bit_cast<uint64_t>(-0.0));
  EXPECT_EQ(out.vx_mps(), in.vx_mps());
  EXPECT_EQ(out.covariance()[0], std::numeric_limits<double>::denorm_min());
}
