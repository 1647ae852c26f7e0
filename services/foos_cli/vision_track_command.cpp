// `foos vision track`: the ball pipeline offline (or on a live camera), one CSV row per frame.
#include "vision_track_command.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"
#include "foos/sim2d/table_config.h"
#include "foos/sim2d/table_model.h"
#include "foos/vision/calibration.h"
#include "foos/vision/pipeline.h"

namespace foos::cli {

namespace {

namespace fs = std::filesystem;

constexpr double kDefaultFps = 200;  // docs/spec.md's camera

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
  bool quiet = false;
};

// A refused input: the message names it; exit code kExitBadInput.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".pnm"})
    if (ext == e) return true;
  return false;
}

// An image as the detector takes it: 8-bit grey or BGR.
cv::Mat as_8bit(const cv::Mat& image, const std::string& name) {
  if (image.depth() != CV_8U)
    throw BadInput(name + ": only 8-bit images are read, this one has " +
                   std::to_string(8 * image.elemSize1()) + "-bit channels");
  if (image.channels() == 1 || image.channels() == 3) return image;
  cv::Mat out;
  if (image.channels() == 4) {
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
    return out;
  }
  throw BadInput(name + ": an image with " + std::to_string(image.channels()) + " channels");
}

cv::Mat read_image(const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw BadInput(file + ": no such image file");
  const cv::Mat image = cv::imread(file, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw BadInput(file + ": cannot read the image");
  return as_8bit(image, file);
}

// Frames in order, each with its capture time: images of a folder or glob (by name, at a fixed
// rate), a video file (at its own rate unless told), or a camera (timed by the clock when no
// rate is given).
class FrameSource {
 public:
  FrameSource(const std::string& input, std::optional<double> fps) {
    const bool all_digits = !input.empty() && std::all_of(input.begin(), input.end(), [](char c) {
      return std::isdigit(static_cast<unsigned char>(c));
    });
    if (all_digits || input.rfind("/dev/video", 0) == 0) {
      live_ = true;
      const bool opened =
          all_digits ? capture_.open(std::stoi(input), cv::CAP_V4L2) ||
                           capture_.open(std::stoi(input), cv::CAP_ANY)
                     : capture_.open(input, cv::CAP_V4L2) || capture_.open(input, cv::CAP_ANY);
      if (!opened || !capture_.isOpened()) throw BadInput(input + ": cannot open the camera");
      fps_ = fps.value_or(0);  // 0: the clock times the frames
      return;
    }
    if (input.find_first_of("*?[") != std::string::npos) {
      images_ = glob(input);
      if (images_.empty()) throw BadInput(input + ": no file matches");
      fps_ = fps.value_or(kDefaultFps);
      return;
    }
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      for (const fs::directory_entry& e : fs::directory_iterator(input, ec))
        if (e.is_regular_file() && is_image_file(e.path())) images_.push_back(e.path().string());
      std::sort(images_.begin(), images_.end());
      if (images_.empty())
        throw BadInput(input + ": the folder holds no images (.png, .jpg, .bmp, .tif, .pgm)");
      fps_ = fps.value_or(kDefaultFps);
      return;
    }
    if (!fs::exists(input, ec)) throw BadInput(input + ": no such file, folder or camera");
    if (is_image_file(input)) {
      images_ = {input};
      fps_ = fps.value_or(kDefaultFps);
      return;
    }
    if (!capture_.open(input, cv::CAP_ANY) || !capture_.isOpened())
      throw BadInput(input + ": cannot open it as a video");
    const double own = capture_.get(cv::CAP_PROP_FPS);
    fps_ = fps.value_or(own > 0 && own < 1e5 ? own : kDefaultFps);
  }

  // The next frame and its time; false at the end.
  bool next(cv::Mat& frame, double* time_s) {
    if (!images_.empty()) {
      if (index_ >= images_.size()) return false;
      name_ = images_[index_];
      frame = read_image(name_);
    } else {
      if (!capture_.read(raw_) || raw_.empty()) return false;
      name_ = "frame " + std::to_string(index_);
      frame = as_8bit(raw_, name_);
    }
    if (fps_ > 0) {
      *time_s = static_cast<double>(index_) / fps_;
    } else {
      const auto now = std::chrono::steady_clock::now();
      if (index_ == 0) start_ = now;
      *time_s = std::chrono::duration<double>(now - start_).count();
    }
    ++index_;
    return true;
  }
  const std::string& name() const { return name_; }
  double fps() const { return fps_; }
  bool live() const { return live_; }

 private:
  // A glob in the file name part (the folder part is taken as it is), in name order.
  static std::vector<std::string> glob(const std::string& pattern) {
    const fs::path p(pattern);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    const std::string name = p.filename().string();
    if (dir.string().find_first_of("*?[") != std::string::npos)
      throw BadInput(pattern + ": wildcards only in the file name, not in folders");
    std::vector<std::string> out;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file() && fnmatch(name.c_str(), e.path().filename().c_str(), 0) == 0)
        out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
  }

  std::vector<std::string> images_;
  cv::VideoCapture capture_;
  cv::Mat raw_;
  size_t index_ = 0;
  double fps_ = 0;
  bool live_ = false;
  std::string name_;
  std::chrono::steady_clock::time_point start_;
};

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

void check_size(const cv::Mat& frame, const vision::Calibration& c, const std::string& what) {
  if (frame.cols != c.intrinsics.width || frame.rows != c.intrinsics.height)
    throw BadInput(what + " is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
                   ", the camera file is for " + std::to_string(c.intrinsics.width) + "x" +
                   std::to_string(c.intrinsics.height));
}

int run(const TrackOptions& o) {
  // Errors are reported here, in one line each; OpenCV would add its own warnings.
  const auto log_level = cv::utils::logging::getLogLevel();
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  struct RestoreLog {
    cv::utils::logging::LogLevel level;
    ~RestoreLog() { cv::utils::logging::setLogLevel(level); }
  } restore_log{log_level};

  const vision::Calibration calibration = vision::load_calibration(o.camera);
  vision::DetectorConfig detector;
  vision::TrackerConfig tracker;
  if (!o.detector.empty()) {
    const config::Node root = config::Node::load_file(o.detector);
    detector = vision::load_detector_config(root.child("detector"));
    tracker = vision::load_tracker_config(root.child("tracker"));
    root.finish();
  }
  const sim2d::TableConfig table =
      o.table.empty() ? sim2d::TableConfig::defaults() : sim2d::load_table_config(o.table);
  const vision::TrackerGeometry geometry = vision::TrackerGeometry::of(sim2d::build_model(table));
  vision::BallPipeline pipeline(calibration, detector, tracker, geometry);
  for (const std::string& file : o.backgrounds) {
    const cv::Mat image = read_image(file);
    check_size(image, calibration, file);
    pipeline.learn_background(image);
  }

  FrameSource source(o.input, o.fps);
  std::FILE* csv = std::fopen(o.csv.c_str(), "w");
  if (!csv) {
    std::fprintf(stderr, "foos vision track: %s: cannot write the file\n", o.csv.c_str());
    return kExitFailed;
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv_closer(csv, std::fclose);
  std::fprintf(csv,
               "frame,time_s,detected,lost,u_px,v_px,x_m,y_m,vx_mps,vy_mps,var_x_m2,var_y_m2,"
               "var_vx_m2ps2,var_vy_m2ps2\n");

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

  cv::Mat frame;
  double t = 0, first_t = 0, last_t = 0;
  long frames = 0, skipped = 0, detected = 0, lost = 0;
  double busy_s = 0, first_s = 0;
  while (!g_stop && (o.max_frames <= 0 || frames < o.max_frames) && source.next(frame, &t)) {
    check_size(frame, calibration, source.name());
    if (skipped < o.background_frames) {  // the empty table at the start
      pipeline.learn_background(frame);
      ++skipped;
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    const vision::BallEstimateV e = pipeline.process(frame, t);
    const double took_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The first frame searches the whole image and warms OpenCV up: reported apart.
    (frames == 0 ? first_s : busy_s) += took_s;
    const vision::Detection& d = pipeline.last_detection();
    if (frames == 0) first_t = t;
    last_t = t;
    detected += e.detected;
    lost += e.lost;
    std::fprintf(csv, "%ld,%.6f,%d,%d,", frames, t, e.detected ? 1 : 0, e.lost ? 1 : 0);
    if (d.found)
      std::fprintf(csv, "%.3f,%.3f,", d.pixel.x, d.pixel.y);
    else
      std::fprintf(csv, ",,");
    if (pipeline.tracker().initialised()) {
      const Eigen::Vector4d& s = e.state;
      const Eigen::Matrix4d& p = e.covariance;
      std::fprintf(csv, "%.6f,%.6f,%.5f,%.5f,%.6g,%.6g,%.6g,%.6g\n", s(0), s(1), s(2), s(3),
                   p(0, 0), p(1, 1), p(2, 2), p(3, 3));
    } else {
      std::fprintf(csv, ",,,,,,,\n");
    }
    ++frames;
  }
  if (std::ferror(csv) || std::fclose(csv_closer.release()) != 0) {
    std::fprintf(stderr, "foos vision track: %s: writing failed\n", o.csv.c_str());
    return kExitFailed;
  }
  if (frames == 0 && skipped == 0) throw BadInput(o.input + ": holds no frames");
  if (!o.quiet) {
    const double pct = frames > 0 ? 100.0 * detected / frames : 0;
    char rate[64] = "the camera's clock";
    if (source.fps() > 0) std::snprintf(rate, sizeof rate, "%g fps", source.fps());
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
                  "A video file, a folder of images or a quoted glob ('run/*.png'), taken in name "
                  "order, or a camera: an index (0) or /dev/videoN")
      ->required();
  app->add_option("--camera", o->camera, "Calibration file (foos vision calibrate)")->required();
  app->add_option("--csv", o->csv, "Write the track here")->required();
  app->add_option("--fps", o->fps,
                  "Frame rate for the frames' times (default: a video's own, else 200; a camera "
                  "without it is timed by the clock)")
      ->check(CLI::Range(0.001, 1e6));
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
