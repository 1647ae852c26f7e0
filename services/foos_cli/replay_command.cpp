#include "replay_command.h"

#include <foosPubSubTypes.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "foos/bus/bus.h"
#include "foos/recording/recording.h"
#include "recording_command.h"

namespace foos::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct ReplayOptions {
  std::string file;
  bool salvage = false;
  double speed = 1.0;
  bool as_fast_as_possible = false;
  std::string table_id;             // empty: as recorded
  std::vector<std::string> topics;  // empty: every recorded topic
  std::string dds_profile;
  double wait_readers_s = 2.0;
  bool dry_run = false;
};

// One topic's writer, whatever its type.
class TopicWriter {
 public:
  virtual ~TopicWriter() = default;
  // Deserializes the stored bytes with the type's PubSubType and publishes them, under
  // `table_id` unless it is empty. False when the sample is not of this topic's type, its bytes
  // do not deserialize, or DDS refused it.
  virtual bool write(const recording::Sample& sample, const std::string& table_id) = 0;
  virtual int matched() const = 0;
};

template <class T, class PubSubType>
class TypedWriter : public TopicWriter {
 public:
  TypedWriter(bus::Participant& p, const std::string& topic) : writer_(p, topic) {}
  bool write(const recording::Sample& s, const std::string& table_id) override {
    if (s.type != recording::type_name<T>() || !recording::decode(s.cdr, m_)) return false;
    if (!table_id.empty()) m_.table_id(table_id);
    return writer_.write(m_);
  }
  int matched() const override { return writer_.matched(); }

 private:
  bus::Writer<T, PubSubType> writer_;
  T m_;  // reused: its sequences and strings stay allocated
};

// Null for a topic this build has no type for (a recording from a newer recorder).
std::unique_ptr<TopicWriter> make_writer(bus::Participant& p, const std::string& topic) {
  using namespace msg;
  if (topic == bus::kTableStateTopic)
    return std::make_unique<TypedWriter<TableState, TableStatePubSubType>>(p, topic);
  if (topic == bus::kRodFeedbackTopic)
    return std::make_unique<TypedWriter<RodFeedback, RodFeedbackPubSubType>>(p, topic);
  if (topic == bus::kBallTopic)
    return std::make_unique<TypedWriter<BallEstimate, BallEstimatePubSubType>>(p, topic);
  if (topic == bus::rod_command_topic(0) || topic == bus::rod_command_topic(1))
    return std::make_unique<TypedWriter<RodCommands, RodCommandsPubSubType>>(p, topic);
  if (topic == bus::motor_command_topic(0) || topic == bus::motor_command_topic(1))
    return std::make_unique<TypedWriter<MotorCommand, MotorCommandPubSubType>>(p, topic);
  if (topic == bus::kMatchTopic)
    return std::make_unique<TypedWriter<MatchState, MatchStatePubSubType>>(p, topic);
  if (topic == bus::kSimControlTopic || topic == bus::kRefereeAckTopic ||
      topic == bus::kSensorAckTopic || topic == bus::kPlayerAckTopic)
    return std::make_unique<TypedWriter<SimControl, SimControlPubSubType>>(p, topic);
  if (topic == bus::kDiagnosticsTopic)
    return std::make_unique<TypedWriter<Diagnostics, DiagnosticsPubSubType>>(p, topic);
  return nullptr;
}

// "table_state" and "foos/table_state" both name the topic.
std::string full_topic_name(const std::string& name) {
  return name.rfind("foos/", 0) == 0 ? name : "foos/" + name;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

struct Counts {
  std::map<std::string, uint64_t> per_topic;
  uint64_t total = 0;
  uint64_t refused = 0;  // DDS refused the write, or the sample did not decode as its type
};

void print_counts(const Counts& c) {
  for (const auto& [topic, n] : c.per_topic)
    std::printf("  %s: %llu\n", topic.c_str(), static_cast<unsigned long long>(n));
  if (c.refused > 0)
    std::printf("  not published (not of the topic's type, not decodable, or DDS refused): %llu\n",
                static_cast<unsigned long long>(c.refused));
}

// The end of the read: a damaged file is an error (exit 1) once what came before it was used; a
// file whose writer was killed is not (its last chunk is all it lost), but said.
int finish(const recording::RecordingReader& reader) {
  print_salvaged("foos replay", reader);
  if (reader.corrupt()) {
    std::fprintf(stderr, "foos replay: %s (--salvage replays on past damage)\n",
                 reader.problem().c_str());
    return kExitFailed;
  }
  if (!reader.problem().empty()) std::printf("note: %s\n", reader.problem().c_str());
  return kExitOk;
}

int run(const ReplayOptions& o) {
  recording::RecordingReader reader(o.file, read_mode(o.salvage));
  const recording::Header& h = reader.header();
  if (!reader.same_idl())
    std::fprintf(stderr,
                 "foos replay: note: %s was recorded with another idl/foos.idl (sha256 %s; this "
                 "build's is %s); a sample that does not decode is not published\n",
                 o.file.c_str(), h.idl_sha256.c_str(), recording::build_idl_sha256().c_str());

  std::vector<std::string> topics;
  for (const recording::TopicInfo& t : h.topics) topics.push_back(t.topic);
  if (!o.topics.empty()) {
    std::vector<std::string> chosen;
    for (const std::string& name : o.topics) {
      const std::string t = full_topic_name(name);
      if (std::find(topics.begin(), topics.end(), t) == topics.end()) {
        std::fprintf(stderr, "foos replay: topic '%s' is not in %s (it has: %s)\n", name.c_str(),
                     o.file.c_str(), joined(topics).c_str());
        return kExitBadInput;
      }
      if (std::find(chosen.begin(), chosen.end(), t) == chosen.end()) chosen.push_back(t);
    }
    topics = chosen;
  }
  std::printf("%s: table %s, recorded at %.3f (unix s), topics %s\n", o.file.c_str(),
              h.table_id.c_str(), h.start_unix_s, joined(topics).c_str());

  Counts counts;
  if (o.dry_run) {
    recording::Sample s;
    double first = 0, last = 0;
    while (reader.next(s)) {
      if (std::find(topics.begin(), topics.end(), s.topic) == topics.end()) continue;
      if (counts.total++ == 0) first = s.receive_monotonic_s;
      last = s.receive_monotonic_s;
      ++counts.per_topic[s.topic];
    }
    std::printf("%llu samples over %.3f s of recording\n",
                static_cast<unsigned long long>(counts.total), last - first);
    print_counts(counts);
    return finish(reader);
  }

  bus::Shutdown::install();
  bus::Participant participant("foos-replay", o.dds_profile);
  std::map<std::string, std::unique_ptr<TopicWriter>> writers;
  for (const std::string& t : topics) {
    if (auto w = make_writer(participant, t))
      writers.emplace(t, std::move(w));
    else
      std::fprintf(stderr, "foos replay: no type for topic %s in this build; skipped\n", t.c_str());
  }
  // Volatile topics give nothing to a reader that matches after the write, so give discovery
  // a moment; a topic no one reads does not hold the replay up past the wait.
  const auto wait_until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(o.wait_readers_s));
  while (Clock::now() < wait_until && !bus::Shutdown::requested() &&
         !std::all_of(writers.begin(), writers.end(),
                      [](const auto& w) { return w.second->matched() > 0; }))
    bus::Shutdown::wait_for(std::chrono::milliseconds(10));

  const double waited_s =
      o.wait_readers_s - std::chrono::duration<double>(wait_until - Clock::now()).count();
  const auto with_readers = std::count_if(writers.begin(), writers.end(),
                                          [](const auto& w) { return w.second->matched() > 0; });
  std::printf("%zu of %zu topics have readers (waited %.3f s)\n", static_cast<size_t>(with_readers),
              writers.size(), std::min(waited_s, o.wait_readers_s));

  const double speed = o.as_fast_as_possible ? 0 : o.speed;
  const auto start = Clock::now();
  bool have_first = false;
  double first_s = 0;
  recording::Sample s;
  while (!bus::Shutdown::requested() && reader.next(s)) {
    const auto it = writers.find(s.topic);
    if (it == writers.end()) continue;
    if (!have_first) first_s = s.receive_monotonic_s, have_first = true;
    if (speed > 0) {
      // Paced from the start, not from the previous sample, so sleeping late does not add up.
      const auto due =
          start + std::chrono::duration_cast<Clock::duration>(
                      std::chrono::duration<double>((s.receive_monotonic_s - first_s) / speed));
      if (due > Clock::now() && bus::Shutdown::wait_for(due - Clock::now())) break;
    }
    if (it->second->write(s, o.table_id)) {
      ++counts.per_topic[s.topic];
      ++counts.total;
    } else {
      ++counts.refused;
    }
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  // Reliable readers still owed samples would lose them when the writers go.
  const auto acked_at = Clock::now();
  // A reader acknowledges on the writer's heartbeat, which Fast DDS sends every 3 s by default,
  // so this can take that long after the last sample.
  const bool acked = participant.publisher()->wait_for_acknowledgments(
                         eprosima::fastrtps::Duration_t(5, 0)) == ReturnCode_t::RETCODE_OK;
  if (!acked)
    std::printf("not every reader acknowledged every sample in %.1f s\n",
                std::chrono::duration<double>(Clock::now() - acked_at).count());
  std::printf("replayed %llu samples in %.3f s%s\n", static_cast<unsigned long long>(counts.total),
              wall_s, bus::Shutdown::requested() ? " (interrupted)" : "");
  print_counts(counts);
  return finish(reader);
}

}  // namespace

Command add_replay_command(CLI::App& foos) {
  // Shared with the callback, which runs after parsing, when this function has returned.
  auto options = std::make_shared<ReplayOptions>();
  CLI::App* app = foos.add_subcommand(
      "replay", "Republish a recording (foos-recorder) on its DDS topics at the recorded pace");
  app->add_option("file", options->file, "Recording file")->required();
  app->add_flag("--salvage", options->salvage,
                "skip damaged parts of the recording (each is named) and replay on");
  auto* speed = app->add_option("--speed", options->speed, "Pace factor (2 = twice as fast)")
                    ->check(CLI::PositiveNumber)
                    ->capture_default_str();
  app->add_flag("--as-fast-as-possible", options->as_fast_as_possible,
                "Publish without pauses (reliable topics still wait for slow readers)")
      ->excludes(speed);
  app->add_option("--table-id", options->table_id,
                  "Publish under this table id instead of the recorded one");
  app->add_option("--topics", options->topics,
                  "Only these topics, comma separated (table_state or foos/table_state)")
      ->delimiter(',');
  app->add_option("--dds-profile", options->dds_profile,
                  "Fast DDS XML profile file (see deploy/dds/)");
  app->add_option("--wait-readers-s", options->wait_readers_s,
                  "Wait up to this long for readers on every topic before the first sample")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_flag("--dry-run", options->dry_run,
                "Read the file and print what would be published, without DDS");
  return {app, [options] {
            try {
              return run(*options);
            } catch (const std::exception& e) {
              std::fprintf(stderr, "foos replay: %s\n", e.what());
              return kExitFailed;
            }
          }};
}

}  // namespace foos::cli
