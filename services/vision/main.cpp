// foos-vision: the ball tracker as a service. Takes images from one source — the simulated
// camera's `foos/camera_frame` on DDS, a V4L2 camera (cv::VideoCapture by index or device
// path) or a video file — finds and tracks the ball with the vision library, and publishes
// `foos/ball` (position, velocity, covariance, capture, estimate and publish times, detected or
// predicted) and diagnostics (fps, processing time per frame, detection rate).
//
// In lockstep (DDS source) it registers as a sensor: the simulator waits, on every tick that
// carried frames, for its ack, sent once the estimate of the tick's last frame is out, so no
// frame is skipped and a player deciding on that tick gets the estimate made from it.
//
// Bad frames (wrong size for the calibration, data length not width x height x channels, a
// channel count other than 1 or 3, another table's) are dropped, counted and logged.
#include <foosPubSubTypes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "foos/bus/bus.h"
#include "foos/config/yaml_config.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/vision/calibration.h"
#include "foos/vision/pipeline.h"
#include "foos/vision/sim_camera.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kName = "foos-vision";

struct Options {
  service::CommonOptions common;
  std::string source = "dds";  // dds | a camera index or /dev/videoN | a video file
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

// Seconds since an arbitrary start, for real cameras without a table clock.
double now_s() {
  static const auto t0 = Clock::now();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

class Vision {
 public:
  explicit Vision(const Options& o)
      : o_(o),
        model_(service::load_model(o.common)),
        participant_(kName, o.common.dds_profile),
        ball_writer_(participant_, bus::kBallTopic),
        control_writer_(participant_, bus::kSimControlTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        drops_(kName) {
    vision::Calibration calibration;
    std::optional<vision::SimCamera> sim;
    if (!o.sim_camera_file.empty()) {
      sim.emplace(vision::load_sim_camera_config(o.sim_camera_file), model_);
      calibration = vision::Calibration::of(sim->camera(), model_.ball_radius_m);
    } else if (!o.calibration_file.empty()) {
      calibration = vision::load_calibration(o.calibration_file);
    } else {
      throw config::ConfigError(
          "foos-vision: give --calibration CAM.yaml (a real camera) or "
          "--sim-camera SIM.yaml (the simulated one)");
    }
    // Default: the simulated camera's latency (capture to delivery), 0 for a real camera.
    predict_ahead_s_ = o.predict_ahead_s >= 0 ? o.predict_ahead_s
                       : sim                  ? sim->config().latency_s
                                              : 0.0;
    size_ = calibration.intrinsics.size();
    vision::DetectorConfig detector =
        o.sim_camera_file.empty() ||
                sim->config().colour == vision::SimCameraConfig::ColourMode::Grey
            ? vision::DetectorConfig::brightness_defaults()
            : vision::DetectorConfig::colour_defaults();
    vision::TrackerConfig tracker;
    if (!o.detector_file.empty()) {
      // The same file as `foos vision track --detector`: sections detector: and tracker:.
      const config::Node root = config::Node::load_file(o.detector_file);
      detector = vision::load_detector_config(root.child("detector"), detector);
      tracker = vision::load_tracker_config(root.child("tracker"));
      root.finish();
    }
    pipeline_.emplace(calibration, detector, tracker, vision::TrackerGeometry::of(model_));
    if (sim) pipeline_->learn_background(sim->background());
    if (!o.background_file.empty()) {
      const cv::Mat bg = cv::imread(o.background_file, cv::IMREAD_UNCHANGED);
      if (bg.empty())
        throw config::ConfigError("--background " + o.background_file + ": cannot read the image");
      pipeline_->learn_background(bg);
    }
    if (!o.csv.empty()) {
      csv_.open(o.csv);
      if (!csv_) throw std::runtime_error("--csv " + o.csv + ": cannot write");
      csv_ << "frame,time_s,detected,lost,u_px,v_px,x_m,y_m,vx_mps,vy_mps,var_x,var_y,var_vx,"
              "var_vy\n";
    }
  }

  int run() {
    service::log(kName, "table " + o_.common.table_id + ", source " + o_.source + ", " +
                            std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                            ", predicting " + std::to_string(predict_ahead_s_ * 1000) +
                            " ms ahead");
    const int code = o_.source == "dds" ? run_dds() : run_capture();
    std::lock_guard lock(mutex_);
    if (video_) video_->release();
    publish_diagnostics();
    service::log(kName, "stopped after " + std::to_string(frames_) + " frames, ball found in " +
                            std::to_string(found_) + "; dropped " +
                            std::to_string(drops_.dropped_count()) + " frames");
    return code;
  }

 private:
  int run_dds() {
    announce();
    frame_reader_.emplace(participant_, bus::kCameraFrameTopic,
                          [this](msg::CameraFrame&& f) { on_frame(f); });
    auto last = Clock::now();
    while (!bus::Shutdown::wait_for(std::chrono::milliseconds(100))) {
      if (Clock::now() - last > std::chrono::seconds(1)) {
        announce();
        std::lock_guard lock(mutex_);
        publish_diagnostics();
        last = Clock::now();
      }
    }
    frame_reader_.reset();
    return 0;
  }

  // A camera or a video file, read on this thread.
  int run_capture() {
    cv::VideoCapture cap;
    const bool is_index =
        !o_.source.empty() && std::all_of(o_.source.begin(), o_.source.end(), ::isdigit);
    const bool is_file = !is_index && o_.source.rfind("/dev/", 0) != 0;
    if (is_index ? !cap.open(std::stoi(o_.source), cv::CAP_V4L2) : !cap.open(o_.source))
      throw config::ConfigError("--source " + o_.source + ": cannot open it as " +
                                (is_index  ? "a camera index"
                                 : is_file ? "a video file"
                                           : "a camera"));
    if (!is_file) {
      if (o_.fps > 0) cap.set(cv::CAP_PROP_FPS, o_.fps);
      if (o_.exposure != 0) cap.set(cv::CAP_PROP_EXPOSURE, o_.exposure);
    }
    const double file_fps = o_.fps > 0 ? o_.fps : cap.get(cv::CAP_PROP_FPS);
    cv::Mat frame, first;
    uint64_t index = 0;
    int learnt = 0;
    cv::Mat background_sum;
    while (!bus::Shutdown::requested() && cap.read(frame)) {
      const double t = is_file ? index / (file_fps > 0 ? file_fps : 200.0) : now_s();
      if (learnt < o_.learn_background_frames) {
        cv::Mat f;
        frame.convertTo(f, CV_32F);
        background_sum = background_sum.empty() ? f : background_sum + f;
        if (++learnt == o_.learn_background_frames) {
          cv::Mat bg;
          background_sum.convertTo(bg, frame.type(), 1.0 / learnt);
          std::lock_guard lock(mutex_);
          pipeline_->learn_background(bg);
        }
        ++index;
        continue;
      }
      std::lock_guard lock(mutex_);
      process(frame, t, o_.exposure_s, index++, 0, false);
    }
    return 0;
  }

  void on_frame(const msg::CameraFrame& f) {
    std::lock_guard lock(mutex_);
    drops_.received();
    if (f.table_id() != o_.common.table_id)
      return drops_.drop("camera_frame for table '" + f.table_id() + "', not served here");
    if (f.channels() != 1 && f.channels() != 3)
      return drops_.drop("camera_frame with " + std::to_string(f.channels()) +
                         " channels (1 grey or 3 BGR)");
    if (f.width() != size_.width || f.height() != size_.height)
      return drops_.drop("camera_frame of " + std::to_string(f.width()) + "x" +
                         std::to_string(f.height()) + ", the calibration is for " +
                         std::to_string(size_.width) + "x" + std::to_string(size_.height));
    const size_t expected = size_t{f.width()} * f.height() * f.channels();
    if (f.data().size() != expected)
      return drops_.drop("camera_frame data of " + std::to_string(f.data().size()) +
                         " bytes, its size says " + std::to_string(expected));
    if (!std::isfinite(f.capture_time_s()))
      return drops_.drop("camera_frame capture time is not finite");
    // A view of the sample's bytes: no copy.
    const cv::Mat image(f.height(), f.width(), f.channels() == 1 ? CV_8UC1 : CV_8UC3,
                        const_cast<uint8_t*>(f.data().data()));
    process(image, f.capture_time_s(), f.exposure_s(), f.frame_index(), f.tick(), f.last_in_tick());
  }

  // mutex_ held.
  void process(const cv::Mat& image, double capture_s, double exposure_s, uint64_t index,
               uint64_t tick, bool ack) {
    const auto t0 = Clock::now();
    // A moving ball's blob is centred where it was in the middle of the exposure, which
    // ends at capture_s: that is when the measurement was taken.
    const double measured_s = capture_s - 0.5 * std::max(0.0, exposure_s);
    vision::BallEstimateV e = pipeline_->process(image, measured_s);
    const bool detected = e.detected;
    e = pipeline_->tracker().estimate_at(capture_s);
    e.detected = detected;
    const vision::BallEstimateV ahead =
        pipeline_->tracker().estimate_at(capture_s + predict_ahead_s_);
    processing_s_.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    ++frames_;
    found_ += e.detected;
    ++frames_since_diag_;
    found_since_diag_ += e.detected;

    msg::BallEstimate b;
    b.table_id(o_.common.table_id);
    b.tick(tick);
    b.capture_time_s(capture_s);
    b.estimate_time_s(capture_s + predict_ahead_s_);
    b.x_m(ahead.state[0]);
    b.y_m(ahead.state[1]);
    b.vx_mps(ahead.state[2]);
    b.vy_mps(ahead.state[3]);
    for (int i = 0; i < 16; ++i) b.covariance()[i] = ahead.covariance(i / 4, i % 4);
    b.detected(e.detected);
    b.lost(e.lost);
    b.publish_time_s(tick ? capture_s : now_s());
    ball_writer_.write(b);
    if (ack) {
      msg::SimControl a = registration();
      a.kind(static_cast<uint8_t>(lockstep::Kind::Ack));
      a.tick(tick);
      control_writer_.write(a);
    }
    if (csv_) write_csv(index, capture_s, e);
    if (!o_.debug_video.empty()) write_debug(image, e);
  }

  void write_csv(uint64_t index, double t, const vision::BallEstimateV& e) {
    const vision::Detection& d = pipeline_->last_detection();
    char line[512];
    std::snprintf(
        line, sizeof line, "%llu,%.6f,%d,%d,%.3f,%.3f,%.6f,%.6f,%.5f,%.5f,%.3e,%.3e,%.3e,%.3e\n",
        static_cast<unsigned long long>(index), t, e.detected ? 1 : 0, e.lost ? 1 : 0,
        d.found ? d.pixel.x : NAN, d.found ? d.pixel.y : NAN, e.state[0], e.state[1], e.state[2],
        e.state[3], e.covariance(0, 0), e.covariance(1, 1), e.covariance(2, 2), e.covariance(3, 3));
    csv_ << line;
  }

  void write_debug(const cv::Mat& image, const vision::BallEstimateV& e) {
    cv::Mat bgr;
    if (image.channels() == 1)
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    else
      bgr = image.clone();
    const vision::Detection& d = pipeline_->last_detection();
    if (d.found) cv::circle(bgr, d.pixel, std::max(3, int(d.radius_px)), {0, 255, 0}, 1);
    cv::Point2d px;
    if (pipeline_->calibration().table_to_pixel({e.state[0], e.state[1]}, &px))
      cv::drawMarker(bgr, px, e.detected ? cv::Scalar(255, 0, 0) : cv::Scalar(0, 0, 255),
                     cv::MARKER_CROSS, 12, 1);
    if (!video_) {
      video_.emplace(o_.debug_video, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 50.0, bgr.size());
      if (!video_->isOpened())
        throw std::runtime_error("--debug-video " + o_.debug_video + ": cannot write");
    }
    video_->write(bgr);
  }

  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, kName, lockstep::Role::Sensor, 255, 1);
  }
  // Never with mutex_ held (foos-control's note: a sim_control write may be delivered at once).
  void announce() { control_writer_.write(registration()); }

  // mutex_ held.
  void publish_diagnostics() {
    double median = 0;
    if (!processing_s_.empty()) {
      std::nth_element(processing_s_.begin(), processing_s_.begin() + processing_s_.size() / 2,
                       processing_s_.end());
      median = processing_s_[processing_s_.size() / 2];
    }
    const double since = std::chrono::duration<double>(Clock::now() - last_diag_).count();
    msg::Diagnostics d = service::diagnostics(o_.common.table_id, kName, 0, drops_,
                                              since > 0 ? frames_since_diag_ / since : 0);
    d.processing_time_s(median);
    d.detection_rate(frames_since_diag_ ? double(found_since_diag_) / frames_since_diag_ : 0);
    diagnostics_writer_.write(d);
    processing_s_.clear();
    frames_since_diag_ = found_since_diag_ = 0;
    last_diag_ = Clock::now();
  }

  Options o_;
  sim2d::TableModel model_;
  double predict_ahead_s_ = 0;
  cv::Size size_;
  bus::Participant participant_;
  bus::Writer<msg::BallEstimate, msg::BallEstimatePubSubType> ball_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control_writer_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  service::DropCounter drops_;
  std::mutex mutex_;  // the pipeline and the counters: frames arrive on a reader's thread
  std::optional<vision::BallPipeline> pipeline_;
  std::ofstream csv_;
  std::optional<cv::VideoWriter> video_;
  std::vector<double> processing_s_;
  uint64_t frames_ = 0, found_ = 0, frames_since_diag_ = 0, found_since_diag_ = 0;
  Clock::time_point last_diag_ = Clock::now();
  // Last: no callback before the rest exists.
  std::optional<bus::Reader<msg::CameraFrame, msg::CameraFramePubSubType>> frame_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-vision: the ball tracker on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  app.add_option("--source", o.source,
                 "dds (foos/camera_frame), a camera (index or /dev/videoN) or a video file")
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
                 "camera/file: average the first N frames (an empty table) as the background")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fps", o.fps, "camera: requested frame rate; file: its frame rate")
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
