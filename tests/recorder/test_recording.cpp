// The recording file on its own: samples and header round-trip exactly, a cut or damaged file
// reads up to the damage and says so, and the write buffer reaches the OS in time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "foos/recording/recording.h"

using namespace foos;
namespace fs = std::filesystem;
namespace pb = recording::pb;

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

pb::Header test_header() {
  pb::Header h;
  h.set_schema_version(recording::kSchemaVersion);
  h.set_table_id("table-7");
  h.set_table_config_yaml("table:\n  field:\n    length_m: 1.1\n");
  h.set_start_unix_s(1.7e9 + 0.125);
  for (const char* a : {"foos-recorder", "--table-id", "table-7", "--out", "x.foosrec"})
    h.add_command_line(a);
  for (const char* t : {"foos/table_state", "foos/rod_feedback"}) h.add_topics(t);
  h.set_seed(42);
  return h;
}

// Values that differ per sample and per field, with fractions that are not exact in binary,
// so that a field copied to the wrong place or through a float shows.
double v(int i, int field) {
  return (i + 1) * 0.1 + field / 3.0 - 2.5;
}

msg::TableState table_state(int i) {
  msg::TableState m;
  m.table_id("table-7");
  m.tick(1000 + i);
  m.time_s(v(i, 0));
  m.ball().x_m(v(i, 1));
  m.ball().y_m(v(i, 2));
  m.ball().vx_mps(v(i, 3));
  m.ball().vy_mps(v(i, 4));
  m.ball().in_play(i % 2 == 0);
  m.ball().pinned_by(i % 5 - 1);
  for (int r = 0; r < 8; ++r) {
    m.rods()[r].lateral().position(v(i, 10 + r));
    m.rods()[r].lateral().velocity(v(i, 20 + r));
    m.rods()[r].lateral().holding(r % 2 == 0);
    m.rods()[r].rotary().position(v(i, 30 + r) * 100);  // angles are not wrapped
    m.rods()[r].rotary().velocity(v(i, 40 + r));
    m.rods()[r].rotary().holding(r % 3 == 0);
  }
  m.score()[0] = i % 7;
  m.score()[1] = i % 4;
  for (int e = 0; e < i % 4; ++e) {
    msg::SimEvent ev;
    ev.type(static_cast<uint8_t>(e + 1));
    ev.time_s(v(i, 50 + e));
    ev.rod(e);
    ev.figure(e - 1);
    ev.side(e % 2);
    ev.value(v(i, 60 + e));
    m.events().push_back(ev);
  }
  return m;
}

msg::RodFeedback rod_feedback(int i) {
  msg::RodFeedback m;
  m.table_id("table-7");
  m.tick(2000 + i);
  m.time_s(v(i, 0));
  for (int r = 0; r < 8; ++r) {
    m.lateral_m()[r] = v(i, r);
    m.angle_rad()[r] = -v(i, 10 + r);
  }
  return m;
}

msg::BallEstimate ball(int i) {
  msg::BallEstimate m;
  m.table_id("table-7");
  m.capture_time_s(v(i, 0));
  m.publish_time_s(v(i, 1));
  m.x_m(v(i, 2));
  m.y_m(v(i, 3));
  m.vx_mps(v(i, 4));
  m.vy_mps(v(i, 5));
  for (int k = 0; k < 16; ++k) m.covariance()[k] = v(i, 10 + k) * 1e-6;
  m.detected(i % 3 != 0);
  m.tick(static_cast<uint64_t>(i) * 7);
  m.estimate_time_s(v(i, 6));
  m.lost(i % 4 == 0);
  return m;
}

msg::RodCommands rod_commands(int i) {
  msg::RodCommands m;
  m.table_id("table-7");
  // Not UTF-8: nothing upstream guarantees it, and the file must still read back.
  m.agent_id(std::string("player.\xff\xfe") + std::to_string(i));
  m.tick(3000 + i);
  for (int r = 0; r < 1 + i % 4; ++r) {
    msg::RodCommand c;
    c.role(static_cast<uint8_t>(r));
    c.mode(static_cast<uint8_t>(i % 5));
    c.lateral(v(i, r));
    c.rotary(v(i, 10 + r));
    for (int k = 0; k < i % 3; ++k) {
      msg::Primitive lat, rot;
      lat.start_s(v(i, 20 + k));
      lat.u(v(i, 30 + k) / 10);
      rot.start_s(v(i, 40 + k));
      rot.u(-v(i, 50 + k) / 10);
      c.lateral_primitives().steps().push_back(lat);
      c.rotary_primitives().steps().push_back(rot);
    }
    c.lateral_primitives().end_s(v(i, 60));
    c.rotary_primitives().end_s(v(i, 61));
    m.rods().push_back(c);
  }
  return m;
}

msg::MotorCommand motor_command(int i) {
  msg::MotorCommand m;
  m.table_id("table-7");
  m.side(static_cast<uint8_t>(i % 2));
  m.tick(4000 + i);
  for (int r = 0; r < 4; ++r) {
    m.rods()[r].lateral().hold(r == i % 4);
    m.rods()[r].lateral().u(static_cast<float>(v(i, r) / 10));
    m.rods()[r].rotary().hold(r != i % 4);
    m.rods()[r].rotary().u(static_cast<float>(-v(i, 10 + r) / 10));
  }
  return m;
}

msg::MatchState match(int i) {
  msg::MatchState m;
  m.table_id("table-7");
  m.seq(5000 + i);
  m.phase(static_cast<uint8_t>(i % 4));
  m.score()[0] = i % 6;
  m.score()[1] = i % 3;
  m.time_s(v(i, 0));
  m.time_limit_s(300);
  m.first_to(5);
  m.serves(static_cast<uint32_t>(i));
  m.stuck_reserves(static_cast<uint32_t>(i / 2));
  m.last_event(i % 2 ? "goal home" : "kickoff");
  m.state_blob(std::string("blob\0with\x01nul", 13) + std::to_string(i));
  return m;
}

msg::SimControl sim_control(int i) {
  msg::SimControl m;
  m.table_id("table-7");
  m.agent_id("foos-control.home");
  m.kind(static_cast<uint8_t>(i % 5));
  m.role(static_cast<uint8_t>(i % 4));
  m.side(i % 3 == 2 ? 255 : static_cast<uint8_t>(i % 3));
  m.period_ticks(static_cast<uint32_t>(1 + i % 4));
  m.tick(6000 + i);
  m.action(static_cast<uint8_t>(i % 3));
  m.x_m(v(i, 0));
  m.y_m(v(i, 1));
  m.vx_mps(v(i, 2));
  m.vy_mps(v(i, 3));
  return m;
}

msg::Diagnostics diagnostics(int i) {
  msg::Diagnostics m;
  m.table_id("table-7");
  m.process("foos-sim");
  m.time_s(v(i, 0));
  m.received(7000 + i);
  m.dropped(static_cast<uint64_t>(i));
  m.last_drop_reason("motor_command power 2 is not in [-1, 1]");
  m.rate_hz(v(i, 1) * 1000);
  return m;
}

struct Expected {
  std::string topic;
  recording::Payload payload;
  double unix_s, monotonic_s;
};

// N samples of every type, interleaved as a live recording would be.
std::vector<Expected> samples_of_every_type(int n) {
  std::vector<Expected> out;
  for (int i = 0; i < n; ++i) {
    const double t = 0.005 * i;
    auto add = [&](const std::string& topic, recording::Payload p) {
      out.push_back({topic, std::move(p), 1.7e9 + t + out.size() * 1e-6, t + out.size() * 1e-7});
    };
    add("foos/table_state", table_state(i));
    add("foos/rod_feedback", rod_feedback(i));
    add("foos/ball", ball(i));
    add(i % 2 ? "foos/away/rod_command" : "foos/home/rod_command", rod_commands(i));
    add("foos/motor_command", motor_command(i));
    add("foos/match", match(i));
    add("foos/sim_control", sim_control(i));
    add("foos/diagnostics", diagnostics(i));
  }
  return out;
}

pb::Sample to_sample(const Expected& e) {
  pb::Sample s;
  s.set_receive_unix_s(e.unix_s);
  s.set_receive_monotonic_s(e.monotonic_s);
  s.set_topic(e.topic);
  recording::set_payload(s, e.payload);
  return s;
}

void write_all(const fs::path& path, const std::vector<Expected>& samples) {
  recording::RecordingWriter w(path.string(), test_header());
  for (const Expected& e : samples) w.write(to_sample(e));
  w.close();
  EXPECT_EQ(w.samples(), samples.size());
  EXPECT_EQ(w.bytes(), fs::file_size(path));
}

std::vector<pb::Sample> read_all(recording::RecordingReader& r) {
  std::vector<pb::Sample> out;
  pb::Sample s;
  while (r.next(s)) out.push_back(s);
  return out;
}

// Byte offsets where each sample's record starts, and the end of the file.
std::vector<uint64_t> record_offsets(const fs::path& path) {
  recording::RecordingReader r(path.string());
  std::vector<uint64_t> at{r.offset()};
  pb::Sample s;
  while (r.next(s)) at.push_back(r.offset());
  return at;
}

void cut(const fs::path& path, uint64_t size) {
  fs::resize_file(path, size);
}

}  // namespace

// Every type, every field: back through the IDL type equal to what went in (tolerance: none;
// doubles are stored as their 64 bits).
TEST(Recording, EverySampleTypeRoundTripsExactly) {
  const fs::path path = temp_file("round_trip.foosrec");
  const int n = 40;
  const std::vector<Expected> expected = samples_of_every_type(n);
  write_all(path, expected);

  recording::RecordingReader r(path.string());
  const std::vector<pb::Sample> got = read_all(r);
  EXPECT_EQ(r.end(), recording::RecordingReader::End::kClean);
  EXPECT_TRUE(r.problem().empty()) << r.problem();
  ASSERT_EQ(got.size(), expected.size());
  for (size_t k = 0; k < got.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k) + " on " + expected[k].topic);
    EXPECT_EQ(got[k].topic(), expected[k].topic);
    EXPECT_EQ(got[k].receive_unix_s(), expected[k].unix_s);
    EXPECT_EQ(got[k].receive_monotonic_s(), expected[k].monotonic_s);
    const std::optional<recording::Payload> p = recording::payload_of(got[k]);
    ASSERT_TRUE(p.has_value());
    ASSERT_EQ(p->index(), expected[k].payload.index());
    EXPECT_TRUE(*p == expected[k].payload);
  }
}

// operator== above could hide a field both directions forget; these name them one by one.
TEST(Recording, TableStateAndRodCommandsFieldByField) {
  const msg::TableState in = table_state(3);
  const pb::TableState p = recording::to_proto(in);
  ASSERT_EQ(p.rods_size(), 8);
  EXPECT_EQ(p.score_size(), 2);
  EXPECT_EQ(p.events_size(), 3);
  const msg::TableState out = recording::from_proto(p);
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
  const msg::RodCommands cout = recording::from_proto(recording::to_proto(cin));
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

  const msg::MotorCommand mout = recording::from_proto(recording::to_proto(motor_command(6)));
  EXPECT_EQ(mout.side(), 0);
  EXPECT_EQ(mout.rods()[2].lateral().hold(), true);
  EXPECT_EQ(mout.rods()[2].lateral().u(), static_cast<float>(v(6, 2) / 10));
  EXPECT_EQ(mout.rods()[3].rotary().u(), static_cast<float>(-v(6, 13) / 10));
}

// Non-finite values and signed zero survive: a recording is evidence of what was sent.
TEST(Recording, SpecialDoublesKeepTheirBits) {
  msg::BallEstimate in = ball(0);
  in.x_m(std::numeric_limits<double>::quiet_NaN());
  in.y_m(-0.0);
  in.vx_mps(std::numeric_limits<double>::infinity());
  in.vy_mps(-std::numeric_limits<double>::infinity());
  in.covariance()[0] = std::numeric_limits<double>::denorm_min();
  const msg::BallEstimate out = recording::from_proto(recording::to_proto(in));
  EXPECT_EQ(std::bit_cast<uint64_t>(out.x_m()), std::bit_cast<uint64_t>(in.x_m()));
  EXPECT_EQ(std::bit_cast<uint64_t>(out.y_m()), std::bit_cast<uint64_t>(-0.0));
  EXPECT_EQ(out.vx_mps(), in.vx_mps());
  EXPECT_EQ(out.vy_mps(), in.vy_mps());
  EXPECT_EQ(out.covariance()[0], std::numeric_limits<double>::denorm_min());
}

// A foreign writer's arrays of the wrong length neither overflow nor shift the IDL arrays.
TEST(Recording, WrongLengthArraysAreCutOrZeroFilled) {
  pb::RodFeedback p;
  for (int k = 0; k < 12; ++k) p.add_lateral_m(k + 1);
  p.add_angle_rad(0.5);
  const msg::RodFeedback m = recording::from_proto(p);
  EXPECT_EQ(m.lateral_m()[7], 8);
  EXPECT_EQ(m.angle_rad()[0], 0.5);
  EXPECT_EQ(m.angle_rad()[1], 0);
}

TEST(Recording, HeaderRoundTrips) {
  const fs::path path = temp_file("header.foosrec");
  { recording::RecordingWriter w(path.string(), test_header()); }
  recording::RecordingReader r(path.string());
  const pb::Header& h = r.header();
  EXPECT_EQ(h.schema_version(), 1u);
  EXPECT_EQ(h.table_id(), "table-7");
  EXPECT_EQ(h.table_config_yaml(), "table:\n  field:\n    length_m: 1.1\n");
  EXPECT_EQ(h.start_unix_s(), 1.7e9 + 0.125);
  ASSERT_EQ(h.command_line_size(), 5);
  EXPECT_EQ(h.command_line(4), "x.foosrec");
  ASSERT_EQ(h.topics_size(), 2);
  EXPECT_EQ(h.topics(1), "foos/rod_feedback");
  EXPECT_EQ(h.seed(), 42u);
  pb::Sample s;
  EXPECT_FALSE(r.next(s));  // a header alone is a whole, empty recording
  EXPECT_EQ(r.end(), recording::RecordingReader::End::kClean);

  // The magic and the delimited header are where the format says.
  std::ifstream in(path, std::ios::binary);
  char magic[8];
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic, 8), "FOOSREC1");
}

// SIGKILL while writing leaves a partial last record: read N-1, say so, do not throw.
TEST(Recording, RecordCutInTheMiddleReadsTheOthersAndIsReported) {
  const fs::path path = temp_file("cut_middle.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(10);
  const size_t n = expected.size();
  write_all(path, expected);
  const std::vector<uint64_t> at = record_offsets(path);
  ASSERT_EQ(at.size(), n + 1);
  const uint64_t last = at[n - 1], end = at[n];
  cut(path, last + (end - last) / 2);

  recording::RecordingReader r(path.string());
  const std::vector<pb::Sample> got = read_all(r);
  EXPECT_EQ(got.size(), n - 1);
  EXPECT_TRUE(r.truncated());
  EXPECT_NE(r.problem().find("cut"), std::string::npos) << r.problem();
  EXPECT_NE(r.problem().find(std::to_string(last)), std::string::npos) << r.problem();
  EXPECT_EQ(got.back().topic(), expected[n - 2].topic);
  EXPECT_TRUE(*recording::payload_of(got.back()) == expected[n - 2].payload);
}

TEST(Recording, RecordCutInsideItsLengthIsReported) {
  const fs::path path = temp_file("cut_length.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(3);
  write_all(path, expected);
  const std::vector<uint64_t> at = record_offsets(path);
  // The last table_state (rods and events: over 127 bytes) has a two-byte length; keep one.
  const size_t last_state = expected.size() - 8;
  ASSERT_GE(at[last_state + 1] - at[last_state], 130u);
  cut(path, at[last_state] + 1);
  recording::RecordingReader r(path.string());
  EXPECT_EQ(read_all(r).size(), last_state);
  EXPECT_TRUE(r.truncated());
  EXPECT_NE(r.problem().find("inside its length"), std::string::npos) << r.problem();
}

TEST(Recording, FileCutBetweenRecordsIsClean) {
  const fs::path path = temp_file("cut_between.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(3);
  write_all(path, expected);
  const std::vector<uint64_t> at = record_offsets(path);
  cut(path, at[5]);
  recording::RecordingReader r(path.string());
  EXPECT_EQ(read_all(r).size(), 5u);
  EXPECT_EQ(r.end(), recording::RecordingReader::End::kClean);
}

TEST(Recording, DamagedRecordEndsTheReadAsCorrupt) {
  const fs::path path = temp_file("damaged.foosrec");
  const std::vector<Expected> expected = samples_of_every_type(3);
  write_all(path, expected);
  const std::vector<uint64_t> at = record_offsets(path);
  {
    // Record 4's first body byte (after its 1- or 2-byte length) becomes a field tag of wire
    // type 7, which does not exist.
    const uint64_t record = at[5] - at[4];
    const uint64_t length_bytes = record - 1 < 128 ? 1 : 2;
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(at[4] + length_bytes));
    f.put(static_cast<char>(0x0F));
  }
  recording::RecordingReader r(path.string());
  EXPECT_EQ(read_all(r).size(), 4u);
  EXPECT_EQ(r.end(), recording::RecordingReader::End::kCorrupt);
  EXPECT_FALSE(r.problem().empty());
}

TEST(Recording, NotARecordingIsRefusedWithThePath) {
  const fs::path path = temp_file("not_a_recording.txt");
  std::ofstream(path) << "table:\n  field: {}\n";
  try {
    recording::RecordingReader r(path.string());
    FAIL() << "a YAML file was read as a recording";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FOOSREC1"), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::trunc) << "FOOSREC1";
  EXPECT_THROW(recording::RecordingReader{path.string()}, std::runtime_error);  // no header
  EXPECT_THROW(recording::RecordingReader{temp_file("missing.foosrec").string()},
               std::runtime_error);
}

TEST(Recording, NewerSchemaIsRefused) {
  const fs::path path = temp_file("newer.foosrec");
  pb::Header h = test_header();
  h.set_schema_version(recording::kSchemaVersion + 1);
  { recording::RecordingWriter w(path.string(), h); }
  EXPECT_THROW(recording::RecordingReader{path.string()}, std::runtime_error);
}

// What makes SIGKILL lose at most the flush interval: buffered samples are in the file (seen
// by another reader, as after the writer's death) once the interval has passed, even if no
// further sample arrives. Tolerance: the interval is 50 ms here; the check waits 150 ms.
TEST(Recording, BufferedSamplesReachTheFileWithinTheFlushInterval) {
  const fs::path path = temp_file("flush.foosrec");
  recording::RecordingWriter w(path.string(), test_header(), std::chrono::milliseconds(50));
  const std::vector<Expected> expected = samples_of_every_type(2);
  auto count_in_file = [&] {
    recording::RecordingReader r(path.string());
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
}
