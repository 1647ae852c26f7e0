#include "render_command.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "foos/config/yaml_config.h"
#include "foos/recording/recording.h"
#include "foos/service/convert.h"
#include "foos/sim2d/render.h"
#include "foos/sim2d/table_config.h"
#include "foos/sim2d/table_model.h"
#include "recording_command.h"

namespace foos::cli {

namespace {

struct RenderOptions {
  std::string file;
  bool salvage = false;
  std::string video;
  std::string png;
  double fps = 50;
  double slowdown = 1;
};

// The table the recorder was told about (its file's text is in the header), else the default.
sim2d::TableModel model_of(const recording::Header& h, const std::string& file) {
  sim2d::TableConfig config = sim2d::TableConfig::defaults();
  if (!h.table_config_yaml.empty()) {
    const config::Node root =
        config::Node::load_string(h.table_config_yaml, file + " (recorded table config)");
    const config::Node table = root.child("table");
    root.finish();
    config = sim2d::parse_table_config(table);
  }
  return sim2d::build_model(config, h.seed);
}

int run(const RenderOptions& o) {
  if (o.video.empty() && o.png.empty()) {
    std::fprintf(stderr, "foos render: nothing to write: give --video and/or --png\n");
    return kExitBadInput;
  }
  recording::RecordingReader reader(o.file, read_mode(o.salvage));
  if (!reader.same_idl())
    std::fprintf(stderr,
                 "foos render: note: %s was recorded with another idl/foos.idl (sha256 %s; this "
                 "build's is %s)\n",
                 o.file.c_str(), reader.header().idl_sha256.c_str(),
                 recording::build_idl_sha256().c_str());
  const sim2d::TableModel model = model_of(reader.header(), o.file);
  std::optional<sim2d::VideoRecorder> video;
  if (!o.video.empty()) video.emplace(o.video, model, o.fps);

  // A frame per 1/(fps*slowdown) of simulated time, from the first state on. Frames are
  // anchored to that first time (anchor + k*interval) so rounding does not drift over a long
  // recording; a state repeats when frames are denser than ticks.
  const double interval_s = 1.0 / (o.fps * o.slowdown);
  constexpr double kTolerance_s = 1e-9;
  double anchor_s = 0, last_s = 0;
  uint64_t next_frame = 0, states = 0;
  std::optional<sim2d::TableState> state;
  recording::Sample s;
  msg::TableState m;
  while (reader.next(s)) {
    if (s.type != recording::type_name<msg::TableState>()) continue;
    if (!recording::decode(s.cdr, m)) {
      std::fprintf(stderr, "foos render: %s: table_state sample %llu (on %s) does not decode\n",
                   o.file.c_str(), static_cast<unsigned long long>(reader.samples_read()),
                   s.topic.c_str());
      return kExitFailed;
    }
    state = service::from_msg(model, m);
    const double t = state->time_s;
    // A simulator restarted (time back) or a jump (a long pause in a real-time clock would not
    // show: time stands still then): start a new run of frames instead of filling the gap.
    if (states++ == 0 || t + kTolerance_s < last_s || t - last_s > 1.0)
      anchor_s = t, next_frame = 0;
    last_s = t;
    if (!video) continue;
    while (t + kTolerance_s >= anchor_s + static_cast<double>(next_frame) * interval_s) {
      video->add(*state);
      ++next_frame;
    }
  }
  // A damaged file renders up to the damage and fails (exit 1) after; a file whose writer was
  // killed renders what it holds.
  print_salvaged("foos render", reader);
  if (reader.corrupt())
    std::fprintf(stderr, "foos render: %s (--salvage renders on past damage)\n",
                 reader.problem().c_str());
  else if (!reader.problem().empty())
    std::fprintf(stderr, "foos render: note: %s\n", reader.problem().c_str());
  if (!state) {
    std::fprintf(stderr, "foos render: %s holds no table_state sample\n", o.file.c_str());
    return kExitFailed;
  }
  if (video) {
    video->close();
    std::printf("%s: %d frames at %g fps (slowdown %g) from %llu table states, %.3f s of play\n",
                o.video.c_str(), video->frames(), o.fps, o.slowdown,
                static_cast<unsigned long long>(states), last_s - anchor_s);
  }
  if (!o.png.empty()) {
    sim2d::write_png(model, *state, o.png);
    std::printf("%s: the final state, t = %.3f s\n", o.png.c_str(), state->time_s);
  }
  return reader.corrupt() ? kExitFailed : kExitOk;
}

}  // namespace

Command add_render_command(CLI::App& foos) {
  // Shared with the callback, which runs after parsing, when this function has returned.
  auto options = std::make_shared<RenderOptions>();
  CLI::App* app = foos.add_subcommand(
      "render", "Render a recording's table states (foos-recorder) to an MP4 video and a PNG");
  app->add_option("file", options->file, "Recording file")->required();
  app->add_flag("--salvage", options->salvage,
                "skip damaged parts of the recording (each is named) and render on");
  app->add_option("--video", options->video, "Write an MP4 video of the recorded play");
  app->add_option("--png", options->png, "Write the last recorded state as a PNG image");
  app->add_option("--fps", options->fps, "Video frame rate")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  app->add_option("--slowdown", options->slowdown, "Slow motion factor (4 = four times slower)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  return {app, [options] {
            try {
              return run(*options);
            } catch (const config::ConfigError& e) {
              std::fprintf(stderr, "foos render: %s\n", e.what());
              return kExitBadInput;
            } catch (const std::exception& e) {
              std::fprintf(stderr, "foos render: %s\n", e.what());
              return kExitFailed;
            }
          }};
}

}  // namespace foos::cli
