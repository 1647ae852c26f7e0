#include "recording_command.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "foos/bus/bus.h"
#include "foos/recording/legacy.h"
#include "foos/recording/recording.h"

namespace foos::cli {

namespace {

int convert(const std::string& from, const std::string& to) {
  const recording::legacy::ConvertResult r = recording::legacy::convert(from, to);
  std::printf("%s: %llu samples in %llu chunks, %llu bytes (from %s)\n", to.c_str(),
              static_cast<unsigned long long>(r.samples), static_cast<unsigned long long>(r.chunks),
              static_cast<unsigned long long>(r.bytes), from.c_str());
  if (r.end == recording::legacy::RecordingReader::End::kCorrupt) {
    std::fprintf(stderr, "foos recording convert: %s; %s holds the samples before the damage\n",
                 r.problem.c_str(), to.c_str());
    return kExitFailed;
  }
  if (!r.problem.empty()) std::printf("note: %s\n", r.problem.c_str());
  return kExitOk;
}

int info(const std::string& file, bool salvage) {
  recording::RecordingReader reader(file, read_mode(salvage));
  const recording::Header& h = reader.header();
  std::printf("%s: FOOSREC2 version %u, table %s, seed %llu, recorded at %.3f (unix s)\n",
              file.c_str(), static_cast<unsigned>(h.format_version), h.table_id.c_str(),
              static_cast<unsigned long long>(h.seed), h.start_unix_s);
  std::string argv;
  for (const std::string& a : h.command_line) argv += (argv.empty() ? "" : " ") + a;
  std::printf("command line: %s\n", argv.c_str());
  std::printf("table config: %s\n",
              h.table_config_yaml.empty() ? "the default table" : "recorded (YAML text)");
  std::printf("idl/foos.idl sha256 %s (%s this build's)\n", h.idl_sha256.c_str(),
              reader.same_idl() ? "the same as" : "not");
  std::printf("index: %s\n", reader.has_index()
                                 ? (std::to_string(reader.index().size()) + " chunks").c_str()
                                 : "none (its writer did not close it); the chunks are scanned");
  std::map<std::string, uint64_t> per_topic;
  // Under DDS Security (version 2): how many samples of each topic each identity wrote.
  std::map<std::string, std::map<std::string, uint64_t>> writers;
  recording::Sample s;
  double first = 0, last = 0;
  uint64_t n = 0;
  // The table's runs: a simulator that resumed from its state file starts a new epoch, whose
  // ticks begin again from the saved one (docs/spec.md 5.2); one started afresh, from 0.
  struct Run {
    uint32_t epoch;
    uint64_t first_tick, last_tick;
    double first_s, last_s;
    uint64_t states = 0;
    uint64_t step = 0;  // the smallest tick step between its states (the table_state period)
  };
  std::vector<Run> runs;
  msg::TableState state;
  while (reader.next(s)) {
    if (n++ == 0) first = s.receive_monotonic_s;
    last = s.receive_monotonic_s;
    ++per_topic[s.topic];
    if (!s.writer.empty()) ++writers[s.topic][s.writer + " (" + s.writer_role + ")"];
    if (s.topic != bus::kTableStateTopic || !recording::decode(s.cdr, state)) continue;
    if (runs.empty() || state.epoch() != runs.back().epoch || state.tick() < runs.back().last_tick)
      runs.push_back({state.epoch(), state.tick(), state.tick(), state.time_s(), state.time_s()});
    Run& run = runs.back();
    const uint64_t step = state.tick() - run.last_tick;
    if (step > 0 && (run.step == 0 || step < run.step)) run.step = step;
    run.last_tick = state.tick();
    run.last_s = state.time_s();
    ++run.states;
  }
  std::printf("%llu samples in %zu chunks over %.3f s of recording\n",
              static_cast<unsigned long long>(n), reader.chunks_read().size(), last - first);
  for (const recording::TopicInfo& t : h.topics) {
    const uint64_t count = per_topic[t.topic];
    std::printf("  %s (%s): %llu", t.topic.c_str(), t.type.c_str(),
                static_cast<unsigned long long>(count));
    uint64_t identified = 0;
    for (const auto& [who, k] : writers[t.topic]) {
      std::printf("%s %s %llu", identified == 0 ? "; written by" : ",", who.c_str(),
                  static_cast<unsigned long long>(k));
      identified += k;
    }
    if (identified > 0 && identified < count)
      std::printf(", no identity %llu", static_cast<unsigned long long>(count - identified));
    std::printf("\n");
  }
  const std::vector<recording::SegmentInfo>& segments = reader.segments();
  std::printf("segments: %zu%s\n", segments.size(),
              segments.size() > 1 ? " (the recorder was restarted)" : "");
  for (size_t i = 1; i < segments.size(); ++i)
    std::printf(
        "  segment %zu at byte %llu: after %llu samples and a gap of %.3f s without "
        "recording, its recorder started at %.3f (unix s)\n",
        i + 1, static_cast<unsigned long long>(segments[i].offset),
        static_cast<unsigned long long>(segments[i].samples_before), segments[i].gap_s,
        segments[i].start_unix_s);
  std::printf("table runs: %zu%s\n", runs.size(),
              runs.size() > 1 ? " (the simulator was restarted)" : "");
  for (size_t i = 0; i < runs.size(); ++i) {
    const Run& r = runs[i];
    std::printf("  epoch %u: ticks %llu-%llu, table time %.2f-%.2f s", r.epoch,
                static_cast<unsigned long long>(r.first_tick),
                static_cast<unsigned long long>(r.last_tick), r.first_s, r.last_s);
    // States the table published and the recording lacks (a recorder that was down).
    const uint64_t expected = r.step ? (r.last_tick - r.first_tick) / r.step + 1 : r.states;
    if (expected > r.states)
      std::printf(", %llu table states missing",
                  static_cast<unsigned long long>(expected - r.states));
    if (i > 0)
      std::printf(", resumed %.2f s of table time %s the previous run's last state",
                  std::abs(r.first_s - runs[i - 1].last_s),
                  r.first_s <= runs[i - 1].last_s ? "before" : "after");
    std::printf("\n");
  }
  print_salvaged("foos recording info", reader);
  if (reader.corrupt()) {
    std::fprintf(stderr, "foos recording info: %s (--salvage reads on past damage)\n",
                 reader.problem().c_str());
    return kExitFailed;
  }
  if (!reader.problem().empty()) std::printf("note: %s\n", reader.problem().c_str());
  return kExitOk;
}

}  // namespace

void print_salvaged(const char* command, const recording::RecordingReader& reader) {
  for (const recording::RecordingReader::Damage& d : reader.damage())
    std::fprintf(stderr, "%s: salvaged: %s; read on at byte %llu\n", command, d.problem.c_str(),
                 static_cast<unsigned long long>(d.resumed_at));
}

Command add_recording_convert_command(CLI::App& recording) {
  // Shared with the callback, which runs after parsing, when this function has returned.
  auto files = std::make_shared<std::pair<std::string, std::string>>();
  CLI::App* app = recording.add_subcommand(
      "convert", "Convert a FOOSREC1 (protobuf) recording to the FOOSREC2 (CDR) format");
  app->add_option("old", files->first, "FOOSREC1 recording")->required();
  app->add_option("new", files->second, "FOOSREC2 file to write (replaced if it exists)")
      ->required();
  return {app, [files] {
            try {
              return convert(files->first, files->second);
            } catch (const std::exception& e) {
              std::fprintf(stderr, "foos recording convert: %s\n", e.what());
              return kExitFailed;
            }
          }};
}

Command add_recording_info_command(CLI::App& recording) {
  auto file = std::make_shared<std::string>();
  auto salvage = std::make_shared<bool>(false);
  CLI::App* app = recording.add_subcommand(
      "info", "Print a recording's header, chunks and samples per topic, and check every CRC");
  app->add_option("file", *file, "Recording file")->required();
  app->add_flag("--salvage", *salvage,
                "skip damaged parts (each is named) and read on: exit 0 (without it, damage "
                "ends the read with exit 1)");
  return {app, [file, salvage] {
            try {
              return info(*file, *salvage);
            } catch (const std::exception& e) {
              std::fprintf(stderr, "foos recording info: %s\n", e.what());
              return kExitFailed;
            }
          }};
}

}  // namespace foos::cli
