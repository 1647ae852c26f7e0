// foos-recorder: writes every sample of one table's topics to a recording file
// (foos/recording/recording.h, FOOSREC2) for `foos replay` and `foos render`. Each sample is
// stored as its CDR bytes: the reader callback hands over the deserialized sample, which is
// serialized again with its type's PubSubType, the code its writer serialized it with. It is an
// observer and registers nothing with the simulator, so lockstep never waits for it; table_state
// and rod_feedback are reliable keep-all (bus/qos.cpp), so it still sees every tick, and a recorder
// that falls behind slows the simulator rather than losing ticks.
//
// SIGINT/SIGTERM: it stops listening, writes what it had received, closes the file and prints
// the samples per topic. SIGKILL: the file holds every chunk up to the last flush (at most
// --flush-interval-s old) and reads back without its index, the cut last chunk ignored. A
// recorder started on such a file (restarted after the kill) appends to it: a new segment
// after its last whole chunk, whose receive times go on from the old ones plus the gap, which
// it reports. A file its writer closed is replaced (--replace: any file).
#include <foosPubSubTypes.h>
#include <sys/resource.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "foos/bus/bus.h"
#include "foos/recording/recording.h"
#include "foos/service/heartbeat.h"
#include "foos/service/service.h"
#include "foos/service/validate.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kName = "foos-recorder";
constexpr std::chrono::milliseconds kBatchPeriod(10);

struct Options {
  service::CommonOptions common;
  std::string out;
  double flush_interval_s = 0.25;
  int chunk_kib = 256;
  std::string compression = "zlib";
  bool replace = false;  // a killed recorder's file too, instead of appending to it
};

// Every topic of idl/foos.idl but camera_frame: frames are large, best effort, and the vision
// output they lead to (foos/ball) is recorded.
constexpr size_t kTopics = 13;
std::array<std::string, kTopics> recorded_topics() {
  return {bus::kTableStateTopic,       bus::kRodFeedbackTopic,    bus::kBallTopic,
          bus::rod_command_topic(0),   bus::rod_command_topic(1), bus::motor_command_topic(0),
          bus::motor_command_topic(1), bus::kMatchTopic,          bus::kSimControlTopic,
          bus::kRefereeAckTopic,       bus::kSensorAckTopic,      bus::kPlayerAckTopic,
          bus::kDiagnosticsTopic};
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw std::runtime_error(path + ": cannot read the table file");
  return text.str();
}

// One sample on its way from a listener thread to the writing thread, stamped on arrival so
// that the queue's delay does not shift the recorded time, and serialized there.
struct Received {
  double unix_s = 0;
  double monotonic_s = 0;
  size_t topic = 0;
  std::string cdr;
  bus::Identity writer;  // under DDS Security: whom its writer authenticated as
};

class Recorder {
 public:
  Recorder(const Options& o, int argc, char** argv)
      : o_(o),
        topics_(recorded_topics()),
        start_(Clock::now()),
        start_unix_(std::chrono::system_clock::now()),
        writer_(o.out, header(argc, argv), writer_options(o),
                o.replace ? recording::RecordingWriter::Open::kCreate
                          : recording::RecordingWriter::Open::kAppend),
        monotonic_offset_s_(writer_.appended() ? writer_.appended()->monotonic_offset_s : 0),
        participant_(kName, o.common.dds_profile),
        drops_(kName) {
    service::log(kName, "recording table " + o_.common.table_id + " to " + o_.out + " (" +
                            std::to_string(topics_.size()) + " topics)");
    if (const auto& a = writer_.appended()) {
      char gap[32];
      std::snprintf(gap, sizeof gap, "%.3f", a->gap_s);
      service::log(kName, "appending a segment to " + o_.out +
                              ", which its writer did not close: " + std::to_string(a->samples) +
                              " samples in " + std::to_string(a->chunks) +
                              " whole chunks kept, a gap of " + gap +
                              " s since its last sample (nothing was recorded then)");
    }
    // Readers last: their callbacks use everything above.
    subscribe<msg::TableState, msg::TableStatePubSubType>(0);
    subscribe<msg::RodFeedback, msg::RodFeedbackPubSubType>(1);
    subscribe<msg::BallEstimate, msg::BallEstimatePubSubType>(2);
    subscribe<msg::RodCommands, msg::RodCommandsPubSubType>(3);
    subscribe<msg::RodCommands, msg::RodCommandsPubSubType>(4);
    subscribe<msg::MotorCommand, msg::MotorCommandPubSubType>(5);
    subscribe<msg::MotorCommand, msg::MotorCommandPubSubType>(6);
    subscribe<msg::MatchState, msg::MatchStatePubSubType>(7);
    subscribe<msg::SimControl, msg::SimControlPubSubType>(8);
    subscribe<msg::SimControl, msg::SimControlPubSubType>(9);
    subscribe<msg::SimControl, msg::SimControlPubSubType>(10);
    subscribe<msg::SimControl, msg::SimControlPubSubType>(11);
    subscribe<msg::Diagnostics, msg::DiagnosticsPubSubType>(12);
    static_assert(kTopics == 13);
  }

  int run() {
    // The samples are taken in batches, every 10 ms, not one by one as they arrive: a wake-up
    // per sample cost this thread about as much CPU as everything else it does, CPU that the
    // processes on lockstep's critical path need on a small machine.
    while (!bus::Shutdown::wait_for(kBatchPeriod)) {
      record_batch();
      writer_.flush_if_due();
      log_matches();
      heartbeat_.beat(0, drops_);
    }
    heartbeat_.beat(0, drops_, 0, /*now=*/true);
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
  // The topics in the order of recorded_topics(), each with the type subscribe() gives it.
  recording::Header header(int argc, char** argv) const {
    // A bad table file is refused (exit status 2) before the output file is touched.
    service::load_model(o_.common);
    recording::Header h;
    h.table_id = o_.common.table_id;
    if (!o_.common.table_file.empty()) h.table_config_yaml = read_text(o_.common.table_file);
    h.start_unix_s = std::chrono::duration<double>(start_unix_.time_since_epoch()).count();
    h.command_line.assign(argv, argv + argc);
    h.seed = o_.common.seed;
    h.idl_sha256 = recording::build_idl_sha256();
    h.idl_text = recording::build_idl_text();
    const std::array<std::string, kTopics> types = {
        recording::type_name<msg::TableState>(),   recording::type_name<msg::RodFeedback>(),
        recording::type_name<msg::BallEstimate>(), recording::type_name<msg::RodCommands>(),
        recording::type_name<msg::RodCommands>(),  recording::type_name<msg::MotorCommand>(),
        recording::type_name<msg::MotorCommand>(), recording::type_name<msg::MatchState>(),
        recording::type_name<msg::SimControl>(),   recording::type_name<msg::SimControl>(),
        recording::type_name<msg::SimControl>(),   recording::type_name<msg::SimControl>(),
        recording::type_name<msg::Diagnostics>()};
    for (size_t i = 0; i < kTopics; ++i) h.topics.push_back({topics_[i], types[i]});
    return h;
  }

  // Chunks of at most one flush interval of samples.
  static recording::WriterOptions writer_options(const Options& o) {
    recording::WriterOptions w;
    w.flush_interval = std::chrono::milliseconds(std::lround(o.flush_interval_s * 1000));
    w.chunk_span_s = o.flush_interval_s;
    w.chunk_bytes = static_cast<size_t>(o.chunk_kib) << 10;
    w.compression =
        o.compression == "none" ? recording::Compression::kNone : recording::Compression::kZlib;
    return w;
  }

  template <class T, class PubSubType>
  void subscribe(size_t index) {
    static_assert(std::is_same_v<typename PubSubType::type, T>);
    auto reader = std::make_shared<bus::Reader<T, PubSubType>>(
        participant_, topics_[index],
        std::function<void(T&&, const bus::Identity&)>(
            [this, index](T&& m, const bus::Identity& writer) {
              on_sample(index, std::move(m), writer);
            }),
        /*keep_all=*/true, service::checked<T>(o_.common.table_id));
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
  void on_sample(size_t index, T&& m, const bus::Identity& writer) {
    const auto now = Clock::now();
    const auto now_unix = std::chrono::system_clock::now();
    Received r{std::chrono::duration<double>(now_unix.time_since_epoch()).count(),
               monotonic_offset_s_ + std::chrono::duration<double>(now - start_).count(),
               index,
               {},
               writer};
    recording::encode(m, r.cdr);
    inbox_.push(std::move(r));
  }

  size_t record_batch() {
    batch_.clear();
    const size_t n = inbox_.drain(batch_);
    for (const Received& r : batch_) record(r);
    return n;
  }

  void record(const Received& r) {
    writer_.write(r.topic, r.monotonic_s, r.unix_s, r.cdr, r.writer.name, r.writer.role);
    ++counts_[r.topic];
  }

  void report() const {
    const double wall_s = std::chrono::duration<double>(Clock::now() - start_).count();
    // The process's CPU time, every thread's (the listeners serialize, this one writes).
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    const auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
    char cpu[64];
    std::snprintf(cpu, sizeof cpu, "; CPU %.3f s user, %.3f s system", seconds(ru.ru_utime),
                  seconds(ru.ru_stime));
    service::log(kName, "recorded " + std::to_string(writer_.samples()) + " samples (" +
                            std::to_string(writer_.bytes()) + " bytes, " +
                            std::to_string(writer_.chunks()) + " chunks) in " +
                            std::to_string(wall_s) + " s to " + o_.out + cpu);
    // Only this table's valid samples are recorded (service::validate, in the bus guard).
    const std::vector<bus::GuardCounts> guards = bus::guard_counts();
    for (size_t i = 0; i < topics_.size(); ++i) {
      std::string line = "  " + topics_[i] + ": " + std::to_string(counts_[i]);
      for (const bus::GuardCounts& g : guards) {
        if (g.topic != topics_[i]) continue;
        if (g.foreign) line += " (+" + std::to_string(g.foreign) + " of other tables";
        if (g.dropped_total())
          line += std::string(g.foreign ? ", +" : " (+") + std::to_string(g.dropped_total()) +
                  " refused";
        if (g.foreign || g.dropped_total()) line += ", not recorded)";
      }
      service::log(kName, line);
    }
  }

  Options o_;
  std::array<std::string, kTopics> topics_;
  Clock::time_point start_;
  std::chrono::system_clock::time_point start_unix_;
  recording::RecordingWriter writer_;  // used by the main thread only
  double monotonic_offset_s_;          // an appended segment's times go on from the file's
  std::array<uint64_t, kTopics> counts_{};
  bus::Participant participant_;
  service::DropCounter drops_;
  service::DiagnosticsHeartbeat heartbeat_{participant_, o_.common.table_id, kName};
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
  app.add_option("--out", o.out,
                 "recording file to write: a closed one is replaced, one whose recorder was "
                 "killed is appended to (a new segment)")
      ->required();
  app.add_flag("--replace", o.replace, "replace the file even if its recorder was killed");
  app.add_option("--flush-interval-s", o.flush_interval_s,
                 "wall time between writes to the OS; a SIGKILL loses at most this much")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  app.add_option("--chunk-kib", o.chunk_kib,
                 "a chunk's size before compression, at most (it also ends after "
                 "--flush-interval-s)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--compression", o.compression,
                 "how chunks are stored: zlib (deflate, level 1) or none")
      ->check(CLI::IsMember({"zlib", "none"}))
      ->capture_default_str();
  return service::run_service(kName, argc, argv, app,
                              [&] { return Recorder(o, argc, argv).run(); });
}
