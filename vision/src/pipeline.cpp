#include "foos/vision/pipeline.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

}  // namespace foos::vision
