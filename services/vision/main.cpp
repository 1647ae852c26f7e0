// foos-vision: the ball tracker as a service; this file is its command line and DDS binding.
// Frames come from `foos/camera_frame` (checked in convert.cpp and pushed into a
// vision::PushedFrameSource by the reader's thread; bad ones dropped, counted and logged) or
// from vision::open_frame_source (a camera, a video, images); a worker thread runs them
// through vision::TrackingLoop, the loop `foos vision track` runs too, and publishes
// `foos/ball`. The main thread announces and publishes diagnostics every second.
//
// In lockstep (DDS source) it registers as a sensor: the simulator waits, on every tick that
// carried frames, for its ack, sent once the estimate of the tick's last frame is out, so no
// frame is skipped and a player deciding on that tick gets the estimate made from it.
#include <foosPubSubTypes.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "convert.h"
#include "foos/bus/bus.h"
#include "foos/config/yaml_config.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/service/validate.h"
#include "foos/vision/frame_source.h"
#include "foos/vision/pipeline.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kName = "foos-vision";

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Options {
  service::CommonOptions common;
  std::string source = "dds";  // dds | vision::open_frame_source's argument
  std::string calibration_file;
  std::string sim_camera_file;  // the exact geometry of a simulated camera instead
  std::string detector_file;
  std::string background_file;
  int learn_background_frames = 0;  // real cameras: the first frames show the empty table
  double fps = 0;                   // requested from a camera; a file's own rate if 0
  double exposure = 0;              // requested from a camera (CAP_PROP_EXPOSURE), 0: leave
  double exposure_s = 0;            // camera/file: the shutter time, for the blur's timing
  double predict_ahead_s = -1;      // <0: the simulated camera's latency, or 0
  std::string debug_video;
  std::string csv;
};

// --calibration or --sim-camera, --detector, --background: what the library builds from.
vision::PipelineFiles pipeline_files(const Options& o) {
  if (o.sim_camera_file.empty() && o.calibration_file.empty())
    throw config::ConfigError(
        "foos-vision: give --calibration CAM.yaml (a real camera) or "
        "--sim-camera SIM.yaml (the simulated one)");
  vision::PipelineFiles files{o.calibration_file, o.sim_camera_file, o.detector_file, {}};
  if (!o.background_file.empty()) files.backgrounds.push_back(o.background_file);
  return files;
}

class Vision {
 public:
  explicit Vision(const Options& o)
      : o_(o),
        model_(service::load_model(o.common)),
        loop_(vision::load_pipeline(pipeline_files(o), model_, &predict_ahead_s_),
              o.learn_background_frames),
        participant_(kName, o.common.dds_profile),
        ball_writer_(participant_, bus::kBallTopic),
        control_writer_(participant_, bus::kSimControlTopic),
        ack_writer_(participant_, bus::kSensorAckTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        drops_(kName),
        recorder_(o.csv, o.debug_video) {
    // Default: the simulated camera's latency (in predict_ahead_s_ now), 0 for a real camera.
    if (o.predict_ahead_s >= 0) predict_ahead_s_ = o.predict_ahead_s;
    size_ = loop_.pipeline().calibration().intrinsics.size();
    if (o.source == "dds") {
      pushed_ = std::make_shared<vision::PushedFrameSource>();
      source_ = pushed_;
    } else {
      try {
        source_ = vision::open_frame_source(o.source, o.fps, o.exposure);
      } catch (const vision::FrameSourceError& e) {
        throw config::ConfigError(std::string("--source ") + e.what());
      }
    }
  }

  int run() {
    service::log(kName, "table " + o_.common.table_id + ", source " + source_->describe() + ", " +
                            std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                            ", predicting " + std::to_string(predict_ahead_s_ * 1000) +
                            " ms ahead");
    if (pushed_)
      if (const std::string w = bus::socket_buffer_warning(); !w.empty()) service::log(kName, w);
    if (pushed_) {
      announce();
      frame_reader_.emplace(
          participant_, bus::kCameraFrameTopic, [this](msg::CameraFrame&& f) { on_frame(f); },
          false, service::checked<msg::CameraFrame>(o_.common.table_id));
    }
    std::thread worker([this] { track_frames(); });
    auto last = Clock::now();
    while (!bus::Shutdown::wait_for(std::chrono::milliseconds(100)) && !done_) {
      if (Clock::now() - last > std::chrono::seconds(1)) {
        if (pushed_) announce();
        std::lock_guard lock(mutex_);
        publish_diagnostics();
        last = Clock::now();
      }
    }
    frame_reader_.reset();
    if (pushed_) pushed_->close();
    worker.join();
    if (error_) std::rethrow_exception(error_);
    recorder_.close();
    std::lock_guard lock(mutex_);
    publish_diagnostics();
    service::log(kName, "stopped after " + std::to_string(stats_.frames()) +
                            " frames, ball found in " + std::to_string(stats_.found()) +
                            "; dropped " + std::to_string(drops_.dropped_count()) + " frames");
    return 0;
  }

 private:
  // The worker: every frame of the source, until its end or shutdown.
  void track_frames() {
    try {
      while (!bus::Shutdown::requested()) {
        std::optional<vision::Frame> f = source_->next();
        if (!f) break;
        if (!pushed_) f->exposure_s = o_.exposure_s;  // DDS frames carry their own
        process(*f);
      }
    } catch (...) {
      error_ = std::current_exception();
    }
    done_ = true;
  }

  // The reader's thread: checks a sample and hands it to the worker.
  void on_frame(const msg::CameraFrame& m) {
    drops_.received();
    std::string why;
    std::optional<vision::Frame> f = vision_service::frame_of(m, size_, &why);
    if (!f) return drops_.drop("not the calibrated size", why);
    if (!pushed_->push(std::move(*f)))
      drops_.drop("pushed out", "a camera_frame pushed out by newer ones before it was tracked");
  }

  // The worker: one frame through the loop, its estimate out.
  void process(const vision::Frame& f) {
    const auto t0 = Clock::now();
    const vision::TrackedFrame t = loop_.process(f);
    const vision::BallEstimateV ahead = loop_.estimate_at(f.capture_time_s + predict_ahead_s_);
    const double took_s = seconds_since(t0);
    if (!t.background) {
      std::lock_guard lock(mutex_);
      stats_.add(took_s, t.estimate.detected);
    }
    // Background frames too (lost: no track yet), on the frame's clock: the table's in
    // lockstep, else capture plus the time since the frame was read.
    const double publish_s = f.capture_time_s + (f.tick ? 0 : seconds_since(t0));
    ball_writer_.write(vision_service::ball_msg(o_.common.table_id, f, t.estimate, ahead,
                                                predict_ahead_s_, publish_s));
    if (f.last_in_tick) {
      msg::SimControl a = registration();
      a.kind(static_cast<uint8_t>(lockstep::Kind::Ack));
      a.tick(f.tick);
      a.epoch(f.epoch);
      ack_writer_.write(a);
    }
    recorder_.record(f, t, loop_.pipeline().calibration());
  }

  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, kName, lockstep::Role::Sensor, 255, 1);
  }
  // Never with mutex_ held (foos-control's note: a sim_control write may be delivered at once).
  void announce() { control_writer_.write(registration()); }

  // mutex_ held.
  void publish_diagnostics() {
    diagnostics_writer_.write(stats_.take(o_.common.table_id, kName, drops_));
  }

  Options o_;
  sim2d::TableModel model_;
  double predict_ahead_s_ = 0;
  vision::TrackingLoop loop_;  // the worker's
  cv::Size size_;
  bus::Participant participant_;
  bus::Writer<msg::BallEstimate, msg::BallEstimatePubSubType> ball_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> ack_writer_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  service::DropCounter drops_;
  std::shared_ptr<vision::FrameSource> source_;
  std::shared_ptr<vision::PushedFrameSource> pushed_;  // the DDS source, else null
  vision::TrackRecorder recorder_;                     // --csv, --debug-video: the worker's
  std::atomic<bool> done_{false};
  std::exception_ptr error_;
  std::mutex mutex_;  // the counters: the worker counts, the main thread publishes
  vision_service::FrameStats stats_;
  // Last: no callback before the rest exists.
  std::optional<bus::Reader<msg::CameraFrame, msg::CameraFramePubSubType>> frame_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-vision: the ball tracker on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  app.add_option("--source", o.source,
                 "dds (foos/camera_frame), a camera (index or /dev/videoN), a video file, a "
                 "folder or glob of images (natural order)")
      ->capture_default_str();
  app.add_option("--calibration", o.calibration_file,
                 "the camera's calibration (foos vision calibrate)")
      ->check(CLI::ExistingFile);
  app.add_option("--sim-camera", o.sim_camera_file,
                 "use the exact geometry of this simulated camera (vision/cameras/sim_*.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--detector", o.detector_file,
                 "detector and tracker settings (YAML, sections detector: and tracker:)")
      ->check(CLI::ExistingFile);
  app.add_option("--background", o.background_file, "an image of the empty table")
      ->check(CLI::ExistingFile);
  app.add_option("--learn-background-frames", o.learn_background_frames,
                 "learn the background from the first N frames (an empty table), each one")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
         "--fps", o.fps,
         "camera: requested frame rate; files: their rate (default a video's own, else 200)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--exposure", o.exposure, "camera: requested exposure (driver units)");
  app.add_option("--exposure-s", o.exposure_s,
                 "camera/file: the shutter time in seconds (a moving ball is measured at its "
                 "middle); DDS frames carry their own")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--predict-ahead-s", o.predict_ahead_s,
                 "publish the ball predicted this far past capture (default: the simulated "
                 "camera's latency, else 0)");
  app.add_option("--debug-video", o.debug_video, "write annotated frames to this MP4");
  app.add_option("--csv", o.csv, "write one row per frame (as foos vision track does)");
  return service::run_service(kName, argc, argv, app, [&] { return Vision(o).run(); });
}
