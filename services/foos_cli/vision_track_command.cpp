// `foos vision track`: the ball pipeline offline (or on a live camera), one CSV row per frame.
#include "vision_track_command.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <opencv2/core/utils/logger.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"
#include "foos/sim2d/table_config.h"
#include "foos/sim2d/table_model.h"
#include "foos/vision/calibration.h"
#include "foos/vision/frame_source.h"
#include "foos/vision/pipeline.h"

namespace foos::cli {

namespace {

struct TrackOptions {
  std::string input;
  std::string camera;
  std::string csv;
  std::optional<double> fps;
  std::string detector;
  std::vector<std::string> backgrounds;
  int background_frames = 0;
  std::string table;
  long max_frames = 0;
  double exposure_s = 0;
  bool quiet = false;
};

// A refused input: the message names it; exit code kExitBadInput.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

int run(const TrackOptions& o) {
  // Errors are reported here, in one line each; OpenCV would add its own warnings.
  const auto log_level = cv::utils::logging::getLogLevel();
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  struct RestoreLog {
    cv::utils::logging::LogLevel level;
    ~RestoreLog() { cv::utils::logging::setLogLevel(level); }
  } restore_log{log_level};

  const sim2d::TableConfig table =
      o.table.empty() ? sim2d::TableConfig::defaults() : sim2d::load_table_config(o.table);
  vision::TrackingLoop loop(
      vision::load_pipeline({o.camera, "", o.detector, o.backgrounds}, sim2d::build_model(table)),
      o.background_frames);
  const std::unique_ptr<vision::FrameSource> source =
      vision::open_frame_source(o.input, o.fps.value_or(0));
  vision::TrackRecorder recorder(o.csv);

  g_stop = 0;
  auto previous_int = std::signal(SIGINT, on_signal);
  auto previous_term = std::signal(SIGTERM, on_signal);
  struct Restore {
    void (*i)(int), (*t)(int);
    ~Restore() {
      std::signal(SIGINT, i);
      std::signal(SIGTERM, t);
    }
  } restore{previous_int, previous_term};

  double first_t = 0, last_t = 0;
  long frames = 0, skipped = 0, detected = 0, lost = 0;
  double busy_s = 0, first_s = 0;
  while (!g_stop && (o.max_frames <= 0 || frames < o.max_frames)) {
    std::optional<vision::Frame> frame = source->next();
    if (!frame) break;
    frame->exposure_s = o.exposure_s;
    const auto start = std::chrono::steady_clock::now();
    vision::TrackedFrame tracked;
    try {
      tracked = loop.process(*frame);
    } catch (const std::invalid_argument& e) {
      throw BadInput(o.input + ": " + e.what());
    }
    if (tracked.background) {  // the empty table at the start
      ++skipped;
      continue;
    }
    const double took_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The first frame searches the whole image and warms OpenCV up: reported apart.
    (frames == 0 ? first_s : busy_s) += took_s;
    if (frames == 0) first_t = frame->capture_time_s;
    last_t = frame->capture_time_s;
    detected += tracked.estimate.detected;
    lost += tracked.estimate.lost;
    recorder.record(*frame, tracked, loop.pipeline().calibration());
    ++frames;
  }
  recorder.close();
  if (frames == 0 && skipped == 0) throw BadInput(o.input + ": holds no frames");
  if (!o.quiet) {
    const double pct = frames > 0 ? 100.0 * detected / frames : 0;
    char rate[64] = "the camera's clock";
    if (source->fps() > 0) std::snprintf(rate, sizeof rate, "%g fps", source->fps());
    std::printf(
        "%s: %ld frames, %.3f s at %s%s; ball detected in %ld (%.1f%%), lost in %ld; pipeline "
        "%.3f ms on the first frame, %.3f ms per frame after\n",
        o.csv.c_str(), frames, last_t - first_t, rate,
        skipped > 0 ? (", after " + std::to_string(skipped) + " background frames").c_str() : "",
        detected, pct, lost, 1e3 * first_s, frames > 1 ? 1e3 * busy_s / (frames - 1) : 0.0);
  }
  return kExitOk;
}

}  // namespace

Command add_vision_track_command(CLI::App& vision) {
  // Shared with the callback, which runs after parsing, when this function has returned.
  auto o = std::make_shared<TrackOptions>();
  CLI::App* app = vision.add_subcommand(
      "track",
      "Track the ball in a video, a folder or glob of images, or a camera; one CSV row per "
      "frame (see vision/README.md, \"Detection and tracking\")");
  app->add_option("input", o->input,
                  "A video file, a folder of images or a quoted glob ('run/*.png'), taken in "
                  "natural order (f2 before f10), or a camera: an index (0) or /dev/videoN")
      ->required();
  app->add_option("--camera", o->camera, "Calibration file (foos vision calibrate)")->required();
  app->add_option("--csv", o->csv, "Write the track here")->required();
  app->add_option("--fps", o->fps,
                  "Frame rate for the frames' times (default: a video's own, else 200); a camera "
                  "is asked for it, and timed by the clock")
      ->check(CLI::Range(0.001, 1e6));
  app->add_option("--exposure-s", o->exposure_s,
                  "The shutter time in seconds: a moving ball is measured at its middle (as "
                  "foos-vision --exposure-s)")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--detector", o->detector,
                  "Detector and tracker settings: a YAML file with `detector:` and `tracker:`");
  app->add_option("--background", o->backgrounds,
                  "An image of the empty table; repeat for a mean over several")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--background-frames", o->background_frames,
                  "Learn the background from the input's first N frames (the table empty), "
                  "then track the rest")
      ->check(CLI::Range(0, 1000000));
  app->add_option("--table", o->table, "Table file (default: the Tornado-class table)");
  app->add_option("--max-frames", o->max_frames, "Stop after this many tracked frames (0: all)")
      ->check(CLI::Range(0L, 1000000000L));
  app->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  return {app, [o] {
            try {
              return run(*o);
            } catch (const BadInput& e) {
              std::fprintf(stderr, "foos vision track: %s\n", e.what());
              return kExitBadInput;
            } catch (const vision::FrameSourceError& e) {
              std::fprintf(stderr, "foos vision track: %s\n", e.what());
              return kExitBadInput;
            } catch (const config::ConfigError& e) {
              std::fprintf(stderr, "foos vision track: %s\n", e.what());
              return kExitBadInput;
            } catch (const std::invalid_argument& e) {
              std::fprintf(stderr, "foos vision track: %s\n", e.what());
              return kExitBadInput;
            } catch (const std::exception& e) {
              std::fprintf(stderr, "foos vision track: %s\n", e.what());
              return kExitFailed;
            }
          }};
}

}  // namespace foos::cli
