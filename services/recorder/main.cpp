// foos-recorder: writes every sample of one table's topics to a recording file
// (foos/recording/recording.h) for `foos replay` and `foos render`. It is an observer and
// registers nothing with the simulator, so lockstep never waits for it; table_state and
// rod_feedback are reliable keep-all (bus/qos.cpp), so it still sees every tick, and a recorder
// that falls behind slows the simulator rather than losing ticks.
//
// SIGINT/SIGTERM: it stops listening, writes what it had received, closes the file and prints
// the samples per topic. SIGKILL: the file holds everything up to the last flush (at most
// --flush-interval-s old) and reads back with the cut last record ignored.
#include <foosPubSubTypes.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "foos/bus/bus.h"
#include "foos/recording/recording.h"
#include "foos/service/service.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kName = "foos-recorder";
constexpr std::chrono::milliseconds kBatchPeriod(10);

struct Options {
  service::CommonOptions common;
  std::string out;
  double flush_interval_s = 0.25;
};

// Every topic of idl/foos.idl but camera_frame: frames are large, best effort, and the vision
// output they lead to (foos/ball) is recorded.
constexpr size_t kTopics = 9;
std::array<std::string, kTopics> recorded_topics() {
  return {bus::kTableStateTopic,     bus::kRodFeedbackTopic,    bus::kBallTopic,
          bus::rod_command_topic(0), bus::rod_command_topic(1), bus::kMotorCommandTopic,
          bus::kMatchTopic,          bus::kSimControlTopic,     bus::kDiagnosticsTopic};
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw std::runtime_error(path + ": cannot read the table file");
  return text.str();
}

// One sample on its way from a listener thread to the writing thread, stamped on arrival so
// that the queue's delay does not shift the recorded time.
struct Received {
  double unix_s = 0;
  double monotonic_s = 0;
  size_t topic = 0;
  recording::Payload payload;
};

class Recorder {
 public:
  Recorder(const Options& o, int argc, char** argv)
      : o_(o),
        topics_(recorded_topics()),
        start_(Clock::now()),
        start_unix_(std::chrono::system_clock::now()),
        writer_(o.out, header(argc, argv),
                std::chrono::milliseconds(std::lround(o.flush_interval_s * 1000))),
        participant_(kName, o.common.dds_profile),
        drops_(kName) {
    service::log(kName, "recording table " + o_.common.table_id + " to " + o_.out + " (" +
                            std::to_string(topics_.size()) + " topics)");
    // Readers last: their callbacks use everything above.
    subscribe<msg::TableState, msg::TableStatePubSubType>(0);
    subscribe<msg::RodFeedback, msg::RodFeedbackPubSubType>(1);
    subscribe<msg::BallEstimate, msg::BallEstimatePubSubType>(2);
    subscribe<msg::RodCommands, msg::RodCommandsPubSubType>(3);
    subscribe<msg::RodCommands, msg::RodCommandsPubSubType>(4);
    subscribe<msg::MotorCommand, msg::MotorCommandPubSubType>(5);
    subscribe<msg::MatchState, msg::MatchStatePubSubType>(6);
    subscribe<msg::SimControl, msg::SimControlPubSubType>(7);
    subscribe<msg::Diagnostics, msg::DiagnosticsPubSubType>(8);
  }

  int run() {
    // The samples are taken in batches, every 10 ms, not one by one as they arrive: a wake-up
    // per sample cost this thread about as much CPU as everything else it does, CPU that the
    // processes on lockstep's critical path need on a small machine.
    while (!bus::Shutdown::wait_for(kBatchPeriod)) {
      record_batch();
      writer_.flush_if_due();
      log_matches();
    }
    // The cluster stops every process at once: samples its writers sent just before their
    // end may still be on their way. Keep listening until 200 ms pass without one (2 s at most).
    const auto stop_at = Clock::now();
    auto last_sample = stop_at;
    while (Clock::now() - last_sample < std::chrono::milliseconds(200) &&
           Clock::now() - stop_at < std::chrono::seconds(2)) {
      if (record_batch() > 0) last_sample = Clock::now();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    // No callback runs once the readers are gone, so the drain below ends and misses nothing
    // that was received.
    readers_.clear();
    record_batch();
    writer_.close();
    report();
    return 0;
  }

 private:
  recording::pb::Header header(int argc, char** argv) const {
    // A bad table file is refused (exit status 2) before the output file is touched.
    service::load_model(o_.common);
    recording::pb::Header h;
    h.set_schema_version(recording::kSchemaVersion);
    h.set_table_id(o_.common.table_id);
    if (!o_.common.table_file.empty()) h.set_table_config_yaml(read_text(o_.common.table_file));
    h.set_start_unix_s(std::chrono::duration<double>(start_unix_.time_since_epoch()).count());
    for (int i = 0; i < argc; ++i) h.add_command_line(argv[i]);
    for (const std::string& t : topics_) h.add_topics(t);
    h.set_seed(o_.common.seed);
    return h;
  }

  template <class T, class PubSubType>
  void subscribe(size_t index) {
    auto reader = std::make_shared<bus::Reader<T, PubSubType>>(
        participant_, topics_[index], [this, index](T&& m) { on_sample(index, std::move(m)); },
        /*keep_all=*/true);
    readers_.push_back({reader, [r = reader.get()] { return r->matched(); }});
  }

  // Logged as they change, so that a user (or a test) sees when the recorder hears the
  // simulator: DDS delivers nothing written before the match.
  void log_matches() {
    for (size_t i = 0; i < readers_.size(); ++i) {
      const int n = readers_[i].matched();
      if (n == matched_[i]) continue;
      matched_[i] = n;
      service::log(kName, topics_[i] + ": " + std::to_string(n) + " writer(s)");
    }
  }

  template <class T>
  void on_sample(size_t index, T&& m) {
    const auto now = Clock::now();
    const auto now_unix = std::chrono::system_clock::now();
    if (m.table_id() != o_.common.table_id) {
      ++not_served_[index];
      drops_.drop(topics_[index] + " for table '" + m.table_id() + "', not served here");
      return;
    }
    inbox_.push(Received{std::chrono::duration<double>(now_unix.time_since_epoch()).count(),
                         std::chrono::duration<double>(now - start_).count(), index,
                         recording::Payload(std::move(m))});
  }

  size_t record_batch() {
    batch_.clear();
    const size_t n = inbox_.drain(batch_);
    for (const Received& r : batch_) record(r);
    return n;
  }

  void record(const Received& r) {
    sample_.Clear();
    sample_.set_receive_unix_s(r.unix_s);
    sample_.set_receive_monotonic_s(r.monotonic_s);
    sample_.set_topic(topics_[r.topic]);
    recording::set_payload(sample_, r.payload);
    writer_.write(sample_);
    ++counts_[r.topic];
  }

  void report() const {
    const double wall_s = std::chrono::duration<double>(Clock::now() - start_).count();
    service::log(kName, "recorded " + std::to_string(writer_.samples()) + " samples (" +
                            std::to_string(writer_.bytes()) + " bytes) in " +
                            std::to_string(wall_s) + " s to " + o_.out);
    for (size_t i = 0; i < topics_.size(); ++i) {
      std::string line = "  " + topics_[i] + ": " + std::to_string(counts_[i]);
      if (const uint64_t n = not_served_[i].load())
        line += " (+" + std::to_string(n) + " of other tables, not recorded)";
      service::log(kName, line);
    }
  }

  Options o_;
  std::array<std::string, kTopics> topics_;
  Clock::time_point start_;
  std::chrono::system_clock::time_point start_unix_;
  recording::RecordingWriter writer_;  // used by the main thread only
  recording::pb::Sample sample_;       // reused: its buffers stay allocated
  std::array<uint64_t, kTopics> counts_{};
  std::array<std::atomic<uint64_t>, kTopics> not_served_{};
  bus::Participant participant_;
  service::DropCounter drops_;
  bus::Mailbox<Received> inbox_;
  std::vector<Received> batch_;  // used by the main thread only
  // Readers of different types; shared_ptr<void> keeps each one's own deleter. Declared after
  // the participant, so they are deleted before it.
  struct AnyReader {
    std::shared_ptr<void> reader;
    std::function<int()> matched;
  };
  std::vector<AnyReader> readers_;
  std::array<int, kTopics> matched_{};
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-recorder: records one table's DDS topics to a file"};
  Options o;
  service::add_common_options(app, o.common);
  app.add_option("--out", o.out, "recording file to write (replaced if it exists)")->required();
  app.add_option("--flush-interval-s", o.flush_interval_s,
                 "wall time between writes to the OS; a SIGKILL loses at most this much")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  return service::run_service(kName, argc, argv, app,
                              [&] { return Recorder(o, argc, argv).run(); });
}
