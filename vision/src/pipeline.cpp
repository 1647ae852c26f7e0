#include "foos/vision/pipeline.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "foos/vision/sim_camera.h"

namespace foos::vision {

namespace {

// Table metres per pixel around `pixel`: the square root of the Jacobian's area scale.
double metres_per_pixel(const Calibration& c, const cv::Point2d& pixel) {
  const double s = std::sqrt(std::abs(c.jacobian(pixel).determinant()));
  if (!std::isfinite(s) || !(s > 0))
    throw std::invalid_argument("the calibration does not map the image centre onto the table");
  return s;
}

}  // namespace

BallPipeline::BallPipeline(const Calibration& calibration, const DetectorConfig& detector,
                           const TrackerConfig& tracker, const TrackerGeometry& geometry)
    : calibration_(calibration),
      detector_(detector),
      tracker_(tracker, geometry),
      metres_per_px_(metres_per_pixel(
          calibration, cv::Point2d(calibration.intrinsics.cx, calibration.intrinsics.cy))) {
  if (detector.ball_radius_px <= 0)
    detector_.set_ball_radius_px(geometry.ball_radius_m / metres_per_px_);
}

bool BallPipeline::last_detection_on_table(Eigen::Vector2d* xy) const {
  if (!last_on_table_) return false;
  *xy = last_xy_;
  return true;
}

BallEstimateV BallPipeline::process(const cv::Mat& frame, double capture_time_s) {
  const Intrinsics& in = calibration_.intrinsics;
  if (frame.cols != in.width || frame.rows != in.height)
    throw std::invalid_argument("the frame is " + std::to_string(frame.cols) + "x" +
                                std::to_string(frame.rows) + ", the calibration's image " +
                                std::to_string(in.width) + "x" + std::to_string(in.height));
  last_on_table_ = false;
  last_window_ = cv::Rect(0, 0, frame.cols, frame.rows);
  const BallEstimateV predicted = tracker_.estimate_at(capture_time_s);
  cv::Point2d centre;
  if (!predicted.lost && calibration_.table_to_pixel(predicted.state.head<2>(), &centre)) {
    // The window holds the configured margin plus three standard deviations of the predicted
    // position, up to four times the configured size (a long occlusion).
    const double sigma_m = std::sqrt(
        std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(
                          predicted.covariance.topLeftCorner<2, 2>(), Eigen::EigenvaluesOnly)
                          .eigenvalues()
                          .maxCoeff()));
    const int base = detector_.config().roi_half_size_px;
    const double grown = base + 3 * sigma_m / metres_per_px_;
    const int half = static_cast<int>(std::ceil(std::min(grown, 4.0 * base)));
    last_window_ = detector_.window_around(frame, centre, half);
  }
  last_detection_ = last_window_.empty() ? Detection{} : detector_.detect(frame, last_window_);

  last_outcome_ = UpdateOutcome::Refused;
  Eigen::Vector2d xy;
  if (last_detection_.found && calibration_.pixel_to_table(last_detection_.pixel, &xy)) {
    last_on_table_ = true;
    last_xy_ = xy;
    const Eigen::Matrix2d j = calibration_.jacobian(last_detection_.pixel);
    const double s = tracker_.config().pixel_noise_px;
    last_outcome_ = tracker_.update(capture_time_s, xy, s * s * j * j.transpose());
  }
  if (last_outcome_ == UpdateOutcome::Refused || last_outcome_ == UpdateOutcome::Rejected)
    tracker_.predict(capture_time_s);
  return tracker_.estimate();
}

BallPipeline load_pipeline(const PipelineFiles& files, const sim2d::TableModel& model,
                           double* sim_latency_s) {
  Calibration calibration;
  std::optional<SimCamera> sim;
  if (!files.sim_camera.empty()) {
    sim.emplace(load_sim_camera_config(files.sim_camera), model);
    calibration = Calibration::of(sim->camera(), model.ball_radius_m);
  } else if (!files.calibration.empty()) {
    calibration = load_calibration(files.calibration);
  } else {
    throw config::ConfigError("no camera: give a calibration file or a simulated camera's");
  }
  if (sim_latency_s) *sim_latency_s = sim ? sim->config().latency_s : 0.0;
  DetectorConfig detector = sim && sim->config().colour == SimCameraConfig::ColourMode::Bgr
                                ? DetectorConfig::colour_defaults()
                                : DetectorConfig::brightness_defaults();
  TrackerConfig tracker;
  if (!files.detector.empty()) {
    const config::Node root = config::Node::load_file(files.detector);
    detector = load_detector_config(root.child("detector"), detector);
    tracker = load_tracker_config(root.child("tracker"));
    root.finish();
  }
  BallPipeline pipeline(calibration, detector, tracker, TrackerGeometry::of(model));
  if (sim) pipeline.learn_background(sim->background());
  for (const std::string& file : files.backgrounds) {
    cv::Mat image;
    try {
      image = read_image_file(file);
    } catch (const FrameSourceError& e) {
      throw config::ConfigError(e.what());
    }
    if (image.size() != calibration.intrinsics.size())
      throw config::ConfigError(file + " is " + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + ", the calibration is for " +
                                std::to_string(calibration.intrinsics.width) + "x" +
                                std::to_string(calibration.intrinsics.height));
    pipeline.learn_background(image);
  }
  return pipeline;
}

TrackingLoop::TrackingLoop(BallPipeline pipeline, int background_frames)
    : pipeline_(std::move(pipeline)), background_left_(std::max(0, background_frames)) {}

TrackedFrame TrackingLoop::process(const Frame& frame) {
  const Intrinsics& in = pipeline_.calibration().intrinsics;
  if (frame.image.cols != in.width || frame.image.rows != in.height)
    throw std::invalid_argument(frame.name + " is " + std::to_string(frame.image.cols) + "x" +
                                std::to_string(frame.image.rows) + ", the calibration is for " +
                                std::to_string(in.width) + "x" + std::to_string(in.height));
  if (frame.image.type() != CV_8UC1 && frame.image.type() != CV_8UC3)
    throw std::invalid_argument(frame.name + ": not an 8-bit grey or BGR image");
  TrackedFrame out;
  if (background_left_ > 0) {
    pipeline_.learn_background(frame.image);
    --background_left_;
    out.background = true;
    out.estimate = pipeline_.tracker().estimate_at(frame.capture_time_s);
    return out;
  }
  const double measured_s = frame.capture_time_s - 0.5 * std::max(0.0, frame.exposure_s);
  const bool detected = pipeline_.process(frame.image, measured_s).detected;
  out.estimate = pipeline_.tracker().estimate_at(frame.capture_time_s);
  out.estimate.detected = detected;
  out.detection = pipeline_.last_detection();
  out.track = pipeline_.tracker().initialised();
  return out;
}

std::string track_csv_header() {
  return "frame,time_s,detected,lost,u_px,v_px,x_m,y_m,vx_mps,vy_mps,var_x_m2,var_y_m2,"
         "var_vx_m2ps2,var_vy_m2ps2,name\n";
}

namespace {

// A CSV field: quoted (quotes doubled) when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

}  // namespace

std::string track_csv_row(const Frame& frame, const TrackedFrame& t) {
  char buf[320];
  int n = std::snprintf(buf, sizeof buf, "%llu,%.6f,%d,%d,",
                        static_cast<unsigned long long>(frame.index), frame.capture_time_s,
                        t.estimate.detected ? 1 : 0, t.estimate.lost ? 1 : 0);
  std::string row(buf, n);
  const Detection& d = t.detection;
  if (d.found) {
    n = std::snprintf(buf, sizeof buf, "%.3f,%.3f,", d.pixel.x, d.pixel.y);
    row.append(buf, n);
  } else {
    row += ",,";
  }
  if (t.track) {
    const Eigen::Vector4d& s = t.estimate.state;
    const Eigen::Matrix4d& p = t.estimate.covariance;
    n = std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.5f,%.5f,%.6g,%.6g,%.6g,%.6g,", s(0), s(1), s(2),
                      s(3), p(0, 0), p(1, 1), p(2, 2), p(3, 3));
    row.append(buf, n);
  } else {
    row += ",,,,,,,,";
  }
  return row + csv_field(frame.name) + "\n";
}

cv::Mat draw_tracked(const cv::Mat& image, const TrackedFrame& t, const Calibration& calibration) {
  cv::Mat bgr;
  if (image.channels() == 1)
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  else
    bgr = image.clone();
  const Detection& d = t.detection;
  if (d.found) cv::circle(bgr, d.pixel, std::max(3, int(d.radius_px)), {0, 255, 0}, 1);
  cv::Point2d px;
  if (calibration.table_to_pixel(t.estimate.state.head<2>(), &px))
    cv::drawMarker(bgr, px, t.estimate.detected ? cv::Scalar(255, 0, 0) : cv::Scalar(0, 0, 255),
                   cv::MARKER_CROSS, 12, 1);
  return bgr;
}

TrackRecorder::TrackRecorder(const std::string& csv_path, const std::string& video_path,
                             double video_fps)
    : csv_path_(csv_path), video_path_(video_path), video_fps_(video_fps) {
  if (csv_path_.empty()) return;
  csv_.open(csv_path_);
  if (!csv_) throw std::runtime_error(csv_path_ + ": cannot write the file");
  csv_ << track_csv_header();
}

void TrackRecorder::record(const Frame& frame, const TrackedFrame& tracked,
                           const Calibration& calibration) {
  if (tracked.background) return;
  if (csv_.is_open()) csv_ << track_csv_row(frame, tracked);
  if (video_path_.empty()) return;
  const cv::Mat bgr = draw_tracked(frame.image, tracked, calibration);
  if (!video_) {
    video_.emplace(video_path_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), video_fps_,
                   bgr.size());
    if (!video_->isOpened()) throw std::runtime_error(video_path_ + ": cannot write the file");
  }
  video_->write(bgr);
}

void TrackRecorder::close() {
  if (video_) video_->release();
  video_.reset();
  if (!csv_.is_open()) return;
  csv_.close();
  if (csv_.fail()) throw std::runtime_error(csv_path_ + ": writing failed");
}

}  // namespace foos::vision
