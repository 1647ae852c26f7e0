// foos-recorder against real processes: foos-sim, two foos-control and the recorder on a DDS
// domain of their own; then `foos render` and `foos replay` on what it recorded.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/dds_domain.h"
#include "foos/recording/legacy.h"
#include "foos/recording/recording.h"
#include "samples.h"

extern char** environ;

using namespace foos;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kBin = FOOS_BIN_DIR;
// A child process with its output in a file; killed in the destructor if still running, so a
// failed assertion does not leave processes behind.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& log) : log_(log) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      pid_ = -1;
      ADD_FAILURE() << "cannot start " << args[0] << ": " << std::strerror(rc);
    }
  }
  ~Child() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      wait(std::chrono::seconds(5));
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool running() const { return pid_ > 0 && !status_; }
  void signal(int sig) const {
    if (running()) ::kill(pid_, sig);
  }
  // The exit status (or 128 + signal); nullopt when it did not end in `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (running()) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_)
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      else if (Clock::now() > deadline)
        return std::nullopt;
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status_;
  }
  std::string output() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

struct Recorded {
  std::map<std::string, uint64_t> per_topic;
  std::vector<uint64_t> table_state_ticks;
  double last_unix_s = 0;
  double last_time_s = 0;  // simulated, of the last table_state
  bool truncated = false;
  std::string problem;
};

Recorded read_recording(const fs::path& path) {
  recording::RecordingReader r(path.string());
  Recorded out;
  recording::Sample s;
  msg::TableState state;
  while (r.next(s)) {
    ++out.per_topic[s.topic];
    if (s.type == recording::type_name<msg::TableState>()) {
      EXPECT_TRUE(recording::decode(s.cdr, state)) << "sample " << r.samples_read();
      out.table_state_ticks.push_back(state.tick());
      out.last_time_s = state.time_s();
    }
    out.last_unix_s = s.receive_unix_s;
  }
  out.truncated = r.truncated();
  out.problem = r.problem();
  return out;
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Each test on its own DDS domain and table id, so tests run in parallel do not see each
// other, and in its own directory.
class RecorderProcesses : public ::testing::Test {
 protected:
  void start(const std::string& table_id) {
    table_id_ = table_id;
    dir_ = fs::temp_directory_path() /
           ("foos_test_recorder_" + table_id + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ::setenv("FASTDDS_DEFAULT_PROFILES_FILE", FOOS_DDS_PROFILE, 1);
    foos::testing::use_claimed_domain();
  }
  // A failed test's directory stays, with every process's log, for a look.
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }
  std::unique_ptr<Child> spawn(const std::string& name, std::vector<std::string> args) {
    args[0] = kBin + "/" + args[0];
    return std::make_unique<Child>(args, dir_ / (name + ".log"));
  }
  std::unique_ptr<Child> recorder(const fs::path& out, const std::string& table_id) {
    return spawn("recorder." + table_id,
                 {"foos-recorder", "--table-id", table_id, "--out", out.string()});
  }
  std::unique_ptr<Child> control(const std::string& side) {
    return spawn("control." + side, {"foos-control", "--side", side, "--table-id", table_id_});
  }

  std::string table_id_;
  fs::path dir_;
};

// Until the recorder logs that it matched the simulator's writers of the clock topics (it logs
// every change of its matches), and a little more: the writer's side of the match may come a
// moment after the reader's.
bool wait_for_matches(const Child& recorder) {
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < deadline) {
    const std::string out = recorder.output();
    if (out.find("foos/table_state: 1 writer(s)") != std::string::npos &&
        out.find("foos/rod_feedback: 1 writer(s)") != std::string::npos) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The number the simulator's log gives in `pattern`'s group, or -1.
int number_in_log(const std::string& log, const char* pattern) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex(pattern))) return -1;
  return std::stoi(m[1]);
}
// "... lockstep clock, tick N ms, table_state every M ticks"; "stopped ... after N ticks, M
// table states".
int tick_ms_in_log(const std::string& log) {
  return number_in_log(log, "tick ([0-9]+) ms");
}
int state_ticks_in_log(const std::string& log) {
  return number_in_log(log, "table_state every ([0-9]+) ticks");
}
int ticks_in_log(const std::string& log) {
  return number_in_log(log, "after ([0-9]+) ticks");
}
int states_in_log(const std::string& log) {
  return number_in_log(log, "ticks, ([0-9]+) table states");
}

}  // namespace

// Lockstep, 2 s of play: the recorder holds every table_state the simulator published (one a
// decision tick), each once and in order (tolerance: none), and a rod_feedback every tick. Then the
// recording renders to a video of 50 frames per simulated second and replays into a second
// recorder.
TEST_F(RecorderProcesses, RecordsEveryTickRendersAndReplays) {
  start("rec-every-tick");
  const fs::path rec = dir_ / "run.foosrec";
  // Chunks of 16 KiB: several whatever the speed of the machine (a chunk also ends after the
  // flush interval of wall time, and lockstep may play the 2 s within one).
  auto recorder1 = spawn("recorder." + table_id_, {"foos-recorder", "--table-id", table_id_,
                                                   "--out", rec.string(), "--chunk-kib", "16"});
  // DDS delivers nothing written before the match, and discovery can take a few seconds
  // (more under load) while the 2 s of play take tens of milliseconds in lockstep. So the
  // controls first, the simulator once the recorder hears their motor commands, and the
  // simulator waits for its two controls and for the recorder's table_state reader.
  auto home = control("home");
  auto away = control("away");
  const auto heard_by = Clock::now() + std::chrono::seconds(10);
  auto heard = [&] {
    const std::string out = recorder1->output();
    return out.find("foos/home/motor_command: 1 writer(s)") != std::string::npos &&
           out.find("foos/away/motor_command: 1 writer(s)") != std::string::npos;
  };
  while (!heard() && Clock::now() < heard_by)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(heard()) << recorder1->output();
  auto sim = spawn("sim", {"foos-sim", "--table-id", table_id_, "--duration-s", "2", "--serve",
                           "--wait-agents", "2", "--wait-readers", "1"});
  ASSERT_TRUE(wait_for_matches(*recorder1)) << recorder1->output();
  const auto sim_status = sim->wait(std::chrono::seconds(15));
  ASSERT_TRUE(sim_status.has_value()) << "foos-sim did not finish 2 s of play in 15 s";
  ASSERT_EQ(*sim_status, 0) << sim->output();
  const int ticks = ticks_in_log(sim->output());
  ASSERT_GT(ticks, 0) << sim->output();
  const int tick_ms = tick_ms_in_log(sim->output());
  ASSERT_GT(tick_ms, 0) << sim->output();
  EXPECT_EQ(ticks, 2000 / tick_ms) << "2 s of " << tick_ms << " ms ticks";
  // table_state on every state_ticks-th tick from tick 0, rod_feedback on every tick.
  const int state_ticks = state_ticks_in_log(sim->output());
  ASSERT_GT(state_ticks, 0) << sim->output();
  const int states = states_in_log(sim->output());
  EXPECT_EQ(states, (ticks + state_ticks - 1) / state_ticks) << sim->output();

  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last samples in flight
  recorder1->signal(SIGTERM);
  const auto rec_status = recorder1->wait(std::chrono::seconds(5));
  ASSERT_TRUE(rec_status.has_value()) << "foos-recorder did not stop on SIGTERM";
  EXPECT_EQ(*rec_status, 0) << recorder1->output();
  home->signal(SIGTERM);
  away->signal(SIGTERM);
  // It reports what it recorded, per topic.
  EXPECT_NE(recorder1->output().find("foos/table_state: " + std::to_string(states)),
            std::string::npos)
      << recorder1->output();

  Recorded r = read_recording(rec);
  EXPECT_FALSE(r.truncated) << r.problem;
  EXPECT_TRUE(r.problem.empty()) << r.problem;
  EXPECT_EQ(r.per_topic.at("foos/table_state"), static_cast<uint64_t>(states));
  EXPECT_EQ(r.per_topic.at("foos/rod_feedback"), static_cast<uint64_t>(ticks));
  ASSERT_EQ(r.table_state_ticks.size(), static_cast<size_t>(states));
  for (int k = 0; k < states; ++k)
    ASSERT_EQ(r.table_state_ticks[k], static_cast<uint64_t>(k * state_ticks));
  EXPECT_GT(r.per_topic["foos/home/motor_command"], 0u);
  EXPECT_GT(r.per_topic["foos/away/motor_command"], 0u);
  for (const auto& [topic, n] : r.per_topic)
    std::printf("recorded %s: %llu\n", topic.c_str(), static_cast<unsigned long long>(n));
  {
    recording::RecordingReader header(rec.string());
    EXPECT_EQ(header.header().table_id, table_id_);
    EXPECT_EQ(header.header().topics.size(), 13u);
    EXPECT_TRUE(header.header().table_config_yaml.empty());
    EXPECT_TRUE(header.same_idl());
    EXPECT_TRUE(header.has_index());
  }

  // foos render: one frame per 20 ms of simulated time from the first state (t = 0) to the
  // last. Tolerance: one frame, for the codec's count.
  const int expected_frames = static_cast<int>(std::floor(r.last_time_s / 0.02 + 1e-9)) + 1;
  const fs::path mp4 = dir_ / "run.mp4", png = dir_ / "run.png";
  auto render = spawn(
      "render", {"foos", "render", rec.string(), "--video", mp4.string(), "--png", png.string()});
  const auto render_status = render->wait(std::chrono::seconds(20));
  ASSERT_TRUE(render_status.has_value());
  ASSERT_EQ(*render_status, 0) << render->output();
  cv::VideoCapture video(mp4.string());
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  for (cv::Mat f; video.read(f);) {
    ASSERT_FALSE(f.empty());
    ++frames;
  }
  EXPECT_NEAR(frames, expected_frames, 1.0);
  EXPECT_FALSE(cv::imread(png.string()).empty());

  // foos replay into a second recorder under another table id: the same ticks arrive.
  const fs::path rec2 = dir_ / "replayed.foosrec";
  auto recorder2 = recorder(rec2, "rec-replayed");
  // Replay waits until both topics have a reader (up to 10 s here) before the first sample,
  // and for their acknowledgments (up to 5 s) before it ends.
  auto replay = spawn(
      "replay", {"foos", "replay", rec.string(), "--as-fast-as-possible", "--table-id",
                 "rec-replayed", "--topics", "table_state,rod_feedback", "--wait-readers-s", "10"});
  const auto replay_status = replay->wait(std::chrono::seconds(20));
  ASSERT_TRUE(replay_status.has_value());
  EXPECT_EQ(*replay_status, 0) << replay->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  recorder2->signal(SIGTERM);
  ASSERT_TRUE(recorder2->wait(std::chrono::seconds(5)).has_value());
  Recorded r2 = read_recording(rec2);
  EXPECT_EQ(r2.table_state_ticks, r.table_state_ticks) << replay->output();
  EXPECT_EQ(r2.per_topic["foos/rod_feedback"], static_cast<uint64_t>(ticks));
  EXPECT_EQ(r2.per_topic.count("foos/home/motor_command"), 0u);  // not chosen

  // foos recording info reads every chunk of it; then one flipped byte in a chunk: info,
  // render and replay say where (the chunk's offset) and exit 1.
  auto info = spawn("info", {"foos", "recording", "info", rec.string()});
  ASSERT_EQ(info->wait(std::chrono::seconds(10)), 0) << info->output();
  EXPECT_NE(
      info->output().find("foos/table_state (foos::msg::TableState): " + std::to_string(states)),
      std::string::npos)
      << info->output();
  std::vector<recording::ChunkInfo> index;
  {
    recording::RecordingReader header(rec.string());
    index = header.index();
  }
  ASSERT_GE(index.size(), 2u);
  const recording::ChunkInfo& bad = index[index.size() / 2];
  uint64_t reader_samples = 0;
  for (const recording::ChunkInfo& c : index) reader_samples += c.records;
  {
    // Flip the byte's bits (writing a fixed value changes nothing when the byte already has it:
    // a clean-root run once hit a compressed chunk whose byte there was 0x5a).
    std::fstream f(rec, std::ios::in | std::ios::out | std::ios::binary);
    const auto at = static_cast<std::streamoff>(bad.offset + bad.bytes / 2);
    f.seekg(at);
    const int c = f.get();
    ASSERT_NE(c, EOF);
    f.seekp(at);
    f.put(static_cast<char>(c ^ 0xff));
    ASSERT_TRUE(f.good());
  }
  const std::string where = "chunk at byte " + std::to_string(bad.offset) + " is damaged: CRC32";
  for (const auto& [name, args] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"info-damaged", {"foos", "recording", "info", rec.string()}},
           {"render-damaged", {"foos", "render", rec.string(), "--png", png.string()}},
           {"replay-damaged", {"foos", "replay", rec.string(), "--dry-run"}}}) {
    auto p = spawn(name, args);
    EXPECT_EQ(p->wait(std::chrono::seconds(20)), 1) << name << ": " << p->output();
    EXPECT_NE(p->output().find(where), std::string::npos) << name << ": " << p->output();
    // --salvage: the damage named, read on past it, exit 0; info counts every other chunk's
    // samples.
    std::vector<std::string> salvaging = args;
    salvaging.push_back("--salvage");
    auto q = spawn(name + "-salvaged", salvaging);
    EXPECT_EQ(q->wait(std::chrono::seconds(20)), 0) << name << ": " << q->output();
    EXPECT_NE(q->output().find("salvaged: " + rec.string() + ": " + where), std::string::npos)
        << name << ": " << q->output();
    EXPECT_NE(q->output().find("read on at byte " + std::to_string(bad.offset + bad.bytes)),
              std::string::npos)
        << name << ": " << q->output();
    if (name == "info-damaged")
      EXPECT_NE(q->output().find(std::to_string(reader_samples - bad.records) + " samples in " +
                                 std::to_string(index.size() - 1) + " chunks"),
                std::string::npos)
          << q->output();
  }
}

// A FOOSREC1 (protobuf) recording: render and replay refuse it naming its format and the
// converter; foos recording convert makes a FOOSREC2 file of it that replay reads.
TEST_F(RecorderProcesses, OldRecordingIsRefusedAndConverted) {
  start("rec-old-format");
  const fs::path old_rec = dir_ / "old.rec", new_rec = dir_ / "new.rec";
  {
    recording::pb::Header h;
    h.set_schema_version(recording::legacy::kSchemaVersion);
    h.set_table_id("table-7");
    for (const recording::TopicInfo& t : recording::test::test_header().topics)
      h.add_topics(t.topic);
    recording::legacy::RecordingWriter w(old_rec.string(), h);
    for (const recording::test::Expected& e : recording::test::samples_of_every_type(10)) {
      recording::pb::Sample s;
      s.set_receive_unix_s(e.unix_s);
      s.set_receive_monotonic_s(e.monotonic_s);
      s.set_topic(e.topic);
      recording::legacy::set_payload(s, e.payload);
      w.write(s);
    }
  }
  const std::string refusal = old_rec.string() +
                              " is a FOOSREC1 (protobuf) recording; convert it with foos "
                              "recording convert " +
                              old_rec.string() + " NEW";
  for (const auto& [name, args] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"render-old", {"foos", "render", old_rec.string(), "--png", (dir_ / "x.png").string()}},
           {"replay-old", {"foos", "replay", old_rec.string(), "--dry-run"}}}) {
    auto p = spawn(name, args);
    EXPECT_EQ(p->wait(std::chrono::seconds(10)), 1) << name << ": " << p->output();
    EXPECT_NE(p->output().find(refusal), std::string::npos) << name << ": " << p->output();
  }
  auto convert =
      spawn("convert", {"foos", "recording", "convert", old_rec.string(), new_rec.string()});
  ASSERT_EQ(convert->wait(std::chrono::seconds(10)), 0) << convert->output();
  EXPECT_NE(convert->output().find("80 samples"), std::string::npos) << convert->output();
  auto replay = spawn("replay-new", {"foos", "replay", new_rec.string(), "--dry-run"});
  ASSERT_EQ(replay->wait(std::chrono::seconds(10)), 0) << replay->output();
  EXPECT_NE(replay->output().find("80 samples"), std::string::npos) << replay->output();
  EXPECT_NE(replay->output().find("foos/table_state: 10"), std::string::npos) << replay->output();
}

// SIGKILL mid-run (real-time clock, so samples keep coming): the file still reads, and its
// last sample was received within 1 s of the kill (the flush interval is 0.25 s).
TEST_F(RecorderProcesses, KilledRecorderLeavesAReadableFile) {
  start("rec-kill-9");
  const fs::path rec = dir_ / "killed.foosrec";
  auto rec_process = recorder(rec, table_id_);
  // No controls: the real-time clock ticks on without them, rods holding.
  auto sim = spawn("sim", {"foos-sim", "--table-id", table_id_, "--clock", "realtime",
                           "--duration-s", "10", "--serve"});
  ASSERT_TRUE(wait_for_matches(*rec_process)) << rec_process->output();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_TRUE(sim->running()) << sim->output();
  const double kill_unix_s = unix_now();
  rec_process->signal(SIGKILL);
  const auto status = rec_process->wait(std::chrono::seconds(5));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 128 + SIGKILL);
  sim->signal(SIGTERM);

  Recorded r;
  ASSERT_NO_THROW(r = read_recording(rec));
  ASSERT_GT(r.per_topic["foos/table_state"], 0u);
  const double lost_s = kill_unix_s - r.last_unix_s;
  std::printf("last sample %.3f s before the kill, %llu table states up to t = %.3f s, %s\n",
              lost_s, static_cast<unsigned long long>(r.per_topic["foos/table_state"]),
              r.last_time_s, r.truncated ? r.problem.c_str() : "no cut record");
  EXPECT_LT(lost_s, 1.0);
  EXPECT_GE(lost_s, -0.05);  // nothing after the kill (clock reads a few ms apart)
  // Over 2 s of real-time play before the kill, less what the last flush had not written:
  // tolerance 1 s.
  EXPECT_GT(r.last_time_s, 1.0);
  EXPECT_TRUE(sim->wait(std::chrono::seconds(5)).has_value());
  const int state_ticks = state_ticks_in_log(sim->output());
  ASSERT_GT(state_ticks, 0) << sim->output();
  for (size_t k = 1; k < r.table_state_ticks.size(); ++k)
    ASSERT_EQ(r.table_state_ticks[k], r.table_state_ticks[k - 1] + state_ticks);
}
